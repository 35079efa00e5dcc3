/* SPDX-License-Identifier: MIT */
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../common/lumx_internal.h"
#include "cli.h"

static void quote_arg(lumx_sbuf *b, const char *a)
{
    /* Quoted like Radiance's printargs lines (formats/radiance.md §1.7), so
     * the line reads back as a shell command. */
    int need = !*a;
    for (const char *p = a; *p; p++)
        if (*p == ' ' || *p == '\t' || *p == '\n' || ((*p == '"' || *p == '\'') && p != a))
            need = 1;
    if (!need) {
        lumx_sbuf_puts(b, a);
        return;
    }
    char q = strchr(a, '"') ? '\'' : '"';
    lumx_sbuf_putc(b, q);
    lumx_sbuf_puts(b, a);
    lumx_sbuf_putc(b, q);
}

/* The history line: "lumx CMD" and the arguments in their original order,
 * less those cli_global_opt marked as not affecting the output (--threads:
 * the bytes of an output are the same for any thread count, README). */
static char *history_line(const cli_state *st)
{
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_puts(&b, "lumx ");
    lumx_sbuf_puts(&b, st->cmd);
    for (int i = 0; i < st->nargs; i++) {
        int drop = 0;
        for (int k = 0; k < st->ndrop && !drop; k++)
            drop = st->args[i] == st->drop[k];
        if (drop)
            continue;
        lumx_sbuf_putc(&b, ' ');
        quote_arg(&b, st->args[i]);
    }
    return lumx_sbuf_take(&b, NULL);
}

/* LUMX_FAIL_ALLOC_LOG=FILE: at exit, how many allocations the hook saw and
 * which one it failed, so that the sweep of tests/fault/fault_mem.sh knows
 * how far to go and that each of its runs really had an allocation fail. */
static const char *fail_alloc_log;

static void write_fail_alloc_log(void)
{
    uint64_t calls, failed;
    lumx_alloc_hook_stats(&calls, &failed);
    FILE *f = fopen(fail_alloc_log, "w");
    if (!f)
        return;
    fprintf(f, "allocations %llu failed %llu\n", (unsigned long long)calls,
            (unsigned long long)failed);
    fclose(f);
}

void cli_init(cli_state *st, const char *cmd, int argc, char **argv)
{
    memset(st, 0, sizeof *st);
    st->cmd = cmd;
    lumx_opts_init(&st->opts);
    /* getopt_long permutes argv: keep the original order for the history */
    st->nargs = argc > 1 ? argc - 1 : 0;
    st->args = lumx_calloc(st->nargs ? (size_t)st->nargs : 1, sizeof *st->args);
    if (st->args) {
        for (int i = 0; i < st->nargs; i++)
            st->args[i] = argv[i + 1];
        st->cmdline = history_line(st);
    }
    const char *fa = getenv("LUMX_FAIL_ALLOC");
    if (fa && *fa) {
        lumx_alloc_fail_after(strtoull(fa, NULL, 10));
        fail_alloc_log = getenv("LUMX_FAIL_ALLOC_LOG");
        if (fail_alloc_log && *fail_alloc_log)
            atexit(write_fail_alloc_log);
    }
}

/* Leave the option whose argument getopt_long returned in arg out of the
 * history line: the word holding arg ("--threads=N"), or the word arg is and
 * the option word before it ("--threads N").  Found by address among the
 * original arguments, so neither getopt's permutation nor a subcommand's
 * shifted argv matters. */
static void drop_from_history(cli_state *st, const char *arg)
{
    if (!st->args || !arg || st->ndrop + 2 > (int)(sizeof st->drop / sizeof *st->drop))
        return;
    for (int i = 0; i < st->nargs; i++) {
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
    free(st->cmdline);
    st->cmdline = NULL;
    free(st->args);
    st->args = NULL;
}

void cli_error(const cli_state *st, const char *fmt, ...)
{
    fflush(stdout);
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "lumx %s: ", st->cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_fail(const cli_state *st, int rc)
{
    const char *m = lumx_errmsg();
    cli_error(st, "%s", *m ? m : lumx_strerror(rc));
    return EXIT_DATA;
}

int cli_usage_error(const cli_state *st, void (*usage)(FILE *), const char *fmt, ...)
{
    fflush(stdout);
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "lumx %s: ", st->cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    if (usage)
        usage(stderr);
    return EXIT_USAGE;
}

static int parse_tile(const char *s, uint32_t *r, uint32_t *c)
{
    unsigned long a, b;
    char *e;
    errno = 0;
    a = strtoul(s, &e, 10);
    if (e == s || (*e != 'x' && *e != 'X'))
        return -1;
    const char *t = e + 1;
    b = strtoul(t, &e, 10);
    if (e == t || *e || errno || !a || !b || a > (1ul << 24) || b > (1ul << 24))
        return -1;
    *r = (uint32_t)a;
    *c = (uint32_t)b;
    return 0;
}

int cli_global_opt(cli_state *st, int c, const char *arg)
{
    uint64_t u;
    int i;
    switch (c) {
    case OPT_THREADS:
        if (lumx_parse_u64(arg, &u) < 0 || u < 1 || u > 256) {
            cli_error(st, "--threads: expected 1..256, got \"%s\"", arg);
            return -1;
        }
        st->opts.threads = (unsigned)u;
        drop_from_history(st, arg);
        return 1;
    case OPT_MEM:
        if (lumx_parse_size(arg, &st->opts.mem) < 0 || st->opts.mem < (1u << 20)) {
            cli_error(st, "--mem: expected a size of at least 1M (e.g. 512M, 2G), got \"%s\"", arg);
            return -1;
        }
        return 1;
    case OPT_TMPDIR: st->opts.tmpdir = arg; return 1;
    case OPT_LEVEL:
        if (lumx_parse_int(arg, &i) < 0 || i < -7 || i > 22) {
            cli_error(st, "--level: expected a zstd level -7..22, or 0 for raw tiles, got \"%s\"",
                      arg);
            return -1;
        }
        st->opts.level = i ? i : LUMX_LEVEL_RAW;
        return 1;
    case OPT_TILE:
        if (parse_tile(arg, &st->opts.tile_rows, &st->opts.tile_cols) < 0) {
            cli_error(st, "--tile: expected ROWSxCOLS (e.g. 64x1024), got \"%s\"", arg);
            return -1;
        }
        return 1;
    case OPT_DTYPE:
        if (!strcmp(arg, "float32") || !strcmp(arg, "float") || !strcmp(arg, "f32"))
            st->opts.dtype = LUMX_F32;
        else if (!strcmp(arg, "float64") || !strcmp(arg, "double") || !strcmp(arg, "f64"))
            st->opts.dtype = LUMX_F64;
        else {
            cli_error(st, "--dtype: expected float32 or float64, got \"%s\"", arg);
            return -1;
        }
        return 1;
    case OPT_NO_HISTORY: st->no_history = 1; return 1;
    case OPT_ALLOW_NONFINITE: st->opts.allow_nonfinite = 1; return 1;
    case OPT_FSYNC: st->opts.stream_flags |= LUMX_STREAM_FSYNC; return 1;
    case OPT_PROGRESS: st->progress = 1; return 1;
    case 'f': st->force = 1; return 1;
    case 'q': st->quiet = 1; return 1;
    default: return 0;
    }
}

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

int cli_set_header_key(lumx_header *h, const char *key, const char *val)
{
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_printf(&b, "%s=%s\n", key, val);
    size_t len;
    char *t = lumx_sbuf_take(&b, &len);
    if (!t)
        return LUMX_ENOMEM;
    int rc = lumx_header_meta_parse(h, t, len);
    free(t);
    return rc;
}

int cli_output_format(cli_state *st, const char *outp, const char *to, lumx_format *f)
{
    *f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, f) < 0)
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    if (*f == LUMX_FMT_AUTO)
        *f = LUMX_FMT_LMX;
    return 0;
}

int cli_emit(cli_state *st, lumx_source *src, const char *outp, lumx_format f)
{
    lumx_header oh;
    int ret = cli_output_header(st, lumx_source_header(src), &oh);
    if (ret) {
        lumx_source_free(src);
        return ret;
    }
    lumx_stream *os;
    if ((ret = cli_open_output(st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
        ret = cli_finish_output(st, os, lumx_write(src, os, &oh, f, &st->opts));
    lumx_header_free(&oh);
    lumx_source_free(src);
    return ret;
}

int cli_parse_ranges(const char *s, lumx_range **out, size_t *n)
{
    /* "a-b,c,d-e": ascending, inclusive */
    *out = NULL;
    *n = 0;
    size_t cap = 0;
    while (*s) {
        char *e;
        unsigned long long a = strtoull(s, &e, 10), b;
        if (e == s)
            goto bad;
        s = e;
        if (*s == '-') {
            b = strtoull(s + 1, &e, 10);
            if (e == s + 1 || b < a)
                goto bad;
            s = e;
        } else {
            b = a;
        }
        if (*n && a < (*out)[*n - 1].first + (*out)[*n - 1].count)
            goto bad;
        if (*n == cap) {
            cap = cap ? cap * 2 : 8;
            lumx_range *r = lumx_realloc(*out, cap * sizeof *r);
            if (!r)
                goto bad;
            *out = r;
        }
        (*out)[(*n)++] = (lumx_range){a, b - a + 1};
        if (*s == ',')
            s++;
        else if (*s)
            goto bad;
    }
    if (*n)
        return 0;
bad:
    free(*out);
    *out = NULL;
    *n = 0;
    return -1;
}
