/* SPDX-License-Identifier: MIT */
/*
 * libFuzzer target: Radiance pictures read as matrices (formats/radiance.md
 * §2; formats/fmt_hdr_read.c's scanline decoder behind lumx_rad_open).  The
 * input is the scanline data; the first bytes choose the picture size and
 * the header (RGBE or XYZE, EXPOSURE), so that mutations spend their time in
 * the flat/run-length decoder rather than in the header.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "../../src/common/lumx_internal.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 3 || size > (1u << 20))
        return 0;
    /* widths around the 8 .. 0x7fff run-length range, small heights */
    unsigned w = 1 + (data[0] | (data[1] & 0x7f) << 8) % 300;
    unsigned hgt = 1 + data[2] % 17;
    if (data[1] & 0x80)
        w += 0x7fff - 150; /* straddle the largest run-length width */
    char head[256];
    int n = snprintf(head, sizeof head, "#?RADIANCE\n%sFORMAT=32-bit_rle_%s\n\n-Y %u +X %u\n",
                     data[2] & 0x40 ? "EXPOSURE=0.5\n" : "", data[2] & 0x80 ? "xyze" : "rgbe",
                     hgt, w);
    uint8_t *buf = malloc((size_t)n + size - 3);
    if (!buf)
        return 0;
    memcpy(buf, head, (size_t)n);
    memcpy(buf + n, data + 3, size - 3);
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = 64u << 20;
    o.tile_rows = 1 + data[0] % 5;
    o.tile_cols = 0;
    lumx_stream *s;
    if (lumx_stream_open_mem(&s, buf, (size_t)n + size - 3, "fuzz.hdr") == 0) {
        lumx_source *src;
        if (lumx_open_stream(&src, s, &o) == 0) {
            const lumx_chunk *c;
            uint64_t done = 0;
            while (done < (UINT64_C(1) << 22) && lumx_source_next(src, &c) > 0)
                done += (uint64_t)c->nrows * c->ncols * c->ncomp;
            lumx_source_free(src);
        }
    }
    free(buf);
    return 0;
}
