/* SPDX-License-Identifier: MIT */
/* libFuzzer target: the LMX reader, sequential and random access.
 * Build: ./configure --enable-fuzzing CC=clang; run: tests/fuzz/fuzz_lmx CORPUS */
#include <stdint.h>
#include <stdlib.h>

#include "../../src/common/lumx_internal.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Read through, but stop after 2^22 values: a valid file of zero tiles can
 * legitimately describe terabytes in a few kilobytes (40 bytes a tile), and
 * decoding them is work, not a bug; the fuzzer would only report timeouts. */
static void drain(lumx_source *s)
{
    const lumx_chunk *c;
    uint64_t done = 0;
    while (done < (UINT64_C(1) << 22) && lumx_source_next(s, &c) > 0)
        done += (uint64_t)c->nrows * c->ncols * c->ncomp;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = 64u << 20;
    for (int seekable = 0; seekable < 2; seekable++) {
        lumx_stream *s;
        if (lumx_stream_open_mem(&s, data, size, "fuzz.lmx") < 0)
            return 0;
        if (!seekable)
            lumx_stream_mem_unseekable(s);
        lumx_source *src;
        if (lumx_open_stream(&src, s, &o) < 0)
            continue;
        const lumx_header *h = lumx_source_header(src);
        if (lumx_source_can_read(src) && h->nrows != LUMX_UNKNOWN && h->nrows && h->ncols &&
            h->nrows * h->ncols * h->ncomp < (1u << 20)) {
            void *buf = malloc(h->nrows * h->ncols * h->ncomp * 8);
            int z;
            if (buf && lumx_source_read(src, 0, 0, h->nrows, h->ncols, buf, &z) == 0) {
            }
            free(buf);
        }
        drain(src);
        lumx_source_free(src);
    }
    return 0;
}
