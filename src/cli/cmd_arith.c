/* SPDX-License-Identifier: MIT */
/* lumx add / sub / mul / div / scale: element-wise arithmetic. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct arith_args {
    cli_out out;
    double factors[LUMX_MAX_NCOMP];
    size_t nf;
} arith_args;

/* -s F[,F...]: up to one factor per component (a trailing comma is allowed). */
static int parse_factors(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    arith_args *a = m;
    a->nf = 0;
    while (*s && a->nf < LUMX_MAX_NCOMP) {
        char *e;
        double v = strtod(s, &e);
        if (e == s || !isfinite(v) || (*e && *e != ','))
            return LUMX_EARG;
        a->factors[a->nf++] = v;
        s = *e ? e + 1 : e;
    }
    return 0;
}

static const cli_opt arith_opts[] = {
    CLI_COL(13), CLI_USE(arith_args, out, cli_out_ext_opts), {0}};
static const cli_opt scale_opts[] = {
    CLI_COL(13),
    CLI_USE(arith_args, out, cli_out_ext_opts),
    {"scale", 's', CLI_CALL, CLI_WHOLE(arith_args), "F[,F...]",
     "factor, one for all components or one per component", .label = "-s F[,F...]",
     .parse = parse_factors, .expect = "numbers separated by commas"},
    {0}};

static void usage_common(FILE *f, const char *name, const char *what, const char *args)
{
    int scale = !strcmp(name, "scale"), by_one = !strcmp(name, "mul") || !strcmp(name, "div");
    fprintf(f,
            "Usage: lumx %s [options] %s\n\n%s\n%s"
            "Arithmetic in float64, one rounding to the output type (float64 if any\n"
            "input is).\n\n"
            "Options:\n",
            name, args, what,
            scale    ? ""
            : by_one ? "Inputs must have equal dimensions; B may have one component, which\n"
                       "applies to all.  "
                     : "Inputs must have equal dimensions.  ");
    cli_help(f, scale ? scale_opts : arith_opts);
}

void usage_add(FILE *f)
{
    usage_common(f, "add", "Sum of matrices, element by element (e.g. window groups).", "A B [C ...]");
}
void usage_sub(FILE *f)
{
    usage_common(f, "sub", "A minus B (minus C ...), element by element.", "A B [C ...]");
}
void usage_mul(FILE *f) { usage_common(f, "mul", "Element-wise product of A and B.", "A B"); }
void usage_div(FILE *f)
{
    usage_common(f, "div", "Element-wise quotient A / B; x / 0 gives 0 and is reported.", "A B");
}
void usage_scale(FILE *f) { usage_common(f, "scale", "Multiply every value by a factor.", "-s F IN"); }

static int run(int argc, char **argv, const char *name, lumx_arith op, void (*usage)(FILE *))
{
    cli_state st;
    arith_args a = {.out.path = "-"};
    const cli_opt *opts = op == LUMX_SCALE ? scale_opts : arith_opts;
    int ret = cli_start(&st, name, opts, &a, usage, argc, argv);
    if (ret || st.done)
        goto out;
    size_t n = (size_t)st.nops;
    size_t need = op == LUMX_SCALE ? 1 : 2;
    if (n < need || (op >= LUMX_MUL && n != need) || n > 256) {
        ret = cli_usage_error(&st, usage, "expected %s input%s", op == LUMX_SCALE ? "one" : op >= LUMX_MUL ? "two" : "two or more",
                              op == LUMX_SCALE ? "" : "s");
        goto out;
    }
    if (op == LUMX_SCALE && !a.nf) {
        ret = cli_usage_error(&st, usage, "scale needs -s FACTOR");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    lumx_source *in[256];
    if ((ret = cli_open_inputs(&st, st.ops, n, in)) != 0)
        goto out;
    lumx_source *r;
    int rc = lumx_arith_new(&r, op, in, n, a.factors, a.nf, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    /* the count of zero divides is known once the source is drained */
    ret = cli_write(&st, r, a.out.path, f);
    uint64_t z = lumx_arith_zero_divides(r);
    if (z && st.quiet < 2)
        cli_error(&st, "warning: %llu division%s by zero gave 0", (unsigned long long)z,
                  z == 1 ? "" : "s");
    lumx_source_free(r);
out:
    cli_done(&st);
    return ret;
}

int cmd_add(int argc, char **argv) { return run(argc, argv, "add", LUMX_ADD, usage_add); }
int cmd_sub(int argc, char **argv) { return run(argc, argv, "sub", LUMX_SUB, usage_sub); }
int cmd_mul(int argc, char **argv) { return run(argc, argv, "mul", LUMX_MUL, usage_mul); }
int cmd_div(int argc, char **argv) { return run(argc, argv, "div", LUMX_DIV, usage_div); }
int cmd_scale(int argc, char **argv) { return run(argc, argv, "scale", LUMX_SCALE, usage_scale); }
