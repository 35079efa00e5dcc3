/* SPDX-License-Identifier: MIT */
/*
 * Value-by-value comparison of two sources.
 * Class: reduction (sequential); memory: one row of tiles of each input.
 * The inputs may have different tile grids and element types: rows are
 * matched through a cursor on each input's row-blocks.
 */
#include <math.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

typedef struct cursor {
    lumx_rowblocks *it;
    const lumx_rowblock *b;
    uint64_t off; /* rows of b already compared */
} cursor;

static int cursor_fill(cursor *c)
{
    while (!c->b || c->off == c->b->nrows) {
        int rc = lumx_rowblocks_next(c->it, &c->b);
        if (rc <= 0) {
            c->b = NULL;
            return rc;
        }
        c->off = 0;
    }
    return 1;
}

static inline double val(const lumx_rowblock *b, size_t i)
{
    return b->dtype == LUMX_F32 ? (double)((const float *)b->data)[i]
                                : ((const double *)b->data)[i];
}

int lumx_cmp(lumx_source *a, lumx_source *b, const lumx_cmp_opts *co, const lumx_opts *o,
             lumx_cmp_result *res)
{
    memset(res, 0, sizeof *res);
    const lumx_header *ha = &a->hdr, *hb = &b->hdr;
    if (ha->ncols != hb->ncols || ha->ncomp != hb->ncomp ||
        (ha->nrows != LUMX_UNKNOWN && hb->nrows != LUMX_UNKNOWN && ha->nrows != hb->nrows)) {
        res->dims_differ = 1;
        return 0;
    }
    cursor ca = {0}, cb = {0};
    int rc = lumx_rowblocks_new(&ca.it, a, o);
    if (rc == 0)
        rc = lumx_rowblocks_new(&cb.it, b, o);
    double sdiff2 = 0, sval2 = 0;
    uint64_t row = 0;
    const uint64_t per_row = ha->ncols * ha->ncomp;
    while (rc == 0) {
        int ra = cursor_fill(&ca), rb = cursor_fill(&cb);
        if (ra < 0 || rb < 0) {
            rc = ra < 0 ? ra : rb;
            break;
        }
        if (!ra || !rb) {
            if (ra || rb)
                res->dims_differ = 1; /* one ended first: row counts differ */
            break;
        }
        uint64_t n = LUMX_MIN(ca.b->nrows - ca.off, cb.b->nrows - cb.off);
        size_t ia = (size_t)(ca.off * per_row), ib = (size_t)(cb.off * per_row);
        for (uint64_t k = 0; k < n * per_row; k++) {
            double x = val(ca.b, ia + k), y = val(cb.b, ib + k);
            res->nvalues++;
            double d, tol, excess;
            if (co->exact) {
                int same = memcmp(&x, &y, sizeof x) == 0;
                d = same ? 0 : isnan(x) || isnan(y) ? INFINITY : fabs(x - y);
                excess = same ? 0 : INFINITY;
                if (isfinite(x) && isfinite(y)) {
                    sdiff2 += (x - y) * (x - y);
                    sval2 += (x * x + y * y) / 2;
                }
            } else if (isnan(x) || isnan(y) || isinf(x) || isinf(y)) {
                int same = (isnan(x) && isnan(y)) || (isinf(x) && x == y);
                d = same ? 0 : INFINITY;
                excess = same ? 0 : INFINITY;
            } else {
                d = fabs(x - y);
                tol = co->atol + co->rtol * fmax(fabs(x), fabs(y));
                excess = d == 0 ? 0 : tol > 0 ? d / tol : INFINITY;
                sdiff2 += d * d;
                sval2 += (x * x + y * y) / 2;
            }
            if (d > res->max_abs)
                res->max_abs = d;
            if (d > 0) {
                double rel = d / fmax(fabs(x), fabs(y));
                if (rel > res->max_rel || isnan(rel))
                    res->max_rel = isnan(rel) ? INFINITY : rel;
            }
            if (excess > 1)
                res->nbad++;
            if (excess > res->worst_excess || res->nvalues == 1) {
                uint64_t e = (row * per_row + k) / ha->ncomp;
                res->worst_excess = excess;
                res->worst_row = e / ha->ncols;
                res->worst_col = e % ha->ncols;
                res->worst_comp = (uint32_t)((row * per_row + k) % ha->ncomp);
                res->worst_a = x;
                res->worst_b = y;
            }
        }
        ca.off += n;
        cb.off += n;
        row += n;
    }
    lumx_rowblocks_free(ca.it);
    lumx_rowblocks_free(cb.it);
    if (rc < 0)
        return rc;
    res->rel_rms = sval2 > 0 ? sqrt(sdiff2 / sval2) : (sdiff2 > 0 ? INFINITY : 0);
    res->pass = !res->dims_differ && res->nbad == 0 && (co->rms < 0 || res->rel_rms <= co->rms);
    return 0;
}
