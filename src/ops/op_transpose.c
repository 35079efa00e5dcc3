/* SPDX-License-Identifier: MIT */
/*
 * Out-of-core transpose.
 * Class: global, blocked.  Output row block j is the transposed column strip
 * j of the input (all rows x W columns), read with random access — pieces of
 * the strip are read in parallel, aligned to the input's tiles so that each
 * tile is decoded once per strip.  A non-seekable input is first spilled to
 * a temporary LMX file in --tmpdir.  Memory: the strip and its transpose,
 * W chosen so that both fit in half of --mem (W <= 1024).
 */
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

typedef struct transp {
    lumx_source base;
    lumx_source *in;
    lumx_pool *pool;
    uint32_t W;
    uint8_t *strip, *blk, *tile;
    uint64_t c0, next_col;
    uint32_t blk_rows;
    int started, ended;
    uint64_t piece;
    lumx_chunk chunk;
} transp;

static int read_piece(void *arg, size_t i)
{
    transp *t = arg;
    const lumx_header *ih = &t->in->hdr;
    size_t el = ih->ncomp * lumx_dtype_size(ih->dtype);
    uint64_t r0 = i * t->piece, nr = LUMX_MIN(t->piece, ih->nrows - r0);
    int z;
    return lumx_source_read(t->in, r0, t->c0, nr, t->blk_rows, t->strip + r0 * t->blk_rows * el,
                            &z);
}

static int next_strip(transp *t)
{
    const lumx_header *ih = &t->in->hdr;
    if (t->started)
        t->c0 += t->blk_rows;
    t->started = 1;
    if (t->c0 >= ih->ncols)
        return 0;
    t->blk_rows = (uint32_t)LUMX_MIN(t->W, ih->ncols - t->c0);
    size_t npieces = (size_t)((ih->nrows + t->piece - 1) / t->piece);
    LUMX_TRY(lumx_pool_for(t->pool, npieces, read_piece, t));
    /* strip: nrows x w  ->  blk: w x nrows, in 32 x 32 blocks for the cache */
    size_t el = ih->ncomp * lumx_dtype_size(ih->dtype);
    uint64_t R = ih->nrows, w = t->blk_rows;
    for (uint64_t i0 = 0; i0 < R; i0 += 32)
        for (uint64_t j0 = 0; j0 < w; j0 += 32)
            for (uint64_t i = i0; i < LUMX_MIN(R, i0 + 32); i++)
                for (uint64_t j = j0; j < LUMX_MIN(w, j0 + 32); j++)
                    memcpy(t->blk + (j * R + i) * el, t->strip + (i * w + j) * el, el);
    t->next_col = 0;
    return 1;
}

static int tr_next(lumx_source *s, const lumx_chunk **out)
{
    transp *t = (transp *)s;
    const lumx_header *h = &s->hdr;
    if (t->ended)
        return 0;
    if (!t->started || t->next_col >= h->ncols) {
        int rc = next_strip(t);
        if (rc <= 0) {
            t->ended = rc == 0;
            return rc;
        }
    }
    t->next_col += lumx_chunk_cut_rows(&t->chunk, h, t->c0, t->blk_rows, t->next_col, t->blk,
                                       t->tile);
    *out = &t->chunk;
    return 1;
}

static void tr_destroy(lumx_source *s)
{
    transp *t = (transp *)s;
    lumx_pool_free(t->pool);
    lumx_source_free(t->in);
    free(t->strip);
    free(t->blk);
    free(t->tile);
    lumx_source_base_free(s);
    free(t);
}

static const lumx_source_ops tr_ops = {"transpose", tr_next, NULL, tr_destroy};

int lumx_transpose_new(lumx_source **out, lumx_source *in, const lumx_opts *o)
{
    *out = NULL;
    int rc = lumx_spill(&in, in, o);
    if (rc < 0)
        return rc;
    transp *t = lumx_calloc(1, sizeof *t);
    if (!t) {
        lumx_source_free(in);
        return LUMX_ENOMEM;
    }
    t->in = in;
    rc = lumx_source_base_init(&t->base, &tr_ops, in->name);
    lumx_header *h = &t->base.hdr;
    const lumx_header *ih = &in->hdr;
    if (rc == 0)
        rc = lumx_header_copy(h, ih);
    size_t el = ih->ncomp * lumx_dtype_size(ih->dtype);
    if (rc == 0) {
        lumx_meta_keep_history(&h->meta);
        h->nrows = ih->ncols;
        h->ncols = ih->nrows;
        lumx_axis tmp = h->rows;
        h->rows = h->cols;
        h->cols = tmp;
        if (h->ncols == 0)
            rc = lumx_fail(LUMX_EDIM, "%s: cannot transpose a matrix without rows", in->name);
    }
    if (rc == 0) {
        /* strip + transposed block within half the budget */
        uint64_t per_col = ih->nrows * el * 2;
        uint64_t w = (lumx_opts_mem(o) / 2) / (per_col ? per_col : 1);
        if (w < 1)
            rc = lumx_fail(LUMX_ELIMIT, "%s: one column of %llu rows does not fit in --mem",
                           in->name, (unsigned long long)ih->nrows);
        t->W = (uint32_t)LUMX_MIN(LUMX_MIN(w, 1024), ih->ncols);
        /* pieces of whole input tiles, at least 1024 rows */
        t->piece = ih->tile_rows;
        while (t->piece < 1024)
            t->piece += ih->tile_rows;
        h->tile_rows = t->W;
        h->tile_cols = (uint32_t)LUMX_MIN(h->ncols, o && o->tile_cols ? o->tile_cols : 1024);
        if (rc == 0)
            rc = lumx_header_check(h);
    }
    if (rc == 0) {
        unsigned threads = lumx_opts_threads(o);
        rc = lumx_pool_new(&t->pool, threads > 1 ? threads : 0);
    }
    if (rc == 0) {
        t->strip = lumx_malloc_array((size_t)ih->nrows * t->W, el);
        t->blk = lumx_malloc_array((size_t)ih->nrows * t->W, el);
        t->tile = lumx_malloc_array((size_t)t->W * h->tile_cols, el);
        if (!t->strip || !t->blk || !t->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        tr_destroy(&t->base);
        return rc;
    }
    *out = &t->base;
    return 0;
}
