/* SPDX-License-Identifier: MIT */
/*
 * libFuzzer target: the LMX reader past its checksums.  fuzz_lmx sees almost
 * every mutation stopped by an XXH64 mismatch; here the checksums of every
 * record the input still has (header, tiles, index, end) are recomputed
 * before reading, so mutations of sizes, offsets, tile indices, codecs and
 * zstd payloads reach the structural checks and the decoder behind them.
 */
#include <stdint.h>
#include <stdlib.h>

#include "../../formats/fmt_lmx.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fix_checksums(uint8_t *b, size_t n)
{
    if (n < LMX_HDR_FIXED + 8 || memcmp(b, LMX_MAGIC, 8))
        return;
    uint64_t M = lumx_ld32(b + 48);
    if (LMX_HDR_FIXED + M + 8 > n)
        return;
    lumx_st64(b + LMX_HDR_FIXED + M, lumx_xxh64(b, LMX_HDR_FIXED + M, 0));
    uint64_t off = LMX_HDR_FIXED + M + 8;
    while (off + LMX_TILE_HDR <= n && !memcmp(b + off, "LMXT", 4)) {
        uint64_t P = lumx_ld64(b + off + 24);
        if (P > n - off - LMX_TILE_HDR)
            return;
        lumx_st64(b + off + 32, lmx_tile_sum(b + off, b + off + LMX_TILE_HDR, (size_t)P));
        off += LMX_TILE_HDR + P;
    }
    if (off + LMX_INDEX_FIXED <= n && !memcmp(b + off, "LMXI", 4)) {
        uint64_t N = lumx_ld64(b + off + 8);
        if (N < (n - off) / 8 && LMX_INDEX_FIXED + 8 * N + 8 <= n - off)
            lumx_st64(b + off + LMX_INDEX_FIXED + 8 * N,
                      lumx_xxh64(b + off, LMX_INDEX_FIXED + 8 * N, 0));
    }
    if (n >= LMX_END_SIZE && !memcmp(b + n - LMX_END_SIZE, "LMXE", 4))
        lumx_st64(b + n - LMX_END_SIZE + 32, lumx_xxh64(b + n - LMX_END_SIZE, 32, 0));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *b = malloc(size ? size : 1);
    if (!b)
        return 0;
    memcpy(b, data, size);
    fix_checksums(b, size);
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = 64u << 20;
    for (int seekable = 0; seekable < 2; seekable++) {
        lumx_stream *s;
        if (lumx_stream_open_mem(&s, b, size, "fuzz.lmx") < 0)
            break;
        if (!seekable)
            lumx_stream_mem_unseekable(s);
        lumx_source *src;
        if (lumx_lmx_open(&src, s, &o) < 0)
            continue;
        const lumx_header *h = lumx_source_header(src);
        /* random access: the whole matrix when small, else a corner */
        if (lumx_source_can_read(src) && h->nrows != LUMX_UNKNOWN && h->nrows) {
            uint64_t nr = h->nrows < 64 ? h->nrows : 64, nc = h->ncols < 64 ? h->ncols : 64;
            void *buf = malloc(nr * nc * h->ncomp * 8);
            int z;
            if (buf)
                (void)!lumx_source_read(src, h->nrows - nr, h->ncols - nc, nr, nc, buf, &z);
            free(buf);
            lumx_lmx_info info;
            (void)!lumx_lmx_info_get(src, &info);
        }
        const lumx_chunk *c;
        uint64_t done = 0;
        while (done < (UINT64_C(1) << 22) && lumx_source_next(src, &c) > 0)
            done += (uint64_t)c->nrows * c->ncols * c->ncomp;
        lumx_source_free(src);
    }
    free(b);
    return 0;
}
