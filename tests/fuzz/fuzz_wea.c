/* SPDX-License-Identifier: MIT */
/* libFuzzer target: the WEA reader and the sky of what it accepts.
 * Build: ./configure --enable-fuzzing CC=clang; run: tests/fuzz/run.sh */
#include "fuzz_weather.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_weather(data, size,
                 "place Here_There\nlatitude 37.7\nlongitude 122.2\ntime_zone 120\n"
                 "site_elevation 2\nweather_data_file_units 1\n");
    return 0;
}
