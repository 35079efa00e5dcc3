/* SPDX-License-Identifier: MIT */
/* lumx slice: rows and columns by index, time steps by date, hour, month or
 * daylight; the selection options are shared with timestep (cli_sel_*). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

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

int cli_hours_parse(const char *s, double *h0, double *h1)
{
    double a, b;
    if (parse_pair(s, "-", &a, &b) < 0 || a < 0 || b > 24 || !(b > a))
        return LUMX_EARG;
    *h0 = a;
    *h1 = b;
    return 0;
}

static int sel_hours(const cli_opt *o, void *m, const char *arg)
{
    (void)o;
    cli_sel *s = m;
    return cli_hours_parse(arg, &s->h0, &s->h1);
}

static int sel_months(const cli_opt *o, void *m, const char *arg)
{
    (void)o;
    cli_sel *s = m;
    double a, b;
    if (parse_pair(arg, "-", &a, &b) < 0 || a < 1 || b > 12 || b < a || a != floor(a) ||
        b != floor(b))
        return LUMX_EARG;
    s->m0 = (int)a;
    s->m1 = (int)b;
    return 0;
}

static int sel_dates(const cli_opt *o, void *m, const char *arg)
{
    (void)o;
    cli_sel *s = m;
    const char *dots = strstr(arg, "..");
    char a[64], b[64];
    size_t la = dots ? (size_t)(dots - arg) : strlen(arg);
    if (la >= sizeof a || (dots && strlen(dots + 2) >= sizeof b))
        return LUMX_EARG;
    memcpy(a, arg, la);
    a[la] = 0;
    snprintf(b, sizeof b, "%s", dots ? dots + 2 : a);
    int ma, da, mb, db, n1 = 0, n2 = 0;
    if (sscanf(a, "%d-%d%n", &ma, &da, &n1) != 2 || a[n1] ||
        sscanf(b, "%d-%d%n", &mb, &db, &n2) != 2 || b[n2] || ma < 1 || ma > 12 || mb < 1 ||
        mb > 12 || da < 1 || db < 1)
        return lumx_fail(LUMX_EARG, "expected MM-DD..MM-DD (inclusive), got \"%s\"", arg);
    /* a day the month does not have would select nothing where the user
     * meant something (02-29 is kept: it is there in leap years) */
    static const int mdays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    static const char *const mname[12] = {"January", "February", "March",     "April",
                                          "May",     "June",     "July",      "August",
                                          "September", "October", "November", "December"};
    if (da > mdays[ma - 1] || db > mdays[mb - 1]) {
        int bad = da > mdays[ma - 1], mo = bad ? ma : mb;
        return lumx_fail(LUMX_EARG, "no such date %02d-%02d: %s has %d days", mo, bad ? da : db,
                         mname[mo - 1], mdays[mo - 1]);
    }
    s->d0 = ma * 100 + da;
    s->d1 = mb * 100 + db;
    return 0;
}

const cli_opt cli_sel_opts[] = {
    CLI_COL(21),
    {"rows", 0, CLI_RANGES, CLI_AT(cli_sel, rows), "RANGES", "keep these rows",
     .expect = "ascending ranges like 0-99,200"},
    {"cols", 0, CLI_RANGES, CLI_AT(cli_sel, cols), "RANGES", "keep these columns",
     .expect = "ascending ranges like 0-99,200"},
    {"hours", 0, CLI_CALL, CLI_WHOLE(cli_sel), "H0-H1",
     "time steps whose hour of day is in [H0, H1)", .parse = sel_hours,
     CLI_SEEN(cli_sel, has_hours), .expect = "H0-H1 within 0-24 (decimal hours, H1 excluded)"},
    {"months", 0, CLI_CALL, CLI_WHOLE(cli_sel), "M0-M1",
     "time steps in these months (1-12, inclusive)", .parse = sel_months,
     CLI_SEEN(cli_sel, has_months), .expect = "M0-M1 within 1-12"},
    {"dates", 0, CLI_CALL, CLI_WHOLE(cli_sel), "MM-DD..MM-DD",
     "time steps in this date range (inclusive; may wrap the year)", .parse = sel_dates,
     CLI_SEEN(cli_sel, has_dates)},
    {"daylight", 0, CLI_FLAG, CLI_AT(cli_sel, daylight), NULL,
     "columns that are not all zero (night steps dropped)"},
    {0}};

typedef struct slice_args {
    cli_sel sel;
    cli_out out;
} slice_args;

static const cli_opt slice_opts[] = {
    CLI_USE(slice_args, sel, cli_sel_opts), CLI_USE(slice_args, out, cli_out_opts), {0}};

void usage_slice(FILE *f)
{
    fputs("Usage: lumx slice [options] IN\n\n"
          "Keep some rows and columns.  Index ranges are 0-based and inclusive,\n"
          "\"a-b,c,d-e\".  Time filters need a time axis (lumx sky writes one; set one\n"
          "with convert --cols \"time n=8760 start=01-01T00:30 step=60\") and apply to\n"
          "the columns (or to the rows when only the rows are time).  Filters combine:\n"
          "a step is kept when it passes all of them.  On a product (the output of a\n"
          "matmul in the same pipeline) only the kept rows and columns are computed.\n\n"
          "Options:\n",
          f);
    cli_help(f, slice_opts);
}

void cli_sel_free(cli_sel *s)
{
    free(s->rows.v);
    free(s->cols.v);
    memset(s, 0, sizeof *s);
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
    *out = cli_calloc(na + nb + 1, sizeof **out);
    if (!*out)
        return LUMX_ENOMEM;
    *n = 0;
    size_t i = 0, j = 0;
    while (i < na && j < nb) {
        uint64_t lo = CLI_MAX(a[i].first, b[j].first);
        uint64_t hi = CLI_MIN(a[i].first + a[i].count, b[j].first + b[j].count);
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
    size_t nr = s->rows.n, nc = s->cols.n;
    if (s->rows.v && !(rows = cli_calloc(nr + 1, sizeof *rows)))
        return cli_fail(st, LUMX_ENOMEM);
    if (s->cols.v && !(cols = cli_calloc(nc + 1, sizeof *cols))) {
        free(rows);
        return cli_fail(st, LUMX_ENOMEM);
    }
    if (rows)
        memcpy(rows, s->rows.v, nr * sizeof *rows);
    if (cols)
        memcpy(cols, s->cols.v, nc * sizeof *cols);
    int timef = s->has_hours || s->has_months || s->has_dates;
    int rc = 0;
    /* time filters apply to the columns, or to the rows if only they are time */
    const lumx_header *ih = lumx_source_header(in);
    int on_rows = ih->cols.kind != LUMX_AXIS_TIME && ih->rows.kind == LUMX_AXIS_TIME;
    if (timef) {
        const lumx_axis *ax = on_rows ? &ih->rows : &ih->cols;
        uint64_t n = on_rows ? ih->nrows : ih->ncols;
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
    if (!s->rows.v && !s->cols.v && !s->has_hours && !s->has_months && !s->has_dates &&
        !s->daylight)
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

int cmd_slice(int argc, char **argv)
{
    cli_state st;
    slice_args a = {.out.path = "-"};
    int ret = cli_start(&st, "slice", slice_opts, &a, usage_slice, argc, argv);
    if (ret || st.done)
        goto out;
    if (st.nops != 1) {
        ret = cli_usage_error(&st, usage_slice, "expected one input");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    lumx_source *in;
    if ((ret = cli_open_input(&st, st.ops[0], &in)) != 0)
        goto out;
    if ((ret = cli_sel_apply(&st, &a.sel, &in)) != 0)
        goto out;
    ret = cli_emit(&st, in, a.out.path, f);
out:
    cli_sel_free(&a.sel);
    cli_done(&st);
    return ret;
}
