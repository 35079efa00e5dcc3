/* SPDX-License-Identifier: MIT */
/*
 * Element-wise arithmetic: add, sub, mul, div, scale.
 * Class: chunk-local.  Memory: one row block (the first input's tile rows)
 * of every input, read through row readers, so inputs may have any grids.
 * Arithmetic in float64; one rounding to the output type.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

#define MAXIN 256

typedef struct arith {
    lumx_source base;
    lumx_arith op;
    size_t n;
    lumx_source *in[MAXIN];
    lumx_rowreader *rr[MAXIN];
    double *buf[MAXIN]; /* row block of each input, float64 */
    double f[LUMX_MAX_NCOMP];
    size_t nf;
    uint8_t *out; /* output row block, output type */
    uint64_t row0, next_col;
    uint32_t rows;
    int ended;
    uint64_t zdiv;
    lumx_opts o;
    lumx_chunk chunk;
} arith;

static int fill(arith *a)
{
    const lumx_header *h = &a->base.hdr;
    uint64_t want = h->tile_rows, got0 = 0;
    a->row0 += a->rows;
    for (size_t i = 0; i < a->n; i++) {
        uint64_t got;
        LUMX_TRY(lumx_rowreader_read(a->rr[i], want, LUMX_F64, a->buf[i], &got));
        if (i == 0)
            got0 = got;
        else if (got != got0)
            return lumx_fail(LUMX_EDIM, "%s: ends after %llu rows, %s has more", a->in[i]->name,
                             (unsigned long long)(a->row0 + got), a->in[0]->name);
    }
    a->rows = (uint32_t)got0;
    a->next_col = 0;
    if (!got0)
        return 0;
    uint32_t nc = h->ncomp;
    size_t n = (size_t)got0 * h->ncols * nc;
    double *r = a->buf[0];
    for (size_t i = 1; i < a->n; i++) {
        const double *x = a->buf[i];
        uint32_t xc = a->in[i]->hdr.ncomp;
        for (size_t q = 0; q < n; q++) {
            double v = xc == nc ? x[q] : x[q / nc];
            switch (a->op) {
            case LUMX_ADD: r[q] += v; break;
            case LUMX_SUB: r[q] -= v; break;
            case LUMX_MUL: r[q] *= v; break;
            case LUMX_DIV:
                if (v == 0) {
                    r[q] = 0;
                    a->zdiv++;
                } else {
                    r[q] /= v;
                }
                break;
            default: break;
            }
        }
    }
    if (a->op == LUMX_SCALE)
        for (size_t q = 0; q < n; q++)
            r[q] *= a->nf == 1 ? a->f[0] : a->f[q % nc];
    size_t bad = n;
    if (!a->o.allow_nonfinite)
        bad = lumx_find_nonfinite(r, LUMX_F64, n);
    if (bad < n)
        return lumx_fail(LUMX_ERANGE, "%s: non-finite result at row %llu column %llu",
                         a->base.name, (unsigned long long)(a->row0 + bad / nc / h->ncols),
                         (unsigned long long)(bad / nc % h->ncols));
    if (lumx_convert_values(a->out, h->dtype, r, LUMX_F64, n, &bad) < 0)
        return lumx_fail(LUMX_ERANGE, "%s: result overflows float32 at row %llu column %llu (use "
                                      "--dtype float64)",
                         a->base.name, (unsigned long long)(a->row0 + bad / nc / h->ncols),
                         (unsigned long long)(bad / nc % h->ncols));
    return 1;
}

static int arith_next(lumx_source *s, const lumx_chunk **out)
{
    arith *a = (arith *)s;
    lumx_header *h = &s->hdr;
    if (a->ended)
        return 0;
    if (!a->rows || a->next_col >= h->ncols) {
        int rc = fill(a);
        if (rc <= 0) {
            a->ended = rc == 0;
            if (rc == 0 && h->nrows == LUMX_UNKNOWN)
                h->nrows = a->row0;
            return rc;
        }
    }
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    uint64_t c0 = a->next_col, nc = LUMX_MIN(h->tile_cols, h->ncols - c0);
    lumx_chunk *c = &a->chunk;
    *c = (lumx_chunk){.row0 = a->row0, .col0 = c0, .nrows = a->rows, .ncols = (uint32_t)nc,
                      .ncomp = h->ncomp, .dtype = h->dtype, .finite = !a->o.allow_nonfinite};
    if (nc == h->ncols) {
        c->data = a->out;
    } else {
        /* the tile goes into the float64 scratch of input 0, no longer needed */
        uint8_t *t = (uint8_t *)a->buf[0];
        for (uint32_t r = 0; r < a->rows; r++)
            memmove(t + r * nc * el, a->out + (r * h->ncols + c0) * el, nc * el);
        c->data = t;
        /* the next tile needs input 0's values no more: out keeps the result */
    }
    a->next_col += nc;
    *out = c;
    return 1;
}

static void arith_destroy(lumx_source *s)
{
    arith *a = (arith *)s;
    for (size_t i = 0; i < a->n; i++) {
        lumx_rowreader_free(a->rr[i]);
        lumx_source_free(a->in[i]);
        free(a->buf[i]);
    }
    free(a->out);
    lumx_source_base_free(s);
    free(a);
}

static const lumx_source_ops arith_ops = {"arith", arith_next, NULL, arith_destroy};

uint64_t lumx_arith_zero_divides(const lumx_source *s)
{
    return s->ops == &arith_ops ? ((const arith *)s)->zdiv : 0;
}

static const char *op_name(lumx_arith op)
{
    static const char *const names[] = {"add", "sub", "mul", "div", "scale"};
    return names[op];
}

int lumx_arith_new(lumx_source **out, lumx_arith op, lumx_source **in, size_t n,
                   const double *factors, size_t nfactors, const lumx_opts *o)
{
    *out = NULL;
    size_t want = op == LUMX_SCALE ? 1 : op == LUMX_MUL || op == LUMX_DIV ? 2 : n;
    arith *a = n >= 1 && n <= MAXIN ? lumx_calloc(1, sizeof *a) : NULL;
    int rc = a ? 0 : n > MAXIN || n == 0 ? lumx_fail(LUMX_EARG, "%zu inputs", n) : LUMX_ENOMEM;
    if (rc == 0 && (n != want || (op <= LUMX_SUB && n < 2)))
        rc = lumx_fail(LUMX_EARG, "%s takes %s input%s, got %zu", op_name(op),
                       op == LUMX_SCALE ? "one" : op <= LUMX_SUB ? "two or more" : "two",
                       op == LUMX_SCALE ? "" : "s", n);
    if (rc < 0) {
        for (size_t i = 0; i < n; i++)
            lumx_source_free(in[i]);
        free(a);
        return rc;
    }
    a->op = op;
    a->n = n;
    for (size_t i = 0; i < n; i++)
        a->in[i] = in[i];
    if (o)
        a->o = *o;
    rc = lumx_source_base_init(&a->base, &arith_ops, op_name(op));
    lumx_header *h = &a->base.hdr;
    const lumx_header *h0 = &in[0]->hdr;
    if (rc == 0)
        rc = lumx_header_copy(h, h0);
    if (rc == 0) {
        lumx_meta_keep_history(&h->meta);
        int any64 = 0;
        for (size_t i = 0; i < n && rc == 0; i++) {
            const lumx_header *hi = &in[i]->hdr;
            any64 |= hi->dtype == LUMX_F64;
            int comp_ok = hi->ncomp == h0->ncomp || (i == 1 && hi->ncomp == 1 && op >= LUMX_MUL);
            if (hi->ncols != h0->ncols || !comp_ok ||
                (hi->nrows != h0->nrows && hi->nrows != LUMX_UNKNOWN && h0->nrows != LUMX_UNKNOWN))
                rc = lumx_fail(LUMX_EDIM, "%s: %s is %llu x %llu x %u, %s is %llu x %llu x %u",
                               op_name(op), in[0]->name, (unsigned long long)h0->nrows,
                               (unsigned long long)h0->ncols, h0->ncomp, in[i]->name,
                               (unsigned long long)hi->nrows, (unsigned long long)hi->ncols,
                               hi->ncomp);
            if (rc == 0 && op <= LUMX_SUB && hi->units != h0->units)
                h->units = LUMX_UNITS_UNKNOWN;
        }
        h->dtype = a->o.dtype ? a->o.dtype : any64 ? LUMX_F64 : LUMX_F32;
        if (op == LUMX_DIV && n == 2 && in[1]->hdr.units == h0->units &&
            h0->units != LUMX_UNITS_UNKNOWN)
            h->units = LUMX_UNITS_COEFF;
        if (op == LUMX_MUL && n == 2 && h0->units == LUMX_UNITS_COEFF)
            h->units = in[1]->hdr.units;
        if (h->nrows == LUMX_UNKNOWN)
            for (size_t i = 1; i < n; i++)
                if (in[i]->hdr.nrows != LUMX_UNKNOWN)
                    h->nrows = in[i]->hdr.nrows;
    }
    if (rc == 0 && op == LUMX_SCALE) {
        if (nfactors != 1 && nfactors != h0->ncomp)
            rc = lumx_fail(LUMX_EARG, "%zu factors for %u components (give 1 or %u)",
                           nfactors, h0->ncomp, h0->ncomp);
        for (size_t k = 0; rc == 0 && k < nfactors; k++) {
            if (!isfinite(factors[k]))
                rc = lumx_fail(LUMX_EARG, "scale: factor %g", factors[k]);
            a->f[k] = factors[k];
        }
        a->nf = nfactors;
    }
    if (rc == 0)
        rc = lumx_budget_check((uint64_t)h->tile_rows * h->ncols * h->ncomp * (8 * n + 8), o,
                               op_name(op), "row blocks of the inputs");
    for (size_t i = 0; rc == 0 && i < n; i++) {
        rc = lumx_rowreader_new(&a->rr[i], in[i], o);
        if (rc == 0) {
            a->buf[i] = lumx_malloc_array((size_t)h->tile_rows * h->ncols * h->ncomp, 8);
            if (!a->buf[i])
                rc = LUMX_ENOMEM;
        }
    }
    if (rc == 0) {
        a->out = lumx_malloc_array((size_t)h->tile_rows * h->ncols * h->ncomp,
                                   lumx_dtype_size(h->dtype));
        if (!a->out)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        arith_destroy(&a->base);
        return rc;
    }
    *out = &a->base;
    return 0;
}
