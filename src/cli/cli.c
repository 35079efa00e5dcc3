/* SPDX-License-Identifier: MIT */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

void *cli_calloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (!p)
        lumx_fail(LUMX_ENOMEM, "out of memory");
    return p;
}

char *cli_strdup(const char *s)
{
    char *d = strdup(s);
    if (!d)
        lumx_fail(LUMX_ENOMEM, "out of memory");
    return d;
}

int cli_text_open(cli_text *t)
{
    t->s = NULL;
    t->len = 0;
    t->f = open_memstream(&t->s, &t->len);
    return t->f ? 0 : lumx_fail(LUMX_ENOMEM, "out of memory");
}

char *cli_text_take(cli_text *t, size_t *len)
{
    int bad = ferror(t->f);
    if (fclose(t->f) != 0 || bad) {
        free(t->s);
        t->s = NULL;
        lumx_fail(LUMX_ENOMEM, "out of memory");
        return NULL;
    }
    if (len)
        *len = t->len;
    return t->s;
}

static void quote_arg(FILE *f, const char *a)
{
    /* Quoted like Radiance's printargs lines (formats/radiance.md §1.7), so
     * the line reads back as a shell command. */
    int need = !*a;
    for (const char *p = a; *p; p++)
        if (*p == ' ' || *p == '\t' || *p == '\n' || ((*p == '"' || *p == '\'') && p != a))
            need = 1;
    if (!need) {
        fputs(a, f);
        return;
    }
    char q = strchr(a, '"') ? '\'' : '"';
    fprintf(f, "%c%s%c", q, a, q);
}

/* The history line: "lumx CMD" and the arguments in their original order,
 * less those marked CLI_NOHIST as not affecting the output (--threads:
 * the bytes of an output are the same for any thread count, README). */
static char *history_line(const cli_state *st)
{
    cli_text t;
    if (cli_text_open(&t) < 0)
        return NULL;
    fprintf(t.f, "lumx %s", st->cmd);
    for (int i = 0; i < st->nargs; i++) {
        int drop = 0;
        for (int k = 0; k < st->ndrop && !drop; k++)
            drop = st->args[i] == st->drop[k];
        if (drop)
            continue;
        fputc(' ', t.f);
        quote_arg(t.f, st->args[i]);
    }
    return cli_text_take(&t, NULL);
}

int cli_start(cli_state *st, const char *cmd, const cli_opt *opts, void *args,
              void (*usage)(FILE *), int argc, char **argv)
{
    cli_init(st, cmd, argc, argv);
    return cli_parse(st, opts, args, usage, argc, argv);
}

double cli_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* One command runs per process, so the progress of its passes is here. */
static struct {
    int mode; /* PROG_OFF, PROG_TTY, PROG_LINES; PROG_UNSET before the first call */
    const char *cmd;
    double start;    /* the command's start: nothing is shown in its first second */
    double interval; /* between plain lines, and before the first */
    double last;     /* when the last line was shown */
    uint64_t total;  /* the current pass */
    double base_t;   /* the rate is measured from here */
    uint64_t base_done;
    int shown; /* PROG_TTY: a line is on the screen; PROG_LINES: a line was written */
    int outer; /* cli_progress_outer */
    unsigned pct; /* the last percentage written */
} prog;
enum { PROG_UNSET, PROG_OFF, PROG_TTY, PROG_LINES };

static void prog_clear(void)
{
    if (prog.mode == PROG_TTY && prog.shown) {
        fputs("\r\033[K", stderr);
        fflush(stderr);
    }
    if (prog.mode == PROG_TTY)
        prog.shown = 0;
}

static void prog_left(char *buf, size_t n, double s)
{
    if (s < 9.95)
        snprintf(buf, n, ", %.1f s left", s);
    else if (s < 60)
        snprintf(buf, n, ", %.0f s left", s);
    else if (s < 3600)
        snprintf(buf, n, ", %d min %02d s left", (int)(s / 60), (int)fmod(s, 60));
    else
        snprintf(buf, n, ", %d h %02d min left", (int)(s / 3600), (int)fmod(s / 60, 60));
}

void cli_progress(void *ud, uint64_t done, uint64_t total)
{
    const cli_state *st = ud;
    if (prog.mode == PROG_UNSET) {
        int tty = isatty(2);
        prog.mode = st->progress ? (tty ? PROG_TTY : PROG_LINES)
                                 : (tty && !st->quiet ? PROG_TTY : PROG_OFF);
        prog.cmd = st->cmd;
        prog.interval = 1;
        const char *e = getenv("LUMX_PROGRESS_INTERVAL");
        char *end;
        double v = e && *e ? strtod(e, &end) : -1;
        if (e && *e && !*end && v >= 0 && v < 1e6)
            prog.interval = v;
    }
    if (prog.mode == PROG_OFF)
        return;
    double now = cli_now();
    if (total != prog.total || done < prog.base_done) { /* a new pass */
        prog.total = total;
        prog.base_t = now;
        prog.base_done = done;
        prog.pct = 0;
        if (total && done >= total) { /* done in one step: nothing to follow */
            prog.pct = 100;
            return;
        }
    }
    int lines = prog.mode == PROG_LINES;
    double gap = lines ? prog.interval : CLI_MIN(prog.interval, 0.2);
    if (now - prog.start < prog.interval || (prog.shown && now - prog.last < gap))
        return;
    char left[48] = "", what[64];
    if (total) {
        unsigned pct = done >= total ? 100 : (unsigned)(100.0 * (double)done / (double)total);
        if (lines && prog.shown && pct == prog.pct)
            return; /* a log line says something new */
        prog.pct = pct;
        double dt = now - prog.base_t;
        if (dt > 0.5 && done > prog.base_done && done < total)
            prog_left(left, sizeof left,
                      (double)(total - done) * dt / (double)(done - prog.base_done));
        snprintf(what, sizeof what, "%u%%", pct);
    } else {
        snprintf(what, sizeof what, "%llu values", (unsigned long long)done);
    }
    fprintf(stderr, lines ? "lumx %s: %s%s\n" : "\rlumx %s: %s%s\033[K", prog.cmd, what, left);
    fflush(stderr);
    prog.shown = 1;
    prog.last = now;
}

void cli_progress_end(int ok)
{
    if (prog.mode == PROG_LINES && prog.shown && ok && prog.total && prog.pct < 100)
        fprintf(stderr, "lumx %s: 100%%\n", prog.cmd);
    prog_clear();
    prog.total = 0;
    prog.base_done = 0;
    prog.pct = 0;
    if (prog.mode == PROG_LINES)
        prog.shown = 0;
}

void cli_progress_outer(int on) { prog.outer = on; }

int cli_write_watched(cli_state *st, lumx_source *src, lumx_stream *s, const lumx_header *h,
                      lumx_format f)
{
    if (prog.outer)
        return lumx_write(src, s, h, f, &st->opts);
    lumx_source_watch(src, cli_progress, st);
    int rc = lumx_write(src, s, h, f, &st->opts);
    lumx_source_watch(src, NULL, NULL);
    cli_progress_end(rc == 0);
    return rc;
}

void cli_init(cli_state *st, const char *cmd, int argc, char **argv)
{
    memset(st, 0, sizeof *st);
    prog.start = cli_now();
    st->cmd = cmd;
    lumx_opts_init(&st->opts);
    /* getopt_long permutes argv: keep the original order for the history */
    st->nargs = argc > 1 ? argc - 1 : 0;
    st->args = cli_calloc((size_t)st->nargs, sizeof *st->args);
    if (st->args) {
        for (int i = 0; i < st->nargs; i++)
            st->args[i] = argv[i + 1];
        st->cmdline = history_line(st);
    }
}

/* Leave the option whose argument getopt_long returned in arg out of the
 * history line: the word holding arg ("--threads=N"), or the word arg is and
 * the option word before it ("--threads N").  Found by address among the
 * original arguments, so neither getopt's permutation nor a subcommand's
 * shifted argv matters. */
void cli_history_drop(cli_state *st, const char *arg)
{
    cli_history_drop_word(st, arg, 1);
}

void cli_history_drop_word(cli_state *st, const char *arg, int has_value)
{
    if (!st->args || !arg || st->ndrop + 2 > (int)(sizeof st->drop / sizeof *st->drop))
        return;
    for (int i = 0; !has_value && i < st->nargs; i++)
        if (arg == st->args[i]) {
            st->drop[st->ndrop++] = st->args[i];
            break;
        }
    for (int i = 0; has_value && i < st->nargs; i++) {
        char *w = st->args[i];
        if (arg == w && i > 0) {
            st->drop[st->ndrop++] = st->args[i - 1];
            st->drop[st->ndrop++] = w;
            break;
        }
        if (arg > w && arg <= w + strlen(w)) {
            st->drop[st->ndrop++] = w;
            break;
        }
    }
    free(st->cmdline);
    st->cmdline = history_line(st);
}

void cli_done(cli_state *st)
{
    cli_parse_free(st);
    free(st->cmdline);
    st->cmdline = NULL;
    free(st->args);
    st->args = NULL;
}

static void verror(const cli_state *st, const char *fmt, va_list ap) LUMX_PRINTF(2, 0);
static void verror(const cli_state *st, const char *fmt, va_list ap)
{
    prog_clear();
    fflush(stdout);
    fprintf(stderr, "lumx %s: ", st->cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void cli_error(const cli_state *st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    verror(st, fmt, ap);
    va_end(ap);
}

int cli_broken_pipe;

int cli_fail(const cli_state *st, int rc)
{
    if (rc == LUMX_EPIPE) {
        cli_broken_pipe = 1;
        return EXIT_DATA;
    }
    const char *m = lumx_errmsg();
    cli_error(st, "%s", *m ? m : lumx_strerror(rc));
    return EXIT_DATA;
}

int cli_usage_error(const cli_state *st, void (*usage)(FILE *), const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    verror(st, fmt, ap);
    va_end(ap);
    if (usage)
        usage(stderr);
    return EXIT_USAGE;
}

static int common_tile(const cli_opt *e, void *m, const char *s)
{
    (void)e;
    lumx_opts *o = m;
    return cli_dims2_parse(s, UINT64_C(1) << 24, &o->tile_rows, &o->tile_cols);
}

static int common_level(const cli_opt *e, void *m, const char *s)
{
    (void)e;
    int i;
    if (lumx_parse_int(s, &i) < 0 || i < -7 || i > 22)
        return LUMX_EARG;
    *(int *)m = i ? i : LUMX_LEVEL_RAW;
    return 0;
}

const cli_opt cli_common_opts[] = {
    CLI_LINE("Common options:"),
    {"threads", 0, CLI_UINT, CLI_AT(cli_state, opts.threads), "N", "worker threads [all cores]",
     .lo = 1, .hi = 256, .expect = "1..256", .flags = CLI_NOHIST},
    {"mem", 0, CLI_SIZE, CLI_AT(cli_state, opts.mem), "SIZE",
     "memory budget, e.g. 512M [1/8 of RAM, 256M..4G]", .lo = 1 << 20, .hi = HUGE_VAL,
     .expect = "a size of at least 1M (e.g. 512M, 2G)"},
    {"tmpdir", 0, CLI_STR, CLI_AT(cli_state, opts.tmpdir), "DIR",
     "where to spill [$TMPDIR or /tmp]"},
    {"level", 0, CLI_CALL, CLI_AT(cli_state, opts.level), "N",
     "zstd level of LMX output, 0 = raw tiles [1]", .parse = common_level,
     .expect = "a zstd level -7..22, or 0 for raw tiles"},
    {"tile", 0, CLI_CALL, CLI_AT(cli_state, opts), "RxC",
     "tile grid of LMX output: 1..2^24 each, at most 256 MiB a\ntile [about 1 MiB tiles, a row of tiles within --mem/4]",
     .parse = common_tile, .expect = "ROWSxCOLS, 1..2^24 each (e.g. 64x1024)"},
    {"dtype", 0, CLI_ENUM, CLI_AT(cli_state, opts.dtype), "T",
     "element type: float32 or float64 [as the input]", .expect = "float32 or float64",
     .names = (const cli_name[]){{"float32", LUMX_F32}, {"float", LUMX_F32}, {"f32", LUMX_F32},
                                 {"float64", LUMX_F64}, {"double", LUMX_F64}, {"f64", LUMX_F64},
                                 {NULL, 0}}},
    {"allow-nonfinite", 0, CLI_FLAG, CLI_AT(cli_state, opts.allow_nonfinite), NULL,
     "pass NaN/Inf through instead of failing"},
    {"no-history", 0, CLI_FLAG, CLI_AT(cli_state, no_history), NULL,
     "do not append this command line to the output header"},
    {"fsync", 0, CLI_OR, CLI_AT(cli_state, opts.stream_flags), NULL,
     "fsync outputs before renaming them into place", .ival = LUMX_STREAM_FSYNC},
    {"force", 'f', CLI_FLAG, CLI_AT(cli_state, force), NULL, "write binary data to a terminal"},
    {"progress", 0, CLI_FLAG, CLI_AT(cli_state, progress), NULL,
     "progress on stderr also when it is not a terminal: a line\nevery second [on a terminal, unless -q]",
     .flags = CLI_NOHIST},
    {"quiet", 'q', CLI_COUNT, CLI_AT(cli_state, quiet), NULL,
     "no report on stderr; warnings about the data stay (-qq: none)"},
    {"help", 0, CLI_HELP_OPT, .help = "this text"},
    {0}};

const cli_opt cli_out_opts[] = {
    {"output", 'o', CLI_STR, CLI_AT(cli_out, path), "FILE", "output [- = stdout]",
     .label = "-o FILE"},
    {"to", 0, CLI_STR, CLI_AT(cli_out, to), "FMT", "lmx, ascii, float, double"},
    {0}};

const cli_opt cli_out_ext_opts[] = {
    {"output", 'o', CLI_STR, CLI_AT(cli_out, path), "FILE",
     "output [- = stdout]; format from the extension or --to", .label = "-o FILE"},
    {"to", 0, CLI_STR, CLI_AT(cli_out, to), "FMT", "lmx, ascii, float, double [lmx for stdout]"},
    {0}};

int cli_open_output(cli_state *st, const char *path, int binary, lumx_stream **out)
{
    *out = NULL;
    if (!strcmp(path, "-") && binary && isatty(1) && !st->force) {
        cli_error(st, "refusing to write binary data to a terminal (redirect it, or use -f)");
        return EXIT_DATA;
    }
    int rc = lumx_stream_open_write(out, path, st->opts.stream_flags);
    if (rc < 0)
        return cli_fail(st, rc);
    return 0;
}

int cli_finish_output(cli_state *st, lumx_stream *s, int rc)
{
    if (rc == 0)
        rc = lumx_stream_commit(s);
    if (rc < 0) {
        cli_fail(st, rc);
        lumx_stream_close(s);
        return EXIT_DATA;
    }
    lumx_stream_close(s);
    return 0;
}

int cli_open_input(cli_state *st, const char *path, lumx_source **out)
{
    int rc = lumx_open(out, path, LUMX_STREAM_ALLOW_CMD, &st->opts);
    if (rc < 0)
        return cli_fail(st, rc);
    return 0;
}

int cli_open_inputs(cli_state *st, char **paths, size_t n, lumx_source **out)
{
    for (size_t i = 0; i < n; i++) {
        int ret = cli_open_input(st, paths[i], &out[i]);
        if (ret) {
            while (i--)
                lumx_source_free(out[i]);
            return ret;
        }
    }
    return 0;
}

lumx_opts cli_input_opts(const cli_state *st)
{
    lumx_opts io = st->opts;
    io.tile_rows = io.tile_cols = 0;
    return io;
}

int cli_output_header(cli_state *st, const lumx_header *h, lumx_header *out)
{
    int rc = lumx_header_copy(out, h);
    /* cli_init could not record the command line (out of memory): fail
     * rather than write an output whose history silently lacks it */
    if (rc == 0 && !st->no_history && !st->cmdline)
        rc = lumx_fail(LUMX_ENOMEM, "out of memory recording the command line");
    if (rc == 0 && !st->no_history)
        rc = lumx_header_add_history(out, st->cmdline);
    if (rc < 0) {
        lumx_header_free(out);
        return cli_fail(st, rc);
    }
    return 0;
}

static int set_header_key(lumx_header *h, const char *key, const char *val)
{
    size_t len = strlen(key) + strlen(val) + 2;
    char *t = cli_calloc(len + 1, 1);
    if (!t)
        return LUMX_ENOMEM;
    snprintf(t, len + 1, "%s=%s\n", key, val);
    int rc = lumx_header_meta_parse(h, t, len);
    free(t);
    return rc;
}

int cli_keys_opt(const cli_opt *o, void *member, const char *val)
{
    cli_keys *k = member;
    const char *eq = strchr(val, '=');
    if (o->ival && (!eq || eq == val))
        return lumx_fail(LUMX_EARG, "expected KEY=VALUE, got \"%s\"", val);
    if (k->n == sizeof k->key / sizeof *k->key)
        return lumx_fail(LUMX_EARG, "more than %zu header options", k->n);
    k->key[k->n] = o->ival ? NULL : o->name;
    k->val[k->n++] = val;
    return 0;
}

int cli_keys_apply(const cli_keys *k, lumx_header *h)
{
    int rc = 0;
    for (size_t i = 0; i < k->n && rc == 0; i++) {
        if (k->key[i]) {
            rc = set_header_key(h, k->key[i], k->val[i]);
        } else {
            const char *v = k->val[i], *eq = strchr(v, '=');
            char key[128];
            snprintf(key, sizeof key, "meta.%.*s", (int)(eq - v), v);
            rc = lumx_meta_add(&h->meta, key, eq + 1);
        }
    }
    return rc;
}

lumx_format cli_tty_format(const cli_state *st, const char *outp, lumx_format f)
{
    /* what Radiance's tools show a person: the numbers, not bytes that
     * garble the terminal; redirected, the same command writes f */
    if (!strcmp(outp, "-") && lumx_format_is_binary(f) && !st->force && isatty(1))
        return LUMX_FMT_RAD_ASCII;
    return f;
}

int cli_output_format(cli_state *st, const char *outp, const char *to, lumx_format *f)
{
    *f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, f) < 0)
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    if (*f == LUMX_FMT_AUTO)
        *f = LUMX_FMT_LMX;
    *f = cli_tty_format(st, outp, *f);
    return 0;
}

int cli_write(cli_state *st, lumx_source *src, const char *outp, lumx_format f)
{
    lumx_header oh;
    int ret = cli_output_header(st, lumx_source_header(src), &oh);
    if (ret)
        return ret;
    lumx_stream *os;
    f = cli_tty_format(st, outp, f);
    if ((ret = cli_open_output(st, outp, lumx_format_is_binary(f), &os)) == 0)
        ret = cli_finish_output(st, os, cli_write_watched(st, src, os, &oh, f));
    lumx_header_free(&oh);
    return ret;
}

int cli_emit(cli_state *st, lumx_source *src, const char *outp, lumx_format f)
{
    int ret = cli_write(st, src, outp, f);
    lumx_source_free(src);
    return ret;
}
