/* SPDX-License-Identifier: MIT */
/* lumx metrics: annual daylight metrics of an illuminance matrix. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "lumx/lumx_image.h"
#include "lumx/lumx_ops.h"

typedef struct metrics_args {
    lumx_metrics_opts mo;
    const char *outp, *occf, *directf, *weightf, *heatmap, *sunsf, *plan, *report, *rpic;
    int csv, plan_metric;
    double hmax;
} metrics_args;

static int parse_occupied(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    lumx_metrics_opts *mo = m;
    return cli_hours_parse(s, &mo->occ_h0, &mo->occ_h1);
}

/* LO,HI[,SPLIT]: without SPLIT, the default one if it lies in the band, else
 * the geometric mean. */
static int parse_udi(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    lumx_metrics_opts *mo = m;
    double lo, hi, split = mo->udi_split;
    int n = 0, k = sscanf(s, "%lf,%lf%n,%lf%n", &lo, &hi, &n, &split, &n);
    if (k < 2 || s[n] || !(lo > 0) || !(hi > lo) || (k == 3 && !(split > lo && split < hi)))
        return LUMX_EARG;
    if (k == 2 && !(split > lo && split < hi))
        split = sqrt(lo * hi);
    mo->udi_lo = lo;
    mo->udi_hi = hi;
    mo->udi_split = split;
    return 0;
}

static int parse_ase(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    lumx_metrics_opts *mo = m;
    double lux, hours;
    int n = 0;
    if (sscanf(s, "%lf,%lf%n", &lux, &hours, &n) != 2 || s[n] || !(lux > 0) || hours < 0)
        return LUMX_EARG;
    mo->ase_lux = lux;
    mo->ase_hours = hours;
    return 0;
}

/* --suns CDS,SUNS: the direct-sun irradiance C_ds . S_sun (the axes must
 * chain: the same suns). */
static int direct_sun(cli_state *st, const char *arg, lumx_source **out)
{
    const char *comma = strchr(arg, ','); /* checked by the caller */
    char *cds = cli_strdup(arg);
    if (!cds)
        return cli_fail(st, LUMX_ENOMEM);
    cds[comma - arg] = 0;
    lumx_source *ops[2] = {NULL, NULL};
    int ret = cli_open_input(st, cds, &ops[0]);
    if (ret == 0 && (ret = cli_open_input(st, comma + 1, &ops[1])) != 0) {
        lumx_source_free(ops[0]);
        ops[0] = NULL;
    }
    free(cds);
    if (ret)
        return ret;
    int rc = lumx_sun_product_new(out, ops[0], ops[1], &st->opts);
    return rc < 0 ? cli_fail(st, rc) : 0;
}

static const cli_opt metrics_opts[] = {
    CLI_COL(23),
    {"occupied", 0, CLI_CALL, CLI_AT(metrics_args, mo), "H0-H1", "occupied hours of the day [8-18]",
     .parse = parse_occupied, .expect = "H0-H1 within 0-24"},
    {"occupancy", 0, CLI_STR, CLI_AT(metrics_args, occf), "FILE",
     "also a 0/1 per time step (a 1 x N or N x 1 matrix)"},
    {"threshold", 0, CLI_DOUBLE, CLI_AT(metrics_args, mo.da), "LUX", "DA and cDA threshold [300]",
     .lo = 0, .hi = HUGE_VAL, .flags = CLI_GT, .expect = "a positive illuminance"},
    {"udi", 0, CLI_CALL, CLI_AT(metrics_args, mo), "LO,HI[,SPLIT]",
     "UDI band and split [100,3000,300]", .parse = parse_udi,
     .expect = "LO,HI[,SPLIT] with LO < SPLIT < HI"},
    {"sda", 0, CLI_DOUBLE, CLI_AT(metrics_args, mo.sda_frac), "FRACTION",
     "sDA: DA needed at a sensor [0.5]", .lo = 0, .hi = 1, .expect = "a fraction 0..1"},
    {"ase", 0, CLI_CALL, CLI_AT(metrics_args, mo), "LUX,HOURS", "ASE [1000,250]",
     .parse = parse_ase, .expect = "LUX,HOURS"},
    {"direct", 0, CLI_STR, CLI_AT(metrics_args, directf), "FILE",
     "direct-sun-only illuminance (or RGB irradiance), for ASE"},
    {"suns", 0, CLI_STR, CLI_AT(metrics_args, sunsf), "CDS,SUNS",
     "for ASE: the direct sun is C_ds . S_sun, the sun\n"
     "coefficients of lumx trace --suns times the sun matrix of\n"
     "lumx sky --suns (instead of --direct)"},
    {"weights", 0, CLI_STR, CLI_AT(metrics_args, weightf), "FILE",
     "area per sensor (N x 1 matrix) for sDA and ASE"},
    {"strict", 0, CLI_FLAG, CLI_AT(metrics_args, mo.strict), NULL,
     "thresholds with > instead of >="},
    {"absent", 0, CLI_ENUM, CLI_AT(metrics_args, mo.skip_absent), "zero|skip",
     "occupied steps of the time axis that the input does\n"
     "not hold (a daylight-only sky, lumx sky -u or slice\n"
     "--daylight): count them as 0 lux, or leave them out\n"
     "(a deliberate slice, e.g. --months) [zero]",
     .names = (const cli_name[]){{"zero", 0}, {"skip", 1}, {NULL, 0}}},
    {"csv", 0, CLI_FLAG, CLI_AT(metrics_args, csv), NULL, "a comma-separated table"},
    {"output", 'o', CLI_STR, CLI_AT(metrics_args, outp), "FILE", "the table [- = stdout]",
     .label = "-o FILE"},
    {"heatmap", 0, CLI_STR, CLI_AT(metrics_args, heatmap), "FILE",
     "the grid's mean illuminance, day of year x hour of day,\n"
     "in false colour with a colour bar in lux (.png, .svg\nor .pdf)"},
    {"heatmap-sensor", 0, CLI_INT, CLI_AT(metrics_args, mo.keep_row), "N",
     "the heat map (also the report's) of sensor N, the\nmatrix's row N from 0, instead of the "
     "grid's mean", .lo = 0, .hi = 1e15, .expect = "a sensor's row number (0, 1, ...)"},
    {"heatmap-max", 0, CLI_DOUBLE, CLI_AT(metrics_args, hmax), "LUX",
     "top of the heat map's scale [a round value above the\n99th percentile]", .lo = 0,
     .hi = HUGE_VAL, .flags = CLI_GT, .expect = "a positive illuminance"},
    {"plan", 0, CLI_STR, CLI_AT(metrics_args, plan), "FILE",
     "the sensors seen from above (their positions in the\nrows' sensor axis), each coloured "
     "by --plan-metric\n(.png, .svg or .pdf)"},
    {"plan-metric", 0, CLI_ENUM, CLI_AT(metrics_args, plan_metric), "da|udi-a|mean",
     "what the plan shows: DA or UDI-a in % of the occupied\nsteps, or the mean illuminance [da]",
     .names = (const cli_name[]){{"da", 0}, {"udi-a", 1}, {"mean", 2}, {NULL, 0}}},
    {"report", 0, CLI_STR, CLI_AT(metrics_args, report), "DIR",
     "a one-page summary: DIR/index.html with the table, the\nplan (as --plan-metric), the heat "
     "map and the picture\nof --report-picture, each an SVG or PNG file beside it"},
    {"report-picture", 0, CLI_STR, CLI_AT(metrics_args, rpic), "FILE",
     "a picture (.png or .svg) for the report, copied into DIR"},
    {0}};

void usage_metrics(FILE *f)
{
    fputs("Usage: lumx metrics [options] ILLUMINANCE\n\n"
          "Annual daylight metrics of an illuminance matrix (sensors x time steps,\n"
          "in lux; an RGB irradiance matrix, what timestep makes with a sensor V, is\n"
          "turned into lux with 179 lm/W and Radiance's exact weights).  Over the\n"
          "occupied steps (hour of day of each step in [H0, H1), local standard time;\n"
          "the columns need a time axis, or 8760 of them for an hourly year):\n"
          "  DA     fraction of steps with E >= threshold (daylight autonomy)\n"
          "  cDA    the same, with partial credit E/threshold below it\n"
          "  UDI    fractions below LO (fell short), LO..SPLIT (UDI-s), SPLIT..HI\n"
          "         (UDI-a), above HI (exceeded)  [Nabil & Mardaljevic, 100-3000 lux]\n"
          "  sDA    fraction of sensors (area-weighted) with DA >= 50 % [IES LM-83]\n"
          "  ASE    fraction of sensors with more than 250 h of direct sun >= 1000 lux\n"
          "         [LM-83]; needs the direct-sun-only illuminance: --direct, or\n"
          "         --suns C_ds,S_sun to form it here\n"
          "Which matrix feeds which metric: ILLUMINANCE (V.T.D.S, DC.S or the\n"
          "five-phase total: all light, the sun smeared or not) gives DA, cDA, UDI,\n"
          "sDA; ASE counts only the sun at sun resolution, C_ds.S_sun (LM-83 asks\n"
          "for it without operable shades: trace C_ds through the bare glazing).\n\n"
          "Options:\n",
          f);
    cli_help(f, metrics_opts);
}

/* Read a small vector (1 x N or N x 1) as doubles. */
static int read_vector(cli_state *st, const char *path, uint64_t want, double **out)
{
    lumx_source *s;
    int ret = cli_open_input(st, path, &s);
    if (ret)
        return ret;
    const lumx_header *h = lumx_source_header(s);
    int rc = 0;
    if (h->ncomp != 1 || (h->nrows != 1 && h->ncols != 1) ||
        (h->nrows == LUMX_UNKNOWN ? 0 : h->nrows) * h->ncols != want)
        rc = lumx_fail(LUMX_EDIM, "%s: expected 1 x %llu (or %llu x 1) with one component",
                       path, (unsigned long long)want, (unsigned long long)want);
    if (rc == 0)
        rc = lumx_source_slurp(s, LUMX_F64, &st->opts, (void **)out);
    lumx_source_free(s);
    return rc < 0 ? cli_fail(st, rc) : 0;
}

/* What the heat map shows, for its title and the report's text: the grid's
 * mean, or the sensor kept (with its position when the rows have them). */
static void heatmap_what(char *buf, size_t len, const lumx_metrics *m, const lumx_header *h,
                         int64_t sensor)
{
    if (sensor < 0) {
        snprintf(buf, len, "Mean illuminance of the grid (%llu sensor%s)",
                 (unsigned long long)m->nsensors, m->nsensors == 1 ? "" : "s");
    } else if (h->rows.kind == LUMX_AXIS_SENSOR && (uint64_t)sensor < h->rows.npoints) {
        const double *p = h->rows.points + 6 * sensor;
        snprintf(buf, len, "Illuminance at sensor %lld (%g, %g, %g)", (long long)sensor, p[0],
                 p[1], p[2]);
    } else {
        snprintf(buf, len, "Illuminance at sensor %lld", (long long)sensor);
    }
}

static int heatmap(cli_state *st, const char *path, const lumx_metrics *m, const lumx_axis *ax,
                   uint64_t n, double top, const lumx_header *h, int64_t sensor)
{
    const double *value = sensor >= 0 ? m->kept : m->grid_mean;
    /* days across, steps of the day up */
    double step = ax->kind == LUMX_AXIS_TIME && !ax->times && ax->step > 0 ? ax->step : 60;
    uint32_t per_day = (uint32_t)CLI_MAX(1, lround(1440.0 / step));
    uint32_t days = 366;
    double *cell = cli_calloc((size_t)days * per_day, sizeof *cell);
    if (!cell)
        return cli_fail(st, LUMX_ENOMEM);
    for (size_t i = 0; i < (size_t)days * per_day; i++)
        cell[i] = NAN; /* a step the input does not hold: grey */
    uint32_t maxday = 0;
    for (uint64_t c = 0; c < n; c++) {
        double t = ax->kind == LUMX_AXIS_TIME ? lumx_axis_time(ax, c) : 30 + 60.0 * (double)c;
        if (!isfinite(t) || t < 0)
            continue;
        uint32_t d = (uint32_t)(t / 1440), k = (uint32_t)(fmod(t, 1440) / step);
        if (d >= days || k >= per_day)
            continue;
        cell[(size_t)k * days + d] = value[c];
        if (d + 1 > maxday)
            maxday = d + 1;
    }
    int year = ax->kind == LUMX_AXIS_TIME ? ax->year : 0;
    uint32_t ndays = lumx_is_leap(year) ? 366 : 365;
    if (maxday > ndays)
        ndays = maxday;
    if (ndays < days) /* the rows of `cell` are `days` long: pack them to ndays */
        for (uint32_t k = 0; k < per_day; k++)
            memmove(cell + (size_t)k * ndays, cell + (size_t)k * days, ndays * sizeof *cell);
    char what[160], title[240];
    heatmap_what(what, sizeof what, m, h, sensor);
    snprintf(title, sizeof title, "%s by day and hour, local standard time", what);
    lumx_png_opts po = {.scale = top, .label = "lux", .title = title,
                        .format = lumx_image_format_from_name(path)};
    lumx_stream *os;
    int ret = cli_open_output(st, path, 0, &os);
    if (ret == 0)
        ret = cli_finish_output(st, os,
                                lumx_heatmap_write(os, cell, ndays, per_day, year, &po, &st->opts));
    free(cell);
    return ret;
}

/* The plan of the sensors coloured by one metric. */
static int plan(cli_state *st, const char *path, const lumx_metrics *m, const lumx_header *h,
                const lumx_metrics_opts *mo, int metric)
{
    if (h->rows.kind != LUMX_AXIS_SENSOR || h->rows.npoints < m->nsensors)
        return cli_fail(st, lumx_fail(LUMX_EDIM, "%s: --plan: the rows are not sensors with "
                                                 "positions (a sensor axis, as lumx trace writes)",
                                      st->ops[0]));
    double *xy = cli_calloc((size_t)m->nsensors * 2, sizeof *xy);
    double *v = cli_calloc((size_t)m->nsensors, sizeof *v);
    int ret = 0;
    if (!xy || !v)
        ret = cli_fail(st, LUMX_ENOMEM);
    for (uint64_t q = 0; !ret && q < m->nsensors; q++) {
        xy[2 * q] = h->rows.points[6 * q];
        xy[2 * q + 1] = h->rows.points[6 * q + 1];
        const lumx_metrics_row *r = &m->row[q];
        v[q] = metric == 0 ? 100 * r->da : metric == 1 ? 100 * r->udi_a : r->mean;
    }
    char title[160];
    if (metric == 0)
        snprintf(title, sizeof title, "Daylight autonomy DA%g: %% of occupied hours at %g lux or more",
                 mo->da, mo->da);
    else if (metric == 1)
        snprintf(title, sizeof title, "Useful daylight UDI-a: %% of occupied hours in %g-%g lux",
                 mo->udi_split, mo->udi_hi);
    else
        snprintf(title, sizeof title, "Mean illuminance over the occupied hours");
    lumx_png_opts po = {.scale = metric < 2 ? 100 : 0, .ndiv = metric < 2 ? 10 : 0,
                        .label = metric < 2 ? "%" : "lux", .title = title,
                        .format = lumx_image_format_from_name(path)};
    lumx_stream *os;
    if (!ret && (ret = cli_open_output(st, path, 0, &os)) == 0)
        ret = cli_finish_output(st, os, lumx_plan_write(os, xy, v, (size_t)m->nsensors, &po,
                                                        &st->opts));
    free(xy);
    free(v);
    return ret;
}

static void html_text(FILE *f, const char *s)
{
    for (; *s; s++)
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
}

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* Copy a file (a picture, at most 256 MiB) into dir under its own name. */
static int copy_into(cli_state *st, const char *src, const char *dst)
{
    lumx_stream *in, *out;
    int rc = lumx_stream_open_read(&in, src, 0);
    if (rc < 0)
        return cli_fail(st, rc);
    int ret = cli_open_output(st, dst, 0, &out);
    if (ret) {
        lumx_stream_close(in);
        return ret;
    }
    size_t bs = (size_t)1 << 16, got, total = 0;
    char *buf = cli_calloc(bs, 1);
    if (!buf)
        rc = LUMX_ENOMEM;
    while (rc == 0 && (rc = lumx_stream_read(in, buf, bs, &got)) == 0 && got) {
        total += got;
        if (total > ((size_t)256 << 20)) {
            rc = lumx_fail(LUMX_ELIMIT, "%s: a picture of more than 256 MiB", src);
            break;
        }
        if ((rc = lumx_stream_write(out, buf, got)) < 0)
            break;
    }
    free(buf);
    lumx_stream_close(in);
    return cli_finish_output(st, out, rc);
}

/* The grid's figures, for the table's "# grid:" line and the report: sDA,
 * the mean DA, and ASE or why it is missing (m->ase is NaN without the
 * direct sun). */
static void grid_summary(FILE *f, const lumx_metrics *m, const lumx_metrics_opts *mo)
{
    fprintf(f, "sDA%g/%g%% %.1f %% of the area; mean DA %.1f %%", mo->da, 100 * mo->sda_frac,
            100 * m->sda, 100 * m->mean_da);
    if (!isnan(m->ase))
        fprintf(f, "; ASE%g,%g %.1f %% of the area", mo->ase_lux, mo->ase_hours, 100 * m->ase);
    else
        fputs("; ASE not computed (needs --direct or --suns)", f);
}

/* The one-page summary: DIR/index.html and the pictures it shows beside it,
 * each written whole or not at all. */
static int report(cli_state *st, const char *dir, const char *summary, const lumx_metrics *m,
                  const lumx_axis *ax, uint64_t n, const lumx_header *h,
                  const lumx_metrics_opts *mo, int metric, double hmax, const char *pic)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return cli_fail(st, lumx_fail(LUMX_EIO, "%s: cannot make the directory: %s", dir,
                                      strerror(errno)));
    const char *pn = pic ? base_name(pic) : NULL;
    if (pn && (!*pn || !strcmp(pn, "index.html") || !strcmp(pn, "plan.svg") ||
               !strcmp(pn, "heatmap.svg")))
        return cli_usage_error(st, NULL, "--report-picture %s: a picture named otherwise", pic);
    size_t dl = strlen(dir) + 32 + (pn ? strlen(pn) : 0);
    char *path = cli_calloc(dl, 1);
    if (!path)
        return cli_fail(st, LUMX_ENOMEM);
    int with_plan = h->rows.kind == LUMX_AXIS_SENSOR && h->rows.npoints >= m->nsensors;
    int ret = 0;
    snprintf(path, dl, "%s/heatmap.svg", dir);
    ret = heatmap(st, path, m, ax, n, hmax, h, mo->keep_row);
    if (ret == 0 && with_plan) {
        snprintf(path, dl, "%s/plan.svg", dir);
        ret = plan(st, path, m, h, mo, metric);
    }
    if (ret == 0 && pic) {
        snprintf(path, dl, "%s/%s", dir, pn);
        ret = copy_into(st, pic, path);
    }
    cli_text t;
    if (ret == 0 && cli_text_open(&t) < 0)
        ret = cli_fail(st, LUMX_ENOMEM);
    if (ret) {
        free(path);
        return ret;
    }
    FILE *f = t.f;
    const char *metric_name = metric == 0 ? "DA" : metric == 1 ? "UDI-a" : "mean illuminance";
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width\">\n<title>lumx metrics: ", f);
    html_text(f, base_name(st->ops[0]));
    fputs("</title>\n<style>\n"
          "body { font-family: \"DejaVu Sans\", sans-serif; margin: 1.5em auto; max-width: 60em;\n"
          "       padding: 0 1em; color: #1a1a1a; }\n"
          "img { max-width: 100%; height: auto; display: block; }\n"
          ".table { overflow-x: auto; }\n"
          "table { border-collapse: collapse; font-size: 0.9em; }\n"
          "th, td { padding: 0.2em 0.7em; text-align: right; border-bottom: 1px solid #ddd; }\n"
          "figure { margin: 1em 0; }\n"
          "</style>\n</head>\n<body>\n<h1>Annual daylight metrics</h1>\n<p id=\"summary\">", f);
    html_text(f, base_name(st->ops[0]));
    fputs(": ", f);
    html_text(f, summary);
    fputs("</p>\n<h2>Sensors</h2>\n<div class=\"table\"><table id=\"metrics\">\n<thead><tr>"
          "<th>sensor</th>", f);
    if (with_plan)
        fputs("<th>x</th><th>y</th><th>z</th>", f);
    int ase = !isnan(m->ase);
    fputs("<th>DA %</th><th>cDA %</th><th>UDI below %</th><th>UDI-s %</th><th>UDI-a %</th>"
          "<th>UDI above %</th><th>mean lux</th>", f);
    fputs(ase ? "<th>ASE h</th></tr></thead>\n<tbody>\n" : "</tr></thead>\n<tbody>\n", f);
    for (uint64_t q = 0; q < m->nsensors; q++) {
        const lumx_metrics_row *r = &m->row[q];
        fprintf(f, "<tr><td>%llu</td>", (unsigned long long)q);
        if (with_plan)
            fprintf(f, "<td>%g</td><td>%g</td><td>%g</td>", h->rows.points[6 * q],
                    h->rows.points[6 * q + 1], h->rows.points[6 * q + 2]);
        fprintf(f, "<td>%.1f</td><td>%.1f</td><td>%.1f</td><td>%.1f</td><td>%.1f</td><td>%.1f</td>"
                   "<td>%.0f</td>",
                100 * r->da, 100 * r->cda, 100 * r->udi_below, 100 * r->udi_s, 100 * r->udi_a,
                100 * r->udi_above, r->mean);
        if (ase)
            fprintf(f, "<td>%g</td>", r->ase_steps * m->step_hours);
        fputs("</tr>\n", f);
    }
    fputs("</tbody>\n</table></div>\n", f);
    if (with_plan)
        fprintf(f, "<h2>Plan</h2>\n<figure><img id=\"plan\" src=\"plan.svg\" alt=\"the sensors "
                   "seen from above, coloured by %s\"></figure>\n",
                metric_name);
    else
        fputs("<p id=\"noplan\">No plan: the rows are not sensors with positions.</p>\n", f);
    char what[160];
    heatmap_what(what, sizeof what, m, h, mo->keep_row);
    fputs("<h2>The year</h2>\n<figure><img id=\"heatmap\" src=\"heatmap.svg\" alt=\"", f);
    html_text(f, what);
    fputs(" by day and hour\"></figure>\n", f);
    if (pn) {
        fputs("<h2>A moment</h2>\n<figure><img id=\"picture\" src=\"", f);
        html_text(f, pn);
        fputs("\" alt=\"", f);
        html_text(f, pn);
        fputs("\"><figcaption>", f);
        html_text(f, pn);
        fputs("</figcaption></figure>\n", f);
    }
    fputs("</body>\n</html>\n", f);
    size_t len;
    char *text = cli_text_take(&t, &len);
    lumx_stream *os;
    snprintf(path, dl, "%s/index.html", dir);
    if (!text)
        ret = cli_fail(st, LUMX_ENOMEM);
    else if ((ret = cli_open_output(st, path, 0, &os)) == 0)
        ret = cli_finish_output(st, os, lumx_stream_write(os, text, len));
    free(text);
    free(path);
    return ret;
}

int cmd_metrics(int argc, char **argv)
{
    cli_state st;
    metrics_args a = {.outp = "-"};
    lumx_metrics_opts_init(&a.mo);
    int ret = cli_start(&st, "metrics", metrics_opts, &a, usage_metrics, argc, argv);
    if (ret || st.done)
        goto out;
    lumx_metrics_opts mo = a.mo;
    const char *outp = a.outp, *occf = a.occf, *directf = a.directf, *weightf = a.weightf,
               *hm = a.heatmap;
    int csv = a.csv;
    double hmax = a.hmax;
    if (st.nops != 1) {
        ret = cli_usage_error(&st, usage_metrics, "expected one illuminance matrix");
        goto out;
    }
    if (directf && a.sunsf) {
        ret = cli_usage_error(&st, usage_metrics, "give --direct or --suns, not both");
        goto out;
    }
    const char *comma = a.sunsf ? strchr(a.sunsf, ',') : NULL;
    if (a.sunsf && (!comma || comma == a.sunsf || !comma[1] || strchr(comma + 1, ','))) {
        ret = cli_usage_error(&st, usage_metrics, "--suns: expected CDS,SUNS");
        goto out;
    }
    lumx_source *ill = NULL, *dir = NULL;
    double *occv = NULL, *wv = NULL;
    uint8_t *occ = NULL;
    if ((ret = cli_open_input(&st, st.ops[0], &ill)) != 0)
        goto out;
    uint64_t N = lumx_source_header(ill)->ncols;
    if (directf && (ret = cli_open_input(&st, directf, &dir)) != 0)
        goto done;
    if (a.sunsf && (ret = direct_sun(&st, a.sunsf, &dir)) != 0)
        goto done;
    if (occf) {
        if ((ret = read_vector(&st, occf, N, &occv)) != 0)
            goto done;
        occ = cli_calloc(N, 1);
        if (!occ) {
            ret = cli_fail(&st, LUMX_ENOMEM);
            goto done;
        }
        for (uint64_t k = 0; k < N; k++)
            occ[k] = occv[k] != 0;
        mo.occ = occ;
    }
    if (weightf) {
        if (lumx_source_header(ill)->nrows == LUMX_UNKNOWN) {
            ret = cli_usage_error(&st, NULL, "--weights needs the sensor count known");
            goto done;
        }
        if ((ret = read_vector(&st, weightf, lumx_source_header(ill)->nrows, &wv)) != 0)
            goto done;
        double wsum = 0;
        for (uint64_t k = 0; k < lumx_source_header(ill)->nrows; k++) {
            if (!(wv[k] >= 0) || !isfinite(wv[k])) {
                ret = cli_fail(&st, lumx_fail(LUMX_ERANGE, "%s: weight %llu is %g: areas are "
                                                           "finite and >= 0",
                                              weightf, (unsigned long long)k, wv[k]));
                goto done;
            }
            wsum += wv[k];
        }
        if (!(wsum > 0)) {
            ret = cli_fail(&st, lumx_fail(LUMX_ERANGE, "%s: the weights sum to 0", weightf));
            goto done;
        }
        mo.weights = wv;
    }
    lumx_axis ax;
    if (lumx_axis_copy(&ax, &lumx_source_header(ill)->cols) < 0) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        goto done;
    }
    const lumx_header hcopy = *lumx_source_header(ill);
    lumx_metrics m;
    lumx_source_watch(ill, cli_progress, &st);
    int rc = lumx_metrics_compute(ill, dir, &mo, &st.opts, &m);
    cli_progress_end(rc == 0);
    if (rc < 0) {
        ret = cli_fail(&st, rc); /* about the data: exit 1 */
        lumx_axis_free(&ax);
        goto done;
    }
    /* the table goes through an output stream: atomic like every output */
    cli_text t;
    if (cli_text_open(&t) < 0) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        lumx_axis_free(&ax);
        lumx_metrics_free(&m);
        goto done;
    }
    const double *pts = hcopy.rows.kind == LUMX_AXIS_SENSOR ? hcopy.rows.points : NULL;
    const char *sep = csv ? "," : " ";
    if (!csv)
    {
        char absent[160] = "";
        if (m.absent)
            snprintf(absent, sizeof absent,
                     " (%llu of them absent from the input: 0 lux, see --absent)",
                     (unsigned long long)m.absent);
        fprintf(t.f, "# lumx metrics: %llu sensors, %llu of %llu steps occupied%s (%g-%g h), "
                             "%g h a step; DA%g, UDI %g-%g-%g lux%s\n",
                         (unsigned long long)m.nsensors, (unsigned long long)m.occupied,
                         (unsigned long long)(hcopy.cols.kind == LUMX_AXIS_TIME && hcopy.cols.sel &&
                                                      !mo.skip_absent
                                                  ? hcopy.cols.nfull
                                                  : m.nsteps),
                         absent, mo.occ_h0, mo.occ_h1,
                         m.step_hours, mo.da, mo.udi_lo, mo.udi_split, mo.udi_hi,
                         mo.strict ? ", strict" : "");
    }
    fprintf(t.f, "%ssensor%s%sDA%scDA%sUDI_below%sUDI_s%sUDI_a%sUDI_above%smean_lux%s\n",
                     csv ? "" : "# ", sep, pts ? (csv ? "x,y,z," : "x y z ") : "", sep, sep, sep,
                     sep, sep, sep, dir ? (csv ? ",ASE_hours" : " ASE_hours") : "");
    for (uint64_t q = 0; q < m.nsensors; q++) {
        const lumx_metrics_row *r = &m.row[q];
        fprintf(t.f, "%llu%s", (unsigned long long)q, sep);
        if (pts && q < hcopy.rows.npoints)
            fprintf(t.f, "%g%s%g%s%g%s", pts[6 * q], sep, pts[6 * q + 1], sep,
                             pts[6 * q + 2], sep);
        fprintf(t.f, "%.4f%s%.4f%s%.4f%s%.4f%s%.4f%s%.4f%s%.6g", r->da, sep, r->cda, sep,
                         r->udi_below, sep, r->udi_s, sep, r->udi_a, sep, r->udi_above, sep,
                         r->mean);
        if (dir)
            fprintf(t.f, "%s%g", sep, r->ase_steps * m.step_hours);
        fputc('\n', t.f);
    }
    if (!csv) {
        fputs("# grid: ", t.f);
        grid_summary(t.f, &m, &mo);
        fputc('\n', t.f);
    }
    size_t tlen;
    char *text = cli_text_take(&t, &tlen);
    lumx_stream *os = NULL;
    if (!text)
        ret = cli_fail(&st, LUMX_ENOMEM);
    else if ((ret = cli_open_output(&st, outp, 0, &os)) == 0)
        ret = cli_finish_output(&st, os, lumx_stream_write(os, text, tlen));
    free(text);
    if (ret == 0 && hm)
        ret = heatmap(&st, hm, &m, &ax, N, hmax, &hcopy, mo.keep_row);
    if (ret == 0 && a.plan)
        ret = plan(&st, a.plan, &m, &hcopy, &mo, a.plan_metric);
    if (ret == 0 && a.report) {
        cli_text su;
        char *summary = NULL;
        if (cli_text_open(&su) == 0) {
            fprintf(su.f, "%llu sensors, %llu of %llu steps occupied (%g-%g h); DA%g, UDI "
                          "%g-%g-%g lux; ",
                    (unsigned long long)m.nsensors, (unsigned long long)m.occupied,
                    (unsigned long long)m.nsteps, mo.occ_h0, mo.occ_h1, mo.da, mo.udi_lo,
                    mo.udi_split, mo.udi_hi);
            grid_summary(su.f, &m, &mo);
            summary = cli_text_take(&su, NULL);
        }
        ret = summary ? report(&st, a.report, summary, &m, &ax, N, &hcopy, &mo, a.plan_metric,
                               hmax, a.rpic)
                      : cli_fail(&st, LUMX_ENOMEM);
        free(summary);
    } else if (ret == 0 && a.rpic) {
        ret = cli_usage_error(&st, NULL, "--report-picture needs --report DIR");
    }
    lumx_axis_free(&ax);
    lumx_metrics_free(&m);
done:
    free(occ);
    free(occv);
    free(wv);
    lumx_source_free(dir);
    lumx_source_free(ill);
out:
    cli_done(&st);
    return ret;
}
