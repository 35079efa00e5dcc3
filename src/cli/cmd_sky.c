/* SPDX-License-Identifier: MIT */
/* lumx sky: annual sky matrices from EPW/WEA files, sky vectors for a moment. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"
#include "lumx/lumx_basis.h"
#include "lumx/lumx_sky.h"
#include "lumx/lumx_trace.h"

void usage_sky(FILE *f)
{
    fprintf(f,
            "Usage: lumx sky [options] WEATHER OUT\n"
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
            "illuminance.\n\n"
            "Sky options (gendaymtx's letters):\n"
            "  -m, --mf N            Reinhart subdivision, 1 = Tregenza [1; with --at or\n"
            "                        --sensors 4]\n"
            "  -g, --ground R[,G,B]  ground reflectance [0.2]\n"
            "  -c, --color R,G,B     sky colour [0.960,1.004,1.118]\n"
            "  -r, --rotate DEG      turn the sky counter-clockwise about the zenith [0]\n"
            "  -d, --sun-only        only the direct sun (sky and ground 0)\n"
            "  -s, --sky-only        no direct sun in the sky patches\n"
            "  -u, --daylight        only time steps with the sun up; the time axis keeps\n"
            "                        the others as unselected entries\n"
            "  -O 0|1                0: visible radiance [default]; 1: solar radiance\n"
            "      --dew-point C     dew point for the luminous efficacies [EPW: the\n"
            "                        file's, 3-record mean; WEA: 11]\n"
            "      --fill-missing    missing values (9999) become 0, counted (else an error)\n"
            "      --clamp           negative or impossible values are clamped, counted\n"
            "                        (else an error)\n"
            "      --to FMT          lmx, ascii, float, double [from OUT's extension;\n"
            "                        - = lmx]\n\n"
            "One moment:\n"
            "      --at \"MM DD HH:MM\" local standard time (a leading + : solar time)\n"
            "      --cie TYPE        clear [default], clear-nosun, intermediate,\n"
            "                        intermediate-nosun, overcast, uniform\n"
            "      --perez DIR,DIF   Perez sky from direct normal and diffuse horizontal\n"
            "                        irradiance (W/m2; see --units)\n"
            "      --units 1|2|3     DIR,DIF as in a WEA file: 1 irradiance [default],\n"
            "                        2 direct horizontal, 3 illuminance (lux)\n"
            "      --lat DEG         site latitude, north [gensky's: 37.815]\n"
            "      --lon DEG         site longitude, EAST [gensky's: -122.041]\n"
            "      --tz H            time zone, hours EAST of UTC [-8]\n"
            "      --turbidity T     CIE clear sky turbidity [2.45]\n"
            "      --zenith W        CIE zenith radiance, W/sr/m2 [gensky's formula]\n"
            "      --solar-radiance W  CIE sun radiance, W/sr/m2 [gensky's formula]\n\n"
            CLI_GLOBAL_HELP);
}

enum { OPT_DEW = 1, OPT_FILL, OPT_CLAMP, OPT_TO, OPT_AT, OPT_CIE, OPT_PEREZ, OPT_UNITS,
       OPT_LAT, OPT_LON, OPT_TZ, OPT_TURB, OPT_ZEN, OPT_SOLRAD, OPT_SENSORS };

/* "a", "a,b,c" or "a b c" into 1 or 3 values. */
static int parse_triple(const char *s, double v[3], int *n)
{
    char *e;
    const char *p = s;
    *n = 0;
    while (*n < 3) {
        v[*n] = strtod(p, &e);
        if (e == p || !isfinite(v[*n]))
            return -1;
        (*n)++;
        p = e;
        while (*p == ' ' || *p == ',')
            p++;
        if (!*p)
            break;
    }
    if (*p || (*n != 1 && *n != 3))
        return -1;
    if (*n == 1)
        v[1] = v[2] = v[0];
    return 0;
}

static int parse_num(const char *s, double *v) { return lumx_parse_double(s, v) < 0 || !isfinite(*v) ? -1 : 0; }

static void report(cli_state *st, const lumx_weather *w, const lumx_sky_info *si)
{
    if (st->quiet)
        return;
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
        row = lumx_malloc_array((size_t)np, sizeof *row);
        data = lumx_malloc_array((size_t)(n * np * 3), sizeof *data);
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
        rc = lumx_mem_source_new(&src, &h, data, 1, path);
        if (rc == 0)
            data = NULL;
    }
    free(pts);
    free(data);
    ret = rc < 0 ? cli_fail(st, rc) : 0;
    lumx_header oh;
    if (ret == 0 && (ret = cli_output_header(st, lumx_source_header(src), &oh)) == 0) {
        lumx_stream *os;
        if ((ret = cli_open_output(st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(st, os, lumx_write(src, os, &oh, f, &st->opts));
        lumx_header_free(&oh);
    }
    lumx_source_free(src);
    lumx_header_free(&h);
    return ret;
}

int cmd_sky(int argc, char **argv)
{
    static const struct option lopts[] = {{"mf", required_argument, NULL, 'm'},
                                          {"ground", required_argument, NULL, 'g'},
                                          {"color", required_argument, NULL, 'c'},
                                          {"rotate", required_argument, NULL, 'r'},
                                          {"sun-only", no_argument, NULL, 'd'},
                                          {"sky-only", no_argument, NULL, 's'},
                                          {"daylight", no_argument, NULL, 'u'},
                                          {"dew-point", required_argument, NULL, OPT_DEW},
                                          {"fill-missing", no_argument, NULL, OPT_FILL},
                                          {"clamp", no_argument, NULL, OPT_CLAMP},
                                          {"to", required_argument, NULL, OPT_TO},
                                          {"at", required_argument, NULL, OPT_AT},
                                          {"sensors", required_argument, NULL, OPT_SENSORS},
                                          {"cie", required_argument, NULL, OPT_CIE},
                                          {"perez", required_argument, NULL, OPT_PEREZ},
                                          {"units", required_argument, NULL, OPT_UNITS},
                                          {"lat", required_argument, NULL, OPT_LAT},
                                          {"lon", required_argument, NULL, OPT_LON},
                                          {"tz", required_argument, NULL, OPT_TZ},
                                          {"turbidity", required_argument, NULL, OPT_TURB},
                                          {"zenith", required_argument, NULL, OPT_ZEN},
                                          {"solar-radiance", required_argument, NULL, OPT_SOLRAD},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "sky", argc, argv);
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    lumx_skyvec_opts vo;
    lumx_skyvec_opts_init(&vo);
    lumx_weather_opts wo = {0};
    const char *to = NULL, *at = NULL, *cie = NULL, *sensors = NULL;
    int sky_opt = 0; /* the last sky option given (refused with --sensors) */
    int mf = 0, c, ret = EXIT_OK, ng = 0, perez = 0, site = 0;
    double g[3] = {0, 0, 0}, pz[3] = {0, 0, 0}, units = 1;
    optind = 1;
    while ((c = getopt_long(argc, argv, "m:g:c:r:dsuO:fq", lopts, NULL)) != -1) {
        int gl = cli_global_opt(&st, c, optarg);
        if (gl < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (gl)
            continue;
        int n;
        /* everything but -m, --to and --sensors describes a sky */
        if (c != 'm' && c != OPT_TO && c != OPT_SENSORS && c != OPT_HELP && c != '?')
            sky_opt = c;
        switch (c) {
        case 'm':
            if (lumx_parse_int(optarg, &mf) < 0 || mf < 1 || mf > 30) {
                ret = cli_usage_error(&st, usage_sky, "-m: expected an integer 1..30");
                goto out;
            }
            break;
        case 'g':
            if (parse_triple(optarg, g, &ng) < 0 || g[0] < 0 || g[1] < 0 || g[2] < 0) {
                ret = cli_usage_error(&st, usage_sky, "-g: expected R or R,G,B (>= 0)");
                goto out;
            }
            break;
        case 'c':
            if (parse_triple(optarg, so.skycolor, &n) < 0 || so.skycolor[0] < 0 ||
                so.skycolor[1] < 0 || so.skycolor[2] < 0) {
                ret = cli_usage_error(&st, usage_sky, "-c: expected R,G,B (>= 0)");
                goto out;
            }
            memcpy(vo.skycolor, so.skycolor, sizeof so.skycolor);
            break;
        case 'r':
            if (parse_num(optarg, &so.rotation) < 0) {
                ret = cli_usage_error(&st, usage_sky, "-r: expected degrees");
                goto out;
            }
            vo.rotation = so.rotation;
            break;
        case 'd': so.sun_only = vo.sun_only = 1; break;
        case 's': so.sky_only = 1; break;
        case 'u': so.daylight_only = 1; break;
        case 'O':
            if (strcmp(optarg, "0") && strcmp(optarg, "1")) {
                ret = cli_usage_error(&st, usage_sky, "-O: expected 0 (visible) or 1 (solar)");
                goto out;
            }
            so.solar = vo.solar = optarg[0] == '1';
            break;
        case OPT_DEW:
            if (parse_num(optarg, &so.dew_point) < 0 ||
                !(so.dew_point >= -70 && so.dew_point <= 70)) {
                ret = cli_usage_error(&st, usage_sky, "--dew-point: expected deg C, -70..70");
                goto out;
            }
            vo.dew_point = so.dew_point;
            break;
        case OPT_FILL: wo.fill_missing = 1; break;
        case OPT_CLAMP: wo.clamp = 1; break;
        case OPT_TO: to = optarg; break;
        case OPT_AT: at = optarg; break;
        case OPT_SENSORS: sensors = optarg; break;
        case OPT_CIE: cie = optarg; break;
        case OPT_PEREZ: {
            char *e1, *e2;
            pz[0] = strtod(optarg, &e1);
            const char *q = e1;
            while (*q == ' ' || *q == ',')
                q++;
            pz[1] = strtod(q, &e2);
            if (e1 == optarg || q == e1 || e2 == q || *e2 || !(pz[0] >= 0) || !(pz[1] >= 0) ||
                !isfinite(pz[0]) || !isfinite(pz[1])) {
                ret = cli_usage_error(&st, usage_sky, "--perez: expected DIR,DIF (>= 0)");
                goto out;
            }
            perez = 1;
            break;
        }
        case OPT_UNITS:
            if (parse_num(optarg, &units) < 0 || (units != 1 && units != 2 && units != 3)) {
                ret = cli_usage_error(&st, usage_sky, "--units: expected 1, 2 or 3");
                goto out;
            }
            break;
        case OPT_LAT:
        case OPT_LON:
        case OPT_TZ: {
            double v;
            if (parse_num(optarg, &v) < 0) {
                ret = cli_usage_error(&st, usage_sky, "--lat/--lon/--tz: expected a number");
                goto out;
            }
            *(c == OPT_LAT ? &vo.lat : c == OPT_LON ? &vo.lon : &vo.tz) = v;
            site = 1;
            break;
        }
        case OPT_TURB:
            if (parse_num(optarg, &vo.turbidity) < 0 || !(vo.turbidity > 0)) {
                ret = cli_usage_error(&st, usage_sky, "--turbidity: expected a number > 0");
                goto out;
            }
            break;
        case OPT_ZEN:
        case OPT_SOLRAD: {
            double v;
            if (parse_num(optarg, &v) < 0 || v < 0) {
                ret = cli_usage_error(&st, usage_sky, "--zenith/--solar-radiance: expected >= 0");
                goto out;
            }
            *(c == OPT_ZEN ? &vo.zenith : &vo.solar_rad) = v;
            break;
        }
        case OPT_HELP: usage_sky(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_sky, "bad option"); goto out;
        }
    }
    int nargs = argc - optind;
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
        ret = sensor_coeffs(&st, sensors, mf ? mf : 4, to, argv[argc - 1]);
        goto out;
    }
    if (at ? nargs != 1 : nargs != 2) {
        ret = cli_usage_error(&st, usage_sky, at ? "with --at, expected OUT only"
                                                 : "expected WEATHER and OUT (or --at)");
        goto out;
    }
    if (!at && (cie || perez || site)) {
        ret = cli_usage_error(&st, usage_sky, "--cie, --perez, --lat/--lon/--tz need --at");
        goto out;
    }
    const char *outp = argv[argc - 1];
    lumx_format f;
    if ((ret = out_format(&st, to, outp, &f)) != 0)
        goto out;
    if (ng) {
        memcpy(so.ground, g, sizeof g);
        memcpy(vo.ground, g, sizeof g);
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
            vo.units = (lumx_weather_units)(int)units;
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
        if ((rc = lumx_weather_open(&w, argv[optind], &wo, &st.opts)) < 0) {
            ret = cli_fail(&st, rc);
            goto out;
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
            mo.tile_cols = (uint32_t)LUMX_MIN(w->n, UINT32_MAX);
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
    lumx_header oh;
    if ((ret = cli_output_header(&st, lumx_source_header(src), &oh)) == 0) {
        lumx_stream *os;
        if ((ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(&st, os, lumx_write(src, os, &oh, f, &st.opts));
        lumx_header_free(&oh);
    }
    lumx_source_free(src);
    lumx_weather_free(w);
out:
    cli_done(&st);
    return ret;
}
