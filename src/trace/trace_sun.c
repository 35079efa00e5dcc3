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
 *
 * BSDF surfaces (Klems, from WINDOW6 XML) do not let shadow rays through:
 * they scatter the sun into their Klems bins, as Radiance's BSDF material
 * does for a source.  Each is covered by a fixed set of points (16 per disc
 * direction in all, spread by area over every BSDF polygon, a scrambled
 * (0,2) net), each lit by one direction of the disc: its sun (shadowed by
 * what is outside, once per sun) times the BSDF between the sun's bin and
 * the bin towards the sensor, times the geometry from the point to the
 * sensor (shadowed by what is inside, once per sensor).  Deterministic too;
 * the points resolve the bins' edges as the sensor sees them to about
 * 1/sqrt(points).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "trace_internal.h"

#define SUN_R (0.2665 * M_PI / 180.) /* the disc's angular radius */
#define MAXHITS 32

typedef struct sun_panel {
    const tr_klems *kl;
    lumx_frame fr; /* Z = the polygon's normal, the BSDF's front */
    uint32_t prim;
} sun_panel;

typedef struct sun_point {
    double p[3];
    uint32_t pan;
} sun_point;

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
    uint64_t nrows;
    unsigned disc;
    double (*off)[2]; /* the spiral, in units of SUN_R */
    float *out;       /* rows x suns x 3 */
    _Atomic uint64_t rays, lit, partial;
    /* BSDF surfaces */
    tr_klems **kl;    /* per material, NULL without BSDF materials */
    size_t npan;      /* BSDF polygons */
    sun_panel *pan;
    size_t npp;       /* points on them */
    sun_point *pp;
    double pp_area;   /* area a point stands for */
    float *sunvis;    /* suns x points x 3: transmission to the sun x |cos| at the point */
    int16_t *sunbin;  /* suns x panels x [side][lobe]: the sun's incident bin (-1: none) */
    int8_t *sunside;  /* suns x panels: the side the sun is on (0 front, 1 back) */
} sun_ctx;

static int keep_opaque_or_glass(const sc_object *o, size_t i, void *ud)
{
    (void)i;
    (void)ud;
    return o->mat >= 0; /* void surfaces are invisible */
}

/* Transmission along o + t d, t < tmax; 0 when something opaque is hit. */
static int seg_ray(const sun_ctx *c, const double *o, const double *d, double tmax, uint32_t skip,
                   double att[3])
{
    tr_hit hits[MAXHITS];
    int nh;
    att[0] = att[1] = att[2] = 1;
    if (tr_occluded(&c->geom, o, d, c->geom.eps, tmax, skip, hits, MAXHITS, &nh))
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

/* Transmission along o + t d to infinity. */
static int sun_ray(const sun_ctx *c, const double *o, const double *d, uint32_t skip,
                   double att[3])
{
    return seg_ray(c, o, d, INFINITY, skip, att);
}

/* Direction k of sun s's disc. */
static void disc_dir(const sun_ctx *c, const double *s, unsigned k, double *d)
{
    double u[3], w[3], sr = sin(SUN_R);
    tr_tangent_frame(s, u, w);
    double a = c->off[k][0] * sr, b = c->off[k][1] * sr;
    double z = sqrt(fmax(0, 1 - a * a - b * b));
    for (int q = 0; q < 3; q++)
        d[q] = z * s[q] + a * u[q] + b * w[q];
}

/* The suns at the points of the BSDF surfaces: sun j's side and incident
 * bins for each panel, and at each point the transmission to one direction
 * of its disc times |cos| there. */
static int sun_points(void *arg, size_t j)
{
    sun_ctx *c = arg;
    const double *s = c->sun + 3 * j;
    double p_in[3] = {-s[0], -s[1], -s[2]};
    uint64_t rays = 0;
    for (size_t q = 0; q < c->npan; q++) {
        const sun_panel *pn = &c->pan[q];
        int16_t *b = c->sunbin + (j * c->npan + q) * 4;
        c->sunside[j * c->npan + q] = v_dot(s, pn->fr.z) > 0 ? 0 : 1;
        for (int side = 0; side < 2; side++)
            for (int lobe = 0; lobe < 2; lobe++)
                b[2 * side + lobe] = (int16_t)tr_klems_bin(pn->kl, side, lobe, 1, &pn->fr, p_in);
    }
    for (size_t k = 0; k < c->npp; k++) {
        const sun_point *pt = &c->pp[k];
        const sun_panel *pn = &c->pan[pt->pan];
        float *v = c->sunvis + (j * c->npp + k) * 3;
        v[0] = v[1] = v[2] = 0;
        double d[3], att[3];
        disc_dir(c, s, (unsigned)(k % c->disc), d);
        /* the point's direction of the disc for the shadow (penumbrae); the
         * incidence cosine the disc's mean, its centre's (to r^2/8): paired
         * with one direction, the cosine's spread over the disc (r tan theta,
         * 2.6 % at 80 deg) would not average out over the points */
        double cn = v_dot(d, pn->fr.z), c0 = v_dot(s, pn->fr.z);
        if ((cn > 0) != (c0 > 0) || cn == 0)
            continue; /* this part of the disc is on the other side */
        rays++;
        if (!sun_ray(c, pt->p, d, pn->prim, att))
            continue;
        for (int q = 0; q < 3; q++)
            v[q] = (float)(att[q] * fabs(c0));
    }
    c->rays += rays;
    return 0;
}

/* A row's view of the BSDF points: per point the geometry to the sensor x
 * (facing n) with what is between, g[3] (0: not seen), the side the sensor
 * is on and the outgoing bins of that side's lobes. */
typedef struct row_pt {
    double g[3];
    int8_t side;
    int16_t o[2];
} row_pt;

static uint64_t row_points(const sun_ctx *c, const double *x, const double *n, uint32_t skip,
                           row_pt *rp)
{
    uint64_t rays = 0;
    for (size_t k = 0; k < c->npp; k++) {
        const sun_point *pt = &c->pp[k];
        const sun_panel *pn = &c->pan[pt->pan];
        row_pt *r = &rp[k];
        memset(r, 0, sizeof *r);
        double w[3];
        v_sub(w, pt->p, x);
        double dist = v_norm(w);
        double cs = v_dot(n, w), cy = v_dot(w, pn->fr.z);
        if (!(dist > 0) || cs <= 0 || cy == 0)
            continue;
        rays++;
        double att[3];
        if (!seg_ray(c, x, w, dist * (1 - 1e-9) - c->geom.eps, skip, att))
            continue;
        r->side = cy < 0 ? 0 : 1; /* the sensor in front: the ray meets the front */
        double p_out[3] = {-w[0], -w[1], -w[2]};
        for (int lobe = 0; lobe < 2; lobe++)
            r->o[lobe] = (int16_t)tr_klems_bin(pn->kl, r->side, lobe, 0, &pn->fr, p_out);
        double gk = cs * fabs(cy) / (dist * dist) * c->pp_area;
        for (int q = 0; q < 3; q++)
            r->g[q] = gk * att[q];
    }
    return rays;
}

/* What the BSDF surfaces give a row under sun j (per unit sun radiance, before
 * the solid angle of the disc). */
static void row_bsdf_sun(const sun_ctx *c, const row_pt *rp, size_t j, double acc[3])
{
    for (size_t k = 0; k < c->npp; k++) {
        const row_pt *r = &rp[k];
        const float *v = c->sunvis + (j * c->npp + k) * 3;
        if (!(r->g[1] > 0 || r->g[0] > 0 || r->g[2] > 0) || !(v[0] > 0 || v[1] > 0 || v[2] > 0))
            continue;
        uint32_t q = c->pp[k].pan;
        int lobe = c->sunside[j * c->npan + q] == r->side ? 1 : 0;
        int i = c->sunbin[(j * c->npan + q) * 4 + 2 * r->side + lobe];
        double f = tr_klems_value(c->pan[q].kl, r->side, lobe, r->o[lobe], i);
        for (int m = 0; m < 3; m++)
            acc[m] += f * r->g[m] * v[m];
    }
}

/* One sensor against every sun (rp: scratch for the BSDF points, or NULL). */
static int sensor_row(sun_ctx *c, size_t i, row_pt *rp)
{
    const double *x = c->pts + 6 * i, *n = c->nrm + 3 * i;
    const double *f = c->fac ? c->fac + 3 * i : NULL;
    double omega = M_PI * SUN_R * SUN_R;
    if (f && !(f[0] > 0 || f[1] > 0 || f[2] > 0)) { /* a pixel of nothing that reflects */
        memset(c->out + i * c->nsun * 3, 0, c->nsun * 3 * sizeof(float));
        return 0;
    }
    double sr = sin(SUN_R);
    uint64_t rays = 0, lit = 0, partial = 0;
    uint32_t skip = c->skip ? c->skip[i] : UINT32_MAX;
    if (rp)
        rays += row_points(c, x, n, skip, rp);
    for (uint64_t j = 0; j < c->nsun; j++) {
        const double *s = c->sun + 3 * j;
        float *o = c->out + (i * c->nsun + j) * 3;
        o[0] = o[1] = o[2] = 0;
        double acc[3] = {0, 0, 0}, bacc[3] = {0, 0, 0};
        if (rp)
            row_bsdf_sun(c, rp, j, bacc);
        unsigned seen = 0;
        /* the whole disc behind the sensor: no direct sun */
        for (unsigned k = 0; v_dot(n, s) > -sr && k < c->disc; k++) {
            double d[3];
            disc_dir(c, s, k, d);
            double cn = v_dot(n, d);
            if (cn <= 0)
                continue;
            rays++;
            double att[3];
            if (!sun_ray(c, x, d, skip, att))
                continue;
            seen++;
            for (int q = 0; q < 3; q++)
                acc[q] += att[q] * cn;
        }
        int bl = bacc[0] > 0 || bacc[1] > 0 || bacc[2] > 0;
        if (seen || bl) {
            lit++;
            partial += seen && seen < c->disc;
        }
        for (int q = 0; q < 3; q++)
            o[q] = (float)(omega * (acc[q] / c->disc + bacc[q]) * (f ? f[q] : 1));
    }
    c->rays += rays;
    c->lit += lit;
    c->partial += partial;
    return 0;
}

#define ROW_BLOCK 64 /* rows a task: one scratch for the BSDF points */

static int sensor_rows(void *arg, size_t b)
{
    sun_ctx *c = arg;
    row_pt *rp = NULL;
    if (c->npp && !(rp = lumx_malloc_array(c->npp, sizeof *rp)))
        return LUMX_ENOMEM;
    int rc = 0;
    for (size_t i = b * ROW_BLOCK; rc == 0 && i < c->nrows && i < (b + 1) * ROW_BLOCK; i++)
        rc = sensor_row(c, i, rp);
    free(rp);
    return rc;
}

/* The BSDF polygons and the points on them (16 per disc direction, at most
 * 65536, by area); the suns at them. */
static int panels_setup(sun_ctx *c, const lumx_opts *o)
{
    const lumx_scene *sc = c->sc;
    LUMX_TRY(tr_klems_tables(&c->kl, sc));
    if (!c->kl)
        return 0;
    double area = 0;
    for (size_t i = 0; i < c->geom.nprim; i++) {
        const tr_prim *pr = &c->geom.prim[i];
        if (pr->mat < 0 || !c->kl[pr->mat])
            continue;
        const sc_object *ob = &sc->obj[pr->obj];
        if (pr->type != SC_POLYGON || !(pr->flags & TP_CONVEX))
            return lumx_fail(LUMX_EARG, "%s: line %llu: --suns: BSDF surface \"%s\" is not a "
                                        "convex polygon (the sun is spread over BSDF polygons only)",
                             sc->files[ob->file], (unsigned long long)ob->line, ob->name);
        c->npan++;
        area += pr->area;
    }
    if (!c->npan)
        return 0;
    c->npp = c->disc >= 4096 ? 65536 : 16 * (size_t)c->disc;
    c->pp_area = area / (double)c->npp;
    LUMX_TRY(lumx_budget_check(c->nsun * c->npp * 3 * sizeof(float), o, "trace --suns",
                               "the suns at the points of the BSDF surfaces"));
    c->pan = lumx_calloc(c->npan, sizeof *c->pan);
    c->pp = lumx_malloc_array(c->npp, sizeof *c->pp);
    c->sunvis = lumx_malloc_array(c->nsun * c->npp * 3, sizeof(float));
    c->sunbin = lumx_malloc_array(c->nsun * c->npan * 4, sizeof(int16_t));
    c->sunside = lumx_malloc_array(c->nsun * c->npan, sizeof(int8_t));
    double *cdf = lumx_malloc_array(c->npan, sizeof(double));
    if (!c->pan || !c->pp || !c->sunvis || !c->sunbin || !c->sunside || !cdf) {
        free(cdf);
        return LUMX_ENOMEM;
    }
    size_t q = 0;
    double run = 0;
    for (size_t i = 0; i < c->geom.nprim; i++) {
        const tr_prim *pr = &c->geom.prim[i];
        if (pr->mat < 0 || !c->kl[pr->mat])
            continue;
        sun_panel *pn = &c->pan[q];
        pn->kl = c->kl[pr->mat];
        pn->prim = (uint32_t)i;
        if (lumx_frame_make(&pn->fr, pr->n, sc->mat[pr->mat].up) < 0) {
            const sc_object *ob = &sc->obj[pr->obj];
            free(cdf);
            return lumx_fail(LUMX_EARG, "%s: line %llu: BSDF surface \"%s\": its material's up "
                                        "vector is along its normal",
                             sc->files[ob->file], (unsigned long long)ob->line, ob->name);
        }
        run += pr->area;
        cdf[q++] = run / area;
    }
    cdf[c->npan - 1] = 1;
    for (size_t k = 0; k < c->npp; k++) {
        double u[2];
        tr_net_2d(0x5b5df, (uint32_t)k, u);
        size_t lo = 0;
        while (lo + 1 < c->npan && u[0] >= cdf[lo])
            lo++;
        double c0 = lo ? cdf[lo - 1] : 0;
        double t = cdf[lo] > c0 ? fmin(fmax((u[0] - c0) / (cdf[lo] - c0), 0), 0.99999999999) : 0.5;
        const tr_prim *pr = &c->geom.prim[c->pan[lo].prim];
        const double *v = c->geom.vert + 3 * (size_t)pr->v0;
        /* a fan triangle by area, then a uniform point in it */
        double tot = 0, ta[3], acc = 0;
        for (uint32_t f = 1; f + 1 < pr->nv; f++) {
            double e1[3], e2[3];
            v_sub(e1, v + 3 * f, v);
            v_sub(e2, v + 3 * (f + 1), v);
            v_cross(ta, e1, e2);
            tot += sqrt(v_dot(ta, ta));
        }
        uint32_t f = 1;
        double fa = 0;
        for (f = 1; f + 1 < pr->nv; f++) {
            double e1[3], e2[3];
            v_sub(e1, v + 3 * f, v);
            v_sub(e2, v + 3 * (f + 1), v);
            v_cross(ta, e1, e2);
            fa = sqrt(v_dot(ta, ta));
            if (t * tot < acc + fa || f + 2 == pr->nv)
                break;
            acc += fa;
        }
        double w = fa > 0 ? fmin(fmax((t * tot - acc) / fa, 0), 1) : 0.5;
        double su = sqrt(w), b1 = (1 - su), b2 = u[1] * su;
        sun_point *pt = &c->pp[k];
        for (int m = 0; m < 3; m++)
            pt->p[m] = b1 * v[m] + b2 * v[3 * f + m] + (1 - b1 - b2) * v[3 * (f + 1) + m];
        pt->pan = (uint32_t)lo;
    }
    free(cdf);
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
    if (rc == 0)
        rc = panels_setup(c, o);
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
    if (rc == 0 && c->npp)
        rc = lumx_pool_for(pool, (size_t)c->nsun, sun_points, c);
    c->nrows = nrows;
    if (rc == 0)
        rc = lumx_pool_for(pool, (size_t)((nrows + ROW_BLOCK - 1) / ROW_BLOCK), sensor_rows, c);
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
    tr_klems_tables_free(c->kl, c->sc);
    free(c->pan);
    free(c->pp);
    free(c->sunvis);
    free(c->sunbin);
    free(c->sunside);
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
