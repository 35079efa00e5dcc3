/* SPDX-License-Identifier: MIT */
/* lumx transpose: out-of-core, blocked, within --mem. */
#include "cli.h"

void usage_transpose(FILE *f)
{
    fprintf(f,
            "Usage: lumx transpose [options] IN\n\n"
            "Swap rows and columns (and their axis descriptors), in column strips that\n"
            "fit in --mem: IN is read by random access; a pipe is first spilled to\n"
            "--tmpdir as LMX.\n\n"
            "Options:\n"
            "  -o FILE    output [- = stdout]\n"
            "  --to FMT   lmx, ascii, float, double\n\n" CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1 };

int cmd_transpose(int argc, char **argv)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"output", required_argument, NULL, 'o'},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "transpose", argc, argv);
    const char *to = NULL, *outp = "-";
    int c, ret = EXIT_OK;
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
        case OPT_HELP: usage_transpose(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_transpose, "bad option"); goto out;
        }
    }
    if (argc - optind != 1) {
        ret = cli_usage_error(&st, usage_transpose, "expected one input");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    if (f != LUMX_FMT_LMX && !st.opts.tile_cols)
        st.opts.tile_cols = 1u << 24; /* whole rows for Radiance output */
    lumx_source *in, *r;
    lumx_opts io = st.opts;
    io.tile_cols = 0;
    int rc = lumx_open(&in, argv[optind], LUMX_STREAM_ALLOW_CMD, &io);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    rc = lumx_transpose_new(&r, in, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    ret = cli_emit(&st, r, outp, f);
out:
    cli_done(&st);
    return ret;
}
