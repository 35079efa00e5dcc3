/* SPDX-License-Identifier: MIT */
/*
 * The sun matrix: the direct sun alone, one row per sun position, as the
 * five-phase method and ASE want it (gendaymtx -5 0.533 -d, or one sun per
 * time step as gendaymtx -D describes them).
 *
 * Class: chunk-local, and sparse: each column holds at most one sun, so the
 * whole matrix is a list of (row, column, value), one per lit step, kept in
 * column order (~24 bytes per lit step); a tile is zeros with the entries
 * of its columns written in.  A year of hourly steps at one sun per step is
 * ~4400 x 8760, nearly all zero tiles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../common/source_internal.h"
#include "sky_internal.h"

typedef struct sun_entry {
    uint64_t row, col;
    float v;
} sun_entry;

typedef struct sun_src {
    lumx_source base;
    sun_entry *e; /* ascending col */
    size_t ne;
    float *tile;
    lumx_chunk chunk;
    uint64_t ti, tj;
} sun_src;

/* The first entry with col >= c. */
static size_t first_at(const sun_src *s, uint64_t c)
{
    size_t lo = 0, hi = s->ne;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->e[mid].col < c)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Fill a region; returns whether it is all zero. */
static int fill(const sun_src *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, float *dst)
{
    memset(dst, 0, (size_t)(nr * nc * 3) * sizeof(float));
    int zero = 1;
    for (size_t k = first_at(s, c0); k < s->ne && s->e[k].col < c0 + nc; k++) {
        const sun_entry *x = &s->e[k];
        if (x->row < r0 || x->row >= r0 + nr)
            continue;
        float *o = dst + ((x->row - r0) * nc + (x->col - c0)) * 3;
        o[0] = o[1] = o[2] = x->v;
        zero = 0;
    }
    return zero;
}

static int sun_next(lumx_source *base, const lumx_chunk **out)
{
    sun_src *s = (sun_src *)base;
    uint64_t r0, c0;
    uint32_t nr, nc;
    if (!sky_tile_step(&base->hdr, &s->ti, &s->tj, &r0, &c0, &nr, &nc))
        return 0;
    int zero = fill(s, r0, c0, nr, nc, s->tile);
    s->chunk = (lumx_chunk){.row0 = r0, .col0 = c0, .nrows = nr, .ncols = nc, .ncomp = 3,
                            .dtype = LUMX_F32, .zero = zero, .data = s->tile};
    *out = &s->chunk;
    return 1;
}

static int sun_read(lumx_source *base, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                    void *dst, int *zero)
{
    sun_src *s = (sun_src *)base;
    const lumx_header *h = &base->hdr;
    if (r0 + nr > h->nrows || c0 + nc > h->ncols)
        return lumx_fail(LUMX_EARG, "%s: read outside the matrix", base->name);
    int z = fill(s, r0, c0, nr, nc, dst);
    if (zero)
        *zero = z;
    return 0;
}

static void sun_destroy(lumx_source *base)
{
    sun_src *s = (sun_src *)base;
    free(s->e);
    free(s->tile);
    lumx_source_base_free(base);
    free(s);
}

static const lumx_source_ops sun_ops = {"sun", sun_next, sun_read, sun_destroy};

/* The nearest patch centre to a direction, as gendaymtx's AddDirect finds it
 * (the first of equals wins; the ground patch 0 is not a candidate). */
static size_t nearest_patch(const sky_geom *g, const double sv[3])
{
    double best = -2;
    size_t bp = 1;
    for (size_t q = 1; q < g->n; q++) {
        const double *v = &g->vec[3 * q];
        double d = v[0] * sv[0] + v[1] * sv[1] + v[2] * sv[2];
        if (d > best) {
            best = d;
            bp = q;
        }
    }
    return bp;
}

int lumx_sun_matrix_new(lumx_source **out, const lumx_weather *w, const lumx_sky_opts *so,
                        int suns_mf, const lumx_opts *o)
{
    *out = NULL;
    if (!w || !w->n)
        return lumx_fail(LUMX_EARG, "sun matrix: no weather records");
    if (suns_mf < 0 || suns_mf > 30)
        return lumx_fail(LUMX_EARG, "sun matrix: MF %d outside 1..30", suns_mf);
    if (!isfinite(so->rotation) || (!isnan(so->dew_point) && !isfinite(so->dew_point)))
        return lumx_fail(LUMX_EARG, "sun matrix: bad rotation or dew point");
    LUMX_TRY(lumx_budget_check((uint64_t)w->n * (sizeof(sky_step) + sizeof(sun_entry) + 1 + 24),
                               o, w->name, "the sun time steps"));
    sun_src *s = lumx_calloc(1, sizeof *s);
    if (!s)
        return LUMX_ENOMEM;
    /* the sun alone: the model's sky and ground black, the sun white */
    lumx_sky_opts mo = *so;
    mo.sun_only = 1;
    mo.sky_only = 0;
    sky_model m;
    memset(&m, 0, sizeof m);
    sky_step *all = lumx_malloc_array(w->n, sizeof *all);
    uint8_t *keep = lumx_malloc(w->n);
    uint64_t *rowof = NULL;
    double *dirs = NULL;
    lumx_sky_info info = {0};
    int rc = lumx_source_base_init(&s->base, &sun_ops, w->name);
    if (rc == 0 && (!all || !keep))
        rc = LUMX_ENOMEM;
    if (rc == 0)
        rc = sky_model_init(&m, suns_mf ? suns_mf : 1, &mo, w->units);
    if (rc == 0) {
        s->e = lumx_malloc_array(w->n, sizeof *s->e);
        dirs = lumx_malloc_array(w->n * 3, sizeof *dirs);
        if (suns_mf)
            rowof = lumx_malloc_array(m.g.n, sizeof *rowof);
        if (!s->e || !dirs || (suns_mf && !rowof))
            rc = LUMX_ENOMEM;
    }
    if (rc < 0)
        goto fail;
    sky_steps_prepare(w, so, all, &info);
    /* gendaymtx's -5 value: the luminous direct normal / 179 spread over the
     * disc's solid angle, computed as it does (float, then / in double) */
    double sa = SKY_PI / 360. * 0.533;
    sa *= sa * SKY_PI;
    uint64_t col = 0, nsun = 0;
    for (size_t i = 0; i < w->n; i++) {
        const sky_step *st = &all[i];
        keep[i] = !so->daylight_only || st->sun_in_sky;
        if (!keep[i])
            continue;
        uint64_t c = col++;
        sky_col sc;
        sky_col_prepare(&m, st, &sc, NULL);
        /* the -D suns (one a step) exist only with the sun in the sky;
         * gendaymtx's AddDirect puts any step's direct into a patch */
        if (sc.zero || sc.dir_illum <= 1e-4 || (!suns_mf && !st->sun_in_sky))
            continue;
        float add = (float)(sc.dir_illum / SKY_EFFICACY);
        float v = (float)((double)add / sa);
        double sv[3] = {cos(st->alt) * sin(st->azi), cos(st->alt) * cos(st->azi), sin(st->alt)};
        s->e[s->ne] = (sun_entry){.col = c, .v = v};
        if (!suns_mf) {
            s->e[s->ne].row = nsun;
            memcpy(dirs + 3 * nsun, sv, sizeof sv);
            nsun++;
        } else {
            s->e[s->ne].row = nearest_patch(&m.g, sv); /* a patch, renumbered below */
        }
        s->ne++;
    }
    if (suns_mf) {
        /* rows: the patches that receive a sun, in patch order */
        for (size_t q = 0; q < m.g.n; q++)
            rowof[q] = UINT64_MAX;
        for (size_t k = 0; k < s->ne; k++)
            rowof[s->e[k].row] = 0;
        for (size_t q = 0; q < m.g.n; q++)
            if (rowof[q] == 0) {
                memcpy(dirs + 3 * nsun, &m.g.vec[3 * q], 3 * sizeof(double));
                rowof[q] = nsun++;
            }
        for (size_t k = 0; k < s->ne; k++)
            s->e[k].row = rowof[s->e[k].row];
    }
    if (!nsun) {
        rc = lumx_fail(LUMX_EDIM, "%s: no time step with direct sun", w->name);
        goto fail;
    }
    lumx_header *h = &s->base.hdr;
    h->nrows = nsun;
    h->ncols = col;
    h->ncomp = 3;
    h->dtype = LUMX_F32;
    h->units = LUMX_UNITS_RADIANCE;
    h->comps = LUMX_COMPS_RGB;
    h->rows.kind = LUMX_AXIS_SUN;
    h->rows.nbins = nsun;
    h->rows.npoints = nsun;
    h->rows.mf = suns_mf;
    h->rows.points = dirs;
    dirs = NULL;
    if ((rc = sky_time_axis(&h->cols, w, so->daylight_only ? keep : NULL)) < 0)
        goto fail;
    {
        char ll[96];
        snprintf(ll, sizeof ll, "LATLONG= %.8f %.8f", w->lat, w->lon);
        if ((rc = lumx_meta_add(&h->meta, LUMX_KEY_RADIANCE, ll)) < 0 ||
            (rc = lumx_meta_set(&h->meta, "meta.sky",
                                so->solar ? "sun 0.533 solar" : "sun 0.533 visible")) < 0)
            goto fail;
    }
    if (o && o->tile_rows) {
        h->tile_rows = (uint32_t)LUMX_MIN((uint64_t)o->tile_rows, h->nrows);
        h->tile_cols = (uint32_t)LUMX_MIN((uint64_t)o->tile_cols, h->ncols);
    } else {
        /* about 1 MiB: 256 suns x 341 steps */
        h->tile_rows = (uint32_t)LUMX_MIN(h->nrows, UINT64_C(256));
        uint64_t tc = (UINT64_C(1) << 20) / ((uint64_t)h->tile_rows * 12);
        h->tile_cols = (uint32_t)LUMX_MAX(UINT64_C(1), LUMX_MIN(tc, h->ncols));
    }
    if ((rc = lumx_header_check(h)) < 0)
        goto fail;
    {
        uint64_t tb = (uint64_t)h->tile_rows * h->tile_cols * 3 * sizeof(float);
        if ((rc = lumx_budget_check(tb, o, w->name, "a sun tile")) < 0)
            goto fail;
        if (!(s->tile = lumx_malloc((size_t)tb))) {
            rc = LUMX_ENOMEM;
            goto fail;
        }
    }
    sky_model_free(&m);
    free(all);
    free(keep);
    free(rowof);
    *out = &s->base;
    return 0;
fail:
    sky_model_free(&m);
    free(all);
    free(keep);
    free(rowof);
    free(dirs);
    lumx_source_free(&s->base);
    return rc;
}
