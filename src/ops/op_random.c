/* SPDX-License-Identifier: MIT */
/*
 * Deterministic random matrices.  Element (r, c, k) = lo + (hi-lo) * u where
 * u is the top 53 bits of splitmix64(splitmix64(seed) ^ index) / 2^53 (the seed
 * mixed first, so that seeds differ in values, not only in order): a pure
 * function of the position, so tiles can be made in any order on any thread.
 * Class: chunk-local; memory: one tile.
 */
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

typedef struct rnd {
    lumx_source base;
    lumx_random_opts ro;
    uint64_t seedmix; /* splitmix(seed) */
    uint64_t ti, tj;
    void *tile;
    lumx_chunk chunk;
} rnd;

static inline uint64_t splitmix(uint64_t x)
{
    x += UINT64_C(0x9E3779B97F4A7C15);
    x = (x ^ (x >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    x = (x ^ (x >> 27)) * UINT64_C(0x94D049BB133111EB);
    return x ^ (x >> 31);
}

static int row_zero(const rnd *g, uint64_t r)
{
    if (g->ro.zero_rows <= 0)
        return 0;
    double u = (double)(splitmix(g->ro.seed * 31 + r + UINT64_C(0x5bd1e995)) >> 11) * 0x1p-53;
    return u < g->ro.zero_rows;
}

static void fill(const rnd *g, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst)
{
    const lumx_header *h = &g->base.hdr;
    double span = g->ro.hi - g->ro.lo;
    size_t o = 0;
    for (uint64_t r = r0; r < r0 + nr; r++) {
        int zr = row_zero(g, r);
        for (uint64_t c = c0; c < c0 + nc; c++) {
            int z = zr || (g->ro.night && ((c % 24) < 6 || (c % 24) >= 18));
            for (uint32_t k = 0; k < h->ncomp; k++, o++) {
                double v = 0;
                if (!z) {
                    uint64_t idx = (r * h->ncols + c) * h->ncomp + k;
                    v = g->ro.lo + span * (double)(splitmix(g->seedmix ^ idx) >> 11) * 0x1p-53;
                }
                if (h->dtype == LUMX_F32)
                    ((float *)dst)[o] = (float)v;
                else
                    ((double *)dst)[o] = v;
            }
        }
    }
}

static int rnd_next(lumx_source *s, const lumx_chunk **out)
{
    rnd *g = (rnd *)s;
    const lumx_header *h = &s->hdr;
    if (g->ti * h->tile_rows >= h->nrows)
        return 0;
    uint64_t r0 = g->ti * h->tile_rows, c0 = g->tj * h->tile_cols;
    uint64_t nr = LUMX_MIN(h->tile_rows, h->nrows - r0), nc = LUMX_MIN(h->tile_cols, h->ncols - c0);
    fill(g, r0, c0, nr, nc, g->tile);
    g->chunk = (lumx_chunk){.row0 = r0, .col0 = c0, .nrows = (uint32_t)nr, .ncols = (uint32_t)nc,
                            .ncomp = h->ncomp, .dtype = h->dtype, .zero = 0, .data = g->tile};
    if (++g->tj * h->tile_cols >= h->ncols) {
        g->tj = 0;
        g->ti++;
    }
    *out = &g->chunk;
    return 1;
}

static int rnd_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                    void *dst, int *zero)
{
    fill((rnd *)s, r0, c0, nr, nc, dst);
    *zero = 0;
    return 0;
}

static void rnd_destroy(lumx_source *s)
{
    rnd *g = (rnd *)s;
    free(g->tile);
    lumx_source_base_free(s);
    free(g);
}

static const lumx_source_ops rnd_ops = {"random", rnd_next, rnd_read, rnd_destroy};

int lumx_random_new(lumx_source **out, const lumx_header *h, const lumx_random_opts *ro)
{
    *out = NULL;
    rnd *g = lumx_calloc(1, sizeof *g);
    if (!g)
        return LUMX_ENOMEM;
    int rc = lumx_source_base_init(&g->base, &rnd_ops, "random");
    if (rc == 0) {
        lumx_header_free(&g->base.hdr);
        rc = lumx_header_copy(&g->base.hdr, h);
    }
    lumx_header *gh = &g->base.hdr;
    if (rc == 0 && gh->nrows == LUMX_UNKNOWN)
        rc = lumx_fail(LUMX_EARG, "random matrix needs a row count");
    if (rc == 0 && (!gh->tile_rows || !gh->tile_cols))
        lumx_header_default_tiles(gh, 0);
    if (rc == 0)
        rc = lumx_header_check(gh);
    if (rc == 0) {
        g->ro = *ro;
        g->seedmix = splitmix(ro->seed);
        g->tile = lumx_malloc_array((size_t)gh->tile_rows * gh->tile_cols,
                                    gh->ncomp * lumx_dtype_size(gh->dtype));
        if (!g->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        rnd_destroy(&g->base);
        return rc;
    }
    *out = &g->base;
    return 0;
}
