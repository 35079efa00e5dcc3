/* SPDX-License-Identifier: MIT */
/* lumx add / sub / mul / div / scale: element-wise arithmetic. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

static void usage_common(FILE *f, const char *name, const char *what, const char *args)
{
    int scale = !strcmp(name, "scale"), by_one = !strcmp(name, "mul") || !strcmp(name, "div");
    fprintf(f,
            "Usage: lumx %s [options] %s\n\n%s\n%s"
            "Arithmetic in float64, one rounding to the output type (float64 if any\n"
            "input is).\n\n"
            "Options:\n"
            "  -o FILE    output [- = stdout]; format from the extension or --to\n"
            "  --to FMT   lmx, ascii, float, double [lmx for stdout]\n%s\n" CLI_GLOBAL_HELP,
            name, args, what,
            scale    ? ""
            : by_one ? "Inputs must have equal dimensions; B may have one component, which\n"
                       "applies to all.  "
                     : "Inputs must have equal dimensions.  ",
            scale ? "  -s F[,F...] factor, one for all components or one per component\n" : "");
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

enum { OPT_TO = 1 };

static int run(int argc, char **argv, const char *name, lumx_arith op, void (*usage)(FILE *))
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"output", required_argument, NULL, 'o'},
                                          {"scale", required_argument, NULL, 's'},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, name, argc, argv);
    const char *to = NULL, *outp = "-";
    double factors[LUMX_MAX_NCOMP];
    size_t nf = 0;
    int c, ret = EXIT_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:s:fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case OPT_TO: to = optarg; break;
        case 'o': outp = optarg; break;
        case 's': {
            if (op != LUMX_SCALE) {
                ret = cli_usage_error(&st, usage, "-s is for scale");
                goto out;
            }
            char *p = optarg;
            nf = 0;
            while (*p && nf < LUMX_MAX_NCOMP) {
                char *e;
                factors[nf] = strtod(p, &e);
                if (e == p || !isfinite(factors[nf]) || (*e && *e != ',')) {
                    ret = cli_usage_error(&st, usage, "-s: expected numbers separated by commas");
                    goto out;
                }
                nf++;
                p = *e ? e + 1 : e;
            }
            break;
        }
        case OPT_HELP: usage(stdout); goto out;
        default: ret = cli_usage_error(&st, usage, "bad option"); goto out;
        }
    }
    size_t n = (size_t)(argc - optind);
    size_t need = op == LUMX_SCALE ? 1 : 2;
    if (n < need || (op >= LUMX_MUL && n != need) || n > 256) {
        ret = cli_usage_error(&st, usage, "expected %s input%s", op == LUMX_SCALE ? "one" : op >= LUMX_MUL ? "two" : "two or more",
                              op == LUMX_SCALE ? "" : "s");
        goto out;
    }
    if (op == LUMX_SCALE && !nf) {
        ret = cli_usage_error(&st, usage, "scale needs -s FACTOR");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    lumx_source *in[256];
    for (size_t i = 0; i < n; i++)
        if ((ret = cli_open_input(&st, argv[optind + (int)i], &in[i])) != 0) {
            for (size_t j = 0; j < i; j++)
                lumx_source_free(in[j]);
            goto out;
        }
    lumx_source *r;
    int rc = lumx_arith_new(&r, op, in, n, factors, nf, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    /* keep a handle on the count of zero divides: emit frees the source */
    lumx_header oh;
    if ((ret = cli_output_header(&st, lumx_source_header(r), &oh)) == 0) {
        lumx_stream *os;
        if ((ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(&st, os, lumx_write(r, os, &oh, f, &st.opts));
        lumx_header_free(&oh);
        uint64_t z = lumx_arith_zero_divides(r);
        if (z && !st.quiet)
            cli_error(&st, "warning: %llu division%s by zero gave 0", (unsigned long long)z,
                      z == 1 ? "" : "s");
    }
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
