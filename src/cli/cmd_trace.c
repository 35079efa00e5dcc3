/* SPDX-License-Identifier: MIT */
/* lumx trace: D and V matrices from a Radiance scene with the bundled tracer. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../common/lumx_internal.h"
#include "cli.h"
#include "lumx/lumx_trace.h"

void usage_trace(FILE *f)
{
    fprintf(f,
            "Usage: lumx trace MODE --window SPEC [options] -o OUT SCENE...\n\n"
            "Trace a Radiance scene (polygon ring sphere cylinder cone and their inverses;\n"
            "plastic metal trans glass glow light source alias; !genbox and !xform lines\n"
            "are interpreted, nothing is executed) into matrices with a Monte Carlo error\n"
            "estimate (printed, and stored in the header as meta.trace.*).\n\n"
            "MODE (one of):\n"
            "  --daylight         D: rows Klems bins of the window group, columns sky\n"
            "                     patches MF:n with the ground first (genklemsamp|rcontrib)\n"
            "  --sensors FILE     V: rows sensors (x y z dx dy dz per line), columns Klems\n"
            "                     bins; irradiance per unit window radiance (rcontrib -I+)\n"
            "  --view VIEW        V: rows pixels of a view (a .vf file or options such as\n"
            "                     \"-vf room.vf -vh 60\"), scanlines top to bottom; radiance\n"
            "                     per unit window radiance, averaged over each pixel\n"
            "  --res WxH          image size for --view [512x512, reduced to the view's\n"
            "                     aspect as vwrays -x -y does]\n\n"
            "Windows:\n"
            "  --window SPEC      PATTERNS[:name=N][:up=X|Y|Z|x,y,z][:basis=kf|kh|kq];\n"
            "                     polygons whose modifier or name matches a comma-separated\n"
            "                     shell pattern; the normal (area-weighted) must point into\n"
            "                     the room; up and basis default to the polygons'\n"
            "                     #@rfluxmtx u= h= directive, else +Z (+Y if |Nz| >= 0.7)\n"
            "                     and Klems full.  Repeat for several groups (V: one run).\n"
            "  -o OUT             output; with several groups it must contain %%s\n"
            "                     (replaced by the group name), e.g. -o v_%%s.lmx\n"
            "  --to FMT           lmx, ascii, float, double [from OUT's extension]\n\n"
            "Sampling:\n"
            "  --samples N        per row, rounded up to batches x 2^k [D 1024, V 16384,\n"
            "                     pixels 256]\n"
            "  --batches N        independent batches for the error estimate [16]\n"
            "  --time SECONDS     repeat rounds of batches until the time is used\n"
            "  --target-error E   repeat rounds until every row's relative standard error\n"
            "                     of its sum is <= E (floored at 1%% of the brightest row)\n"
            "  --seed N           [1]; same seed, same output for any --threads\n"
            "  --resume           (MPI) reuse the rows an interrupted run kept beside -o,\n"
            "                     trace only the missing ones (see lumx-mpi(7))\n"
            "  --bounces N        diffuse bounces, as Radiance -ab [D 1, V 12]\n"
            "  --no-nee           V: blind hemisphere sampling (as rcontrib), no window\n"
            "                     sampling; for comparisons\n"
            "  --split N          D: rays per diffuse hit at the first bounce [32]\n"
            "  --mf N             D: Reinhart sky subdivision [1]\n"
            "  --klems-sampling M D: uniform (theta uniform, genklemsamp) or cosine\n"
            "                     (projected solid angle, rfluxmtx) [uniform]\n\n" CLI_GLOBAL_HELP);
}

enum {
    OPT_DAYLIGHT = 1,
    OPT_SENSORS,
    OPT_WINDOW,
    OPT_TO,
    OPT_SAMPLES,
    OPT_BATCHES,
    OPT_TIME,
    OPT_TARGET,
    OPT_SEED,
    OPT_BOUNCES,
    OPT_NONEE,
    OPT_SPLIT,
    OPT_MF,
    OPT_KSAMP,
    OPT_VIEW,
    OPT_RES,
    OPT_RESUME
};

#define MAXWIN 256

typedef struct win_arg {
    char *buf;
    lumx_window_spec spec;
} win_arg;

static int parse_window(char *s, lumx_window_spec *w)
{
    memset(w, 0, sizeof *w);
    char *save = NULL;
    char *tok = strtok_r(s, ":", &save);
    if (!tok || !*tok)
        return lumx_fail(LUMX_EARG, "--window: no pattern");
    w->patterns = tok;
    while ((tok = strtok_r(NULL, ":", &save))) {
        if (!strncmp(tok, "name=", 5) && tok[5]) {
            w->name = tok + 5;
        } else if (!strncmp(tok, "basis=", 6)) {
            const char *b = tok + 6;
            if (!strcmp(b, "kf") || !strcmp(b, "full"))
                w->basis = LUMX_KLEMS_FULL;
            else if (!strcmp(b, "kh") || !strcmp(b, "half"))
                w->basis = LUMX_KLEMS_HALF;
            else if (!strcmp(b, "kq") || !strcmp(b, "quarter"))
                w->basis = LUMX_KLEMS_QUARTER;
            else
                return lumx_fail(LUMX_EARG, "--window: basis=%s: expected kf, kh or kq", b);
        } else if (!strncmp(tok, "up=", 3)) {
            const char *u = tok + 3;
            double v[3] = {0, 0, 0};
            int sg = 1;
            if (*u == '-' || *u == '+')
                sg = *u++ == '-' ? -1 : 1;
            if ((*u == 'X' || *u == 'Y' || *u == 'Z' || *u == 'x' || *u == 'y' || *u == 'z') &&
                !u[1]) {
                v[(*u | 0x20) - 'x'] = sg;
            } else {
                char *e;
                v[0] = strtod(tok + 3, &e);
                if (*e++ != ',')
                    goto bad;
                v[1] = strtod(e, &e);
                if (*e++ != ',')
                    goto bad;
                v[2] = strtod(e, &e);
                if (*e)
                    goto bad;
            }
            if (!(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 0))
                goto bad;
            memcpy(w->up, v, sizeof v);
            w->has_up = 1;
        } else {
            return lumx_fail(LUMX_EARG, "--window: unknown field \"%s\" (name=, up=, basis=)", tok);
        }
    }
    return 0;
bad:
    return lumx_fail(LUMX_EARG, "--window: %s: expected up=X|Y|Z (optionally signed) or x,y,z", tok);
}

typedef struct prog {
    int on;
    double last;
} prog;

static void on_progress(void *ud, uint64_t done, uint64_t total)
{
    prog *p = ud;
    if (!p->on)
        return;
    fprintf(stderr, "\rlumx trace: %llu/%llu", (unsigned long long)done, (unsigned long long)total);
    fflush(stderr);
}

static void report(const lumx_trace_result *r, int sensors)
{
    for (size_t g = 0; g < lumx_trace_ngroups(r); g++) {
        lumx_trace_stats st;
        lumx_trace_get_stats(r, g, &st);
        fprintf(stderr,
                "lumx trace: %s: %llu x %llu, %llu samples per row in %llu batches, %.2f s, "
                "%.3g rays (%.3g Mrays/s)\n",
                lumx_trace_group_name(r, g), (unsigned long long)st.rows,
                (unsigned long long)st.cols, (unsigned long long)st.samples,
                (unsigned long long)st.batches, st.seconds, (double)st.rays,
                st.seconds > 0 ? st.rays / st.seconds * 1e-6 : 0);
        fprintf(stderr,
                "lumx trace: %s: error (1 s.e., green): rms per element %.3g; row sums: "
                "relative %.3g mean, %.3g max\n",
                lumx_trace_group_name(r, g), st.rms_error, st.mean_rel_rowsum, st.max_rel_rowsum);
        if (sensors && st.rows <= 64) {
            const double *d = lumx_trace_data(r, g);
            for (uint64_t i = 0; i < st.rows; i++) {
                double s = 0;
                for (uint64_t j = 0; j < st.cols; j++)
                    s += d[(i * st.cols + j) * 3 + 1];
                fprintf(stderr, "lumx trace: %s: row %llu: sum %.5g +- %.2g%%, rms %.3g\n",
                        lumx_trace_group_name(r, g), (unsigned long long)i, s,
                        100 * st.row_rel[i], st.row_rms[i]);
            }
        }
    }
}

typedef struct view_ud {
    lumx_view v;
    uint32_t w, h;
} view_ud;

/* Pixel (x, y), y = 0 the top scanline, sub-pixel (u, v): Radiance's image
 * position has y from the bottom. */
static int view_ray(void *ud, uint32_t x, uint32_t y, double u, double v, double org[3],
                    double dir[3])
{
    const view_ud *vu = ud;
    double ix = (x + u) / vu->w, iy = (vu->h - 1 - y + v) / vu->h;
    return lumx_view_ray(&vu->v, ix, iy, org, dir, NULL) ? 0 : 1;
}

static int out_name(char *buf, size_t n, const char *pat, const char *name)
{
    const char *p = strstr(pat, "%s");
    if (!p)
        return snprintf(buf, n, "%s", pat) >= (int)n ? -1 : 0;
    return snprintf(buf, n, "%.*s%s%s", (int)(p - pat), pat, name, p + 2) >= (int)n ? -1 : 0;
}

int cmd_trace(int argc, char **argv)
{
    static const struct option lopts[] = {{"daylight", no_argument, NULL, OPT_DAYLIGHT},
                                          {"sensors", required_argument, NULL, OPT_SENSORS},
                                          {"window", required_argument, NULL, OPT_WINDOW},
                                          {"to", required_argument, NULL, OPT_TO},
                                          {"samples", required_argument, NULL, OPT_SAMPLES},
                                          {"batches", required_argument, NULL, OPT_BATCHES},
                                          {"time", required_argument, NULL, OPT_TIME},
                                          {"target-error", required_argument, NULL, OPT_TARGET},
                                          {"seed", required_argument, NULL, OPT_SEED},
                                          {"bounces", required_argument, NULL, OPT_BOUNCES},
                                          {"no-nee", no_argument, NULL, OPT_NONEE},
                                          {"split", required_argument, NULL, OPT_SPLIT},
                                          {"mf", required_argument, NULL, OPT_MF},
                                          {"klems-sampling", required_argument, NULL, OPT_KSAMP},
                                          {"view", required_argument, NULL, OPT_VIEW},
                                          {"res", required_argument, NULL, OPT_RES},
                                          {"resume", no_argument, NULL, OPT_RESUME},
                                          {"output", required_argument, NULL, 'o'},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "trace", argc, argv);
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    int resume = 0;
    void *mh = NULL; /* distributed tracing (MPI ranks or --resume) */
    lumx_trace_dist dist;
    int mode = 0, c, ret = EXIT_OK;
    const char *sensors = NULL, *outp = NULL, *fmt = NULL, *view = NULL;
    uint32_t resw = 512, resh = 512;
    win_arg win[MAXWIN];
    size_t nwin = 0;
    lumx_window_spec specs[MAXWIN];
    lumx_scene *sc = NULL;
    lumx_trace_result *res = NULL;
    double *pts = NULL;
    uint64_t npts = 0, u;
    double d;
    int i;
    prog pg = {0, 0};
    optind = 1;
    while ((c = getopt_long(argc, argv, "fqo:", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case OPT_DAYLIGHT:
        case OPT_SENSORS:
        case OPT_VIEW:
            if (mode && mode != c) {
                ret = cli_usage_error(&st, usage_trace, "give one of --daylight, --sensors, --view");
                goto out;
            }
            mode = c;
            if (c == OPT_SENSORS)
                sensors = optarg;
            if (c == OPT_VIEW)
                view = optarg;
            break;
        case OPT_RESUME: resume = 1; break;
        case OPT_RES: {
            unsigned a, b;
            int nn = 0;
            if (sscanf(optarg, "%ux%u%n", &a, &b, &nn) != 2 || optarg[nn] || !a || !b ||
                a > 16384 || b > 16384) {
                ret = cli_usage_error(&st, usage_trace, "--res: expected WxH (1..16384)");
                goto out;
            }
            resw = a;
            resh = b;
            break;
        }
        case OPT_WINDOW:
            if (nwin == MAXWIN) {
                ret = cli_usage_error(&st, NULL, "more than %d --window groups", MAXWIN);
                goto out;
            }
            win[nwin].buf = strdup(optarg);
            if (!win[nwin].buf || parse_window(win[nwin].buf, &win[nwin].spec) < 0) {
                free(win[nwin].buf);
                ret = cli_usage_error(&st, NULL, "%s", lumx_errmsg());
                goto out;
            }
            nwin++;
            break;
        case 'o': outp = optarg; break;
        case OPT_TO: fmt = optarg; break;
        case OPT_SAMPLES:
            if (lumx_parse_u64(optarg, &u) < 0 || !u || u > (UINT64_C(1) << 34)) {
                ret = cli_usage_error(&st, usage_trace, "--samples: expected 1..2^34");
                goto out;
            }
            to.samples = u;
            break;
        case OPT_BATCHES:
            if (lumx_parse_u64(optarg, &u) < 0 || u < 2 || u > 4096) {
                ret = cli_usage_error(&st, usage_trace, "--batches: expected 2..4096");
                goto out;
            }
            to.batches = (unsigned)u;
            break;
        case OPT_TIME:
            if (lumx_parse_double(optarg, &d) < 0 || !(d > 0) || d > 1e7) {
                ret = cli_usage_error(&st, usage_trace, "--time: expected seconds > 0");
                goto out;
            }
            to.time_limit = d;
            break;
        case OPT_TARGET:
            if (lumx_parse_double(optarg, &d) < 0 || !(d > 0) || d >= 1) {
                ret = cli_usage_error(&st, usage_trace, "--target-error: expected 0 < E < 1");
                goto out;
            }
            to.target_error = d;
            break;
        case OPT_SEED:
            if (lumx_parse_u64(optarg, &u) < 0) {
                ret = cli_usage_error(&st, usage_trace, "--seed: expected an integer");
                goto out;
            }
            to.seed = u;
            break;
        case OPT_BOUNCES:
            if (lumx_parse_int(optarg, &i) < 0 || i < 0 || i > 1000) {
                ret = cli_usage_error(&st, usage_trace, "--bounces: expected 0..1000");
                goto out;
            }
            to.bounces = i;
            break;
        case OPT_NONEE: to.nee = 0; break;
        case OPT_SPLIT:
            if (lumx_parse_int(optarg, &i) < 0 || i < 1 || i > 65536) {
                ret = cli_usage_error(&st, usage_trace, "--split: expected 1..65536");
                goto out;
            }
            to.split = i;
            break;
        case OPT_MF:
            if (lumx_parse_int(optarg, &i) < 0 || i < 1 || i > 64) {
                ret = cli_usage_error(&st, usage_trace, "--mf: expected 1..64");
                goto out;
            }
            to.mf = i;
            break;
        case OPT_KSAMP:
            if (!strcmp(optarg, "uniform"))
                to.ksamp = LUMX_KSAMP_UNIFORM;
            else if (!strcmp(optarg, "cosine"))
                to.ksamp = LUMX_KSAMP_COSINE;
            else {
                ret = cli_usage_error(&st, usage_trace, "--klems-sampling: uniform or cosine");
                goto out;
            }
            break;
        case OPT_HELP: usage_trace(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_trace, "bad option"); goto out;
        }
    }
    if (!mode || !nwin || !outp || optind >= argc) {
        ret = cli_usage_error(&st, usage_trace, "expected a mode (--daylight, --sensors, --view), --window, -o OUT and scene files");
        goto out;
    }
    if (nwin > 1 && !strstr(outp, "%s")) {
        ret = cli_usage_error(&st, NULL, "-o %s: several window groups need %%s in the name", outp);
        goto out;
    }
    lumx_format f = LUMX_FMT_AUTO;
    if (fmt && lumx_format_parse(fmt, &f) < 0) {
        ret = cli_usage_error(&st, usage_trace, "%s", lumx_errmsg());
        goto out;
    }
    for (size_t k = 0; k < nwin; k++)
        specs[k] = win[k].spec;
    int rc = lumx_scene_new(&sc);
    for (int k = optind; k < argc && rc == 0; k++)
        rc = lumx_scene_load(sc, argv[k], &st.opts);
    if (rc == 0 && mode == OPT_SENSORS)
        rc = lumx_points_read(sensors, &pts, &npts, &st.opts);
    view_ud vu;
    char vtext[1024] = "";
    if (rc == 0 && mode == OPT_VIEW) {
        lumx_view_init(&vu.v);
        if (view[0] == '-')
            rc = lumx_view_parse(&vu.v, view, 1, "--view");
        else
            rc = lumx_view_load(&vu.v, view, NULL, NULL, NULL);
        double asp = 1;
        if (rc >= 0)
            rc = lumx_view_setup(&vu.v);
        if (rc >= 0)
            rc = lumx_view_resolution(&vu.v, &asp, &resw, &resh);
        if (rc >= 0) {
            rc = 0;
            vu.w = resw;
            vu.h = resh;
            lumx_view_format(&vu.v, vtext, sizeof vtext);
        }
    }
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    pg.on = st.progress || (!st.quiet && isatty(2));
    to.progress = on_progress;
    to.progress_ud = &pg;
    if (cli_mpi_wanted(resume)) {
        cli_strip_resume(&st);
        const char *ins[66];
        size_t nin = 0;
        for (int k = optind; k < argc && nin < 64; k++)
            ins[nin++] = argv[k];
        if (sensors)
            ins[nin++] = sensors;
        if ((ret = cli_mpi_trace_begin(&st, outp, (char **)ins, nin, resume, &to, &dist, &mh)) !=
            0)
            goto out;
        if (mh)
            to.dist = &dist;
    }
    if (mode == OPT_DAYLIGHT)
        rc = lumx_trace_daylight(&res, sc, specs, nwin, &to, &st.opts);
    else if (mode == OPT_SENSORS)
        rc = lumx_trace_sensors(&res, sc, pts, npts, specs, nwin, &to, &st.opts);
    else
        rc = lumx_trace_pixels(&res, sc, resw, resh, vtext, view_ray, &vu, specs, nwin, &to,
                               &st.opts);
    if (pg.on)
        fprintf(stderr, "\r\033[K");
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    /* under MPI every rank has the matrices; rank 0 writes them */
    for (size_t g = 0; g < lumx_trace_ngroups(res) && ret == 0 && cli_mpi_rank0(); g++) {
        char name[4096];
        if (out_name(name, sizeof name, outp, lumx_trace_group_name(res, g)) < 0) {
            ret = cli_usage_error(&st, NULL, "-o: name too long");
            break;
        }
        lumx_format ff = f;
        if (ff == LUMX_FMT_AUTO) {
            ff = lumx_format_from_name(name);
            if (ff == LUMX_FMT_AUTO)
                ff = LUMX_FMT_LMX;
        }
        lumx_source *src;
        if ((rc = lumx_trace_source(&src, res, g)) < 0) {
            ret = cli_fail(&st, rc);
            break;
        }
        lumx_header oh;
        if ((ret = cli_output_header(&st, lumx_source_header(src), &oh)) == 0) {
            lumx_stream *os;
            if ((ret = cli_open_output(&st, name, ff != LUMX_FMT_RAD_ASCII, &os)) == 0)
                ret = cli_finish_output(&st, os, lumx_write(src, os, &oh, ff, &st.opts));
            lumx_header_free(&oh);
        }
        lumx_source_free(src);
    }
    if (mh) {
        cli_mpi_trace_end(&st, mh, ret == 0, 0);
        mh = NULL;
    }
    if (ret == 0 && !st.quiet && cli_mpi_rank0())
        report(res, mode == OPT_SENSORS);
out:
    if (mh)
        cli_mpi_trace_end(&st, mh, 0, 0);
    for (size_t k = 0; k < nwin; k++)
        free(win[k].buf);
    lumx_trace_free(res);
    lumx_scene_free(sc);
    free(pts);
    cli_done(&st);
    return ret;
}
