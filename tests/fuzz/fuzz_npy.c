/* SPDX-License-Identifier: MIT */
/* libFuzzer target: NumPy .npy headers (the dict parser on its own) and
 * whole .npy files read as a source, from a pipe and from a file. */
#include <stdint.h>
#include <stdlib.h>

#include "../../formats/fmt_npy.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    npy_hdr h;
    (void)npy_header_parse(data, size, "fuzz.npy", &h);
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = 64u << 20;
    for (int seekable = 0; seekable < 2; seekable++) {
        lumx_stream *s;
        if (lumx_stream_open_mem(&s, data, size, "fuzz.npy") < 0)
            return 0;
        if (!seekable)
            lumx_stream_mem_unseekable(s);
        lumx_source *src;
        if (lumx_npy_open(&src, s, &o) < 0)
            continue;
        /* a shape may claim far more rows than the input holds (a stream
         * is read until it ends short): stop after 2^22 values */
        const lumx_chunk *c;
        uint64_t done = 0;
        while (done < (UINT64_C(1) << 22) && lumx_source_next(src, &c) > 0)
            done += (uint64_t)c->nrows * c->ncols * c->ncomp;
        if (seekable && lumx_source_header(src)->nrows && lumx_source_can_read(src)) {
            /* random access: the last element */
            uint8_t v[8 * LUMX_MAX_NCOMP];
            int zero;
            (void)lumx_source_read(src, lumx_source_header(src)->nrows - 1, lumx_source_header(src)->ncols - 1, 1, 1, v, &zero);
        }
        lumx_source_free(src);
    }
    return 0;
}
