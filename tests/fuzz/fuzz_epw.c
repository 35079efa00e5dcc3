/* SPDX-License-Identifier: MIT */
/* libFuzzer target: the EPW reader and the sky of what it accepts.
 * Build: ./configure --enable-fuzzing CC=clang; run: tests/fuzz/run.sh */
#include "fuzz_weather.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_weather(data, size,
                 "LOCATION,Here,ST,XYZ,TMY3,1,37.7,-122.2,-8.0,2.0\n"
                 "DESIGN CONDITIONS,0\nTYPICAL/EXTREME PERIODS,0\nGROUND TEMPERATURES,0\n"
                 "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0\nCOMMENTS 1,\nCOMMENTS 2,\n"
                 "DATA PERIODS,1,1,Data,Sunday, 1/ 1,12/31\n");
    return 0;
}
