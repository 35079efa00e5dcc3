/* SPDX-License-Identifier: MIT */
/*
 * The direct-sun product C_ds . S_sun with the sun matrix kept sparse.
 *
 * Class: global (the output is built whole, then served from memory).  A
 * sun matrix has at most one sun in each time step, so the product needs,
 * per column, the row of its sun and the sun's value: S_sun is read once,
 * tile by tile, keeping those (zero tiles cost nothing), and C_ds is held
 * as float64.  A general matmul would hold S_sun dense (0.45 GB for a year
 * of one sun per hour).
 */
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"
#include "ops_internal.h"

static double elem(const lumx_chunk *c, size_t i)
{
    return c->dtype == LUMX_F64 ? ((const double *)c->data)[i] : ((const float *)c->data)[i];
}

int lumx_sun_product_new(lumx_source **out, lumx_source *cds, lumx_source *sun,
                         const lumx_opts *o)
{
    *out = NULL;
    const lumx_header *hc = &cds->hdr, *hs = &sun->hdr;
    double *C = NULL, *sv = NULL;
    uint64_t *srow = NULL;
    float *R = NULL;
    lumx_header h;
    lumx_header_init(&h);
    int rc = 0;
    uint32_t nc = LUMX_MAX(hc->ncomp, hs->ncomp);
    uint64_t M = hc->nrows, K = hc->ncols, N = hs->ncols;
    if (M == LUMX_UNKNOWN || hs->nrows == LUMX_UNKNOWN)
        rc = lumx_fail(LUMX_EDIM, "%s . %s: the sizes must be known", cds->name, sun->name);
    else if ((hc->ncomp != 1 && hc->ncomp != nc) || (hs->ncomp != 1 && hs->ncomp != nc))
        rc = lumx_fail(LUMX_EDIM, "%s . %s: %u and %u components", cds->name, sun->name,
                       hc->ncomp, hs->ncomp);
    else if ((rc = lumx_axis_chain(&hc->cols, K, &hs->rows, hs->nrows)) < 0)
        lumx_fail_prefix(rc, "sun product");
    if (rc == 0)
        rc = lumx_budget_check(M * K * nc * 8 + M * N * nc * 4 + N * (8 + 8 * nc), o, cds->name,
                               "the direct-sun product");
    if (rc == 0) {
        C = lumx_malloc_array(M * K * nc, sizeof *C);
        R = lumx_calloc(M * N * nc, sizeof *R);
        srow = lumx_malloc_array(N ? N : 1, sizeof *srow);
        sv = lumx_calloc(N ? N * nc : 1, sizeof *sv);
        if (!C || !R || !srow || !sv)
            rc = LUMX_ENOMEM;
    }
    const lumx_chunk *ch;
    /* C_ds whole, a 1-component input broadcast */
    while (rc == 0 && (rc = lumx_source_next(cds, &ch)) > 0) {
        for (uint32_t r = 0; r < ch->nrows; r++)
            for (uint32_t c = 0; c < ch->ncols; c++)
                for (uint32_t k = 0; k < nc; k++)
                    C[((ch->row0 + r) * K + ch->col0 + c) * nc + k] =
                        elem(ch, ((size_t)r * ch->ncols + c) * ch->ncomp +
                                     (ch->ncomp == 1 ? 0 : k));
        rc = 0;
    }
    for (uint64_t j = 0; rc == 0 && j < N; j++)
        srow[j] = UINT64_MAX;
    /* the suns: per column its row and value */
    while (rc == 0 && (rc = lumx_source_next(sun, &ch)) > 0) {
        rc = 0;
        if (ch->zero)
            continue;
        for (uint32_t r = 0; r < ch->nrows && rc == 0; r++)
            for (uint32_t c = 0; c < ch->ncols && rc == 0; c++) {
                size_t e = ((size_t)r * ch->ncols + c) * ch->ncomp;
                int any = 0;
                for (uint32_t k = 0; k < ch->ncomp; k++) {
                    double v = elem(ch, e + k);
                    if (!isfinite(v))
                        rc = lumx_fail(LUMX_ERANGE, "%s: non-finite value at row %llu column %llu",
                                       sun->name, (unsigned long long)(ch->row0 + r),
                                       (unsigned long long)(ch->col0 + c));
                    any |= v != 0;
                }
                if (!any || rc)
                    continue;
                uint64_t j = ch->col0 + c;
                if (srow[j] != UINT64_MAX) {
                    rc = lumx_fail(LUMX_EFORMAT,
                                   "%s: column %llu has suns in rows %llu and %llu: not a sun "
                                   "matrix of lumx sky --suns (multiply with matmul)",
                                   sun->name, (unsigned long long)j, (unsigned long long)srow[j],
                                   (unsigned long long)(ch->row0 + r));
                    break;
                }
                srow[j] = ch->row0 + r;
                for (uint32_t k = 0; k < nc; k++)
                    sv[j * nc + k] = elem(ch, e + (ch->ncomp == 1 ? 0 : k));
            }
    }
    if (rc == 0) {
        for (uint64_t j = 0; j < N; j++) {
            if (srow[j] == UINT64_MAX)
                continue;
            for (uint64_t i = 0; i < M; i++)
                for (uint32_t k = 0; k < nc; k++)
                    R[(i * N + j) * nc + k] =
                        (float)(C[(i * K + srow[j]) * nc + k] * sv[j * nc + k]);
        }
        h.nrows = M;
        h.ncols = N;
        h.ncomp = nc;
        h.dtype = LUMX_F32;
        h.comps = hc->ncomp == nc ? hc->comps : hs->comps;
        h.units = hc->units == LUMX_UNITS_COEFF ? hs->units : LUMX_UNITS_UNKNOWN;
        if (h.units == LUMX_UNITS_RADIANCE && hc->rows.kind == LUMX_AXIS_SENSOR)
            h.units = LUMX_UNITS_IRRADIANCE;
        if ((rc = lumx_axis_copy(&h.rows, &hc->rows)) == 0 &&
            (rc = lumx_axis_copy(&h.cols, &hs->cols)) == 0) {
            lumx_header_default_tiles(&h, 0);
            rc = lumx_mem_source_new(out, &h, R, 1, "sun product");
            if (rc == 0)
                R = NULL;
        }
    }
    lumx_header_free(&h);
    free(C);
    free(R);
    free(srow);
    free(sv);
    lumx_source_free(cds);
    lumx_source_free(sun);
    return rc;
}
