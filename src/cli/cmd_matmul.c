/* SPDX-License-Identifier: MIT */
/* lumx matmul: chains of matrix products, in the cheapest order. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_matmul(FILE *f)
{
    fprintf(f,
            "Usage: lumx matmul [options] A B [C ...]\n\n"
            "Multiply a chain of matrices (any formats lumx reads).  Components multiply\n"
            "per channel (3 x 3 -> 3); a 1-component operand broadcasts.  The columns of\n"
            "each operand must chain with the rows of the next: counts equal, and axis\n"
            "descriptors compatible (Klems with Klems of the same basis and orientation,\n"
            "sky with sky of the same subdivision); a mismatch prints both descriptors.\n"
            "The association order is chosen from the dimensions by cost; the first\n"
            "operand is streamed when that order allows it (its rows are read once),\n"
            "the rest is held in memory within --mem.\n\n"
            "Options:\n"
            "  -o FILE     output [- = stdout]; format from the extension or --to\n"
            "  --to FMT    lmx, ascii, float, double [lmx for stdout]\n"
            "  --exact     accumulate in float64 throughout\n"
            "  --float     float32 GEMM everywhere (fastest, least accurate)\n"
            "              [default: float32 where no factor is negative, float64\n"
            "              otherwise, sums across blocks in float64]\n"
            "  --force     multiply even when the axis descriptors do not chain\n"
            "  -v          report the order, the work done and skipped, and the time\n\n"
            CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1, OPT_EXACT, OPT_FLOAT, OPT_FORCE_CHAIN };

/* Shared by matmul and timestep: parse, open operands, run, write. */
int cli_run_product(int argc, char **argv, const char *cmd, void (*usage)(FILE *),
                    int (*check)(cli_state *, lumx_source **, size_t));

int cli_run_product(int argc, char **argv, const char *cmd, void (*usage)(FILE *),
                    int (*check)(cli_state *, lumx_source **, size_t))
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"exact", no_argument, NULL, OPT_EXACT},
                                          {"float", no_argument, NULL, OPT_FLOAT},
                                          {"force-chain", no_argument, NULL, OPT_FORCE_CHAIN},
                                          {"output", required_argument, NULL, 'o'},
                                          {"verbose", no_argument, NULL, 'v'},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, cmd, argc, argv);
    const char *to = NULL, *outp = "-";
    lumx_matmul_opts mo = {0};
    int c, ret = EXIT_OK, verbose = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:vfq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g) {
            if (c == 'f')
                mo.force = 1; /* -f/--force also lets bases that do not chain through */
            continue;
        }
        switch (c) {
        case OPT_TO: to = optarg; break;
        case OPT_EXACT: mo.precision = LUMX_PREC_EXACT; break;
        case OPT_FLOAT: mo.precision = LUMX_PREC_FLOAT; break;
        case OPT_FORCE_CHAIN: mo.force = 1; break;
        case 'o': outp = optarg; break;
        case 'v': verbose = 1; break;
        case OPT_HELP: usage(stdout); goto out;
        default: ret = cli_usage_error(&st, usage, "bad option"); goto out;
        }
    }
    size_t n = (size_t)(argc - optind);
    if (n < 2 || n > 64) {
        ret = cli_usage_error(&st, usage, "expected 2 to 64 operands");
        goto out;
    }
    lumx_format f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, &f) < 0) {
        ret = cli_usage_error(&st, usage, "%s", lumx_errmsg());
        goto out;
    }
    if (f == LUMX_FMT_AUTO)
        f = LUMX_FMT_LMX;
    int stdin_used = 0;
    for (size_t i = 0; i < n; i++)
        if (!strcmp(argv[optind + (int)i], "-") && stdin_used++) {
            ret = cli_usage_error(&st, usage, "stdin (-) can be only one operand");
            goto out;
        }
    lumx_source *ops[64] = {0};
    /* Radiance output is written by whole rows: tiles as wide as the matrix
     * avoid a copy; LMX keeps its usual column tiles for random access. */
    if (f != LUMX_FMT_LMX && !st.opts.tile_cols)
        st.opts.tile_cols = 1u << 24;
    for (size_t i = 0; i < n; i++) {
        lumx_opts io = st.opts;
        io.tile_rows = io.tile_cols = 0;
        int rc = lumx_open(&ops[i], argv[optind + (int)i], LUMX_STREAM_ALLOW_CMD, &io);
        if (rc < 0) {
            ret = cli_fail(&st, rc);
            for (size_t j = 0; j < i; j++)
                lumx_source_free(ops[j]);
            goto out;
        }
    }
    if (check && (ret = check(&st, ops, n)) != 0) {
        for (size_t j = 0; j < n; j++)
            lumx_source_free(ops[j]);
        goto out;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    lumx_source *prod;
    int rc = lumx_matmul_new(&prod, ops, n, &mo, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    lumx_header oh;
    if ((ret = cli_output_header(&st, &prod->hdr, &oh)) != 0) {
        lumx_source_free(prod);
        goto out;
    }
    lumx_stream *os;
    if ((ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0) {
        rc = lumx_write(prod, os, &oh, f, &st.opts);
        ret = cli_finish_output(&st, os, rc);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (verbose && ret == 0) {
        lumx_matmul_info mi;
        if (lumx_matmul_info_get(prod, &mi) == 0)
            fprintf(stderr,
                    "lumx %s: order %s: %.3g multiply-adds a component (left to right: %.3g, "
                    "%.1fx more); %.3g issued; %llu night columns and %llu zero rows skipped, "
                    "%llu zero blocks; %llu float64 calls; %.3f s\n",
                    cmd, mi.order, mi.macs_planned, mi.macs_left_to_right,
                    mi.macs_planned > 0 ? mi.macs_left_to_right / mi.macs_planned : 0,
                    mi.macs_done, (unsigned long long)mi.cols_skipped,
                    (unsigned long long)mi.rows_skipped, (unsigned long long)mi.blocks_skipped,
                    (unsigned long long)mi.calls_f64,
                    (double)(t1.tv_sec - t0.tv_sec) + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-9);
    }
    lumx_header_free(&oh);
    lumx_source_free(prod);
out:
    cli_done(&st);
    return ret;
}

int cmd_matmul(int argc, char **argv)
{
    return cli_run_product(argc, argv, "matmul", usage_matmul, NULL);
}
