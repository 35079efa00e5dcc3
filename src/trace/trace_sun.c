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
 *
 * Pixels: the surface each pixel's centre ray meets is a sensor of its
 * normal on the seen side, and its diffuse reflectance / pi turns that
 * irradiance into the radiance the pixel sees: the sun patches of an image.
 * What is seen through glazing (a window: the sunlit ground, the sun's
 * disc) is not followed: it stays in the three-phase term, as trace --view
 * --direct leaves it there (V_d); glazing counts only its own diffuse
 * reflection (none for glass).  The sun's specular reflections are not
 * included.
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
    const double *pts; /* 6 per sensor (pixels: the point seen, in xyz[]) */
    double *nrm;       /* unit sensor directions, 3 per sensor */
    double *fac;       /* pixels: rd / pi x the transmission to the eye, 3 per row; NULL */
    double *xyz;       /* pixels: the point seen and its normal, 6 per row */
    uint32_t *skip;    /* pixels: the planar primitive the point is on (UINT32_MAX: none) */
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
static int sun_ray(const sun_ctx *c, const double *o, const double *d, uint32_t skip,
                   double att[3])
{
    tr_hit hits[MAXHITS];
    int nh;
    att[0] = att[1] = att[2] = 1;
    if (tr_occluded(&c->geom, o, d, c->geom.eps, INFINITY, skip, hits, MAXHITS, &nh))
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
    const double *f = c->fac ? c->fac + 3 * i : NULL;
    double omega = M_PI * SUN_R * SUN_R;
    if (f && !(f[0] > 0 || f[1] > 0 || f[2] > 0)) { /* a pixel of nothing that reflects */
        memset(c->out + i * c->nsun * 3, 0, c->nsun * 3 * sizeof(float));
        return 0;
    }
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
            if (!sun_ray(c, x, d, c->skip ? c->skip[i] : UINT32_MAX, att))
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
            o[q] = (float)(omega * acc[q] / c->disc * (f ? f[q] : 1));
    }
    c->rays += rays;
    c->lit += lit;
    c->partial += partial;
    return 0;
}

/* What sensors and pixels share, before their rows: the suns checked, the
 * budget, the spiral and the scene's geometry. */
static int sun_begin(sun_ctx *c, const lumx_scene *sc, const lumx_axis *suns, unsigned disc,
                     uint64_t nrows, const lumx_opts *o)
{
    memset(c, 0, sizeof *c);
    if (!suns || suns->kind != LUMX_AXIS_SUN || !suns->points || !suns->npoints)
        return lumx_fail(LUMX_EARG, "--suns: not a sun axis with directions (lumx sky --suns "
                                    "makes one)");
    if (!nrows)
        return lumx_fail(LUMX_EARG, "no sensors");
    if (disc < 1 || disc > 65536)
        return lumx_fail(LUMX_EARG, "--samples %u: 1..65536 directions a sun", disc);
    c->sc = sc;
    c->sun = suns->points;
    c->nsun = suns->npoints;
    c->disc = disc;
    uint64_t nval = nrows * c->nsun * 3;
    LUMX_TRY(lumx_budget_check(nval * sizeof(float), o, "trace --suns", "the sun coefficients"));
    for (uint64_t j = 0; j < c->nsun; j++) {
        double l = sqrt(v_dot(c->sun + 3 * j, c->sun + 3 * j));
        if (!(fabs(l - 1) < 1e-6))
            return lumx_fail(LUMX_EARG, "--suns: sun %llu is not a unit direction",
                             (unsigned long long)j + 1);
    }
    int32_t *group_of = lumx_malloc_array(sc->nobj ? sc->nobj : 1, sizeof(int32_t));
    c->nrm = lumx_malloc_array(nrows * 3, sizeof(double));
    c->off = lumx_malloc_array(disc, sizeof *c->off);
    c->out = lumx_malloc_array(nval, sizeof(float));
    if (!group_of || !c->nrm || !c->off || !c->out) {
        free(group_of);
        return LUMX_ENOMEM;
    }
    for (size_t i = 0; i < sc->nobj; i++)
        group_of[i] = -1;
    /* the golden angle turns each point so that any N covers the disc evenly */
    double ga = M_PI * (3 - sqrt(5.));
    for (unsigned k = 0; k < disc; k++) {
        double rr = sqrt((k + 0.5) / disc);
        c->off[k][0] = rr * cos(k * ga);
        c->off[k][1] = rr * sin(k * ga);
    }
    int rc = tr_geom_build(&c->geom, sc, keep_opaque_or_glass, NULL, group_of);
    free(group_of);
    for (size_t i = 0; rc == 0 && i < c->geom.nprim; i++) {
        tr_prim *pr = &c->geom.prim[i];
        if (tr_mat_transparent(pr->mat >= 0 ? &sc->mat[pr->mat] : NULL))
            pr->flags |= TP_TRANSP;
    }
    return rc;
}

/* Every row against every sun, then the matrix (rows: the axis given,
 * borrowed; columns: the suns). */
static int sun_finish(sun_ctx *c, lumx_source **out, lumx_trace_sun_stats *st, uint64_t nrows,
                      const lumx_axis *rows, const lumx_axis *suns, double t0, const lumx_opts *o)
{
    lumx_pool *pool = NULL;
    unsigned threads = lumx_opts_threads(o);
    int rc = lumx_pool_new(&pool, threads > 1 ? threads - 1 : 0);
    if (rc == 0)
        rc = lumx_pool_for(pool, (size_t)nrows, sensor_row, c);
    lumx_pool_free(pool);
    if (rc < 0)
        return rc;
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = nrows;
    h.ncols = c->nsun;
    h.ncomp = 3;
    h.dtype = LUMX_F32;
    h.units = LUMX_UNITS_COEFF;
    h.comps = LUMX_COMPS_RGB;
    h.rows = *rows;
    h.cols = *suns;
    lumx_header_default_tiles(&h, 0);
    char buf[64];
    snprintf(buf, sizeof buf, "%u", c->disc);
    rc = lumx_meta_set(&h.meta, "meta.trace.disc_samples", buf);
    if (rc == 0)
        rc = lumx_mem_source_new(out, &h, c->out, 1, "trace --suns");
    if (rc == 0)
        c->out = NULL;
    /* the axes were borrowed: the header keeps only its metadata */
    lumx_axis_init(&h.rows);
    lumx_axis_init(&h.cols);
    lumx_header_free(&h);
    if (rc == 0 && st)
        *st = (lumx_trace_sun_stats){.rows = nrows, .cols = c->nsun, .disc = c->disc,
                                     .rays = c->rays, .lit = c->lit, .partial = c->partial,
                                     .seconds = lumx_now_s() - t0};
    return rc;
}

static void sun_end(sun_ctx *c)
{
    tr_geom_free(&c->geom);
    free(c->nrm);
    free(c->fac);
    free(c->xyz);
    free(c->skip);
    free(c->off);
    free(c->out);
}

int lumx_trace_suns(lumx_source **out, lumx_trace_sun_stats *st, const lumx_scene *sc,
                    const double *pts, uint64_t npts, const lumx_axis *suns, unsigned disc,
                    const lumx_opts *o)
{
    *out = NULL;
    double t0 = lumx_now_s();
    sun_ctx c;
    int rc = sun_begin(&c, sc, suns, disc, npts, o);
    c.pts = pts;
    for (uint64_t i = 0; rc == 0 && i < npts; i++) {
        memcpy(c.nrm + 3 * i, pts + 6 * i + 3, 3 * sizeof(double));
        if (!(v_norm(c.nrm + 3 * i) > 0))
            rc = lumx_fail(LUMX_EARG, "sensor %llu: zero direction", (unsigned long long)i + 1);
    }
    lumx_axis rows;
    lumx_axis_init(&rows);
    rows.kind = LUMX_AXIS_SENSOR;
    rows.points = (double *)pts;
    rows.npoints = npts;
    if (rc == 0)
        rc = sun_finish(&c, out, st, npts, &rows, suns, t0, o);
    sun_end(&c);
    return rc;
}

int lumx_trace_suns_pixels(lumx_source **out, lumx_trace_sun_stats *st, const lumx_scene *sc,
                           uint32_t width, uint32_t height, const char *view,
                           lumx_pixel_ray_fn ray, void *ray_ud, const lumx_axis *suns,
                           unsigned disc, const lumx_opts *o)
{
    *out = NULL;
    if (!width || !height || (uint64_t)width * height > (UINT64_C(1) << 32))
        return lumx_fail(LUMX_EARG, "image size %ux%u", width, height);
    double t0 = lumx_now_s();
    uint64_t n = (uint64_t)width * height;
    sun_ctx c;
    int rc = sun_begin(&c, sc, suns, disc, n, o);
    if (rc == 0) {
        c.xyz = lumx_malloc_array(n * 6, sizeof(double));
        c.fac = lumx_calloc(n * 3, sizeof(double));
        c.skip = lumx_malloc_array(n, sizeof(uint32_t));
        if (!c.xyz || !c.fac || !c.skip)
            rc = LUMX_ENOMEM;
    }
    /* each pixel's centre ray to the first surface that is not glass */
    for (uint64_t i = 0; rc == 0 && i < n; i++) {
        double o0[3], d[3];
        double *x = c.xyz + 6 * i, *nr = c.nrm + 3 * i;
        memset(x, 0, 6 * sizeof(double));
        nr[0] = nr[1] = 0;
        nr[2] = 1;
        c.skip[i] = UINT32_MAX;
        if (ray(ray_ud, (uint32_t)(i % width), (uint32_t)(i / width), 0.5, 0.5, o0, d) != 0)
            continue;
        v_norm(d);
        tr_hit h;
        if (!tr_intersect(&c.geom, o0, d, 0, INFINITY, UINT32_MAX, &h))
            continue;
        int32_t m = c.geom.prim[h.prim].mat;
        const sc_material *mat = m >= 0 ? &sc->mat[m] : NULL;
        double rd[3], ns[3];
        if (tr_diffuse(mat, d, h.n, rd, ns)) {
            memcpy(x, h.p, 3 * sizeof(double));
            memcpy(x + 3, ns, 3 * sizeof(double));
            memcpy(nr, ns, 3 * sizeof(double));
            for (int k = 0; k < 3; k++)
                c.fac[3 * i + k] = rd[k] / M_PI;
            /* rays leave the surface: it cannot shade itself (a flat one) */
            if (c.geom.prim[h.prim].type == SC_POLYGON || c.geom.prim[h.prim].type == SC_RING)
                c.skip[i] = h.prim;
        }
    }
    c.pts = c.xyz;
    lumx_axis rows;
    lumx_axis_init(&rows);
    rows.kind = LUMX_AXIS_PIXEL;
    rows.width = width;
    rows.height = height;
    rows.view = (char *)view;
    if (rc == 0)
        rc = sun_finish(&c, out, st, n, &rows, suns, t0, o);
    sun_end(&c);
    return rc;
}
