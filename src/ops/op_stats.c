/* SPDX-License-Identifier: MIT */
/* Per-component statistics.  Class: reduction; memory: one row of tiles. */
#include <math.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

int lumx_stats_compute(lumx_source *s, const lumx_opts *o, lumx_stats *out)
{
    uint32_t nc = s->hdr.ncomp;
    for (uint32_t k = 0; k < nc; k++)
        out[k] = (lumx_stats){.min = INFINITY, .max = -INFINITY};
    lumx_rowblocks *it;
    LUMX_TRY(lumx_rowblocks_new(&it, s, o));
    const lumx_rowblock *b;
    int rc;
    while ((rc = lumx_rowblocks_next(it, &b)) > 0) {
        size_t n = (size_t)b->nrows * b->ncols * nc;
        for (size_t i = 0; i < n; i++) {
            double v = b->dtype == LUMX_F32 ? (double)((const float *)b->data)[i]
                                            : ((const double *)b->data)[i];
            lumx_stats *st = &out[i % nc];
            st->n++;
            if (isnan(v))
                st->nans++;
            else if (isinf(v))
                *(v > 0 ? &st->pinfs : &st->ninfs) += 1;
            else {
                if (v == 0)
                    st->zeros++;
                if (v < st->min)
                    st->min = v;
                if (v > st->max)
                    st->max = v;
                st->sum += v;
            }
        }
    }
    lumx_rowblocks_free(it);
    return rc;
}
