/* SPDX-License-Identifier: MIT */
/*
 * View rays as a matrix source: row p = pixel p in vwrays' order, column 0
 * the origin, column 1 the direction (scaled to the aft clipping distance,
 * or zero without a ray, as vwrays).  Class: chunk-local, computed on
 * demand; memory: one tile.
 */
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_image.h"

typedef struct rays_src {
    lumx_source base;
    lumx_view v;
    uint32_t w, h;
    uint64_t next_row;
    void *buf;
    lumx_chunk chunk;
} rays_src;

static void rays_fill(const rays_src *r, uint64_t r0, uint64_t nr, uint64_t c0, uint64_t nc,
                      void *dst)
{
    int dbl = r->base.hdr.dtype == LUMX_F64;
    for (uint64_t i = 0; i < nr; i++) {
        double o[3], d[3], v[6];
        lumx_view_pixel_ray(&r->v, r->w, r->h, r0 + i, o, d);
        memcpy(v, o, sizeof o);
        memcpy(v + 3, d, sizeof d);
        for (uint64_t c = 0; c < nc; c++)
            for (int k = 0; k < 3; k++) {
                size_t at = (size_t)((i * nc + c) * 3 + (uint64_t)k);
                double x = v[(c0 + c) * 3 + (uint64_t)k];
                if (dbl)
                    ((double *)dst)[at] = x;
                else
                    ((float *)dst)[at] = (float)x;
            }
    }
}

static int rays_next(lumx_source *s, const lumx_chunk **out)
{
    rays_src *r = (rays_src *)s;
    const lumx_header *h = &s->hdr;
    if (r->next_row >= h->nrows)
        return 0;
    uint64_t nr = LUMX_MIN(h->tile_rows, h->nrows - r->next_row);
    rays_fill(r, r->next_row, nr, 0, 2, r->buf);
    lumx_chunk *c = &r->chunk;
    c->row0 = r->next_row;
    c->col0 = 0;
    c->nrows = (uint32_t)nr;
    c->ncols = 2;
    c->ncomp = 3;
    c->dtype = h->dtype;
    c->zero = 0;
    c->data = r->buf;
    r->next_row += nr;
    *out = c;
    return 1;
}

static int rays_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst,
                     int *zero)
{
    rays_src *r = (rays_src *)s;
    if (r0 + nr > s->hdr.nrows || c0 + nc > 2 || r0 + nr < r0)
        return lumx_fail(LUMX_EARG, "%s: read outside the matrix", s->name);
    rays_fill(r, r0, nr, c0, nc, dst);
    if (zero)
        *zero = 0;
    return 0;
}

static void rays_destroy(lumx_source *s)
{
    free(((rays_src *)s)->buf);
    lumx_source_base_free(s);
    free(s);
}

static const lumx_source_ops rays_ops = {"rays", rays_next, rays_read, rays_destroy};

int lumx_rays_source_new(lumx_source **out, const lumx_view *v, uint32_t width, uint32_t height,
                         lumx_dtype dtype)
{
    *out = NULL;
    if (!v->ready)
        return lumx_fail(LUMX_EARG, "view rays: the view is not set up");
    if (!width || !height || width > LUMX_IMAGE_MAX_DIM || height > LUMX_IMAGE_MAX_DIM)
        return lumx_fail(LUMX_EARG, "view rays: picture size %u x %u", width, height);
    rays_src *r = lumx_calloc(1, sizeof *r);
    if (!r)
        return LUMX_ENOMEM;
    int rc = lumx_source_base_init(&r->base, &rays_ops, "view rays");
    if (rc < 0) {
        free(r);
        return rc;
    }
    r->v = *v;
    r->w = width;
    r->h = height;
    lumx_header *h = &r->base.hdr;
    h->nrows = (uint64_t)width * height;
    h->ncols = 2;
    h->ncomp = 3;
    h->dtype = dtype == LUMX_F64 ? LUMX_F64 : LUMX_F32;
    h->tile_rows = (uint32_t)LUMX_MIN(h->nrows, 32768);
    h->tile_cols = 2;
    h->rows.kind = LUMX_AXIS_PIXEL;
    h->rows.width = width;
    h->rows.height = height;
    char buf[512];
    lumx_view_format(v, buf, sizeof buf);
    if (!(h->rows.view = lumx_strdup(buf)) ||
        lumx_meta_add(&h->meta, "meta.columns", "origin direction") < 0)
        rc = LUMX_ENOMEM;
    if (rc == 0 && !(r->buf = lumx_malloc_array((size_t)h->tile_rows * 6, lumx_dtype_size(h->dtype))))
        rc = LUMX_ENOMEM;
    if (rc == 0)
        rc = lumx_header_check(h);
    if (rc < 0) {
        rays_destroy(&r->base);
        return rc;
    }
    *out = &r->base;
    return 0;
}
