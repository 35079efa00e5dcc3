/* SPDX-License-Identifier: MIT */
/*
 * libFuzzer target: the time parser and formatter (lumx_time_parse,
 * lumx_time_format, lumx_time_split; formats/lmx.md §4.1).  The first input
 * byte picks the year (typical, leap, common), the rest is the text.  Checks
 * that whatever parses formats back to a time that parses to the same
 * minutes, and that splitting any double (huge, negative, NaN) is defined.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size > 256)
        return 0;
    static const int years[] = {0, 2024, 2023, 1900};
    int year = years[data[0] & 3];
    char text[260];
    memcpy(text, data + 1, size - 1);
    text[size - 1] = 0;
    double m;
    char buf[64];
    if (lumx_time_parse(text, year, &m) == 0) {
        lumx_time_format(m, year, buf, sizeof buf);
        double m2;
        /* the formatter writes seconds with 6 decimals: 1e-6 s = 1.7e-8 min */
        if (lumx_time_parse(buf, year, &m2) < 0 || !(fabs(m2 - m) <= 1e-7)) {
            fprintf(stderr, "\"%s\" -> %.17g min -> \"%s\" does not read back (%s)\n", text, m,
                    buf, lumx_errmsg());
            abort();
        }
    }
    /* any double through the splitter and formatter */
    if (size >= 9) {
        double v;
        memcpy(&v, data + 1, sizeof v);
        int mo, dd;
        double hh;
        lumx_time_split(v, year, &mo, &dd, &hh);
        lumx_time_format(v, year, buf, sizeof buf);
    }
    return 0;
}
