/* SPDX-License-Identifier: MIT */
/*
 * The Perez all-weather sky as gendaymtx computes it (formats/radiance.md §8.3-8.5).
 *
 * References: Perez, Ineichen, Seals, Michalsky, Stewart 1990, "Modeling
 * daylight availability and irradiance components from direct and global
 * irradiance", Solar Energy 44(5) (clearness categories, Table 1; luminous
 * efficacy models, Table 4, Eqns. 7-8); Perez, Seals, Michalsky 1993,
 * "All-weather model for sky luminance distribution", Solar Energy 50(3)
 * (coefficients, Table 1, Eqns. 1, 6-8) and its erratum, Solar Energy 51(5).
 *
 * To agree with gendaymtx's output to float rounding, the values that
 * gendaymtx keeps in single precision (patch angles and solid angles, patch
 * radiances, colours) are single precision here too, and the sum that
 * normalises the sky uses Radiance's table sine (tcos.c).  Everything else
 * is double, in gendaymtx's order of operations.
 */
#include <math.h>
#include <stdlib.h>

#include "sky_internal.h"

#define DEG (SKY_PI / 180.)
#define SOLAR_CONST_E 1367.0 /* W m-2 */
#define SOLAR_CONST_L 127.5  /* klux */
#define FTINY 1e-6

/* Perez 1993, Table 1: for each clearness category, a, b, c, d, e each as
 * (x1, x2, x3, x4) in  p = x1 + x2 Z + D (x3 + x4 Z)  (Z zenith angle, D
 * brightness); category 1 uses Eqns. 7-8 for c and d. */
static const double perez_coef[8][20] = {
    {1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004,
     1.2375, 1.0000, 1.8734, 0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938},
    {-1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774,
     6.4477, -0.1239, -1.5798, -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285},
    {-1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812,
     -37.7000, 34.8438, -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562},
    {-0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000,
     -62.2500, 52.0781, -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329},
    {-0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656,
     -21.5906, 7.2492, -3.5000, -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294},
    {-1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999,
     -7.1406, 7.5469, -3.4000, -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844},
    {-1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000,
     1.2438, -1.9094, -4.0000, 0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656},
    {-1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000,
     -46.1148, 55.3750, -7.2312, 0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636}};

/* Perez 1990, Table 1: clearness category bounds (the last one open above
 * 12, as gendaymtx has it). */
static const double clear_lo[8] = {1.000, 1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200};
static const double clear_hi[8] = {1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200, 12.01};

/* Perez 1990, Table 4: luminous efficacy a + b W + c cos Z + d ln D (diffuse)
 * and a + b W + c exp(5.73 Z - 5) + d D (direct). */
static const double eff_dif[8][4] = {
    {97.24, -0.46, 12.00, -8.91},   {107.22, 1.15, 0.59, -3.95},  {104.97, 2.96, -5.53, -8.77},
    {102.39, 5.59, -13.95, -13.90}, {100.71, 5.94, -22.75, -23.74}, {106.42, 3.83, -36.15, -28.83},
    {141.88, 1.90, -53.24, -14.03}, {152.23, 0.35, -45.27, -7.98}};
static const double eff_dir[8][4] = {
    {57.20, -4.55, -2.98, 117.12}, {98.99, -3.46, -1.21, 12.38}, {109.83, -4.90, -1.71, -8.81},
    {110.34, -5.84, -1.99, -4.56}, {106.36, -3.97, -1.75, -6.16}, {107.19, -1.25, -1.51, -26.73},
    {105.75, 0.77, -1.26, -34.44}, {101.18, 1.58, -1.10, -8.29}};

double sky_bright(const double c[3])
{
    /* CIE Y weights of Radiance's standard primaries (color.h CIE_rf...) */
    const double xr = 0.640, yr = 0.330, xg = 0.290, yg = 0.600, xb = 0.150, yb = 0.060;
    const double xw = 1. / 3., yw = 1. / 3.;
    double D = xr * (yg - yb) + xg * (yb - yr) + xb * (yr - yg);
    double CrD = (1. / yw) * (xw * (yg - yb) - yw * (xg - xb) + xg * yb - xb * yg);
    double CgD = (1. / yw) * (xw * (yb - yr) - yw * (xb - xr) - xr * yb + xb * yr);
    double CbD = (1. / yw) * (xw * (yr - yg) - yw * (xr - xg) + xr * yg - xg * yr);
    return yr * CrD / D * c[0] + yg * CgD / D * c[1] + yb * CbD / D * c[2];
}

/* ---- geometry ----------------------------------------------------------------- */

/* Radiance's tcos(): a 1024-entry cosine table over a quarter turn, nearest
 * entry, no interpolation; tsin(x) = tcos(x - pi/2). */
static double table_sin(double x)
{
    x -= SKY_PI / 2.;
    if (x < 0.)
        x = -x;
    int i = (int)((1024 * 2. / SKY_PI) * x + 0.5);
    while (i >= 4 * 1024)
        i -= 4 * 1024;
    double t;
    switch (i / 1024) {
    case 0: t = cos((SKY_PI / 2. / 1024) * i); break;
    case 1: t = -cos((SKY_PI / 2. / 1024) * (2 * 1024 - i)); break;
    case 2: t = -cos((SKY_PI / 2. / 1024) * (i - 2 * 1024)); break;
    default: t = cos((SKY_PI / 2. / 1024) * (4 * 1024 - i)); break;
    }
    return t;
}

void sky_geom_free(sky_geom *g)
{
    free(g->alt);
    free(g->azi);
    free(g->dom);
    free(g->cz);
    free(g->sz);
    free(g->ca);
    free(g->sa);
    free(g->vec);
    free(g->tsin);
    free(g->row);
    free(g->row_first);
    memset(g, 0, sizeof *g);
}

int sky_geom_init(sky_geom *g, int mf)
{
    static const int tnaz[7] = {30, 30, 24, 24, 18, 12, 6};
    memset(g, 0, sizeof *g);
    if (mf < 1 || mf > 100)
        return lumx_fail(LUMX_EARG, "sky subdivision MF %d outside 1..100", mf);
    g->mf = mf;
    g->n = (size_t)lumx_sky_count(mf);
    g->nrows = 7 * (size_t)mf + 1;
    size_t n = g->n;
    g->alt = lumx_malloc_array(n, sizeof(float));
    g->azi = lumx_malloc_array(n, sizeof(float));
    g->dom = lumx_malloc_array(n, sizeof(float));
    g->cz = lumx_malloc_array(n, sizeof(double));
    g->sz = lumx_malloc_array(n, sizeof(double));
    g->ca = lumx_malloc_array(n, sizeof(double));
    g->sa = lumx_malloc_array(n, sizeof(double));
    g->vec = lumx_malloc_array(n, 3 * sizeof(double));
    g->tsin = lumx_malloc_array(n, sizeof(double));
    g->row = lumx_malloc_array(n, sizeof(uint32_t));
    g->row_first = lumx_malloc_array(g->nrows + 1, sizeof(size_t));
    if (!g->alt || !g->azi || !g->dom || !g->cz || !g->sz || !g->ca || !g->sa || !g->vec ||
        !g->tsin || !g->row || !g->row_first) {
        sky_geom_free(g);
        return LUMX_ENOMEM;
    }
    /* rh_init: alpha = (pi/2) / (7 mf + 0.5); float angles and solid angles */
    const double alpha = (SKY_PI / 2.) / (7 * mf + .5);
    g->alt[0] = (float)(-SKY_PI / 2.);
    g->azi[0] = 0;
    g->dom[0] = (float)(2. * SKY_PI);
    g->alt[n - 1] = (float)(SKY_PI / 2.);
    g->azi[n - 1] = 0;
    g->dom[n - 1] = (float)(2. * SKY_PI * (1. - cos(alpha * .5)));
    size_t p = 1;
    for (int i = 0; i < 7 * mf; i++) {
        const float ralt = (float)(alpha * (i + .5));
        const int ninrow = tnaz[i / mf] * mf;
        const float dom = (float)(2. * SKY_PI * (sin(alpha * (i + 1)) - sin(alpha * i)) /
                                  (double)ninrow);
        g->row_first[i] = p;
        for (int j = 0; j < ninrow; j++) {
            g->alt[p] = ralt;
            g->azi[p] = (float)(2. * SKY_PI * j / (double)ninrow);
            g->dom[p] = dom;
            g->row[p] = (uint32_t)i;
            p++;
        }
    }
    g->row_first[7 * mf] = n - 1;
    g->row_first[7 * mf + 1] = n;
    g->row[n - 1] = (uint32_t)(7 * mf);
    g->row[0] = 0;
    for (size_t k = 0; k < n; k++) {
        double zsa = SKY_PI * 0.5 - g->alt[k];
        g->cz[k] = cos(zsa);
        g->sz[k] = sin(zsa);
        g->ca[k] = cos((double)g->azi[k]);
        g->sa[k] = sin((double)g->azi[k]);
        /* gendaymtx's vector(): y = cos(alt), x = y sin(azi), y *= cos(azi) */
        double c = cos((double)g->alt[k]);
        g->vec[3 * k] = c * sin((double)g->azi[k]);
        g->vec[3 * k + 1] = c * cos((double)g->azi[k]);
        g->vec[3 * k + 2] = sin((double)g->alt[k]);
        g->tsin[k] = table_sin(g->alt[k]);
    }
    return 0;
}

/* ---- the model ---------------------------------------------------------------- */

int sky_model_init(sky_model *m, int mf, const lumx_sky_opts *so, lumx_weather_units units)
{
    memset(m, 0, sizeof *m);
    LUMX_TRY(sky_geom_init(&m->g, mf));
    m->units = units;
    m->solar = so->solar;
    double sc[3], su[3] = {1, 1, 1};
    for (int k = 0; k < 3; k++) {
        m->skycolor[k] = so->sun_only ? 0.f : (float)so->skycolor[k];
        m->grefl[k] = so->sun_only ? 0.f : (float)so->ground[k];
        m->suncolor[k] = so->sky_only ? 0.f : 1.f;
        sc[k] = m->skycolor[k];
        su[k] = m->suncolor[k];
    }
    m->sky_on = sky_bright(sc) > 1e-4;
    m->sun_on = sky_bright(su) > 1e-4;
    return 0;
}

void sky_model_free(sky_model *m) { sky_geom_free(&m->g); }

/* The per-time-step scalars of ComputeSky (gendaymtx). */
typedef struct perez_in {
    double sz;           /* sun zenith angle, clamped to 3..90 deg */
    double apwc;         /* precipitable water */
    int jd;
    double dir_irrad, diff_irrad, dir_illum, diff_illum;
    double clearness, brightness;
} perez_in;

static double air_mass(const perez_in *p)
{
    return 1.0 / (cos(p->sz) + 0.15 * pow(93.885 - p->sz * (180. / SKY_PI), -1.253));
}

static double eccentricity(const perez_in *p)
{
    double da = (p->jd - 1.0) * (2.0 * SKY_PI / 365.0);
    return 1.00011 + 0.034221 * cos(da) + 0.00128 * sin(da) + 0.000719 * cos(2.0 * da) +
           0.000077 * sin(2.0 * da);
}

static double sky_brightness(const perez_in *p)
{
    return p->diff_irrad * air_mass(p) / (SOLAR_CONST_E * eccentricity(p));
}

static double sky_clearness(const perez_in *p)
{
    double z3 = p->sz * p->sz * p->sz;
    return ((p->diff_irrad + p->dir_irrad) / p->diff_irrad + 1.041 * z3) / (1.0 + 1.041 * z3);
}

static int category(double clearness)
{
    int i;
    for (i = 0; i < 8; i++)
        if (clearness >= clear_lo[i] && clearness < clear_hi[i])
            break;
    return i < 8 ? i : 7;
}

static double diffuse_ratio(const perez_in *p, int i)
{
    const double *e = eff_dif[i];
    return e[0] + e[1] * p->apwc + e[2] * cos(p->sz) + e[3] * log(p->brightness);
}

static double direct_ratio(const perez_in *p, int i)
{
    const double *e = eff_dir[i];
    double r = e[0] + e[1] * p->apwc + e[2] * exp(5.73 * p->sz - 5.0) + e[3] * p->brightness;
    return r > 0 ? r : 0;
}

static void clamp_params(perez_in *p, double top)
{
    if (p->clearness > top)
        p->clearness = top;
    else if (p->clearness < 1.0)
        p->clearness = 1.0;
    if (p->brightness < 0.01)
        p->brightness = 0.01;
    else if (p->brightness > 0.6)
        p->brightness = 0.6;
}

/* Photometric input: iterate the inverse of the efficacy models (gendaymtx's
 * CalcSkyParamFromIllum: at most 5 rounds, until both irradiances settle
 * within 10 W m-2). */
static int params_from_illum(perez_in *p)
{
    double t1 = 0.1, t2 = 0.1;
    p->diff_irrad = p->diff_illum * SOLAR_CONST_E / (SOLAR_CONST_L * 1000.0);
    p->dir_irrad = p->dir_illum * SOLAR_CONST_E / (SOLAR_CONST_L * 1000.0);
    p->brightness = sky_brightness(p);
    p->clearness = sky_clearness(p);
    clamp_params(p, 12.0);
    int count = 0;
    while ((fabs(p->diff_irrad - t1) > 10.0 || fabs(p->dir_irrad - t2) > 10.0) && count != 5) {
        t1 = p->diff_irrad;
        t2 = p->dir_irrad;
        count++;
        int i = category(p->clearness);
        p->diff_irrad = p->diff_illum / diffuse_ratio(p, i);
        p->dir_irrad = direct_ratio(p, i);
        if (p->dir_irrad > 0.1)
            p->dir_irrad = p->dir_illum / p->dir_irrad;
        p->brightness = sky_brightness(p);
        p->clearness = sky_clearness(p);
        clamp_params(p, 12.0);
    }
    return category(p->clearness);
}

static void perez_params(double sz, double eps, double delta, int index, double pp[5])
{
    if (eps > 1.065 && eps < 2.8 && delta < 0.2)
        delta = 0.2;
    const double *x = perez_coef[index];
    if (index != 0) {
        for (int i = 0; i < 5; i++)
            pp[i] = x[4 * i] + x[4 * i + 1] * sz + delta * (x[4 * i + 2] + x[4 * i + 3] * sz);
        return;
    }
    pp[0] = x[0] + x[1] * sz + delta * (x[2] + x[3] * sz);
    pp[1] = x[4] + x[5] * sz + delta * (x[6] + x[7] * sz);
    pp[4] = x[16] + x[17] * sz + delta * (x[18] + x[19] * sz);
    pp[2] = exp(pow(delta * (x[8] + x[9] * sz), x[10])) - x[11];
    pp[3] = -exp(delta * (x[12] + x[13] * sz)) + x[14] + delta * x[15];
}

/* The zenith-angle factor 1 + a exp(b / cos zeta) of a row. */
static double row_term(const sky_model *m, const sky_col *c, size_t row)
{
    size_t p = m->g.row_first[row];
    return 1.0 + c->pp[0] * exp(c->pp[1] / m->g.cz[p]);
}

/* Relative luminance of sky patch i, as the float gendaymtx stores. */
static inline float rel_lum(const sky_model *m, const sky_col *c, size_t i, double zterm)
{
    const sky_geom *g = &m->g;
    /* cos of the sun-patch angle: cos Z cos zeta + sin Z sin zeta cos(dazi) */
    double caas = g->ca[i] * c->caz + g->sa[i] * c->saz;
    double x = c->csz * g->cz[i] + c->ssz * g->sz[i] * caas;
    if (x > 1)
        x = 1;
    else if (x < -1)
        x = -1;
    double gam = acos(x);
    double v = zterm * (1.0 + c->pp[2] * exp(c->pp[3] * gam) + c->pp[4] * x * x);
    float f = (float)v;
    return f < 0 ? 0.f : f;
}

void sky_col_prepare(const sky_model *m, const sky_step *st, sky_col *c, float *L)
{
    const sky_geom *g = &m->g;
    memset(c, 0, sizeof *c);
    if (st->dir + st->dif <= 1e-4) {
        c->zero = 1;
        return;
    }
    perez_in p = {0};
    p.jd = st->jd;
    p.apwc = exp(0.07 * st->dew - 0.075);
    double alt = st->alt;
    if (alt <= 0.0)
        p.sz = 90.0 * DEG;
    else if (alt >= 87.0 * DEG)
        p.sz = 3.0 * DEG;
    else
        p.sz = 90.0 * DEG - alt;
    double dir = st->dir, dif = st->dif;
    if (m->units == LUMX_WEATHER_DHOR_DHI && alt > FTINY)
        dir /= sin(alt);
    int index;
    if (m->units == LUMX_WEATHER_ILLUM) {
        p.dir_illum = dir;
        p.diff_illum = dif;
        index = params_from_illum(&p);
    } else {
        p.dir_irrad = dir;
        p.diff_irrad = dif;
        p.brightness = sky_brightness(&p);
        p.clearness = sky_clearness(&p);
        clamp_params(&p, 11.9);
        index = category(p.clearness);
        /* the efficacy fits go negative only far outside weather (a dew
         * point near 70 C makes W over 100 cm): no negative light */
        p.diff_illum = p.diff_irrad * fmax(0.0, diffuse_ratio(&p, index));
        p.dir_illum = p.dir_irrad * fmax(0.0, direct_ratio(&p, index));
    }
    if (m->solar) {
        p.diff_illum = p.diff_irrad * SKY_EFFICACY;
        p.dir_illum = p.dir_irrad * SKY_EFFICACY;
    }
    /* ground: reflectance x horizontal illuminance / (pi 179) */
    float gr = (float)p.diff_illum;
    if (alt > 0)
        gr = (float)((double)gr + p.dir_illum * sin(alt));
    gr = (float)(gr * (1. / SKY_PI / SKY_EFFICACY));
    for (int k = 0; k < 3; k++)
        c->ground[k] = gr * m->grefl[k];
    c->csz = cos(p.sz);
    c->ssz = sin(p.sz);
    c->caz = cos(st->azi);
    c->saz = sin(st->azi);
    if (m->sky_on) {
        c->sky = 1;
        perez_params(p.sz, p.clearness, p.brightness, index, c->pp);
        /* normalise to the diffuse horizontal illuminance: sum L cos(zeta) omega
         * with gendaymtx's float L and table sine, in patch order */
        double norm = 0;
        for (size_t row = 0; row < g->nrows; row++) {
            double zt = row_term(m, c, row);
            for (size_t i = g->row_first[row]; i < g->row_first[row + 1]; i++) {
                float f = rel_lum(m, c, i, zt);
                if (L)
                    L[i] = f;
                norm += f * g->tsin[i] * g->dom[i];
            }
        }
        if (norm <= FTINY) {
            c->uniform = 1;
            norm = SKY_PI;
        }
        c->sf = p.diff_illum / norm * (1. / SKY_EFFICACY);
    }
    c->dir_illum = p.dir_illum;
    if (p.dir_illum <= 1e-4 || !m->sun_on)
        return;
    /* the sun into the 4 nearest patch centres, weights 1 / (1.002 - cos) */
    double sv[3] = {cos(alt) * sin(st->azi), cos(alt) * cos(st->azi), sin(alt)};
    double best[4] = {-1, -1, -1, -1};
    uint32_t bp[4] = {0, 0, 0, 0};
    for (size_t q = 1; q < g->n; q++) {
        const double *v = &g->vec[3 * q];
        double d = v[0] * sv[0] + v[1] * sv[1] + v[2] * sv[2];
        for (int i = 0; i < 4; i++)
            if (d > best[i]) {
                for (int j = 3; j > i; j--) {
                    best[j] = best[j - 1];
                    bp[j] = bp[j - 1];
                }
                best[i] = d;
                bp[i] = (uint32_t)q;
                break;
            }
    }
    double w[4], wtot = 0;
    for (int i = 4; i--;)
        wtot += w[i] = 1. / (1.002 - best[i]);
    c->nsun = 4;
    for (int i = 4; i--;) {
        float add = (float)(w[i] * p.dir_illum / (SKY_EFFICACY * wtot));
        add = (float)((double)add / (double)g->dom[bp[i]]);
        c->sun_patch[i] = bp[i];
        for (int k = 0; k < 3; k++)
            c->sun_add[i][k] = add * m->suncolor[k];
    }
}

void sky_col_eval(const sky_model *m, const sky_col *c, size_t p0, size_t p1, const float *L,
                  float *out, size_t stride)
{
    const sky_geom *g = &m->g;
    if (c->zero) {
        for (size_t p = p0; p < p1; p++)
            out[(p - p0) * stride] = out[(p - p0) * stride + 1] = out[(p - p0) * stride + 2] = 0;
        return;
    }
    size_t p = p0;
    if (p == 0 && p < p1) {
        for (int k = 0; k < 3; k++)
            out[k] = c->ground[k];
        p++;
    }
    while (p < p1) {
        size_t row = g->row[p], end = g->row_first[row + 1] < p1 ? g->row_first[row + 1] : p1;
        if (!c->sky) {
            for (; p < end; p++)
                out[(p - p0) * stride] = out[(p - p0) * stride + 1] =
                    out[(p - p0) * stride + 2] = 0;
            continue;
        }
        double zt = c->uniform || L ? 0 : row_term(m, c, row);
        for (; p < end; p++) {
            float f = c->uniform ? 1.f : L ? L[p] : rel_lum(m, c, p, zt);
            float v = (float)(f * c->sf);
            float *o = out + (p - p0) * stride;
            o[0] = v * m->skycolor[0];
            o[1] = v * m->skycolor[1];
            o[2] = v * m->skycolor[2];
        }
    }
    for (int i = c->nsun; i--;) {
        size_t q = c->sun_patch[i];
        if (q >= p0 && q < p1)
            for (int k = 0; k < 3; k++)
                out[(q - p0) * stride + k] += c->sun_add[i][k];
    }
}
