/* SPDX-License-Identifier: MIT */
/*
 * Sky vectors for one moment.
 *
 * CIE and uniform skies: gensky's computation (src/gen/gensky.c) of the sun
 * position, zenith, ground and solar radiance, passed through the precision
 * gensky prints them with (%.3e, sun direction %f), because in Radiance the
 * sky reaches genskyvec as text.  genskyvec (formats/radiance.md §9.2) then
 * averages skybright.cal over 16 deterministic directions per patch (the
 * calc-language hash rand() of record numbers), each sample a float as
 * rtrace returns it, times the sky colour; and spreads the sun over the 3
 * patch centres nearest to it within 30 degrees with weights 1/(angle+0.02)
 * (angles as rcalc prints them, %.9g).
 *
 * Perez: one column of the annual model (sky_perez.c) for the given values.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sky_internal.h"

#define DEG (SKY_PI / 180.)
#define SKYEFFICACY 203.0 /* gensky: D65 efficacy used for the zenith klux */
#define SUNEFFICACY 208.0

void lumx_skyvec_opts_init(lumx_skyvec_opts *vo)
{
    memset(vo, 0, sizeof *vo);
    vo->type = LUMX_SKYVEC_CIE_CLEAR;
    /* gensky's built-in site: 0.66 rad north, 2.13 rad west, meridian 120 W */
    vo->lat = 0.66 / DEG;
    vo->lon = -2.13 / DEG;
    vo->tz = -8;
    vo->sun = 1;
    vo->ground_refl = 0.2;
    vo->turbidity = 2.45;
    vo->mf = 4;
    vo->skycolor[0] = 0.960;
    vo->skycolor[1] = 1.004;
    vo->skycolor[2] = 1.118;
    vo->units = LUMX_WEATHER_DNI_DHI;
    vo->dew_point = NAN;
    vo->ground[0] = vo->ground[1] = vo->ground[2] = 0.2;
}

/* A value as it reads back from printf("%.3e"), ("%f"), ("%.9g"). */
static double printed_e3(double v)
{
    char b[64];
    snprintf(b, sizeof b, "%.3e", v);
    return strtod(b, NULL);
}

static double printed_f(double v)
{
    char b[400];
    snprintf(b, sizeof b, "%f", v);
    return strtod(b, NULL);
}

static double printed_g9(double v)
{
    char b[64];
    snprintf(b, sizeof b, "%.9g", v);
    return strtod(b, NULL);
}

/* ---- gensky -------------------------------------------------------------------- */

typedef struct cie_sky {
    int type;             /* 1 clear, 2 overcast, 3 uniform, 4 intermediate */
    double zenith, ground, F2;
    double sundir[3];     /* printed %f */
    int sun;              /* a solar source is present */
    double solar;         /* printed %.3e */
} cie_sky;

static double normsc(int inter, double alt)
{
    static const double nfc[2][5] = {{2.766521, 0.547665, -0.369832, 0.009237, 0.059229},
                                     {3.5556, -2.7152, -1.3081, 1.0660, 0.60227}};
    const double *nf = nfc[inter];
    double x = (alt - SKY_PI / 4.0) / (SKY_PI / 4.0);
    int i = 4;
    double nsc = nf[i];
    while (i--)
        nsc = nsc * x + nf[i];
    return nsc;
}

static int gensky(const lumx_skyvec_opts *vo, cie_sky *cs, lumx_skyvec_info *info)
{
    memset(cs, 0, sizeof *cs);
    cs->type = (int)vo->type;
    int overcast = vo->type == LUMX_SKYVEC_CIE_OVERCAST || vo->type == LUMX_SKYVEC_UNIFORM;
    double lat = vo->lat * DEG, lon_w = -vo->lon * DEG, mer_w = -15. * vo->tz * DEG;
    int jd = lumx_sun_julian(vo->month, vo->day);
    double sd = sky_sdec(jd), st = vo->hour;
    if (!vo->solar_time)
        st = vo->hour + sky_stadj(jd, lon_w, mer_w);
    double alt = sky_salt(lat, sd, st), azi = sky_sazi(lat, sd, st);
    info->solar_hour = st;
    if (!overcast && alt > 87. * SKY_PI / 180.)
        alt = 87. * SKY_PI / 180.; /* gensky: sun too close to the zenith */
    double sundir[3] = {-sin(azi) * cos(alt), -cos(azi) * cos(alt), sin(alt)};
    info->alt = alt;
    info->azi = azi + SKY_PI - vo->rotation * DEG;
    double norm = 1.0, F2 = 0;
    switch (vo->type) {
    case LUMX_SKYVEC_UNIFORM: norm = 1.0; break;
    case LUMX_SKYVEC_CIE_OVERCAST: norm = 0.777778; break;
    case LUMX_SKYVEC_CIE_CLEAR:
        F2 = 0.274 * (0.91 + 10.0 * exp(-3.0 * (SKY_PI / 2.0 - alt)) + 0.45 * sundir[2] * sundir[2]);
        norm = normsc(0, alt) / F2 / SKY_PI;
        break;
    case LUMX_SKYVEC_CIE_INTERMEDIATE:
        F2 = (2.739 + .9891 * sin(.3119 + 2.6 * alt)) *
             exp(-(SKY_PI / 2.0 - alt) * (.4441 + 1.48 * alt));
        norm = normsc(1, alt) / F2 / SKY_PI;
        break;
    default: return lumx_fail(LUMX_EARG, "sky vector: unknown sky type %d", (int)vo->type);
    }
    double zen = vo->zenith;
    if (!(zen > 0)) {
        if (overcast)
            zen = 8.6 * sundir[2] + .123;
        else
            zen = (1.376 * vo->turbidity - 1.81) * tan(alt) + 0.38;
        if (vo->type == LUMX_SKYVEC_CIE_INTERMEDIATE)
            zen = (zen + 8.6 * sundir[2] + .123) / 2.0;
        if (zen < 0.0)
            zen = 0.0;
        else
            zen *= 1000.0 / SKYEFFICACY;
    }
    double ground = zen * norm, solar = 0;
    int dosun = vo->sun && !overcast;
    if (!overcast && sundir[2] > 0.0) {
        if (vo->solar_rad > 0) {
            solar = vo->solar_rad;
        } else {
            solar = 1.5e9 / SUNEFFICACY * (1.147 - .147 / (sundir[2] > .16 ? sundir[2] : .16));
            if (vo->type == LUMX_SKYVEC_CIE_INTERMEDIATE)
                solar *= 0.15;
        }
        ground += 6e-5 / SKY_PI * solar * sundir[2];
    } else {
        dosun = 0;
    }
    ground *= vo->ground_refl;
    /* what the sky description carries */
    cs->zenith = printed_e3(zen);
    cs->ground = printed_e3(ground);
    cs->F2 = printed_e3(F2);
    for (int k = 0; k < 3; k++)
        cs->sundir[k] = printed_f(sundir[k]);
    cs->sun = dosun;
    cs->solar = dosun ? printed_e3(solar) : 0;
    info->zenith = cs->zenith;
    info->ground = cs->ground;
    info->solar_rad = cs->solar;
    return 0;
}

/* skybright.cal at a unit direction d. */
static double skybright(const cie_sky *cs, const double d[3])
{
    double Dz = d[2];
    double cg = d[0] * cs->sundir[0] + d[1] * cs->sundir[1] + Dz * cs->sundir[2];
    double gamma = acos(cg < -1 ? -1 : cg > 1 ? 1 : cg);
    double zt = acos(cs->sundir[2] < -1 ? -1 : cs->sundir[2] > 1 ? 1 : cs->sundir[2]);
    double eta = acos(Dz < -1 ? -1 : Dz > 1 ? 1 : Dz);
    double A2 = cs->zenith, A4 = cs->F2, sky;
    switch (cs->type) {
    case 1:
        sky = A2 * (.91 + 10 * exp(-3 * gamma) + .45 * cg * cg) *
              (Dz - .01 > 0 ? 1.0 - exp(-.32 / Dz) : 1.0) / A4;
        break;
    case 2: sky = A2 * (1 + 2 * Dz) / 3; break;
    case 3: sky = A2; break;
    default:
        sky = A2 * ((1.35 * sin(5.631 - 3.59 * eta) + 3.12) * sin(4.396 - 2.6 * zt) + 6.37 - eta) /
              2.326 * exp(gamma * -.563 * ((2.629 - eta) * (1.562 - zt) + .812)) / A4;
        break;
    }
    double a = pow(Dz + 1.01, 10), b = pow(Dz + 1.01, -10);
    return (a * sky + b * cs->ground) / (a + b);
}

/* ---- genskyvec ------------------------------------------------------------------ */

/* The calc language's rand(): a hash of the argument into [0, 1). */
static double cal_rand(double x)
{
    x *= 1.0 / (1.0 + x * x) + 2.71828182845904;
    x += .785398163397447 - floor(x);
    x = 1e5 / x;
    return x - floor(x);
}

/* genskyvec's rhcal: direction for patch bin (0 = ground) and numbers x1,
 * x2 (the patch centre for 0.5, 0.5), and the patch solid angle. */
static void rh_dir(int mf, uint64_t bin, double x1, double x2, double d[3], double *omega)
{
    static const int tnaz[7] = {30, 30, 24, 24, 18, 12, 6};
    const double RAH = 90. / (mf * 7 + .5) * (SKY_PI / 180);
    uint64_t nsky = 144u * (uint64_t)mf * mf + 1; /* Rmax */
    int row = 0;
    uint64_t first = 1, rn = 30u * (uint64_t)mf;
    if (bin >= nsky) {
        row = 7 * mf;
        first = nsky;
        rn = 1;
    } else if (bin > 0) {
        uint64_t rem = bin;
        for (;;) {
            rn = row >= 7 * mf ? 1 : (uint64_t)mf * tnaz[row / mf];
            if (rem <= rn)
                break;
            rem -= rn;
            first += rn;
            row++;
        }
    }
    double width = 2 * SKY_PI / (double)rn, az, alt;
    if (bin > 0) {
        az = ((double)(bin - first) + x2 - .5) * width;
        alt = (row + x1) * RAH;
    } else {
        az = 2 * SKY_PI * x2;
        alt = asin(-x1);
    }
    double c = cos(alt);
    d[0] = sin(az) * c;
    d[1] = cos(az) * c;
    d[2] = sin(alt);
    if (omega)
        *omega = bin == 0 ? 2 * SKY_PI
                 : bin < nsky ? width * (sin(RAH * (row + 1)) - sin(RAH * row))
                              : 2 * SKY_PI * (1 - cos(RAH / 2));
}

typedef struct sun_near {
    double ang, dom;
    uint64_t bin;
} sun_near;

static int cie_vector(const lumx_skyvec_opts *vo, const cie_sky *cs, double *out)
{
    const int mf = vo->mf;
    const uint64_t n = lumx_sky_count(mf);
    float col[3];
    for (int k = 0; k < 3; k++)
        col[k] = (float)vo->skycolor[k];
    /* rotating the sky is rotating the sun (the CIE skies are symmetric about
     * the sun's vertical) */
    cie_sky rs = *cs;
    if (vo->rotation != 0) {
        double r = -vo->rotation * DEG, x = cs->sundir[0], y = cs->sundir[1];
        rs.sundir[0] = x * cos(r) + y * sin(r);
        rs.sundir[1] = -x * sin(r) + y * cos(r);
    }
    for (uint64_t b = 0; b < n; b++) {
        double sum[3] = {0, 0, 0};
        for (int s = 0; s < 16 && !vo->sun_only; s++) {
            double rec = (double)(16 * b + (uint64_t)s + 1);
            double x1 = cal_rand(rec * .37 - 5.3), x2 = cal_rand(rec * -1.47 + .86);
            double d[3];
            rh_dir(mf, b, x1, x2, d, NULL);
            /* rcalc -of writes floats; rtrace normalises the direction */
            double f[3] = {(float)d[0], (float)d[1], (float)d[2]};
            double len = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
            for (int k = 0; k < 3; k++)
                f[k] /= len;
            double br = skybright(&rs, f);
            for (int k = 0; k < 3; k++)
                sum[k] += (float)(col[k] * br);
        }
        for (int k = 0; k < 3; k++)
            out[3 * b + k] = sum[k] / 16;
    }
    if (!rs.sun || !(rs.sundir[2] > 0))
        return 0;
    /* the sun: patch centres within 30 degrees, the 3 nearest share it */
    sun_near best[3];
    int nb = 0;
    for (uint64_t b = 1; b < n; b++) {
        double d[3], om;
        rh_dir(mf, b, .5, .5, d, &om);
        double dot = d[0] * rs.sundir[0] + d[1] * rs.sundir[1] + d[2] * rs.sundir[2];
        if (!(dot - .866 > 0))
            continue;
        sun_near c = {printed_g9(1 - dot > 0 ? acos(dot) : 0), printed_g9(om), b};
        /* keep the 3 smallest angles; on ties the earlier patch stays first,
         * as genskyvec's (stable) sort keeps them */
        int i = nb < 3 ? nb : 3;
        while (i > 0 && c.ang < best[i - 1].ang)
            i--;
        if (i < 3) {
            for (int j = (nb < 3 ? nb : 2); j > i; j--)
                best[j] = best[j - 1];
            best[i] = c;
            if (nb < 3)
                nb++;
        }
    }
    double somega = (0.5 / 360) * (0.5 / 360) * pow(3.141592654, 3), wtot = 0;
    for (int i = 0; i < nb; i++)
        wtot += 1. / (best[i].ang + .02);
    for (int i = 0; i < nb; i++) {
        double wt = 1. / (best[i].ang + .02) / wtot * somega / best[i].dom;
        for (int k = 0; k < 3; k++)
            out[3 * best[i].bin + k] += wt * rs.solar;
    }
    return 0;
}

/* ---- Perez for one moment -------------------------------------------------------- */

static int perez_vector(const lumx_skyvec_opts *vo, double *out, lumx_skyvec_info *info)
{
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    so.mf = vo->mf;
    for (int k = 0; k < 3; k++) {
        so.ground[k] = vo->ground[k];
        so.skycolor[k] = vo->skycolor[k];
    }
    so.sun_only = vo->sun_only;
    so.sky_only = vo->sky_only;
    so.rotation = vo->rotation;
    so.solar = vo->solar;
    sky_model m;
    LUMX_TRY(sky_model_init(&m, vo->mf, &so, vo->units));
    sky_step st = {0};
    st.jd = lumx_sun_julian(vo->month, vo->day);
    lumx_sun_position(vo->lat, vo->lon, vo->tz, st.jd, vo->hour, &st.alt, &st.azi);
    st.azi -= vo->rotation * DEG;
    st.dir = (float)vo->dir;
    st.dif = (float)vo->dif;
    if (vo->units == LUMX_WEATHER_DHOR_DHI)
        st.dir = (float)((float)(st.dir + st.dif) - (float)st.dif);
    st.dew = isnan(vo->dew_point) ? 11.0 : vo->dew_point;
    info->alt = st.alt;
    info->azi = st.azi;
    float *v = lumx_malloc_array(m.g.n, 3 * sizeof(float));
    if (!v) {
        sky_model_free(&m);
        return LUMX_ENOMEM;
    }
    sky_col c;
    sky_col_prepare(&m, &st, &c, NULL);
    sky_col_eval(&m, &c, 0, m.g.n, NULL, v, 3);
    for (size_t i = 0; i < 3 * m.g.n; i++)
        out[i] = v[i];
    free(v);
    sky_model_free(&m);
    return 0;
}

/* ---- API ---------------------------------------------------------------------------- */

static int check_opts(const lumx_skyvec_opts *vo)
{
    if (vo->mf < 1 || vo->mf > 30)
        return lumx_fail(LUMX_EARG, "sky vector: MF %d outside 1..30", vo->mf);
    if (vo->month < 1 || vo->month > 12 || vo->day < 1 || vo->day > 31 || !(vo->hour >= 0) ||
        !(vo->hour <= 24))
        return lumx_fail(LUMX_EARG, "sky vector: bad date or time");
    if (!(vo->lat >= -90 && vo->lat <= 90) || !(vo->lon >= -180 && vo->lon <= 180) ||
        !(vo->tz >= -12 && vo->tz <= 14))
        return lumx_fail(LUMX_EARG, "sky vector: bad site (latitude, longitude or time zone)");
    for (int k = 0; k < 3; k++)
        if (!(vo->skycolor[k] >= 0) || !(vo->ground[k] >= 0))
            return lumx_fail(LUMX_EARG, "sky vector: colours must be >= 0");
    if (!(vo->ground_refl >= 0) || !(vo->turbidity > 0) || !isfinite(vo->rotation))
        return lumx_fail(LUMX_EARG, "sky vector: bad ground reflectance, turbidity or rotation");
    if (vo->type == LUMX_SKYVEC_PEREZ &&
        (!(vo->dir >= 0) || !(vo->dif >= 0) || !isfinite(vo->dir) || !isfinite(vo->dif)))
        return lumx_fail(LUMX_EARG, "sky vector: Perez needs direct and diffuse values >= 0");
    return 0;
}

int lumx_skyvec_compute(const lumx_skyvec_opts *vo, double *out, lumx_skyvec_info *info)
{
    lumx_skyvec_info tmp;
    if (!info)
        info = &tmp;
    memset(info, 0, sizeof *info);
    LUMX_TRY(check_opts(vo));
    if (vo->type == LUMX_SKYVEC_PEREZ)
        return perez_vector(vo, out, info);
    cie_sky cs;
    LUMX_TRY(gensky(vo, &cs, info));
    return cie_vector(vo, &cs, out);
}

int lumx_skyvec_new(lumx_source **out, const lumx_skyvec_opts *vo, lumx_skyvec_info *info)
{
    *out = NULL;
    LUMX_TRY(check_opts(vo));
    uint64_t n = lumx_sky_count(vo->mf);
    /* double: a vector is small, and genskyvec prints 9 digits */
    double *v = lumx_malloc_array((size_t)n, 3 * sizeof(double));
    int rc = v ? 0 : LUMX_ENOMEM;
    if (rc == 0)
        rc = lumx_skyvec_compute(vo, v, info);
    for (size_t i = 0; rc == 0 && i < 3 * n; i++)
        if (!isfinite(v[i]))
            rc = lumx_fail(LUMX_ERANGE, "sky vector: patch %zu is not finite", i / 3);
    if (rc < 0) {
        free(v);
        return rc;
    }
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = n;
    h.ncols = 1;
    h.ncomp = 3;
    h.dtype = LUMX_F64;
    h.units = LUMX_UNITS_RADIANCE;
    h.comps = LUMX_COMPS_RGB;
    h.rows.kind = LUMX_AXIS_SKY;
    h.rows.mf = vo->mf;
    h.rows.ground = LUMX_GROUND_FIRST;
    h.cols.kind = LUMX_AXIS_TIME;
    h.cols.nfull = 1;
    h.cols.start = lumx_time_of(0, vo->month, vo->day, vo->hour);
    h.cols.step = 60;
    h.cols.has_site = 1;
    h.cols.tz = vo->tz;
    h.cols.lat = vo->lat;
    h.cols.lon = vo->lon;
    static const char *const names[] = {"", "cie clear", "cie overcast", "uniform",
                                        "cie intermediate", "perez"};
    rc = lumx_meta_set(&h.meta, "meta.sky", names[vo->type]);
    lumx_header_default_tiles(&h, 0);
    if (rc == 0)
        rc = lumx_mem_source_new(out, &h, v, 1, "sky vector");
    else
        free(v);
    lumx_header_free(&h);
    return rc;
}
