/* SPDX-License-Identifier: MIT */
/*
 * Component transforms: out[k] = sum_j m[k][j] in[j] per element (the role of
 * rmtxop -c), e.g. RGB -> lux with 179 lm/W and Radiance's exact weights.
 * Class: chunk-local, same tile grid as the input; memory: one tile.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

/* Radiance's primaries, no white balance (formats/radiance.md §10) */
const double lumx_rgb2xyz[9] = {0.514144621, 0.323884480, 0.161970899,
                                LUMX_CIE_RF, LUMX_CIE_GF, LUMX_CIE_BF,
                                0.024100529, 0.122852734, 0.853046737};

typedef struct comp {
    lumx_source base;
    lumx_source *in;
    double *m;
    uint32_t nin, nout;
    void *buf;
    lumx_chunk chunk;
} comp;

static int apply(comp *c, const void *src, lumx_dtype st, size_t nel, void *dst, uint64_t row0,
                 uint64_t col0, uint64_t ncols)
{
    lumx_dtype ot = c->base.hdr.dtype;
    for (size_t e = 0; e < nel; e++)
        for (uint32_t k = 0; k < c->nout; k++) {
            double v = 0;
            for (uint32_t j = 0; j < c->nin; j++) {
                size_t q = e * c->nin + j;
                double x = st == LUMX_F32 ? (double)((const float *)src)[q]
                                          : ((const double *)src)[q];
                v += c->m[k * c->nin + j] * x;
            }
            if (ot == LUMX_F32) {
                if (fabs(v) > FLT_MAX && isfinite(v))
                    return lumx_fail(LUMX_ERANGE, "%s: row %llu column %llu overflows float32",
                                     c->base.name, (unsigned long long)(row0 + e / ncols),
                                     (unsigned long long)(col0 + e % ncols));
                ((float *)dst)[e * c->nout + k] = (float)v;
            } else {
                ((double *)dst)[e * c->nout + k] = v;
            }
        }
    return 0;
}

static int comp_next(lumx_source *s, const lumx_chunk **out)
{
    comp *c = (comp *)s;
    const lumx_chunk *ic;
    int rc = lumx_source_next(c->in, &ic);
    if (rc <= 0) {
        s->hdr.nrows = c->in->hdr.nrows;
        return rc;
    }
    size_t nel = (size_t)ic->nrows * ic->ncols;
    LUMX_TRY(apply(c, ic->data, ic->dtype, nel, c->buf, ic->row0, ic->col0, ic->ncols));
    c->chunk = *ic;
    c->chunk.ncomp = c->nout;
    c->chunk.dtype = s->hdr.dtype;
    c->chunk.data = c->buf;
    c->chunk.finite = ic->finite;
    *out = &c->chunk;
    return 1;
}

static int comp_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                     void *dst, int *zero)
{
    comp *c = (comp *)s;
    void *tmp = lumx_malloc_array((size_t)(nr * nc * c->nin), lumx_dtype_size(c->in->hdr.dtype));
    if (!tmp)
        return LUMX_ENOMEM;
    int rc = lumx_source_read(c->in, r0, c0, nr, nc, tmp, zero);
    if (rc == 0)
        rc = apply(c, tmp, c->in->hdr.dtype, (size_t)(nr * nc), dst, r0, c0, nc);
    free(tmp);
    return rc;
}

static void comp_destroy(lumx_source *s)
{
    comp *c = (comp *)s;
    lumx_source_free(c->in);
    free(c->m);
    free(c->buf);
    lumx_source_base_free(s);
    free(c);
}

static const lumx_source_ops comp_ops = {"comp", comp_next, comp_read, comp_destroy};
static const lumx_source_ops comp_seq_ops = {"comp", comp_next, NULL, comp_destroy};

int lumx_comp_new(lumx_source **out, lumx_source *in, const double *m, uint32_t nout,
                  lumx_comps comps, lumx_units units)
{
    *out = NULL;
    comp *c = lumx_calloc(1, sizeof *c);
    if (!c) {
        lumx_source_free(in);
        return LUMX_ENOMEM;
    }
    c->in = in;
    c->nin = in->hdr.ncomp;
    c->nout = nout;
    int rc = lumx_source_base_init(&c->base, lumx_source_can_read(in) ? &comp_ops : &comp_seq_ops,
                                   in->name);
    if (rc == 0 && (nout < 1 || nout > LUMX_MAX_NCOMP))
        rc = lumx_fail(LUMX_EARG, "component transform to %u components", nout);
    if (rc == 0) {
        c->m = lumx_malloc_array((size_t)nout * c->nin, sizeof *c->m);
        if (!c->m)
            rc = LUMX_ENOMEM;
        else
            memcpy(c->m, m, (size_t)nout * c->nin * sizeof *m);
    }
    for (size_t i = 0; rc == 0 && i < (size_t)nout * c->nin; i++)
        if (!isfinite(m[i]))
            rc = lumx_fail(LUMX_EARG, "component transform coefficient %g", m[i]);
    lumx_header *h = &c->base.hdr;
    if (rc == 0)
        rc = lumx_header_copy(h, &in->hdr);
    if (rc == 0) {
        lumx_meta_keep_history(&h->meta);
        h->ncomp = nout;
        h->comps = comps;
        h->units = units;
        rc = lumx_header_check(h);
    }
    if (rc == 0) {
        c->buf = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols * nout,
                                   lumx_dtype_size(h->dtype));
        if (!c->buf)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        comp_destroy(&c->base);
        return rc;
    }
    *out = &c->base;
    return 0;
}
