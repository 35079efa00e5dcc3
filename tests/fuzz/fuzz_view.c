/* SPDX-License-Identifier: MIT */
/* libFuzzer target: Radiance view options (strict and lenient), setup, and
 * the rays and locations of every pixel of a small picture. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = 0;
    for (int strict = 0; strict < 2; strict++) {
        lumx_view v;
        lumx_view_init(&v);
        /* -vf would read files: only the lenient parse sees it, and skips it */
        if (strict && strstr(text, "-vf"))
            continue;
        if (lumx_view_parse(&v, text, strict, "fuzz") < 0 || lumx_view_setup(&v) < 0)
            continue;
        uint32_t w = 7, h = 5;
        double pa = 1;
        (void)lumx_view_resolution(&v, &pa, &w, &h);
        for (uint64_t p = 0; p < (uint64_t)w * h && p < 64; p++) {
            double o[3], d[3], ip[3];
            if (lumx_view_pixel_ray(&v, w, h, p, o, d)) {
                double q[3] = {o[0] + d[0], o[1] + d[1], o[2] + d[2]};
                (void)lumx_view_locate(&v, q, ip);
            }
        }
        char buf[512];
        lumx_view_format(&v, buf, sizeof buf);
    }
    free(text);
    return 0;
}
