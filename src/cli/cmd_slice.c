/* SPDX-License-Identifier: MIT */
/* lumx slice: rows and columns by index, time steps by date, hour, month or
 * daylight; the selection options are shared with timestep (cli_sel_*). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_slice(FILE *f)
{
    fprintf(f,
            "Usage: lumx slice [options] IN\n\n"
            "Keep some rows and columns.  Index ranges are 0-based and inclusive,\n"
            "\"a-b,c,d-e\".  Time filters need a time axis (lumx sky writes one; set one\n"
            "with convert --cols \"time n=8760 start=01-01T00:30 step=60\") and apply to\n"
            "the columns (or to the rows when only the rows are time).  Filters combine:\n"
            "a step is kept when it passes all of them.  On a product (the output of a\n"
            "matmul in the same pipeline) only the kept rows and columns are computed.\n\n"
            "Options:\n" CLI_SEL_HELP
            "  -o FILE            output [- = stdout]\n"
            "  --to FMT           lmx, ascii, float, double\n\n" CLI_GLOBAL_HELP);
}

void cli_sel_init(cli_sel *s) { memset(s, 0, sizeof *s); }

void cli_sel_free(cli_sel *s)
{
    free(s->rows);
    free(s->cols);
    cli_sel_init(s);
}

static int parse_pair(const char *s, const char *sep, double *a, double *b)
{
    char *e;
    *a = strtod(s, &e);
    if (e == s)
        return -1;
    if (!*e) {
        *b = *a;
        return 0;
    }
    if (strncmp(e, sep, strlen(sep)))
        return -1;
    const char *t = e + strlen(sep);
    *b = strtod(t, &e);
    return e == t || *e ? -1 : 0;
}

int cli_sel_opt(cli_state *st, cli_sel *s, int c, const char *arg)
{
    switch (c) {
    case OPT_SEL_ROWS:
        free(s->rows);
        if (cli_parse_ranges(arg, &s->rows, &s->nrows) < 0) {
            cli_error(st, "--rows: expected ascending ranges like 0-99,200, got \"%s\"", arg);
            return -1;
        }
        return 1;
    case OPT_SEL_COLS:
        free(s->cols);
        if (cli_parse_ranges(arg, &s->cols, &s->ncols) < 0) {
            cli_error(st, "--cols: expected ascending ranges like 0-99,200, got \"%s\"", arg);
            return -1;
        }
        return 1;
    case OPT_SEL_HOURS:
        if (parse_pair(arg, "-", &s->h0, &s->h1) < 0 || s->h0 < 0 || s->h1 > 24 ||
            !(s->h1 > s->h0)) {
            cli_error(st, "--hours: expected H0-H1 within 0-24 (decimal hours, H1 excluded), got "
                          "\"%s\"", arg);
            return -1;
        }
        s->has_hours = 1;
        return 1;
    case OPT_SEL_MONTHS: {
        double a, b;
        if (parse_pair(arg, "-", &a, &b) < 0 || a < 1 || b > 12 || b < a || a != floor(a) ||
            b != floor(b)) {
            cli_error(st, "--months: expected M0-M1 within 1-12, got \"%s\"", arg);
            return -1;
        }
        s->m0 = (int)a;
        s->m1 = (int)b;
        s->has_months = 1;
        return 1;
    }
    case OPT_SEL_DATES: {
        const char *dots = strstr(arg, "..");
        char a[64], b[64];
        size_t la = dots ? (size_t)(dots - arg) : strlen(arg);
        if (la >= sizeof a || (dots && strlen(dots + 2) >= sizeof b)) {
            cli_error(st, "--dates: too long");
            return -1;
        }
        memcpy(a, arg, la);
        a[la] = 0;
        snprintf(b, sizeof b, "%s", dots ? dots + 2 : a);
        int ma, da, mb, db, n1 = 0, n2 = 0;
        if (sscanf(a, "%d-%d%n", &ma, &da, &n1) != 2 || a[n1] || sscanf(b, "%d-%d%n", &mb, &db, &n2) != 2 ||
            b[n2] || ma < 1 || ma > 12 || mb < 1 || mb > 12 || da < 1 || da > 31 || db < 1 ||
            db > 31) {
            cli_error(st, "--dates: expected MM-DD..MM-DD (inclusive), got \"%s\"", arg);
            return -1;
        }
        s->d0 = ma * 100 + da;
        s->d1 = mb * 100 + db;
        s->has_dates = 1;
        return 1;
    }
    case OPT_SEL_DAYLIGHT: s->daylight = 1; return 1;
    default: return 0;
    }
}

static int pred(void *ud, int month, int day, double hour)
{
    const cli_sel *s = ud;
    if (s->has_months && (month < s->m0 || month > s->m1))
        return 0;
    if (s->has_dates) {
        int md = month * 100 + day;
        int in = s->d0 <= s->d1 ? md >= s->d0 && md <= s->d1 : md >= s->d0 || md <= s->d1;
        if (!in)
            return 0;
    }
    if (s->has_hours && (hour < s->h0 || hour >= s->h1))
        return 0;
    return 1;
}

/* a AND b, both ascending non-overlapping */
static int intersect(const lumx_range *a, size_t na, const lumx_range *b, size_t nb,
                     lumx_range **out, size_t *n)
{
    *out = lumx_malloc_array(na + nb + 1, sizeof **out);
    if (!*out)
        return LUMX_ENOMEM;
    *n = 0;
    size_t i = 0, j = 0;
    while (i < na && j < nb) {
        uint64_t lo = LUMX_MAX(a[i].first, b[j].first);
        uint64_t hi = LUMX_MIN(a[i].first + a[i].count, b[j].first + b[j].count);
        if (lo < hi)
            (*out)[(*n)++] = (lumx_range){lo, hi - lo};
        if (a[i].first + a[i].count < b[j].first + b[j].count)
            i++;
        else
            j++;
    }
    return 0;
}

static int and_into(lumx_range **cur, size_t *ncur, lumx_range *add, size_t nadd)
{
    if (!*cur) {
        *cur = add;
        *ncur = nadd;
        return 0;
    }
    lumx_range *r;
    size_t n;
    int rc = intersect(*cur, *ncur, add, nadd, &r, &n);
    free(add);
    if (rc < 0)
        return rc;
    free(*cur);
    *cur = r;
    *ncur = n;
    return 0;
}

int cli_sel_resolve(cli_state *st, const cli_sel *s, lumx_source **src, lumx_range **rows_out,
                    size_t *nr_out, lumx_range **cols_out, size_t *nc_out)
{
    lumx_source *in = *src;
    lumx_range *rows = NULL, *cols = NULL;
    size_t nr = s->nrows, nc = s->ncols;
    if (s->rows && !(rows = lumx_malloc_array(nr + 1, sizeof *rows)))
        return cli_fail(st, LUMX_ENOMEM);
    if (s->cols && !(cols = lumx_malloc_array(nc + 1, sizeof *cols))) {
        free(rows);
        return cli_fail(st, LUMX_ENOMEM);
    }
    if (rows)
        memcpy(rows, s->rows, nr * sizeof *rows);
    if (cols)
        memcpy(cols, s->cols, nc * sizeof *cols);
    int timef = s->has_hours || s->has_months || s->has_dates;
    int rc = 0;
    /* time filters apply to the columns, or to the rows if only they are time */
    int on_rows = lumx_source_header(in)->cols.kind != LUMX_AXIS_TIME && lumx_source_header(in)->rows.kind == LUMX_AXIS_TIME;
    if (timef) {
        const lumx_axis *ax = on_rows ? &lumx_source_header(in)->rows : &lumx_source_header(in)->cols;
        uint64_t n = on_rows ? lumx_source_header(in)->nrows : lumx_source_header(in)->ncols;
        lumx_range *t;
        size_t nt;
        rc = lumx_time_select(ax, n, pred, (void *)s, &t, &nt);
        if (rc == 0)
            rc = on_rows ? and_into(&rows, &nr, t, nt) : and_into(&cols, &nc, t, nt);
    }
    if (rc == 0 && s->daylight) {
        /* the non-zero columns: known from a product's sky; a stream is
         * spilled so that it can be read twice */
        lumx_range *d = NULL;
        size_t nd = 0;
        rc = lumx_nonzero_cols(&in, &st->opts, &d, &nd);
        if (rc == 0 && nd == 0)
            rc = lumx_fail(LUMX_EDIM, "%s: no daylight: every column is zero",
                           lumx_source_name(in));
        if (rc == 0)
            rc = and_into(&cols, &nc, d, nd);
    }
    if (rc == 0 && ((rows && nr == 0) || (cols && nc == 0)))
        rc = lumx_fail(LUMX_EARG, "%s: the selection keeps nothing", lumx_source_name(in));
    *src = in;
    if (rc < 0) {
        free(rows);
        free(cols);
        /* a selection that does not fit the data is a usage error */
        return rc == LUMX_EARG ? cli_usage_error(st, NULL, "%s", lumx_errmsg()) : cli_fail(st, rc);
    }
    *rows_out = rows;
    *nr_out = nr;
    *cols_out = cols;
    *nc_out = nc;
    return 0;
}

int cli_sel_apply(cli_state *st, cli_sel *s, lumx_source **src)
{
    if (!s->rows && !s->cols && !s->has_hours && !s->has_months && !s->has_dates && !s->daylight)
        return 0;
    lumx_range *rows, *cols;
    size_t nr, nc;
    int ret = cli_sel_resolve(st, s, src, &rows, &nr, &cols, &nc);
    if (ret) {
        lumx_source_free(*src);
        *src = NULL;
        return ret;
    }
    lumx_source *out = NULL;
    int rc = lumx_slice_new(&out, *src, rows, nr, cols, nc, &st->opts);
    free(rows);
    free(cols);
    *src = out;
    if (rc == LUMX_EARG)
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    return rc < 0 ? cli_fail(st, rc) : 0;
}

enum { OPT_TO = 1 };

int cmd_slice(int argc, char **argv)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"output", required_argument, NULL, 'o'},
                                          CLI_SEL_LONGOPTS,
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "slice", argc, argv);
    cli_sel sel;
    cli_sel_init(&sel);
    const char *to = NULL, *outp = "-";
    int c, ret = EXIT_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g == 0)
            g = cli_sel_opt(&st, &sel, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case OPT_TO: to = optarg; break;
        case 'o': outp = optarg; break;
        case OPT_HELP: usage_slice(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_slice, "bad option"); goto out;
        }
    }
    if (argc - optind != 1) {
        ret = cli_usage_error(&st, usage_slice, "expected one input");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    lumx_source *in;
    if ((ret = cli_open_input(&st, argv[optind], &in)) != 0)
        goto out;
    if ((ret = cli_sel_apply(&st, &sel, &in)) != 0)
        goto out;
    ret = cli_emit(&st, in, outp, f);
out:
    cli_sel_free(&sel);
    cli_done(&st);
    return ret;
}
