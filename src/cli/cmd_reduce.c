/* SPDX-License-Identifier: MIT */
/* lumx sum / mean / max / min: reductions over rows or columns. */
#include <string.h>

#include "cli.h"

typedef struct reduce_args {
    int axis;
    cli_out out;
} reduce_args;

static const cli_opt reduce_opts[] = {
    CLI_COL(21),
    {"over", 0, CLI_ENUM, CLI_AT(reduce_args, axis), "rows|cols",
     "which axis disappears [required]", .expect = "rows or cols",
     .names = (const cli_name[]){{"rows", LUMX_OVER_ROWS},
                                 {"cols", LUMX_OVER_COLS},
                                 {"columns", LUMX_OVER_COLS},
                                 {NULL, 0}}},
    CLI_USE(reduce_args, out, cli_out_opts),
    {0}};

static void usage_red(FILE *f, const char *name)
{
    fprintf(f,
            "Usage: lumx %s [options] --over rows|cols IN\n\n"
            "The %s over the rows (one value per column: a 1 x N result, e.g. over all\n"
            "sensors for each hour) or over the columns (one value per row: N x 1,\n"
            "e.g. over the year for each sensor), per component.\n%s\n\n"
            "Options:\n",
            name, name,
            !strcmp(name, "max") || !strcmp(name, "min")
                ? "A NaN in the input is an error, as in a sum (--allow-nonfinite: NaN out)."
                : "Sums in float64.");
    cli_help(f, reduce_opts);
}
void usage_sum(FILE *f) { usage_red(f, "sum"); }
void usage_mean(FILE *f) { usage_red(f, "mean"); }
void usage_max(FILE *f) { usage_red(f, "max"); }
void usage_min(FILE *f) { usage_red(f, "min"); }

static int run(int argc, char **argv, const char *name, lumx_reduce_op op, void (*usage)(FILE *))
{
    cli_state st;
    reduce_args a = {.axis = -1, .out.path = "-"};
    int ret = cli_start(&st, name, reduce_opts, &a, usage, argc, argv);
    if (ret || st.done)
        goto out;
    if (st.nops != 1 || a.axis < 0) {
        ret = cli_usage_error(&st, usage, "expected --over rows|cols and one input");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    lumx_source *in, *r;
    if ((ret = cli_open_input(&st, st.ops[0], &in)) != 0)
        goto out;
    int rc = lumx_reduce_new(&r, in, op, (lumx_reduce_axis)a.axis, &st.opts);
    ret = rc < 0 ? cli_fail(&st, rc) : cli_emit(&st, r, a.out.path, f);
out:
    cli_done(&st);
    return ret;
}

int cmd_sum(int argc, char **argv) { return run(argc, argv, "sum", LUMX_RED_SUM, usage_sum); }
int cmd_mean(int argc, char **argv) { return run(argc, argv, "mean", LUMX_RED_MEAN, usage_mean); }
int cmd_max(int argc, char **argv) { return run(argc, argv, "max", LUMX_RED_MAX, usage_max); }
int cmd_min(int argc, char **argv) { return run(argc, argv, "min", LUMX_RED_MIN, usage_min); }
