/* SPDX-License-Identifier: MIT */
/* lumx gen: deterministic random matrices for tests and benchmarks. */
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_gen(FILE *f)
{
    fprintf(f,
            "Usage: lumx gen --shape RxC[xK] [options] OUT\n\n"
            "Write a matrix of uniform random values that depend only on the seed and\n"
            "the position, so the same options always give the same matrix.\n\n"
            "Options:\n"
            "  --shape RxC[xK]    rows, columns, components [K = 3]\n"
            "  --seed N           [1]\n"
            "  --range LO:HI      value range [0:1]\n"
            "  --night            zero every column c with c mod 24 outside 6..17\n"
            "  --zero-rows F      make a fraction F of the rows all zero [0]\n"
            "  --to FMT           lmx, ascii, float, double [from OUT's extension; - = lmx]\n"
            "  --rows AXIS, --cols AXIS, --units U, --components C   as for convert\n\n"
            CLI_GLOBAL_HELP);
}

enum { OPT_SHAPE = 1, OPT_SEED, OPT_RANGE, OPT_NIGHT, OPT_ZROWS, OPT_TO, OPT_ROWS, OPT_COLS,
       OPT_UNITS, OPT_COMPS };

int cmd_gen(int argc, char **argv)
{
    static const struct option lopts[] = {{"shape", required_argument, NULL, OPT_SHAPE},
                                          {"seed", required_argument, NULL, OPT_SEED},
                                          {"range", required_argument, NULL, OPT_RANGE},
                                          {"night", no_argument, NULL, OPT_NIGHT},
                                          {"zero-rows", required_argument, NULL, OPT_ZROWS},
                                          {"to", required_argument, NULL, OPT_TO},
                                          {"rows", required_argument, NULL, OPT_ROWS},
                                          {"cols", required_argument, NULL, OPT_COLS},
                                          {"units", required_argument, NULL, OPT_UNITS},
                                          {"components", required_argument, NULL, OPT_COMPS},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "gen", argc, argv);
    lumx_random_opts ro = {.seed = 1, .lo = 0, .hi = 1};
    unsigned long long R = 0, C = 0, K = 3;
    const char *to = NULL, *keys[8][2];
    int nkeys = 0, c, ret = EXIT_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        int n = 0;
        switch (c) {
        case OPT_SHAPE:
            K = 3;
            if ((sscanf(optarg, "%llux%llux%llu%n", &R, &C, &K, &n) != 3 &&
                 (n = 0, sscanf(optarg, "%llux%llu%n", &R, &C, &n) != 2)) ||
                optarg[n] || !R || !C || !K || K > LUMX_MAX_NCOMP) {
                ret = cli_usage_error(&st, usage_gen, "--shape: expected RxC or RxCxK, got \"%s\"",
                                      optarg);
                goto out;
            }
            break;
        case OPT_SEED:
            if (lumx_parse_u64(optarg, &ro.seed) < 0) {
                ret = cli_usage_error(&st, usage_gen, "--seed: expected an integer");
                goto out;
            }
            break;
        case OPT_RANGE:
            if (sscanf(optarg, "%lf:%lf%n", &ro.lo, &ro.hi, &n) != 2 || optarg[n]) {
                ret = cli_usage_error(&st, usage_gen, "--range: expected LO:HI");
                goto out;
            }
            break;
        case OPT_NIGHT: ro.night = 1; break;
        case OPT_ZROWS:
            if (lumx_parse_double(optarg, &ro.zero_rows) < 0 || ro.zero_rows < 0 ||
                ro.zero_rows > 1) {
                ret = cli_usage_error(&st, usage_gen, "--zero-rows: expected 0..1");
                goto out;
            }
            break;
        case OPT_TO: to = optarg; break;
        case OPT_ROWS:
        case OPT_COLS:
        case OPT_UNITS:
        case OPT_COMPS:
            if (nkeys < 8) {
                keys[nkeys][0] = c == OPT_ROWS ? "rows" : c == OPT_COLS ? "cols"
                                                      : c == OPT_UNITS  ? "units"
                                                                        : "components";
                keys[nkeys++][1] = optarg;
            }
            break;
        case OPT_HELP: usage_gen(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_gen, "bad option"); goto out;
        }
    }
    if (!R || argc - optind != 1) {
        ret = cli_usage_error(&st, usage_gen, "expected --shape and OUT");
        goto out;
    }
    const char *outp = argv[optind];
    lumx_format f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, &f) < 0) {
        ret = cli_usage_error(&st, usage_gen, "%s", lumx_errmsg());
        goto out;
    }
    if (f == LUMX_FMT_AUTO)
        f = LUMX_FMT_LMX;
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = R;
    h.ncols = C;
    h.ncomp = (uint32_t)K;
    h.dtype = st.opts.dtype ? st.opts.dtype : LUMX_F32;
    h.tile_rows = st.opts.tile_rows;
    h.tile_cols = st.opts.tile_cols;
    if (!h.tile_rows)
        lumx_header_default_tiles(&h, 0);
    else if (h.tile_cols > h.ncols)
        h.tile_cols = (uint32_t)h.ncols;
    int rc = 0;
    for (int i = 0; i < nkeys && rc == 0; i++)
        rc = cli_set_header_key(&h, keys[i][0], keys[i][1]);
    lumx_source *src = NULL;
    if (rc == 0)
        rc = lumx_random_new(&src, &h, &ro);
    if (rc < 0) {
        /* a bad --rows/--cols/--units is the user's; running out of memory is not */
        ret = rc == LUMX_ENOMEM ? cli_fail(&st, rc)
                                : cli_usage_error(&st, NULL, "%s", lumx_errmsg());
        lumx_header_free(&h);
        goto out;
    }
    lumx_header oh;
    if ((ret = cli_output_header(&st, lumx_source_header(src), &oh)) == 0) {
        lumx_stream *os;
        if ((ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(&st, os, lumx_write(src, os, &oh, f, &st.opts));
        lumx_header_free(&oh);
    }
    lumx_source_free(src);
    lumx_header_free(&h);
out:
    cli_done(&st);
    return ret;
}
