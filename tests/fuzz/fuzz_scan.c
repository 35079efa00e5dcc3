/* SPDX-License-Identifier: MIT */
/*
 * libFuzzer target: lumx_scan_double, the fast number scanner of ascii
 * matrices, against strtod.  It promises the correctly rounded value (what
 * strtod gives) for every token it accepts, and must never read past the end
 * of its buffer (the input is not NUL-terminated here, as in the reader).
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../src/common/lumx_internal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096)
        return 0;
    /* an exact-size heap copy, so that ASan sees any read past the end */
    char *buf = malloc(size ? size : 1);
    if (!buf)
        return 0;
    memcpy(buf, data, size);
    const char *p = buf, *end = buf + size;
    for (int guard = 0; guard < 4096; guard++) {
        const char *tok = p;
        double v;
        int r = lumx_scan_double(&p, end, &v);
        if (r <= 0)
            break;
        if (p <= tok || p > end) {
            fprintf(stderr, "scanner did not advance within the buffer\n");
            abort();
        }
        /* the token as strtod sees it */
        while (tok < p && (*tok == ' ' || *tok == '\t' || *tok == '\n' || *tok == '\r' ||
                           *tok == '\f' || *tok == '\v'))
            tok++;
        char t[160];
        size_t n = (size_t)(p - tok);
        if (n >= sizeof t)
            continue;
        memcpy(t, tok, n);
        t[n] = 0;
        char *e;
        errno = 0;
        double ref = strtod(t, &e);
        if (*e == 0 && memcmp(&ref, &v, sizeof v) != 0 && !(ref != ref && v != v)) {
            fprintf(stderr, "\"%s\": scanned %.17g, strtod %.17g\n", t, v, ref);
            abort();
        }
        if (p < end && *p == ',')
            p++;
    }
    free(buf);
    return 0;
}
