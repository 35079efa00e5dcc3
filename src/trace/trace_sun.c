/* SPDX-License-Identifier: MIT */
/*
 * Direct sun coefficients C_ds: each sensor against each sun disc, by shadow
 * rays only.  The five-phase method subtracts the sun the three-phase matrices
 * smear over sky patches and Klems bins and adds it back at sun resolution;
 * ASE counts the hours a sensor gets direct sun.  Both need the sun as a
 * disc, not as a patch: a sensor near a window's edge sees part of it.
 *
 * The disc is sampled by a fixed Vogel spiral (points at radius r sqrt((k +
 * 1/2) / N), turned by the golden angle), which covers it evenly for any N,
 * so the visible fraction is resolved to about 1/N with no noise: there is
 * no random number here and no error estimate beyond that resolution.
 * Work: rows x suns x N rays at most; suns below a sensor's own horizon, and
 * below the horizon, cost nothing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "trace_internal.h"

#define SUN_R (0.2665 * M_PI / 180.) /* the disc's angular radius */
#define MAXHITS 32

typedef struct sun_ctx {
    tr_geom geom;
    const lumx_scene *sc;
    const double *pts; /* 6 per sensor */
    double *nrm;       /* unit sensor directions, 3 per sensor */
    const double *sun; /* 3 per sun */
    uint64_t nsun;
    unsigned disc;
    double (*off)[2]; /* the spiral, in units of SUN_R */
    float *out;       /* rows x suns x 3 */
    _Atomic uint64_t rays, lit, partial;
} sun_ctx;

static int keep_opaque_or_glass(const sc_object *o, size_t i, void *ud)
{
    (void)i;
    (void)ud;
    return o->mat >= 0; /* void surfaces are invisible */
}

/* Transmission along o + t d to infinity; 0 when something opaque is hit. */
static int sun_ray(const sun_ctx *c, const double *o, const double *d, double att[3])
{
    tr_hit hits[MAXHITS];
    int nh;
    att[0] = att[1] = att[2] = 1;
    if (tr_occluded(&c->geom, o, d, c->geom.eps, INFINITY, UINT32_MAX, hits, MAXHITS, &nh))
        return 0;
    for (int i = 0; i < nh; i++) {
        double ts[3];
        int32_t m = c->geom.prim[hits[i].prim].mat;
        tr_transmission(m >= 0 ? &c->sc->mat[m] : NULL, d, hits[i].n, ts);
        for (int k = 0; k < 3; k++)
            att[k] *= ts[k];
    }
    return att[0] + att[1] + att[2] > 0;
}

/* One sensor against every sun. */
static int sensor_row(void *arg, size_t i)
{
    sun_ctx *c = arg;
    const double *x = c->pts + 6 * i, *n = c->nrm + 3 * i;
    double omega = M_PI * SUN_R * SUN_R;
    double sr = sin(SUN_R);
    uint64_t rays = 0, lit = 0, partial = 0;
    for (uint64_t j = 0; j < c->nsun; j++) {
        const double *s = c->sun + 3 * j;
        float *o = c->out + (i * c->nsun + j) * 3;
        o[0] = o[1] = o[2] = 0;
        /* the whole disc behind the sensor: nothing to add */
        if (v_dot(n, s) <= -sr)
            continue;
        double u[3], w[3], acc[3] = {0, 0, 0};
        tr_tangent_frame(s, u, w);
        unsigned seen = 0;
        for (unsigned k = 0; k < c->disc; k++) {
            double a = c->off[k][0] * sr, b = c->off[k][1] * sr, d[3];
            double z = sqrt(fmax(0, 1 - a * a - b * b));
            for (int q = 0; q < 3; q++)
                d[q] = z * s[q] + a * u[q] + b * w[q];
            double cn = v_dot(n, d);
            if (cn <= 0)
                continue;
            rays++;
            double att[3];
            if (!sun_ray(c, x, d, att))
                continue;
            seen++;
            for (int q = 0; q < 3; q++)
                acc[q] += att[q] * cn;
        }
        if (seen) {
            lit++;
            partial += seen < c->disc;
        }
        for (int q = 0; q < 3; q++)
            o[q] = (float)(omega * acc[q] / c->disc);
    }
    c->rays += rays;
    c->lit += lit;
    c->partial += partial;
    return 0;
}

int lumx_trace_suns(lumx_source **out, lumx_trace_sun_stats *st, const lumx_scene *sc,
                    const double *pts, uint64_t npts, const lumx_axis *suns, unsigned disc,
                    const lumx_opts *o)
{
    *out = NULL;
    if (!suns || suns->kind != LUMX_AXIS_SUN || !suns->points || !suns->npoints)
        return lumx_fail(LUMX_EARG, "--suns: not a sun axis with directions (lumx sky --suns "
                                    "makes one)");
    if (!npts)
        return lumx_fail(LUMX_EARG, "no sensors");
    if (disc < 1 || disc > 65536)
        return lumx_fail(LUMX_EARG, "--samples %u: 1..65536 directions a sun", disc);
    double t0 = lumx_now_s();
    sun_ctx c;
    memset(&c, 0, sizeof c);
    c.sc = sc;
    c.pts = pts;
    c.sun = suns->points;
    c.nsun = suns->npoints;
    c.disc = disc;
    uint64_t nval = npts * c.nsun * 3;
    int rc = lumx_budget_check(nval * sizeof(float), o, "trace --suns", "the sun coefficients");
    if (rc < 0)
        return rc;
    int32_t *group_of = lumx_malloc_array(sc->nobj ? sc->nobj : 1, sizeof(int32_t));
    c.nrm = lumx_malloc_array(npts * 3, sizeof(double));
    c.off = lumx_malloc_array(disc, sizeof *c.off);
    c.out = lumx_malloc_array(nval, sizeof(float));
    lumx_pool *pool = NULL;
    if (!group_of || !c.nrm || !c.off || !c.out) {
        rc = LUMX_ENOMEM;
        goto done;
    }
    for (size_t i = 0; i < sc->nobj; i++)
        group_of[i] = -1;
    for (uint64_t i = 0; i < npts; i++) {
        memcpy(c.nrm + 3 * i, pts + 6 * i + 3, 3 * sizeof(double));
        if (!(v_norm(c.nrm + 3 * i) > 0)) {
            rc = lumx_fail(LUMX_EARG, "sensor %llu: zero direction", (unsigned long long)i + 1);
            goto done;
        }
    }
    for (uint64_t j = 0; j < c.nsun; j++) {
        double l = sqrt(v_dot(c.sun + 3 * j, c.sun + 3 * j));
        if (!(fabs(l - 1) < 1e-6)) {
            rc = lumx_fail(LUMX_EARG, "--suns: sun %llu is not a unit direction",
                           (unsigned long long)j + 1);
            goto done;
        }
    }
    /* the golden angle turns each point so that any N covers the disc evenly */
    double ga = M_PI * (3 - sqrt(5.));
    for (unsigned k = 0; k < disc; k++) {
        double rr = sqrt((k + 0.5) / disc);
        c.off[k][0] = rr * cos(k * ga);
        c.off[k][1] = rr * sin(k * ga);
    }
    if ((rc = tr_geom_build(&c.geom, sc, keep_opaque_or_glass, NULL, group_of)) < 0)
        goto done;
    for (size_t i = 0; i < c.geom.nprim; i++) {
        tr_prim *pr = &c.geom.prim[i];
        if (tr_mat_transparent(pr->mat >= 0 ? &sc->mat[pr->mat] : NULL))
            pr->flags |= TP_TRANSP;
    }
    unsigned threads = lumx_opts_threads(o);
    if ((rc = lumx_pool_new(&pool, threads > 1 ? threads - 1 : 0)) < 0)
        goto done;
    if ((rc = lumx_pool_for(pool, (size_t)npts, sensor_row, &c)) < 0)
        goto done;
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = npts;
    h.ncols = c.nsun;
    h.ncomp = 3;
    h.dtype = LUMX_F32;
    h.units = LUMX_UNITS_COEFF;
    h.comps = LUMX_COMPS_RGB;
    h.rows.kind = LUMX_AXIS_SENSOR;
    h.rows.points = (double *)pts;
    h.rows.npoints = npts;
    h.cols = *suns;
    lumx_header_default_tiles(&h, 0);
    char buf[64];
    snprintf(buf, sizeof buf, "%u", disc);
    rc = lumx_meta_set(&h.meta, "meta.trace.disc_samples", buf);
    if (rc == 0)
        rc = lumx_mem_source_new(out, &h, c.out, 1, "trace --suns");
    if (rc == 0)
        c.out = NULL;
    /* the axes were borrowed: the header keeps only its metadata */
    lumx_axis_init(&h.rows);
    lumx_axis_init(&h.cols);
    lumx_header_free(&h);
    if (st) {
        *st = (lumx_trace_sun_stats){.rows = npts, .cols = c.nsun, .disc = disc, .rays = c.rays,
                                     .lit = c.lit, .partial = c.partial,
                                     .seconds = lumx_now_s() - t0};
    }
done:
    lumx_pool_free(pool);
    tr_geom_free(&c.geom);
    free(group_of);
    free(c.nrm);
    free(c.off);
    free(c.out);
    return rc;
}
