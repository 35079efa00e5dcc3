/* SPDX-License-Identifier: MIT */
/*
 * The annual sky matrix as a source (the role of gendaymtx).
 *
 * Class: chunk-local.  Each column (time step) depends only on its record and
 * on the sequential state gendaymtx carries from record to record (the dew
 * point running mean and the leap-day shift), which is resolved up front
 * into one small `sky_step` per record.  Memory: the steps (~64 bytes per
 * record), one tile, and for grids that are not whole columns the per-column
 * parameters (~150 bytes per column).  Tiles of whole columns evaluate each
 * Perez value once; other grids evaluate it twice (once to normalise, once
 * for the tile).  Columns are spread over a thread pool; each value is a
 * pure function of its column, so the bytes do not depend on the threads.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../common/source_internal.h"
#include "sky_internal.h"

typedef struct sky_src {
    lumx_source base;
    sky_model m;
    sky_step *steps; /* one per column */
    uint64_t ncols;
    lumx_pool *pool;
    sky_col *cols;     /* per-column parameters, for banded tiles and read() */
    uint8_t *col_done;
    float *tile;
    lumx_chunk chunk;
    uint64_t ti, tj; /* next tile */
    lumx_sky_info info;
} sky_src;

void lumx_sky_opts_init(lumx_sky_opts *so)
{
    memset(so, 0, sizeof *so);
    so->mf = 1;
    so->ground[0] = so->ground[1] = so->ground[2] = 0.2;
    so->skycolor[0] = 0.960;
    so->skycolor[1] = 1.004;
    so->skycolor[2] = 1.118;
    so->dew_point = NAN;
}

/* ---- evaluation jobs ------------------------------------------------------------ */

typedef struct tile_job {
    sky_src *s;
    uint64_t r0, c0;
    uint32_t nr, nc;
    uint32_t per; /* columns per job: contiguous, so threads do not share cache
                     lines of the tile (one value is 12 bytes, a line 64) */
    float *dst;
    size_t dst_stride; /* floats per row of dst */
} tile_job;

/* Whole columns: prepare with the luminances kept, evaluate from them. */
static int full_cols(void *arg, size_t g)
{
    tile_job *t = arg;
    sky_src *s = t->s;
    size_t n = s->m.g.n;
    float *L = lumx_malloc_array(n, sizeof(float));
    if (!L)
        return LUMX_ENOMEM;
    uint32_t j0 = (uint32_t)g * t->per, j1 = LUMX_MIN(j0 + t->per, t->nc);
    for (uint32_t j = j0; j < j1; j++) {
        sky_col c;
        sky_col_prepare(&s->m, &s->steps[t->c0 + j], &c, L);
        sky_col_eval(&s->m, &c, 0, n, L, t->dst + 3 * (size_t)j, t->dst_stride);
    }
    free(L);
    return 0;
}

static void ensure_col(sky_src *s, uint64_t c)
{
    /* each column is prepared by exactly one job of a pool_for (the columns
     * of a call are distinct), so no lock is needed */
    if (!s->col_done[c]) {
        sky_col_prepare(&s->m, &s->steps[c], &s->cols[c], NULL);
        s->col_done[c] = 1;
    }
}

static int band_cols(void *arg, size_t g)
{
    tile_job *t = arg;
    sky_src *s = t->s;
    uint32_t j0 = (uint32_t)g * t->per, j1 = LUMX_MIN(j0 + t->per, t->nc);
    for (uint32_t j = j0; j < j1; j++) {
        uint64_t c = t->c0 + j;
        ensure_col(s, c);
        sky_col_eval(&s->m, &s->cols[c], t->r0, t->r0 + t->nr, NULL, t->dst + 3 * (size_t)j,
                     t->dst_stride);
    }
    return 0;
}

static int alloc_cols(sky_src *s)
{
    if (s->cols)
        return 0;
    s->cols = lumx_malloc_array(s->ncols, sizeof(sky_col));
    s->col_done = lumx_calloc(s->ncols, 1);
    if (!s->cols || !s->col_done)
        return LUMX_ENOMEM;
    return 0;
}

static int compute(sky_src *s, uint64_t r0, uint64_t c0, uint32_t nr, uint32_t nc, float *dst,
                   size_t stride)
{
    /* about 4 jobs per thread for balance, at least 8 columns each */
    size_t nt = (size_t)lumx_pool_workers(s->pool) + 1;
    uint32_t per = (uint32_t)LUMX_MAX((size_t)8, (nc + 4 * nt - 1) / (4 * nt));
    tile_job t = {.s = s, .r0 = r0, .c0 = c0, .nr = nr, .nc = nc, .per = per, .dst = dst,
                  .dst_stride = stride};
    size_t njobs = (nc + per - 1) / per;
    if (r0 == 0 && nr == s->m.g.n)
        return lumx_pool_for(s->pool, njobs, full_cols, &t);
    LUMX_TRY(alloc_cols(s));
    return lumx_pool_for(s->pool, njobs, band_cols, &t);
}

static int sky_next(lumx_source *base, const lumx_chunk **out)
{
    sky_src *s = (sky_src *)base;
    uint64_t r0, c0;
    uint32_t nr, nc;
    if (!sky_tile_step(&base->hdr, &s->ti, &s->tj, &r0, &c0, &nr, &nc))
        return 0;
    LUMX_TRY(compute(s, r0, c0, nr, nc, s->tile, (size_t)nc * 3));
    int zero = 1;
    for (uint32_t j = 0; j < nc && zero; j++)
        zero = s->steps[c0 + j].dir + s->steps[c0 + j].dif <= 1e-4;
    s->chunk = (lumx_chunk){.row0 = r0, .col0 = c0, .nrows = nr, .ncols = nc, .ncomp = 3,
                            .dtype = LUMX_F32, .zero = zero, .data = s->tile};
    *out = &s->chunk;
    return 1;
}

static int sky_read(lumx_source *base, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                    void *dst, int *zero)
{
    sky_src *s = (sky_src *)base;
    const lumx_header *h = &base->hdr;
    if (r0 + nr > h->nrows || c0 + nc > h->ncols || nr > UINT32_MAX || nc > UINT32_MAX)
        return lumx_fail(LUMX_EARG, "%s: read outside the matrix", base->name);
    if (zero)
        *zero = 0;
    if (!nr || !nc)
        return 0;
    return compute(s, r0, c0, (uint32_t)nr, (uint32_t)nc, dst, (size_t)nc * 3);
}

static void sky_destroy(lumx_source *base)
{
    sky_src *s = (sky_src *)base;
    sky_model_free(&s->m);
    lumx_pool_free(s->pool);
    free(s->steps);
    free(s->cols);
    free(s->col_done);
    free(s->tile);
    lumx_source_base_free(base);
    free(s);
}

static const lumx_source_ops sky_ops = {"sky", sky_next, sky_read, sky_destroy};

int lumx_sky_matrix_info(const lumx_source *src, lumx_sky_info *info)
{
    if (!src || src->ops != &sky_ops)
        return lumx_fail(LUMX_EARG, "not a sky matrix source");
    *info = ((const sky_src *)src)->info;
    return 0;
}

/* ---- set-up ------------------------------------------------------------------------- */

/* The time axis of the columns: the whole series with the site; with
 * daylight_only, the selected entries as ranges. */
int sky_time_axis(lumx_axis *a, const lumx_weather *w, const uint8_t *keep)
{
    lumx_axis_init(a);
    a->kind = LUMX_AXIS_TIME;
    a->year = w->year;
    a->nfull = w->n;
    a->has_site = 1;
    a->tz = w->tz;
    a->lat = w->lat;
    a->lon = w->lon;
    a->elev = w->elev;
    if (w->step > 0) {
        a->start = w->rec[0].minutes;
        a->step = w->step;
    } else {
        a->times = lumx_malloc_array(w->n, sizeof(double));
        if (!a->times)
            return LUMX_ENOMEM;
        for (size_t i = 0; i < w->n; i++)
            a->times[i] = w->rec[i].minutes;
    }
    if (!keep)
        return 0;
    size_t nr = 0;
    for (size_t i = 0; i < w->n; i++)
        nr += keep[i] && (i == 0 || !keep[i - 1]);
    if (nr == 1 && keep[0] && keep[w->n - 1])
        return 0; /* everything kept */
    if (nr == 0)
        return lumx_fail(LUMX_EDIM, "%s: no daylight time steps", w->name);
    a->sel = lumx_malloc_array(nr, sizeof(lumx_range));
    if (!a->sel)
        return LUMX_ENOMEM;
    for (size_t i = 0; i < w->n; i++) {
        if (!keep[i])
            continue;
        if (i == 0 || !keep[i - 1])
            a->sel[a->nsel++] = (lumx_range){i, 0};
        a->sel[a->nsel - 1].count++;
    }
    return 0;
}

/* The sequential part of gendaymtx's loop, record by record: one step per
 * record of w into all[0..w->n), the warnings counted into info. */
void sky_steps_prepare(const lumx_weather *w, const lumx_sky_opts *so, sky_step *all,
                       lumx_sky_info *info)
{
    int leap_day = 0;
    float hist[2] = {-100, -100};
    double dew = 11.0;
    info->nsteps = w->n;
    for (size_t i = 0; i < w->n; i++) {
        const lumx_weather_rec *r = &w->rec[i];
        sky_step *st = &all[i];
        if (!isnan(r->dew)) {
            if (hist[0] < -99)
                hist[0] = hist[1] = r->dew;
            dew = (1. / 3.) * (hist[0] + hist[1] + r->dew);
            hist[0] = hist[1];
            hist[1] = r->dew;
        } else {
            hist[0] = -100;
        }
        st->dew = isnan(so->dew_point) ? dew : so->dew_point;
        if (r->month == 2 && r->day == 29) {
            st->jd = 60;
            leap_day = 1;
        } else {
            st->jd = lumx_sun_julian(r->month, r->day) + leap_day;
        }
        double azi;
        lumx_sun_position(w->lat, w->lon, w->tz, st->jd, (double)r->hour, &st->alt, &azi);
        st->azi = azi - so->rotation * (SKY_PI / 180.);
        st->sun_in_sky = st->alt > -SKY_SUN_HALF_DEG * (SKY_PI / 180.);
        if (w->units == LUMX_WEATHER_DHOR_DHI) {
            /* gendaymtx: global = v1 + v2 (float), direct = global - diffuse */
            float glob = r->dir + r->dif;
            st->dir = (float)(glob - r->dif);
        } else {
            st->dir = r->dir;
        }
        st->dif = r->dif;
        double bright = w->units == LUMX_WEATHER_ILLUM ? 20. * SKY_EFFICACY : 20.;
        if (!st->sun_in_sky && st->dir + st->dif > 1e-4 && st->dir > bright) {
            if (!info->nbright++)
                snprintf(info->first_bright, sizeof info->first_bright,
                         "line %llu: direct %g with the sun down", (unsigned long long)r->line,
                         st->dir);
        }
    }
}

int lumx_sky_matrix_new(lumx_source **out, const lumx_weather *w, const lumx_sky_opts *so,
                        const lumx_opts *o)
{
    *out = NULL;
    if (!w || !w->n)
        return lumx_fail(LUMX_EARG, "sky matrix: no weather records");
    if (so->mf < 1 || so->mf > 30)
        return lumx_fail(LUMX_EARG, "sky matrix: MF %d outside 1..30", so->mf);
    for (int k = 0; k < 3; k++)
        if (!(so->ground[k] >= 0 && so->ground[k] <= 1e3) ||
            !(so->skycolor[k] >= 0 && so->skycolor[k] <= 1e3))
            return lumx_fail(LUMX_EARG, "sky matrix: colours and reflectances must be >= 0");
    if (!isfinite(so->rotation) || (!isnan(so->dew_point) && !isfinite(so->dew_point)))
        return lumx_fail(LUMX_EARG, "sky matrix: bad rotation or dew point");
    sky_src *s = lumx_calloc(1, sizeof *s);
    if (!s)
        return LUMX_ENOMEM;
    int rc = lumx_source_base_init(&s->base, &sky_ops, w->name);
    if (rc == 0)
        rc = sky_model_init(&s->m, so->mf, so, w->units);
    uint8_t *keep = NULL;
    sky_step *all = NULL;
    if (rc == 0) {
        rc = lumx_budget_check((uint64_t)w->n * (sizeof(sky_step) + sizeof(sky_col) + 1), o,
                               w->name, "the sky time steps");
    }
    if (rc == 0) {
        all = lumx_malloc_array(w->n, sizeof *all);
        keep = lumx_malloc(w->n);
        if (!all || !keep)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0)
        goto fail;
    sky_steps_prepare(w, so, all, &s->info);
    for (size_t i = 0; i < w->n; i++)
        keep[i] = !so->daylight_only || all[i].sun_in_sky;
    /* the kept steps are the columns */
    s->steps = lumx_malloc_array(w->n, sizeof *s->steps);
    if (!s->steps) {
        rc = LUMX_ENOMEM;
        goto fail;
    }
    for (size_t i = 0; i < w->n; i++)
        if (keep[i])
            s->steps[s->ncols++] = all[i];
    s->info.ncols = s->ncols;
    lumx_header *h = &s->base.hdr;
    h->nrows = s->m.g.n;
    h->ncols = s->ncols;
    h->ncomp = 3;
    h->dtype = LUMX_F32;
    h->units = LUMX_UNITS_RADIANCE;
    h->comps = LUMX_COMPS_RGB;
    h->rows.kind = LUMX_AXIS_SKY;
    h->rows.mf = so->mf;
    h->rows.ground = LUMX_GROUND_FIRST;
    if ((rc = sky_time_axis(&h->cols, w, so->daylight_only ? keep : NULL)) < 0)
        goto fail;
    {
        char ll[96];
        snprintf(ll, sizeof ll, "LATLONG= %.8f %.8f", w->lat, w->lon);
        if ((rc = lumx_meta_add(&h->meta, LUMX_KEY_RADIANCE, ll)) < 0 ||
            (rc = lumx_meta_set(&h->meta, "meta.sky", so->solar ? "perez solar" : "perez visible")) <
                0)
            goto fail;
    }
    /* tile grid: as asked, else whole columns in tiles of about 1 MiB */
    if (o && o->tile_rows) {
        h->tile_rows = (uint32_t)LUMX_MIN((uint64_t)o->tile_rows, h->nrows);
        h->tile_cols = (uint32_t)LUMX_MIN((uint64_t)o->tile_cols, h->ncols);
    } else {
        uint64_t per_col = h->nrows * 3 * sizeof(float);
        uint64_t tc = (UINT64_C(1) << 20) / per_col;
        h->tile_rows = (uint32_t)h->nrows;
        h->tile_cols = (uint32_t)LUMX_MAX(UINT64_C(1), LUMX_MIN(LUMX_MIN(tc, UINT64_C(1024)), h->ncols));
    }
    if ((rc = lumx_header_check(h)) < 0)
        goto fail;
    {
        uint64_t tb = (uint64_t)h->tile_rows * h->tile_cols * 3 * sizeof(float);
        if ((rc = lumx_budget_check(tb, o, w->name, "a sky tile")) < 0)
            goto fail;
        s->tile = lumx_malloc((size_t)tb);
        if (!s->tile) {
            rc = LUMX_ENOMEM;
            goto fail;
        }
    }
    unsigned threads = lumx_opts_threads(o);
    if ((rc = lumx_pool_new(&s->pool, threads > 1 ? threads - 1 : 0)) < 0)
        goto fail;
    free(all);
    free(keep);
    *out = &s->base;
    return 0;
fail:
    free(all);
    free(keep);
    lumx_source_free(&s->base);
    return rc;
}
