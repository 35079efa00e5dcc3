/* SPDX-License-Identifier: MIT */
/* Option tables (cli.h): from one table per command, the getopt_long arrays,
 * the option lines of --help and typed parsing with uniform messages. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* One option as getopt sees it, and the struct its member lies in. */
typedef struct flat_opt {
    const cli_opt *o;
    char *base;
} flat_opt;

struct cli_parse_mem {
    char **vec; /* argv with [0] = "lumx CMD": getopt's messages name the command */
    struct option *lopts;
    flat_opt *flat;
};

static int integer_kind(cli_kind k)
{
    return k == CLI_SET || k == CLI_OR || k == CLI_INT || k == CLI_UINT || k == CLI_ENUM;
}

static int is_option(cli_kind k)
{
    return k != CLI_END && k != CLI_TEXT && k != CLI_COLUMN && k != CLI_INCLUDE && k != CLI_DOC;
}

static int takes_arg(cli_kind k)
{
    return k != CLI_FLAG && k != CLI_COUNT && k != CLI_SET && k != CLI_OR && k != CLI_HELP_OPT;
}

/* A table entry whose member cannot hold its kind: a mistake in this
 * program's tables, caught by the first run of the command (every --help is
 * tested). */
static const char *table_error(const cli_opt *o)
{
    size_t z = o->size;
    if (!o->name && !o->letter)
        return "an option without a name";
    switch (o->kind) {
    case CLI_FLAG:
    case CLI_COUNT: return z == sizeof(int) ? NULL : "a flag's member is not an int";
    case CLI_STR: return z == sizeof(char *) ? NULL : "a string's member is not a pointer";
    case CLI_DOUBLE: return z == sizeof(double) ? NULL : "a double's member is not a double";
    case CLI_SIZE: return z == sizeof(size_t) ? NULL : "a size's member is not a size_t";
    case CLI_RANGES: return z == sizeof(cli_ranges) ? NULL : "a range list's member is wrong";
    case CLI_ENUM: return !o->names ? "an enumeration without names" : NULL;
    case CLI_CALL: return !o->parse ? "a callback option without a callback" : NULL;
    default: break;
    }
    if (integer_kind(o->kind) && z != 1 && z != 2 && z != 4 && z != 8)
        return "an integer's member has an odd size";
    return NULL;
}

static void store_int(void *p, size_t size, uint64_t v)
{
    /* the low bytes of v (two's complement for a negative value), in the
     * member's own width: memcpy, as the member may be an enum */
    uint8_t b1 = (uint8_t)v;
    uint16_t b2 = (uint16_t)v;
    uint32_t b4 = (uint32_t)v;
    memcpy(p, size == 1 ? (void *)&b1 : size == 2 ? (void *)&b2 : size == 4 ? (void *)&b4 : &v,
           size);
}

static uint64_t load_uint(const void *p, size_t size)
{
    uint8_t b1;
    uint16_t b2;
    uint32_t b4;
    uint64_t b8;
    switch (size) {
    case 1: memcpy(&b1, p, 1); return b1;
    case 2: memcpy(&b2, p, 2); return b2;
    case 4: memcpy(&b4, p, 4); return b4;
    default: memcpy(&b8, p, 8); return b8;
    }
}

/* Within the entry's bounds (lo = hi = 0: none). */
static int in_bounds(const cli_opt *o, double v)
{
    if (o->lo == 0 && o->hi == 0)
        return 1;
    if (o->flags & CLI_GT ? !(v > o->lo) : !(v >= o->lo))
        return 0;
    return o->flags & CLI_LT ? v < o->hi : v <= o->hi;
}

/* What a value must be, when the entry does not say: from its kind and
 * bounds ("an integer 1..256", "a number > 0", "rows, cols or columns"). */
static void default_expect(const cli_opt *o, char *buf, size_t n)
{
    if (o->kind == CLI_ENUM) {
        size_t k = 0, len = 0;
        while (o->names[k].name)
            k++;
        buf[0] = 0;
        for (size_t i = 0; i < k && len < n; i++)
            len += (size_t)snprintf(buf + len, n - len, "%s%s", o->names[i].name,
                                    i + 2 < k ? ", " : i + 2 == k ? " or " : "");
        return;
    }
    const char *what = o->kind == CLI_DOUBLE ? "a number"
                       : o->kind == CLI_SIZE ? "a size"
                       : o->kind == CLI_UINT ? "a non-negative integer"
                       : o->kind == CLI_INT  ? "an integer"
                                             : "a value";
    int has_lo = o->lo != 0 || o->hi != 0, has_hi = has_lo && o->hi != HUGE_VAL;
    if (o->kind == CLI_UINT && has_lo && o->lo >= 0)
        what = "an integer";
    if (!has_lo)
        snprintf(buf, n, "%s", what);
    else if (has_hi && !(o->flags & (CLI_GT | CLI_LT)))
        snprintf(buf, n, "%s %.10g..%.10g", what, o->lo, o->hi);
    else if (has_hi)
        snprintf(buf, n, "%s %s %.10g and %s %.10g", what, o->flags & CLI_GT ? ">" : ">=", o->lo,
                 o->flags & CLI_LT ? "<" : "<=", o->hi);
    else
        snprintf(buf, n, "%s %s %.10g", what, o->flags & CLI_GT ? ">" : ">=", o->lo);
}

/* "lumx CMD: --opt: expected WHAT, got "ARG"", exit 2. */
static int bad_value(const cli_state *st, const cli_opt *o, const char *typed, const char *arg)
{
    char buf[256];
    const char *what = o->expect;
    if (!what) {
        default_expect(o, buf, sizeof buf);
        what = buf;
    }
    cli_error(st, "%s: expected %s, got \"%s\"", typed, what, arg);
    return EXIT_USAGE;
}

/* Apply one option.  0, or an exit status. */
/* word: the argument getopt_long read the option from (for the history) */
static int apply(cli_state *st, const flat_opt *fo, const char *typed, const char *arg,
                 const char *word)
{
    const cli_opt *o = fo->o;
    void *m = fo->base + o->off;
    int i;
    uint64_t u;
    double d;
    size_t z;
    int rc = 0;
    switch (o->kind) {
    case CLI_FLAG: *(int *)m = 1; break;
    case CLI_COUNT: *(int *)m += *(int *)m < 9; break;
    case CLI_SET: store_int(m, o->size, (uint64_t)(int64_t)o->ival); break;
    case CLI_OR: store_int(m, o->size, load_uint(m, o->size) | (uint64_t)(int64_t)o->ival); break;
    case CLI_STR: *(const char **)m = arg; break;
    case CLI_INT:
        if (lumx_parse_int(arg, &i) < 0 || !in_bounds(o, i) ||
            (o->size < sizeof(int64_t) && (i < -(INT64_C(1) << (8 * o->size - 1)) ||
                                           i >= (INT64_C(1) << (8 * o->size - 1)))))
            return bad_value(st, o, typed, arg);
        store_int(m, o->size, (uint64_t)(int64_t)i);
        break;
    case CLI_UINT:
        if (lumx_parse_u64(arg, &u) < 0 || !in_bounds(o, (double)u) ||
            (o->size < sizeof(uint64_t) && u >> (8 * o->size)))
            return bad_value(st, o, typed, arg);
        store_int(m, o->size, u);
        break;
    case CLI_DOUBLE:
        if (lumx_parse_double(arg, &d) < 0 || !isfinite(d) || !in_bounds(o, d))
            return bad_value(st, o, typed, arg);
        *(double *)m = d;
        break;
    case CLI_SIZE:
        if (lumx_parse_size(arg, &z) < 0 || !in_bounds(o, (double)z))
            return bad_value(st, o, typed, arg);
        *(size_t *)m = z;
        break;
    case CLI_ENUM: {
        const cli_name *nm = o->names;
        while (nm->name && strcmp(nm->name, arg))
            nm++;
        if (!nm->name)
            return bad_value(st, o, typed, arg);
        store_int(m, o->size, (uint64_t)(int64_t)nm->value);
        break;
    }
    case CLI_RANGES: {
        cli_ranges *r = m;
        free(r->v);
        r->v = NULL;
        r->n = 0;
        rc = lumx_ranges_parse(arg, &r->v, &r->n);
        if (rc == LUMX_EARG)
            return bad_value(st, o, typed, arg);
        break;
    }
    case CLI_CALL:
        lumx_errclear();
        rc = o->parse(o, m, arg);
        if (rc == LUMX_EARG && (o->expect || !*lumx_errmsg()))
            return bad_value(st, o, typed, arg);
        if (rc == LUMX_EARG) {
            cli_error(st, "%s: %s", typed, lumx_errmsg());
            return EXIT_USAGE;
        }
        break;
    default: break;
    }
    if (rc < 0)
        return cli_fail(st, rc);
    if (o->seen)
        *(int *)(fo->base + o->seen - 1) = 1;
    if (o->flags & CLI_NOHIST)
        cli_history_drop_word(st, arg ? arg : word, arg != NULL);
    return 0;
}

/* The options of a table and those it includes, in order. */
static size_t flatten(const cli_opt *t, char *base, flat_opt *out, size_t n)
{
    for (; t->kind != CLI_END; t++) {
        if (t->kind == CLI_INCLUDE)
            n = flatten(t->sub, base + t->off, out, n);
        else if (is_option(t->kind)) {
            if (out)
                out[n] = (flat_opt){t, base};
            n++;
        }
    }
    return n;
}

void cli_parse_free(cli_state *st)
{
    if (!st->pm)
        return;
    free(st->pm->vec);
    free(st->pm->lopts);
    free(st->pm->flat);
    free(st->pm);
    st->pm = NULL;
}

int cli_parse(cli_state *st, const cli_opt *opts, void *args, void (*usage)(FILE *), int argc,
              char **argv)
{
    cli_parse_free(st);
    size_t nc = flatten(opts, args, NULL, 0);
    size_t n = nc + flatten(cli_common_opts, (char *)st, NULL, 0);
    struct cli_parse_mem *pm = cli_calloc(1, sizeof *pm);
    if (!pm)
        return cli_fail(st, LUMX_ENOMEM);
    st->pm = pm;
    pm->vec = cli_calloc((size_t)argc + 1, sizeof *pm->vec);
    pm->lopts = cli_calloc(n + 1, sizeof *pm->lopts);
    pm->flat = cli_calloc(n, sizeof *pm->flat);
    char shorts[2 + 3 * 64];
    if (!pm->vec || !pm->lopts || !pm->flat)
        return cli_fail(st, LUMX_ENOMEM);
    flatten(opts, args, pm->flat, 0);
    flatten(cli_common_opts, (char *)st, pm->flat + nc, 0);
    size_t ns = 0, nl = 0;
    for (size_t i = 0; i < n; i++) {
        const cli_opt *o = pm->flat[i].o;
        const char *why = table_error(o);
        for (size_t j = 0; j < i && !why; j++) {
            const cli_opt *p = pm->flat[j].o;
            if ((o->name && p->name && !strcmp(o->name, p->name)) ||
                (o->letter && o->letter == p->letter))
                why = "defined twice";
        }
        if (why || ns + 3 >= sizeof shorts) {
            char nm[64];
            if (o->name)
                snprintf(nm, sizeof nm, "--%s", o->name);
            else
                snprintf(nm, sizeof nm, "-%c", o->letter);
            cli_error(st, "internal error: option %s: %s", nm, why ? why : "too many letters");
            return EXIT_DATA;
        }
        if (o->letter) {
            shorts[ns++] = o->letter;
            if (takes_arg(o->kind))
                shorts[ns++] = ':';
        }
        if (o->name)
            pm->lopts[nl++] = (struct option){o->name, takes_arg(o->kind) ? required_argument
                                                                           : no_argument,
                                              NULL, 256 + (int)i};
    }
    shorts[ns] = 0;
    snprintf(st->prog, sizeof st->prog, "lumx %s", st->cmd);
    pm->vec[0] = st->prog;
    for (int i = 1; i < argc; i++)
        pm->vec[i] = argv[i];
    int c;
    optind = 1;
    opterr = 1;
    while ((c = getopt_long(argc, pm->vec, shorts, pm->lopts, NULL)) != -1) {
        const flat_opt *fo = NULL;
        if (c >= 256 && (size_t)(c - 256) < n)
            fo = &pm->flat[c - 256];
        for (size_t i = 0; !fo && c != '?' && i < n; i++)
            if (pm->flat[i].o->letter == c)
                fo = &pm->flat[i];
        if (!fo) {
            /* getopt said what (naming "lumx CMD") */
            usage(stderr);
            return EXIT_USAGE;
        }
        if (fo->o->kind == CLI_HELP_OPT) {
            usage(stdout);
            st->done = 1;
            return EXIT_OK;
        }
        char typed[64];
        if (c >= 256)
            snprintf(typed, sizeof typed, "--%s", fo->o->name);
        else
            snprintf(typed, sizeof typed, "-%c", c);
        int ret = apply(st, fo, typed, optarg, pm->vec[optind - 1]);
        if (ret)
            return ret;
    }
    st->ops = pm->vec + optind;
    st->nops = argc - optind;
    return 0;
}

int cli_dims_parse(const char *s, int nmin, int nmax, uint64_t max, uint64_t *v)
{
    int n = 0;
    for (;;) {
        if (n == nmax || *s < '0' || *s > '9')
            return -1;
        uint64_t x = 0;
        for (; *s >= '0' && *s <= '9'; s++) {
            uint64_t d = (uint64_t)(*s - '0');
            if (x > (max - d) / 10)
                return -1;
            x = x * 10 + d;
        }
        if (!x || x > max)
            return -1;
        v[n++] = x;
        if (!*s)
            return n >= nmin ? n : -1;
        if (*s != 'x' && *s != 'X')
            return -1;
        s++;
    }
}

int cli_dims2_parse(const char *s, uint64_t max, uint32_t *a, uint32_t *b)
{
    uint64_t v[2];
    if (cli_dims_parse(s, 2, 2, max, v) < 0)
        return LUMX_EARG;
    *a = (uint32_t)v[0];
    *b = (uint32_t)v[1];
    return 0;
}

/* ---- --help ----------------------------------------------------------------- */

static void help_line(FILE *f, const cli_opt *o, int col, int indent_long)
{
    char label[160];
    if (o->label)
        snprintf(label, sizeof label, "%s", o->label);
    else if (o->name && o->letter)
        snprintf(label, sizeof label, "-%c, --%s%s%s", o->letter, o->name, o->arg ? " " : "",
                 o->arg ? o->arg : "");
    else if (o->name)
        snprintf(label, sizeof label, "%*s--%s%s%s", indent_long ? 4 : 0, "", o->name,
                 o->arg ? " " : "", o->arg ? o->arg : "");
    else
        snprintf(label, sizeof label, "-%c%s%s", o->letter, o->arg ? " " : "",
                 o->arg ? o->arg : "");
    int len = 2 + (int)strlen(label);
    /* the text at the column; one space after a label that ends there, two
     * after one that runs past it */
    fprintf(f, "  %s%*s", label, len < col ? col - len : len == col ? 1 : 2, "");
    for (const char *h = o->help; *h; h++) {
        fputc(*h, f);
        if (*h == '\n')
            fprintf(f, "%*s", col, "");
    }
    fputc('\n', f);
}

static void help_table(FILE *f, const cli_opt *t, int *col, int *indent_long)
{
    for (; t->kind != CLI_END; t++) {
        if (t->kind == CLI_COLUMN) {
            *col = t->ival;
            *indent_long = (t->flags & CLI_INDENT_LONG) != 0;
        } else if (t->kind == CLI_TEXT) {
            fprintf(f, "%s\n", t->help);
        } else if (t->kind == CLI_INCLUDE) {
            int c = *col, il = *indent_long;
            help_table(f, t->sub, &c, &il);
        } else if (t->help) {
            help_line(f, t, *col, *indent_long);
        }
    }
}

void cli_help(FILE *f, const cli_opt *opts)
{
    int col = 21, il = 0;
    help_table(f, opts, &col, &il);
    fputc('\n', f);
    col = 21;
    il = 0;
    help_table(f, cli_common_opts, &col, &il);
}
