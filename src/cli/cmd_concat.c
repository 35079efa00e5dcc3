/* SPDX-License-Identifier: MIT */
/* lumx concat: stack matrices along rows or columns. */
#include "cli.h"

typedef struct concat_args {
    int cols;
    cli_out out;
} concat_args;

static const cli_opt concat_opts[] = {
    CLI_COL(13),
    {"cols", 0, CLI_FLAG, CLI_AT(concat_args, cols), NULL, "along the columns"},
    CLI_USE(concat_args, out, cli_out_opts),
    {0}};

void usage_concat(FILE *f)
{
    fputs("Usage: lumx concat [options] A B [C ...]\n\n"
          "Stack matrices: below each other (equal columns), or with --cols side by\n"
          "side (equal rows), streaming one row block of each at a time.\n\n"
          "Options:\n",
          f);
    cli_help(f, concat_opts);
}

int cmd_concat(int argc, char **argv)
{
    cli_state st;
    concat_args a = {.out.path = "-"};
    int ret = cli_start(&st, "concat", concat_opts, &a, usage_concat, argc, argv);
    if (ret || st.done)
        goto out;
    size_t n = (size_t)st.nops;
    if (n < 2 || n > 256) {
        ret = cli_usage_error(&st, usage_concat, "expected 2 to 256 inputs");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    lumx_source *in[256], *r;
    if ((ret = cli_open_inputs(&st, st.ops, n, in)) != 0)
        goto out;
    int rc = lumx_concat_new(&r, in, n, a.cols, &st.opts);
    ret = rc < 0 ? cli_fail(&st, rc) : cli_emit(&st, r, a.out.path, f);
out:
    cli_done(&st);
    return ret;
}
