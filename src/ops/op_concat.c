/* SPDX-License-Identifier: MIT */
/*
 * Concatenation of matrices along rows or columns.
 *
 * concat — class: chunk-local; memory: one row block of each input.
 */
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"
#include "ops_internal.h"

#define MAXCAT 256

typedef struct concat {
    lumx_source base;
    lumx_source *in[MAXCAT];
    lumx_rowreader *rr[MAXCAT];
    size_t n, cur;
    int cols;
    uint8_t *blk, *tile, *tmp;
    uint64_t blk_row0, next_col;
    uint32_t blk_rows;
    int ended;
    lumx_chunk chunk;
} concat;

static int cat_fill(concat *c)
{
    const lumx_header *h = &c->base.hdr;
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    uint64_t got = 0;
    if (!c->cols) {
        while (got < h->tile_rows && c->cur < c->n) {
            uint64_t g;
            LUMX_TRY(lumx_rowreader_read(c->rr[c->cur], h->tile_rows - got, h->dtype,
                                         c->blk + got * h->ncols * el, &g));
            got += g;
            if (got < h->tile_rows)
                c->cur++;
        }
        return (int)got;
    }
    uint64_t c0 = 0, got0 = 0;
    for (size_t i = 0; i < c->n; i++) {
        uint64_t w = c->in[i]->hdr.ncols, g;
        LUMX_TRY(lumx_rowreader_read(c->rr[i], h->tile_rows, h->dtype, c->tmp, &g));
        if (i == 0)
            got0 = g;
        else if (g != got0)
            return lumx_fail(LUMX_EDIM, "concat: %s has fewer rows than %s", c->in[g < got0 ? i : 0]->name,
                             c->in[g < got0 ? 0 : i]->name);
        for (uint64_t r = 0; r < g; r++)
            memcpy(c->blk + (r * h->ncols + c0) * el, c->tmp + r * w * el, (size_t)w * el);
        c0 += w;
    }
    return (int)got0;
}

static int cat_next(lumx_source *s, const lumx_chunk **out)
{
    concat *c = (concat *)s;
    lumx_header *h = &s->hdr;
    if (c->ended)
        return 0;
    if (!c->blk_rows || c->next_col >= h->ncols) {
        c->blk_row0 += c->blk_rows;
        int got = cat_fill(c);
        if (got < 0)
            return got;
        c->blk_rows = (uint32_t)got;
        c->next_col = 0;
        if (!got) {
            c->ended = 1;
            h->nrows = c->blk_row0;
            return 0;
        }
    }
    c->next_col += lumx_chunk_cut_rows(&c->chunk, h, c->blk_row0, c->blk_rows, c->next_col,
                                       c->blk, c->tile);
    *out = &c->chunk;
    return 1;
}

static void cat_destroy(lumx_source *s)
{
    concat *c = (concat *)s;
    for (size_t i = 0; i < c->n; i++) {
        lumx_rowreader_free(c->rr[i]);
        lumx_source_free(c->in[i]);
    }
    free(c->blk);
    free(c->tile);
    free(c->tmp);
    lumx_source_base_free(s);
    free(c);
}

static const lumx_source_ops cat_ops = {"concat", cat_next, NULL, cat_destroy};

int lumx_concat_new(lumx_source **out, lumx_source **in, size_t n, int along_cols,
                    const lumx_opts *o)
{
    *out = NULL;
    concat *c = n >= 1 && n <= MAXCAT ? lumx_calloc(1, sizeof *c) : NULL;
    if (!c) {
        for (size_t i = 0; i < n; i++)
            lumx_source_free(in[i]);
        return n >= 1 && n <= MAXCAT ? LUMX_ENOMEM
                                     : lumx_fail(LUMX_EARG, "concat takes 1..%d inputs", MAXCAT);
    }
    for (size_t i = 0; i < n; i++)
        c->in[i] = in[i];
    c->n = n;
    c->cols = along_cols;
    int rc = lumx_source_base_init(&c->base, &cat_ops, "concat");
    lumx_header *h = &c->base.hdr;
    const lumx_header *h0 = &in[0]->hdr;
    if (rc == 0)
        rc = lumx_header_copy(h, h0);
    int any64 = 0;
    uint64_t total = 0, maxw = 0;
    for (size_t i = 0; rc == 0 && i < n; i++) {
        const lumx_header *hi = &in[i]->hdr;
        any64 |= hi->dtype == LUMX_F64;
        maxw = LUMX_MAX(maxw, hi->ncols);
        if (hi->ncomp != h0->ncomp)
            rc = lumx_fail(LUMX_EDIM, "concat: %s has %u components, %s %u", in[i]->name,
                           hi->ncomp, in[0]->name, h0->ncomp);
        else if (!along_cols && hi->ncols != h0->ncols)
            rc = lumx_fail(LUMX_EDIM, "concat along rows: %s has %llu columns, %s %llu",
                           in[i]->name, (unsigned long long)hi->ncols, in[0]->name,
                           (unsigned long long)h0->ncols);
        else if (along_cols && hi->nrows != h0->nrows)
            rc = lumx_fail(LUMX_EDIM, "concat along columns: %s has %llu rows, %s %llu",
                           in[i]->name, (unsigned long long)hi->nrows, in[0]->name,
                           (unsigned long long)h0->nrows);
        else if (!along_cols && hi->nrows == LUMX_UNKNOWN)
            total = LUMX_UNKNOWN;
        else if (total != LUMX_UNKNOWN)
            total += along_cols ? hi->ncols : hi->nrows;
    }
    if (rc == 0) {
        lumx_meta_keep_history(&h->meta);
        h->dtype = o && o->dtype ? o->dtype : any64 ? LUMX_F64 : LUMX_F32;
        if (along_cols) {
            h->ncols = total;
            lumx_axis_free(&h->cols);
        } else {
            h->nrows = total;
            lumx_axis_free(&h->rows);
        }
        h->tile_cols = (uint32_t)LUMX_MIN(h->ncols, 1024);
        if (!h->tile_rows)
            h->tile_rows = 64;
        rc = lumx_header_check(h);
    }
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    if (rc == 0)
        rc = lumx_budget_check((uint64_t)h->tile_rows * (h->ncols + h->tile_cols + maxw) * el, o,
                               "concat", "row blocks");
    for (size_t i = 0; rc == 0 && i < n; i++)
        rc = lumx_rowreader_new(&c->rr[i], in[i], o);
    if (rc == 0) {
        c->blk = lumx_malloc_array((size_t)h->tile_rows * h->ncols, el);
        c->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols, el);
        c->tmp = lumx_malloc_array((size_t)h->tile_rows * maxw, el);
        if (!c->blk || !c->tile || !c->tmp)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        cat_destroy(&c->base);
        return rc;
    }
    *out = &c->base;
    return 0;
}
