/* SPDX-License-Identifier: MIT */
/* lumx concat: stack matrices along rows or columns. */
#include "cli.h"

void usage_concat(FILE *f)
{
    fprintf(f,
            "Usage: lumx concat [options] A B [C ...]\n\n"
            "Stack matrices: below each other (equal columns), or with --cols side by\n"
            "side (equal rows), streaming one row block of each at a time.\n\n"
            "Options:\n"
            "  --cols     along the columns\n"
            "  -o FILE    output [- = stdout]\n"
            "  --to FMT   lmx, ascii, float, double\n\n" CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1, OPT_COLS };

int cmd_concat(int argc, char **argv)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"output", required_argument, NULL, 'o'},
                                          {"cols", no_argument, NULL, OPT_COLS},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "concat", argc, argv);
    const char *to = NULL, *outp = "-";
    int c, ret = EXIT_OK, cols = 0;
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
        case OPT_COLS: cols = 1; break;
        case OPT_HELP: usage_concat(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_concat, "bad option"); goto out;
        }
    }
    size_t n = (size_t)(argc - optind);
    if (n < 2 || n > 256) {
        ret = cli_usage_error(&st, usage_concat, "expected 2 to 256 inputs");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    lumx_source *in[256], *r;
    for (size_t i = 0; i < n; i++)
        if ((ret = cli_open_input(&st, argv[optind + (int)i], &in[i])) != 0) {
            for (size_t j = 0; j < i; j++)
                lumx_source_free(in[j]);
            goto out;
        }
    int rc = lumx_concat_new(&r, in, n, cols, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    ret = cli_emit(&st, r, outp, f);
out:
    cli_done(&st);
    return ret;
}
