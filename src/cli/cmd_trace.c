/* SPDX-License-Identifier: MIT */
/* lumx trace: D and V matrices from a Radiance scene with the bundled tracer. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "lumx/lumx_trace.h"

#define MAXWIN 256

enum { MODE_DAYLIGHT = 1, MODE_SENSORS, MODE_VIEW };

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
        return lumx_fail(LUMX_EARG, "no pattern");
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
                return lumx_fail(LUMX_EARG, "basis=%s: expected kf, kh or kq", b);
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
            return lumx_fail(LUMX_EARG, "unknown field \"%s\" (name=, up=, basis=)", tok);
        }
    }
    return 0;
bad:
    return lumx_fail(LUMX_EARG, "%s: expected up=X|Y|Z (optionally signed) or x,y,z", tok);
}

typedef struct trace_args {
    lumx_trace_opts to;
    int daylight, resume, sky, mf_seen;
    const char *sensors, *view, *outp, *fmt, *suns;
    uint32_t res[2];
    win_arg win[MAXWIN];
    size_t nwin;
} trace_args;

static int parse_res(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    uint32_t *res = m;
    return cli_dims2_parse(s, 16384, &res[0], &res[1]);
}

/* One more window group (the option may repeat). */
static int add_window(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    trace_args *a = m;
    if (a->nwin == MAXWIN)
        return lumx_fail(LUMX_EARG, "more than %d groups", MAXWIN);
    char *buf = cli_strdup(s);
    if (!buf)
        return LUMX_ENOMEM;
    int rc = parse_window(buf, &a->win[a->nwin].spec);
    if (rc < 0) {
        free(buf);
        return rc;
    }
    a->win[a->nwin++].buf = buf;
    return 0;
}

static const cli_opt trace_opts[] = {
    CLI_COL(21),
    {"daylight", 0, CLI_FLAG, CLI_AT(trace_args, daylight), NULL,
     "D: rows Klems bins of the window group, columns sky\n"
     "patches MF:n with the ground first (genklemsamp|rcontrib)"},
    {"sensors", 0, CLI_STR, CLI_AT(trace_args, sensors), "FILE",
     "V: rows sensors (x y z dx dy dz per line), columns Klems\n"
     "bins; irradiance per unit window radiance (rcontrib -I+)"},
    {"view", 0, CLI_STR, CLI_AT(trace_args, view), "VIEW",
     "V: rows pixels of a view (a .vf file or options such as\n"
     "\"-vf room.vf -vh 60\"), scanlines top to bottom; radiance\n"
     "per unit window radiance, averaged over each pixel"},
    {"suns", 0, CLI_STR, CLI_AT(trace_args, suns), "SUNS",
     "with --sensors: C_ds, direct sun only: rows sensors,\n"
     "columns the suns of SUNS (lumx sky --suns); irradiance\n"
     "per unit sun radiance through glass and trans, shadowed\n"
     "by everything else; no --window; --samples = directions\n"
     "over each sun disc [64]"},
    {"sky", 0, CLI_INT, CLI_AT(trace_args, sky), "MF",
     "with --sensors or --view: two-phase daylight coefficients\n"
     "DC, columns the sky patches of MF:N (ground first)\n"
     "through the glazing as modelled; the --window polygons\n"
     "are the portals (glass, trans, or void for an opening)",
     .lo = 1, .hi = 64, .expect = "a Reinhart subdivision 1..64"},
    {"res", 0, CLI_CALL, CLI_AT(trace_args, res), "WxH",
     "image size for --view [512x512, reduced to the view's\naspect as vwrays -x -y does]",
     .parse = parse_res, .expect = "WxH (1..16384)"},
    CLI_LINE(""),
    CLI_LINE("Windows:"),
    {"window", 0, CLI_CALL, CLI_WHOLE(trace_args), "SPEC",
     "PATTERNS[:name=N][:up=X|Y|Z|x,y,z][:basis=kf|kh|kq];\n"
     "polygons whose modifier or name matches a comma-separated\n"
     "shell pattern; the normal (area-weighted) must point into\n"
     "the room; up and basis default to the polygons'\n"
     "#@rfluxmtx u= h= directive, else +Z (+Y if |Nz| >= 0.7)\n"
     "and Klems full.  Repeat for several groups (V: one run).",
     .parse = add_window},
    {"output", 'o', CLI_STR, CLI_AT(trace_args, outp), "OUT",
     "output; with several groups it must contain %s\n"
     "(replaced by the group name), e.g. -o v_%s.lmx",
     .label = "-o OUT"},
    {"to", 0, CLI_STR, CLI_AT(trace_args, fmt), "FMT",
     "lmx, ascii, float, double [from OUT's extension]"},
    CLI_LINE(""),
    CLI_LINE("Sampling:"),
    {"samples", 0, CLI_UINT, CLI_AT(trace_args, to.samples), "N",
     "per row, rounded up to batches x 2^k [D 1024, V 16384,\npixels 256]", .lo = 1,
     .hi = 17179869184.0, .expect = "1..2^34"},
    {"batches", 0, CLI_UINT, CLI_AT(trace_args, to.batches), "N",
     "independent batches for the error estimate [16]", .lo = 2, .hi = 4096,
     .expect = "2..4096"},
    {"time", 0, CLI_DOUBLE, CLI_AT(trace_args, to.time_limit), "SECONDS",
     "repeat rounds of batches until the time is used", .lo = 0, .hi = 1e7, .flags = CLI_GT,
     .expect = "seconds > 0"},
    {"target-error", 0, CLI_DOUBLE, CLI_AT(trace_args, to.target_error), "E",
     "repeat rounds until every row's relative standard error\n"
     "of its sum is <= E (floored at 1% of the brightest row)",
     .lo = 0, .hi = 1, .flags = CLI_GT | CLI_LT, .expect = "0 < E < 1"},
    {"seed", 0, CLI_UINT, CLI_AT(trace_args, to.seed), "N",
     "[1]; same seed, same output for any --threads", .expect = "an integer"},
    {"resume", 0, CLI_FLAG, CLI_AT(trace_args, resume), NULL,
     "(MPI) reuse the rows an interrupted run kept beside -o,\n"
     "trace only the missing ones (see lumx-mpi(7))"},
    {"bounces", 0, CLI_INT, CLI_AT(trace_args, to.bounces), "N",
     "diffuse bounces, as Radiance -ab [D 1, V 12]", .lo = 0, .hi = 1000, .expect = "0..1000"},
    {"direct", 0, CLI_FLAG, CLI_AT(trace_args, to.direct), NULL,
     "direct light only, the five-phase V_d and D_d: D the\n"
     "sky seen straight from the window, V the window seen\n"
     "straight from a sensor or from the surface a pixel sees;\n"
     "all else black but glass and specular trans (a black\nroom)"},
    {"no-nee", 0, CLI_SET, CLI_AT(trace_args, to.nee), NULL,
     "V: blind hemisphere sampling (as rcontrib), no window\nsampling; for comparisons",
     .ival = 0},
    {"split", 0, CLI_INT, CLI_AT(trace_args, to.split), "N",
     "D: rays per diffuse hit at the first bounce [32]", .lo = 1, .hi = 65536,
     .expect = "1..65536"},
    {"mf", 0, CLI_INT, CLI_AT(trace_args, to.mf), "N", "D: Reinhart sky subdivision [1]",
     CLI_SEEN(trace_args, mf_seen), .lo = 1,
     .hi = 64, .expect = "1..64"},
    {"klems-sampling", 0, CLI_ENUM, CLI_AT(trace_args, to.ksamp), "M",
     "D: uniform (theta uniform, genklemsamp) or cosine\n"
     "(projected solid angle, rfluxmtx) [uniform]",
     .names = (const cli_name[]){{"uniform", LUMX_KSAMP_UNIFORM},
                                 {"cosine", LUMX_KSAMP_COSINE},
                                 {NULL, 0}}},
    {0}};

void usage_trace(FILE *f)
{
    fputs("Usage: lumx trace MODE --window SPEC [options] -o OUT SCENE...\n"
          "       lumx trace --sensors FILE --suns SUNS [--samples N] -o OUT SCENE...\n\n"
          "Trace a Radiance scene (polygon ring sphere cylinder cone and their inverses;\n"
          "plastic metal trans glass glow light source alias; !genbox and !xform lines\n"
          "are interpreted, nothing is executed) into matrices with a Monte Carlo error\n"
          "estimate (printed, and stored in the header as meta.trace.*).\n\n"
          "MODE (one of):\n",
          f);
    cli_help(f, trace_opts);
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

/* The view of --view (a .vf file or options) at the size of --res, reduced
 * to the view's aspect (said, unless -q), as text for the header. */
static int setup_view(cli_state *st, const char *view, const uint32_t res[2], view_ud *vu,
                      char *vtext, size_t n)
{
    uint32_t w = res[0], h = res[1];
    lumx_view_init(&vu->v);
    vu->w = w;
    vu->h = h;
    int rc = view[0] == '-' ? lumx_view_parse(&vu->v, view, 1, "--view")
                            : lumx_view_load(&vu->v, view, NULL, NULL, NULL);
    double asp = 1;
    if (rc >= 0)
        rc = lumx_view_setup(&vu->v);
    if (rc >= 0)
        rc = lumx_view_resolution(&vu->v, &asp, &w, &h);
    if (rc < 0)
        return rc;
    if ((w != res[0] || h != res[1]) && !st->quiet)
        cli_error(st, "--res %ux%u gives %ux%u pixels: the view's aspect (height/width "
                      "%.4g) with square pixels, as vwrays -x -y does",
                  res[0], res[1], w, h, lumx_view_aspect(&vu->v));
    vu->w = w;
    vu->h = h;
    lumx_view_format(&vu->v, vtext, n);
    return 0;
}

/* lumx trace --sensors F --suns SUNS (or --view V): the direct sun coefficients. */
static int trace_suns(cli_state *st, const trace_args *a, lumx_format f)
{
    lumx_scene *sc = NULL;
    lumx_source *sun = NULL, *src = NULL;
    double *pts = NULL;
    uint64_t npts = 0;
    lumx_trace_sun_stats ts;
    if (a->to.samples > 65536)
        return cli_usage_error(st, usage_trace, "--samples: with --suns at most 65536 a sun");
    int rc = lumx_scene_new(&sc);
    for (int k = 0; k < st->nops && rc == 0; k++)
        rc = lumx_scene_load(sc, st->ops[k], &st->opts);
    view_ud vu;
    char vtext[1024] = "";
    if (rc == 0 && a->sensors)
        rc = lumx_points_read(a->sensors, &pts, &npts, &st->opts);
    else if (rc == 0)
        rc = setup_view(st, a->view, a->res, &vu, vtext, sizeof vtext);
    int ret = 0;
    if (rc == 0 && (ret = cli_open_input(st, a->suns, &sun)) != 0)
        goto out;
    unsigned disc = a->to.samples ? (unsigned)a->to.samples : 64;
    if (rc == 0) {
        const lumx_axis *suns = &lumx_source_header(sun)->rows;
        rc = a->sensors ? lumx_trace_suns(&src, &ts, sc, pts, npts, suns, disc, &st->opts)
                        : lumx_trace_suns_pixels(&src, &ts, sc, vu.w, vu.h, vtext, view_ray, &vu,
                                                 suns, disc, &st->opts);
        if (rc == LUMX_EARG) {
            char why[512];
            snprintf(why, sizeof why, "%s", lumx_errmsg());
            rc = lumx_fail(LUMX_EFORMAT, "%s: %s", a->suns, why);
        }
    }
    if (rc < 0) {
        ret = cli_fail(st, rc);
        goto out;
    }
    if (f == LUMX_FMT_AUTO && (f = lumx_format_from_name(a->outp)) == LUMX_FMT_AUTO)
        f = LUMX_FMT_LMX;
    ret = cli_emit(st, src, a->outp, f);
    if (ret == 0 && !st->quiet)
        fprintf(stderr,
                "lumx trace: suns: %llu %s x %llu suns, %u directions a disc, %.2f s, "
                "%.3g rays; %llu %s-suns lit, %llu of them in a penumbra\n",
                (unsigned long long)ts.rows, a->sensors ? "sensors" : "pixels",
                (unsigned long long)ts.cols, ts.disc, ts.seconds,
                (double)ts.rays, (unsigned long long)ts.lit, a->sensors ? "sensor" : "pixel",
                (unsigned long long)ts.partial);
out:
    lumx_source_free(sun);
    lumx_scene_free(sc);
    free(pts);
    return ret;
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
    cli_state st;
    trace_args a = {.res = {512, 512}};
    lumx_trace_opts_init(&a.to);
    int ret = cli_start(&st, "trace", trace_opts, &a, usage_trace, argc, argv);
    void *mh = NULL; /* distributed tracing (MPI ranks or --resume) */
    lumx_scene *sc = NULL;
    lumx_trace_result *res = NULL;
    double *pts = NULL;
    if (ret || st.done)
        goto out;
    lumx_trace_opts to = a.to;
    int resume = a.resume;
    lumx_trace_dist dist;
    const char *sensors = a.sensors, *outp = a.outp, *fmt = a.fmt, *view = a.view;
    uint32_t resw = a.res[0], resh = a.res[1];
    size_t nwin = a.nwin;
    lumx_window_spec specs[MAXWIN];
    uint64_t npts = 0;
    if (a.daylight + !!sensors + !!view > 1) {
        ret = cli_usage_error(&st, usage_trace, "give one of --daylight, --sensors, --view");
        goto out;
    }
    int mode = a.daylight ? MODE_DAYLIGHT : sensors ? MODE_SENSORS : view ? MODE_VIEW : 0;
    if (a.sky) {
        if ((!sensors && !view) || a.suns) {
            ret = cli_usage_error(&st, usage_trace, "--sky takes --sensors or --view (and no --suns)");
            goto out;
        }
        if (a.mf_seen && a.to.mf != a.sky) {
            ret = cli_usage_error(&st, usage_trace, "--sky %d and --mf %d: give one", a.sky,
                                  a.to.mf);
            goto out;
        }
        to.sky = 1;
        to.mf = a.sky;
    }
    if (a.to.direct && (a.to.bounces >= 0 || a.suns)) {
        ret = cli_usage_error(&st, usage_trace, "--direct sets the bounces (D 0, V 1) and "
                                                "takes no --bounces or --suns (direct already)");
        goto out;
    }
    if (a.suns) {
        if ((mode != MODE_SENSORS && mode != MODE_VIEW) || nwin || !outp || st.nops < 1 ||
            resume || cli_mpi_wanted(0)) {
            ret = cli_usage_error(&st, usage_trace, "--suns takes --sensors or --view, -o OUT "
                                                    "and scene files, no --window (and no MPI)");
            goto out;
        }
        lumx_format f = LUMX_FMT_AUTO;
        if (fmt && lumx_format_parse(fmt, &f) < 0) {
            ret = cli_usage_error(&st, usage_trace, "%s", lumx_errmsg());
            goto out;
        }
        ret = trace_suns(&st, &a, f);
        goto out;
    }
    if (!mode || !nwin || !outp || st.nops < 1) {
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
        specs[k] = a.win[k].spec;
    int rc = lumx_scene_new(&sc);
    for (int k = 0; k < st.nops && rc == 0; k++)
        rc = lumx_scene_load(sc, st.ops[k], &st.opts);
    if (rc == 0 && mode == MODE_SENSORS)
        rc = lumx_points_read(sensors, &pts, &npts, &st.opts);
    view_ud vu;
    char vtext[1024] = "";
    if (rc == 0 && mode == MODE_VIEW && (rc = setup_view(&st, view, a.res, &vu, vtext,
                                                         sizeof vtext)) == 0) {
        resw = vu.w;
        resh = vu.h;
    }
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    to.progress = cli_progress;
    to.progress_ud = &st;
    if (cli_mpi_wanted(resume)) {
        cli_strip_resume(&st);
        const char *ins[66];
        size_t nin = 0;
        for (int k = 0; k < st.nops && nin < 64; k++)
            ins[nin++] = st.ops[k];
        if (sensors)
            ins[nin++] = sensors;
        if ((ret = cli_mpi_trace_begin(&st, outp, (char **)ins, nin, resume, &to, &dist, &mh)) !=
            0)
            goto out;
        if (mh)
            to.dist = &dist;
    }
    if (mode == MODE_DAYLIGHT)
        rc = lumx_trace_daylight(&res, sc, specs, nwin, &to, &st.opts);
    else if (mode == MODE_SENSORS)
        rc = lumx_trace_sensors(&res, sc, pts, npts, specs, nwin, &to, &st.opts);
    else
        rc = lumx_trace_pixels(&res, sc, resw, resh, vtext, view_ray, &vu, specs, nwin, &to,
                               &st.opts);
    cli_progress_end(rc == 0);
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
        ret = cli_emit(&st, src, name, ff);
    }
    if (mh) {
        cli_mpi_trace_end(&st, mh, ret == 0, 0);
        mh = NULL;
    }
    if (ret == 0 && !st.quiet && cli_mpi_rank0())
        report(res, mode == MODE_SENSORS);
out:
    if (mh)
        cli_mpi_trace_end(&st, mh, 0, 0);
    for (size_t k = 0; k < a.nwin; k++)
        free(a.win[k].buf);
    lumx_trace_free(res);
    lumx_scene_free(sc);
    free(pts);
    cli_done(&st);
    return ret;
}
