/* SPDX-License-Identifier: MIT */
/* libFuzzer target: Radiance matrix headers and data (ascii, float, double,
 * RGBE pictures), from a pipe and from a file. */
#include <stdint.h>
#include <stdlib.h>

#include "../../src/common/lumx_internal.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = 64u << 20;
    for (int seekable = 0; seekable < 2; seekable++) {
        lumx_stream *s;
        if (lumx_stream_open_mem(&s, data, size, "fuzz.mtx") < 0)
            return 0;
        if (!seekable)
            lumx_stream_mem_unseekable(s);
        lumx_source *src;
        if (lumx_rad_open(&src, s, &o) < 0)
            continue;
        /* stop after 2^22 values: a run-length picture or a pipe without
         * NROWS can describe far more data than its size (that is work, not
         * a bug) */
        const lumx_chunk *c;
        uint64_t done = 0;
        while (done < (UINT64_C(1) << 22) && lumx_source_next(src, &c) > 0)
            done += (uint64_t)c->nrows * c->ncols * c->ncomp;
        lumx_source_free(src);
    }
    return 0;
}
