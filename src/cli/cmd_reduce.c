/* SPDX-License-Identifier: MIT */
/* lumx sum / mean / max / min: reductions over rows or columns. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void usage_red(FILE *f, const char *name)
{
    fprintf(f,
            "Usage: lumx %s [options] --over rows|cols IN\n\n"
            "The %s over the rows (one value per column: a 1 x N result, e.g. over all\n"
            "sensors for each hour) or over the columns (one value per row: N x 1,\n"
            "e.g. over the year for each sensor), per component.\n%s\n\n"
            "Options:\n"
            "  --over rows|cols   which axis disappears [required]\n"
            "  -o FILE            output [- = stdout]\n"
            "  --to FMT           lmx, ascii, float, double\n\n" CLI_GLOBAL_HELP,
            name, name,
            !strcmp(name, "max") || !strcmp(name, "min")
                ? "A NaN in the input is an error, as in a sum (--allow-nonfinite: NaN out)."
                : "Sums in float64.");
}
void usage_sum(FILE *f) { usage_red(f, "sum"); }
void usage_mean(FILE *f) { usage_red(f, "mean"); }
void usage_max(FILE *f) { usage_red(f, "max"); }
void usage_min(FILE *f) { usage_red(f, "min"); }

enum { OPT_TO = 1, OPT_OVER };

static int run(int argc, char **argv, const char *name, lumx_reduce_op op, void (*usage)(FILE *))
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"output", required_argument, NULL, 'o'},
                                          {"over", required_argument, NULL, OPT_OVER},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, name, argc, argv);
    const char *to = NULL, *outp = "-";
    int c, ret = EXIT_OK, axis = -1;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:fq", lopts, NULL)) != -1) {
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
        case OPT_OVER:
            axis = !strcmp(optarg, "rows") ? LUMX_OVER_ROWS : !strcmp(optarg, "cols") ||
                                                                      !strcmp(optarg, "columns")
                                                                  ? LUMX_OVER_COLS
                                                                  : -2;
            if (axis == -2) {
                ret = cli_usage_error(&st, usage, "--over: rows or cols, not \"%s\"", optarg);
                goto out;
            }
            break;
        case OPT_HELP: usage(stdout); goto out;
        default: ret = cli_usage_error(&st, usage, "bad option"); goto out;
        }
    }
    if (argc - optind != 1 || axis < 0) {
        ret = cli_usage_error(&st, usage, "expected --over rows|cols and one input");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    lumx_source *in, *r;
    if ((ret = cli_open_input(&st, argv[optind], &in)) != 0)
        goto out;
    int rc = lumx_reduce_new(&r, in, op, (lumx_reduce_axis)axis, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    ret = cli_emit(&st, r, outp, f);
out:
    cli_done(&st);
    return ret;
}

int cmd_sum(int argc, char **argv) { return run(argc, argv, "sum", LUMX_RED_SUM, usage_sum); }
int cmd_mean(int argc, char **argv) { return run(argc, argv, "mean", LUMX_RED_MEAN, usage_mean); }
int cmd_max(int argc, char **argv) { return run(argc, argv, "max", LUMX_RED_MAX, usage_max); }
int cmd_min(int argc, char **argv) { return run(argc, argv, "min", LUMX_RED_MIN, usage_min); }
