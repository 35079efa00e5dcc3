/* SPDX-License-Identifier: MIT */
/* lumx transpose: out-of-core, blocked, within --mem. */
#include "cli.h"

typedef struct transpose_args {
    cli_out out;
} transpose_args;

static const cli_opt transpose_opts[] = {
    CLI_COL(13), CLI_USE(transpose_args, out, cli_out_opts), {0}};

void usage_transpose(FILE *f)
{
    fputs("Usage: lumx transpose [options] IN\n\n"
          "Swap rows and columns (and their axis descriptors), in column strips that\n"
          "fit in --mem: IN is read by random access; a pipe is first spilled to\n"
          "--tmpdir as LMX.\n\n"
          "Options:\n",
          f);
    cli_help(f, transpose_opts);
}

int cmd_transpose(int argc, char **argv)
{
    cli_state st;
    transpose_args a = {.out.path = "-"};
    int ret = cli_start(&st, "transpose", transpose_opts, &a, usage_transpose, argc, argv);
    if (ret || st.done)
        goto out;
    if (st.nops != 1) {
        ret = cli_usage_error(&st, usage_transpose, "expected one input");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    if (f != LUMX_FMT_LMX && !st.opts.tile_cols)
        st.opts.tile_cols = 1u << 24; /* whole rows for Radiance output */
    lumx_source *in, *r;
    lumx_opts io = st.opts;
    io.tile_cols = 0;
    int rc = lumx_open(&in, st.ops[0], LUMX_STREAM_ALLOW_CMD, &io);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    rc = lumx_transpose_new(&r, in, &st.opts);
    ret = rc < 0 ? cli_fail(&st, rc) : cli_emit(&st, r, a.out.path, f);
out:
    cli_done(&st);
    return ret;
}
