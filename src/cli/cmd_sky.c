/* SPDX-License-Identifier: MIT */
/* lumx sky: annual sky matrices from EPW/WEA files, sky vectors for a moment. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "lumx/lumx_basis.h"
#include "lumx/lumx_sky.h"
#include "lumx/lumx_trace.h"

typedef struct sky_args {
    lumx_sky_opts so;
    lumx_skyvec_opts vo;
    lumx_weather_opts wo;
    const char *to, *at, *cie, *sensors;
    int mf, ng, perez, site, units, suns, colour;
    int sky_opt; /* a sky option was given (refused with --sensors) */
    double g[3], pz[2];
} sky_args;

/* "a", "a,b,c" or "a b c" into 1 or 3 values, all >= 0 (1: the three the
 * same); the count, or -1. */
static int parse_triple(const char *s, double v[3])
{
    char *e;
    const char *p = s;
    int n = 0;
    while (n < 3) {
        v[n] = strtod(p, &e);
        if (e == p || !isfinite(v[n]) || v[n] < 0)
            return -1;
        n++;
        p = e;
        while (*p == ' ' || *p == ',')
            p++;
        if (!*p)
            break;
    }
    if (*p || (n != 1 && n != 3))
        return -1;
    if (n == 1)
        v[1] = v[2] = v[0];
    return n;
}

static int parse_ground(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    sky_args *a = m;
    double v[3];
    int n = parse_triple(s, v);
    if (n < 0)
        return LUMX_EARG;
    memcpy(a->g, v, sizeof v);
    a->ng = n;
    return 0;
}

static int parse_color(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    double v[3];
    if (parse_triple(s, v) < 0)
        return LUMX_EARG;
    memcpy(m, v, sizeof v);
    return 0;
}

/* DIR,DIF (or DIR DIF), both >= 0 */
static int parse_perez(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    double *pz = m;
    char *e1, *e2;
    double dir = strtod(s, &e1);
    const char *q = e1;
    while (*q == ' ' || *q == ',')
        q++;
    double dif = strtod(q, &e2);
    if (e1 == s || q == e1 || e2 == q || *e2 || !(dir >= 0) || !(dif >= 0) || !isfinite(dir) ||
        !isfinite(dif))
        return LUMX_EARG;
    pz[0] = dir;
    pz[1] = dif;
    return 0;
}

/* Every option but -m, --to and --sensors describes a sky. */
#define SKY CLI_SEEN(sky_args, sky_opt)

static const cli_opt sky_opts[] = {
    CLI_COL_INDENT(24),
    {"mf", 'm', CLI_INT, CLI_AT(sky_args, mf), "N",
     "Reinhart subdivision, 1 = Tregenza [1; with --at or\n--sensors 4]", .lo = 1, .hi = 30},
    {"ground", 'g', CLI_CALL, CLI_WHOLE(sky_args), "R[,G,B]", "ground reflectance [0.2]",
     .parse = parse_ground, .expect = "R or R,G,B (>= 0)", SKY},
    {"color", 'c', CLI_CALL, CLI_AT(sky_args, so.skycolor), "R,G,B",
     "sky colour [0.960,1.004,1.118]", .parse = parse_color, .expect = "R,G,B (>= 0)",
     CLI_SEEN(sky_args, colour)},
    {"rotate", 'r', CLI_DOUBLE, CLI_AT(sky_args, so.rotation), "DEG",
     "turn the sky counter-clockwise about the zenith [0]", .expect = "degrees", SKY},
    {"sun-only", 'd', CLI_FLAG, CLI_AT(sky_args, so.sun_only), NULL,
     "only the direct sun (sky and ground 0)", SKY},
    {"sky-only", 's', CLI_FLAG, CLI_AT(sky_args, so.sky_only), NULL,
     "no direct sun in the sky patches", SKY},
    {"daylight", 'u', CLI_FLAG, CLI_AT(sky_args, so.daylight_only), NULL,
     "only time steps with the sun up; the time axis keeps\nthe others as unselected entries",
     SKY},
    {NULL, 'O', CLI_ENUM, CLI_AT(sky_args, so.solar), "0|1",
     "0: visible radiance [default]; 1: solar radiance", .expect = "0 (visible) or 1 (solar)",
     .names = (const cli_name[]){{"0", 0}, {"1", 1}, {NULL, 0}}, SKY},
    {"dew-point", 0, CLI_DOUBLE, CLI_AT(sky_args, so.dew_point), "C",
     "dew point for the luminous efficacies [EPW: the\nfile's, 3-record mean; WEA: 11]",
     .lo = -70, .hi = 70, .expect = "deg C, -70..70", SKY},
    {"fill-missing", 0, CLI_FLAG, CLI_AT(sky_args, wo.fill_missing), NULL,
     "missing values (9999) become 0, counted (else an error)", SKY},
    {"clamp", 0, CLI_FLAG, CLI_AT(sky_args, wo.clamp), NULL,
     "negative or impossible values are clamped, counted\n(else an error)", SKY},
    {"suns", 0, CLI_FLAG, CLI_AT(sky_args, suns), NULL,
     "the sun alone at sun resolution (see above); with -m N\nthe MF:N patch centres",
     SKY},
    {"to", 0, CLI_STR, CLI_AT(sky_args, to), "FMT",
     "lmx, ascii, float, double [from OUT's extension;\n- = lmx]"},
    {"sensors", 0, CLI_STR, CLI_AT(sky_args, sensors), "FILE"},
    CLI_LINE(""),
    CLI_LINE("One moment:"),
    {"at", 0, CLI_STR, CLI_AT(sky_args, at), "\"MM DD HH:MM\"",
     "local standard time (a leading + : solar time)", SKY},
    {"cie", 0, CLI_STR, CLI_AT(sky_args, cie), "TYPE",
     "clear [default], clear-nosun, intermediate,\nintermediate-nosun, overcast, uniform", SKY},
    {"perez", 0, CLI_CALL, CLI_AT(sky_args, pz), "DIR,DIF",
     "Perez sky from direct normal and diffuse horizontal\nirradiance (W/m2; see --units)",
     .parse = parse_perez, .expect = "DIR,DIF (>= 0)", CLI_SEEN(sky_args, perez)},
    {"units", 0, CLI_ENUM, CLI_AT(sky_args, units), "1|2|3",
     "DIR,DIF as in a WEA file: 1 irradiance [default],\n2 direct horizontal, 3 illuminance (lux)",
     .names = (const cli_name[]){{"1", 1}, {"2", 2}, {"3", 3}, {NULL, 0}}, SKY},
    {"lat", 0, CLI_DOUBLE, CLI_AT(sky_args, vo.lat), "DEG",
     "site latitude, north [gensky's: 37.815]", CLI_SEEN(sky_args, site)},
    {"lon", 0, CLI_DOUBLE, CLI_AT(sky_args, vo.lon), "DEG",
     "site longitude, EAST [gensky's: -122.041]", CLI_SEEN(sky_args, site)},
    {"tz", 0, CLI_DOUBLE, CLI_AT(sky_args, vo.tz), "H", "time zone, hours EAST of UTC [-8]",
     CLI_SEEN(sky_args, site)},
    {"turbidity", 0, CLI_DOUBLE, CLI_AT(sky_args, vo.turbidity), "T",
     "CIE clear sky turbidity [2.45]", .lo = 0, .hi = HUGE_VAL, .flags = CLI_GT, SKY},
    {"zenith", 0, CLI_DOUBLE, CLI_AT(sky_args, vo.zenith), "W",
     "CIE zenith radiance, W/sr/m2 [gensky's formula]", .lo = 0, .hi = HUGE_VAL, SKY},
    {"solar-radiance", 0, CLI_DOUBLE, CLI_AT(sky_args, vo.solar_rad), "W",
     "CIE sun radiance, W/sr/m2 [gensky's formula]", .lo = 0, .hi = HUGE_VAL, SKY},
    {0}};

void usage_sky(FILE *f)
{
    fputs("Usage: lumx sky [options] WEATHER OUT\n"
          "       lumx sky --at \"MM DD HH:MM\" [options] OUT\n"
          "       lumx sky --sensors FILE [-m N] OUT\n\n"
          "With a weather file (EPW, read directly, or WEA): the annual sky matrix of\n"
          "the Perez all-weather model as gendaymtx makes it: rows = sky patches\n"
          "(ground first), columns = time steps, RGB radiance in W/sr/m2 (x 179 =\n"
          "cd/m2).  An hourly EPW record for hour h is computed and stamped at h-0.5.\n"
          "With --at: one sky vector, a CIE sky as gensky + genskyvec make it, or the\n"
          "Perez sky of given direct and diffuse values.\n"
          "With --sensors: not a sky but the daylight coefficients of unobstructed\n"
          "sensors (x y z dx dy dz per line), such as one on a roof: rows = sensors,\n"
          "columns = the patches of MF:N (ground first, the lower hemisphere), the\n"
          "irradiance per unit patch radiance, integrated exactly over each patch\n"
          "(a row sums to pi).  `lumx timestep DC SKY | lumx lux -` is the sensors'\n"
          "illuminance.\n"
          "With --suns: the sun alone, for the direct sun of the five-phase method\n"
          "and ASE: rows = suns, columns = time steps, the RGB radiance of a disc of\n"
          "0.533 deg (gendaymtx -5 0.533 -d).  Without -m one row per time step with\n"
          "the sun up and direct light, at the sun's own position (the suns of\n"
          "gendaymtx -D); with -m N the centres of the MF:N patches the suns fall in\n"
          "(gendaymtx -5 0.533 -d -m N, patches that never get a sun left out).  The\n"
          "header's rows are the suns' directions, for lumx trace --suns.\n\n"
          "Sky options (gendaymtx's letters):\n",
          f);
    cli_help(f, sky_opts);
}

static void report(cli_state *st, const lumx_weather *w, const lumx_sky_info *si)
{
    if (st->quiet > 1)
        return;
    if (w->nexpected && w->n < w->nexpected)
        cli_error(st, "%s: warning: %zu time steps read of the %zu its DATA PERIODS promise "
                  "(the file ends at line %llu: cut short?)",
                  w->name, w->n, w->nexpected,
                  w->n ? (unsigned long long)w->rec[w->n - 1].line : 0ULL);
    if (w->nfilled)
        cli_error(st, "%s: warning: %llu missing values made 0 (first at %s)", w->name,
                  (unsigned long long)w->nfilled, w->first_problem);
    if (w->nclamped)
        cli_error(st, "%s: warning: %llu impossible values clamped (first at %s)", w->name,
                  (unsigned long long)w->nclamped, w->first_problem);
    if (si && si->nbright)
        cli_error(st, "%s: warning: %llu time steps unusually bright with the sun down (first at "
                  "%s)",
                  w->name, (unsigned long long)si->nbright, si->first_bright);
}

/* The output format: --to, else OUT's extension, else LMX; matrices only. */
static int out_format(cli_state *st, const char *to, const char *outp, lumx_format *f)
{
    *f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, f) < 0)
        return cli_usage_error(st, usage_sky, "%s", lumx_errmsg());
    if (*f == LUMX_FMT_AUTO)
        *f = LUMX_FMT_LMX;
    if (*f != LUMX_FMT_LMX && *f != LUMX_FMT_RAD_ASCII && *f != LUMX_FMT_RAD_FLOAT &&
        *f != LUMX_FMT_RAD_DOUBLE)
        return cli_usage_error(st, usage_sky, "--to: expected lmx, ascii, float or double");
    return 0;
}

/* lumx sky --sensors: one row of lumx_sky_sensor_coeffs per sensor. */
static int sensor_coeffs(cli_state *st, const char *path, int mf, const char *to,
                         const char *outp)
{
    lumx_format f;
    int ret = out_format(st, to, outp, &f);
    if (ret)
        return ret;
    double *pts = NULL, *row = NULL;
    float *data = NULL;
    uint64_t n = 0, np = lumx_sky_count(mf);
    int rc = lumx_points_read(path, &pts, &n, &st->opts);
    if (rc == 0 && !n)
        rc = lumx_fail(LUMX_EFORMAT, "%s: no sensors", path);
    if (rc == 0) {
        row = cli_calloc((size_t)np, sizeof *row);
        data = cli_calloc((size_t)(n * np * 3), sizeof *data);
        if (!row || !data)
            rc = LUMX_ENOMEM;
    }
    for (uint64_t i = 0; rc == 0 && i < n; i++) {
        rc = lumx_sky_sensor_coeffs(mf, pts + 6 * i + 3, row);
        if (rc < 0) {
            char why[256];
            snprintf(why, sizeof why, "%s", lumx_errmsg());
            rc = lumx_fail(rc, "%s: sensor %llu: %s", path, (unsigned long long)i + 1, why);
            break;
        }
        for (uint64_t p = 0; p < np; p++)
            for (int k = 0; k < 3; k++)
                data[(i * np + p) * 3 + k] = (float)row[p];
    }
    free(row);
    lumx_header h;
    lumx_header_init(&h);
    lumx_source *src = NULL;
    if (rc == 0) {
        h.nrows = n;
        h.ncols = np;
        h.ncomp = 3;
        h.dtype = LUMX_F32;
        h.units = LUMX_UNITS_COEFF;
        h.comps = LUMX_COMPS_RGB;
        h.rows.kind = LUMX_AXIS_SENSOR;
        h.rows.points = pts;
        h.rows.npoints = n;
        pts = NULL;
        h.cols.kind = LUMX_AXIS_SKY;
        h.cols.mf = mf;
        h.cols.ground = LUMX_GROUND_FIRST;
        lumx_header_default_tiles(&h, 0);
        lumx_header_fit_tiles(&h, st->opts.mem);
        rc = lumx_mem_source_new(&src, &h, data, 1, path);
        if (rc == 0)
            data = NULL;
    }
    free(pts);
    free(data);
    ret = rc < 0 ? cli_fail(st, rc) : cli_emit(st, src, outp, f);
    lumx_header_free(&h);
    return ret;
}

int cmd_sky(int argc, char **argv)
{
    cli_state st;
    sky_args a = {.units = 1};
    lumx_sky_opts_init(&a.so);
    lumx_skyvec_opts_init(&a.vo);
    int ret = cli_start(&st, "sky", sky_opts, &a, usage_sky, argc, argv);
    if (ret || st.done)
        goto out;
    lumx_sky_opts so = a.so;
    lumx_skyvec_opts vo = a.vo;
    /* what the matrix and the vector share (their defaults are the same) */
    memcpy(vo.skycolor, so.skycolor, sizeof so.skycolor);
    vo.rotation = so.rotation;
    vo.sun_only = so.sun_only;
    vo.solar = so.solar;
    vo.dew_point = so.dew_point;
    const char *to = a.to, *at = a.at, *cie = a.cie, *sensors = a.sensors;
    int mf = a.mf, ng = a.ng, perez = a.perez, site = a.site, units = a.units;
    int sky_opt = a.sky_opt || perez || site || a.colour;
    const double *g = a.g, *pz = a.pz;
    int nargs = st.nops;
    if (sensors) {
        if (nargs != 1 || at) {
            ret = cli_usage_error(&st, usage_sky, "with --sensors, expected OUT only");
            goto out;
        }
        if (sky_opt) {
            ret = cli_usage_error(&st, usage_sky, "--sensors takes -m and --to only (the "
                                                  "coefficients do not depend on a sky)");
            goto out;
        }
        ret = sensor_coeffs(&st, sensors, mf ? mf : 4, to, st.ops[nargs - 1]);
        goto out;
    }
    if (at ? nargs != 1 : nargs != 2) {
        ret = cli_usage_error(&st, usage_sky, at ? "with --at, expected OUT only"
                                                 : "expected WEATHER and OUT (or --at)");
        goto out;
    }
    if (a.suns && (at || ng || a.colour || so.sky_only)) {
        ret = cli_usage_error(&st, usage_sky, "--suns takes no --at, -g, -c or -s (the sun "
                                              "alone)");
        goto out;
    }
    if (!at && (cie || perez || site)) {
        ret = cli_usage_error(&st, usage_sky, "--cie, --perez, --lat/--lon/--tz need --at");
        goto out;
    }
    const char *outp = st.ops[nargs - 1];
    lumx_format f;
    if ((ret = out_format(&st, to, outp, &f)) != 0)
        goto out;
    if (ng) {
        memcpy(so.ground, a.g, sizeof a.g);
        memcpy(vo.ground, a.g, sizeof a.g);
    }
    lumx_source *src = NULL;
    lumx_weather *w = NULL;
    int rc;
    if (at) {
        /* "MM DD HH:MM", a leading + on the hour for solar time */
        char buf[64];
        snprintf(buf, sizeof buf, "%s", at);
        char *plus = strchr(buf, '+');
        if (plus) {
            vo.solar_time = 1;
            *plus = ' ';
        }
        double minutes;
        if (lumx_time_parse(buf, 0, &minutes) < 0) {
            ret = cli_usage_error(&st, usage_sky, "--at: %s", lumx_errmsg());
            goto out;
        }
        lumx_time_split(minutes, 0, &vo.month, &vo.day, &vo.hour);
        vo.mf = mf ? mf : 4;
        if (perez && cie) {
            ret = cli_usage_error(&st, usage_sky, "--cie and --perez exclude each other");
            goto out;
        }
        if (perez) {
            vo.type = LUMX_SKYVEC_PEREZ;
            vo.dir = pz[0];
            vo.dif = pz[1];
            vo.units = (lumx_weather_units)units;
            vo.sky_only = so.sky_only;
            if (so.daylight_only) {
                ret = cli_usage_error(&st, usage_sky, "-u is for annual skies, not one vector");
                goto out;
            }
            if (vo.solar_time) {
                ret = cli_usage_error(&st, usage_sky, "--perez takes a standard time");
                goto out;
            }
        } else {
            static const struct {
                const char *name;
                lumx_skyvec_type t;
                int sun;
            } types[] = {{"clear", LUMX_SKYVEC_CIE_CLEAR, 1},
                         {"clear-nosun", LUMX_SKYVEC_CIE_CLEAR, 0},
                         {"intermediate", LUMX_SKYVEC_CIE_INTERMEDIATE, 1},
                         {"intermediate-nosun", LUMX_SKYVEC_CIE_INTERMEDIATE, 0},
                         {"overcast", LUMX_SKYVEC_CIE_OVERCAST, 0},
                         {"uniform", LUMX_SKYVEC_UNIFORM, 0}};
            size_t k;
            for (k = 0; k < sizeof types / sizeof *types; k++)
                if (!strcmp(cie ? cie : "clear", types[k].name))
                    break;
            if (k == sizeof types / sizeof *types) {
                ret = cli_usage_error(&st, usage_sky, "--cie: unknown sky \"%s\"", cie);
                goto out;
            }
            vo.type = types[k].t;
            vo.sun = types[k].sun;
            if (ng && (g[0] != g[1] || g[1] != g[2])) {
                ret = cli_usage_error(&st, usage_sky, "-g: a CIE sky has one ground reflectance");
                goto out;
            }
            if (ng)
                vo.ground_refl = g[0];
            if (so.sky_only || so.daylight_only || so.solar) {
                ret = cli_usage_error(&st, usage_sky, "-s, -u and -O 1 are for Perez skies");
                goto out;
            }
        }
        lumx_skyvec_info info;
        rc = lumx_skyvec_new(&src, &vo, &info);
        if (rc < 0) {
            ret = rc == LUMX_EARG ? cli_usage_error(&st, usage_sky, "%s", lumx_errmsg())
                                  : cli_fail(&st, rc);
            goto out;
        }
    } else {
        if ((rc = lumx_weather_open(&w, st.ops[0], &a.wo, &st.opts)) < 0) {
            ret = cli_fail(&st, rc);
            goto out;
        }
        if (a.suns) {
            rc = lumx_sun_matrix_new(&src, w, &so, mf, &st.opts);
            if (rc < 0) {
                ret = cli_fail(&st, rc);
                lumx_weather_free(w);
                goto out;
            }
            report(&st, w, NULL);
            goto emit;
        }
        so.mf = mf ? mf : 1;
        lumx_opts mo = st.opts;
        if (f != LUMX_FMT_LMX && !mo.tile_rows) {
            /* Radiance output is written row by row: bands of 64 rows over all
             * columns (fewer under a small --mem).  Evaluating each value twice
             * this way is faster than gathering whole columns into one
             * matrix-sized row block (measured: 0.55 s user + 0.05 s system
             * against 0.87 + 0.63 s for MF 4 x 8760), and memory stays small. */
            uint64_t n = lumx_sky_count(so.mf), per_row = (uint64_t)w->n * 12;
            uint64_t tr = lumx_opts_mem(&st.opts) / 8 / per_row;
            mo.tile_rows = (uint32_t)(tr < 1 ? 1 : tr > 64 ? 64 : tr > n ? n : tr);
            mo.tile_cols = (uint32_t)CLI_MIN(w->n, UINT32_MAX);
        }
        rc = lumx_sky_matrix_new(&src, w, &so, &mo);
        if (rc < 0) {
            ret = cli_fail(&st, rc);
            lumx_weather_free(w);
            goto out;
        }
        lumx_sky_info si;
        if (lumx_sky_matrix_info(src, &si) == 0)
            report(&st, w, &si);
    }
emit:
    ret = cli_emit(&st, src, outp, f);
    lumx_weather_free(w);
out:
    cli_done(&st);
    return ret;
}
