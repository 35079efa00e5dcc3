/* SPDX-License-Identifier: MIT */
/*
 * Reductions: sum, mean, max, min over the rows (-> 1 x ncols) or over the
 * columns (-> nrows x 1).  Sums in float64.
 * Class: reduction.  Memory: one row of tiles, plus one float64 row per
 * component for a reduction over the rows.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

typedef struct reduce {
    lumx_source base;
    lumx_source *in;
    lumx_reduce_op op;
    lumx_reduce_axis axis;
    lumx_rowblocks *rb;
    double *acc;   /* over rows: ncols x ncomp */
    void *out;     /* output tile */
    uint64_t rows_in;
    uint64_t next_col;
    int ended, done_rows;
    lumx_opts o;
    lumx_chunk chunk;
} reduce;

static inline double get(const lumx_rowblock *b, size_t i)
{
    return b->dtype == LUMX_F32 ? (double)((const float *)b->data)[i]
                                : ((const double *)b->data)[i];
}

static void combine(lumx_reduce_op op, double *acc, double v)
{
    switch (op) {
    /* a NaN wins (then stays), so that it reaches the output check as
     * it does in a sum, instead of being skipped by the comparison */
    case LUMX_RED_MAX: *acc = v > *acc || isnan(v) ? v : *acc; break;
    case LUMX_RED_MIN: *acc = v < *acc || isnan(v) ? v : *acc; break;
    default: *acc += v; break;
    }
}

static double start_value(lumx_reduce_op op)
{
    return op == LUMX_RED_MAX ? -INFINITY : op == LUMX_RED_MIN ? INFINITY : 0;
}

static int put(reduce *r, size_t i, double v)
{
    if (r->base.hdr.dtype == LUMX_F32) {
        if (fabs(v) > FLT_MAX && isfinite(v))
            return lumx_fail(LUMX_ERANGE, "%s: result overflows float32 (use --dtype float64)",
                             r->base.name);
        ((float *)r->out)[i] = (float)v;
    } else {
        ((double *)r->out)[i] = v;
    }
    return 0;
}

static int red_next(lumx_source *s, const lumx_chunk **out)
{
    reduce *r = (reduce *)s;
    lumx_header *h = &s->hdr;
    const lumx_header *ih = &r->in->hdr;
    uint32_t nc = ih->ncomp;
    if (r->ended)
        return 0;
    if (r->axis == LUMX_OVER_COLS) {
        /* one output value per input row: a row block gives a tile */
        const lumx_rowblock *b;
        int rc = lumx_rowblocks_next(r->rb, &b);
        if (rc <= 0) {
            r->ended = 1;
            h->nrows = ih->nrows;
            return rc;
        }
        for (uint32_t q = 0; q < b->nrows; q++)
            for (uint32_t k = 0; k < nc; k++) {
                double a = start_value(r->op);
                for (uint64_t c = 0; c < b->ncols; c++)
                    combine(r->op, &a, get(b, (size_t)((q * b->ncols + c) * nc + k)));
                if (r->op == LUMX_RED_MEAN)
                    a /= (double)b->ncols;
                LUMX_TRY(put(r, (size_t)q * nc + k, a));
            }
        r->chunk = (lumx_chunk){.row0 = b->row0, .col0 = 0, .nrows = b->nrows, .ncols = 1,
                                .ncomp = nc, .dtype = h->dtype, .data = r->out};
        *out = &r->chunk;
        return 1;
    }
    if (!r->done_rows) {
        const lumx_rowblock *b;
        int rc;
        while ((rc = lumx_rowblocks_next(r->rb, &b)) > 0) {
            size_t n = (size_t)b->nrows * b->ncols * nc, per = (size_t)(b->ncols * nc);
            for (size_t i = 0; i < n; i++)
                combine(r->op, &r->acc[i % per], get(b, i));
            r->rows_in += b->nrows;
        }
        if (rc < 0)
            return rc;
        r->done_rows = 1;
        if (r->op == LUMX_RED_MEAN)
            for (size_t i = 0; i < ih->ncols * nc; i++)
                r->acc[i] = r->rows_in ? r->acc[i] / (double)r->rows_in : NAN;
        if (r->rows_in == 0 && r->op != LUMX_RED_SUM)
            return lumx_fail(LUMX_EDIM, "%s: reduction of an empty matrix", r->in->name);
    }
    if (r->next_col >= h->ncols) {
        r->ended = 1;
        return 0;
    }
    uint64_t c0 = r->next_col, ncl = LUMX_MIN(h->tile_cols, h->ncols - c0);
    for (uint64_t i = 0; i < ncl * nc; i++)
        LUMX_TRY(put(r, (size_t)i, r->acc[c0 * nc + i]));
    r->chunk = (lumx_chunk){.row0 = 0, .col0 = c0, .nrows = 1, .ncols = (uint32_t)ncl, .ncomp = nc,
                            .dtype = h->dtype, .data = r->out};
    r->next_col += ncl;
    *out = &r->chunk;
    return 1;
}

static void red_destroy(lumx_source *s)
{
    reduce *r = (reduce *)s;
    lumx_rowblocks_free(r->rb);
    lumx_source_free(r->in);
    free(r->acc);
    free(r->out);
    lumx_source_base_free(s);
    free(r);
}

static const lumx_source_ops red_ops = {"reduce", red_next, NULL, red_destroy};

int lumx_reduce_new(lumx_source **out, lumx_source *in, lumx_reduce_op op, lumx_reduce_axis axis,
                    const lumx_opts *o)
{
    *out = NULL;
    reduce *r = lumx_calloc(1, sizeof *r);
    if (!r) {
        lumx_source_free(in);
        return LUMX_ENOMEM;
    }
    r->in = in;
    r->op = op;
    r->axis = axis;
    if (o)
        r->o = *o;
    int rc = lumx_source_base_init(&r->base, &red_ops, "reduce");
    lumx_header *h = &r->base.hdr;
    const lumx_header *ih = &in->hdr;
    if (rc == 0)
        rc = lumx_header_copy(h, ih);
    if (rc == 0) {
        lumx_meta_keep_history(&h->meta);
        if (axis == LUMX_OVER_ROWS) {
            h->nrows = 1;
            lumx_axis_free(&h->rows);
            h->tile_rows = 1;
            h->tile_cols = (uint32_t)LUMX_MIN(ih->ncols, 1024);
        } else {
            h->ncols = 1;
            lumx_axis_free(&h->cols);
            h->tile_cols = 1;
        }
        rc = lumx_header_check(h);
    }
    if (rc == 0)
        rc = lumx_rowblocks_new(&r->rb, in, o);
    if (rc == 0) {
        size_t no = axis == LUMX_OVER_ROWS ? (size_t)h->tile_cols * h->ncomp
                                           : (size_t)ih->tile_rows * h->ncomp;
        r->out = lumx_malloc_array(no, lumx_dtype_size(h->dtype));
        if (!r->out)
            rc = LUMX_ENOMEM;
        if (rc == 0 && axis == LUMX_OVER_ROWS) {
            rc = lumx_budget_check(ih->ncols * h->ncomp * 8, o, in->name, "the column sums");
            if (rc == 0 && !(r->acc = lumx_malloc_array((size_t)(ih->ncols * h->ncomp), 8)))
                rc = LUMX_ENOMEM;
            for (size_t i = 0; rc == 0 && i < ih->ncols * h->ncomp; i++)
                r->acc[i] = start_value(op);
        }
    }
    if (rc < 0) {
        red_destroy(&r->base);
        return rc;
    }
    *out = &r->base;
    return 0;
}
