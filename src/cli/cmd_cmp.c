/* SPDX-License-Identifier: MIT */
/* lumx cmp: compare two matrices within tolerances (the role of radcompare). */
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_cmp(FILE *f)
{
    fprintf(f,
            "Usage: lumx cmp [options] A B\n\n"
            "Compare two matrices (any formats lumx reads) value by value.  A value\n"
            "passes when |a-b| <= atol + rtol*max(|a|,|b|); NaN matches only NaN and an\n"
            "infinity only the same infinity.  With --rms, the relative RMS difference\n"
            "sqrt(sum (a-b)^2 / sum (a^2+b^2)/2) must also stay within the bound.\n"
            "Prints one line about the worst value; exits 0 when the matrices agree,\n"
            "1 when they differ (or cannot be read), 2 on a usage error.\n\n"
            "Options:\n"
            "  --rtol R   relative tolerance per value [1e-6]\n"
            "  --atol A   absolute tolerance per value [0]\n"
            "  --rms X    bound on the relative RMS difference [off]\n"
            "  --exact    values must be bit-identical (-0 differs from +0)\n\n" CLI_GLOBAL_HELP);
}

enum { OPT_RTOL = 1, OPT_ATOL, OPT_RMS, OPT_EXACT };

int cmd_cmp(int argc, char **argv)
{
    static const struct option lopts[] = {{"rtol", required_argument, NULL, OPT_RTOL},
                                          {"atol", required_argument, NULL, OPT_ATOL},
                                          {"rms", required_argument, NULL, OPT_RMS},
                                          {"exact", no_argument, NULL, OPT_EXACT},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "cmp", argc, argv);
    lumx_cmp_opts co = {.rtol = 1e-6, .atol = 0, .rms = -1};
    int c, ret = EXIT_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        double v;
        switch (c) {
        case OPT_RTOL:
        case OPT_ATOL:
        case OPT_RMS:
            if (lumx_parse_double(optarg, &v) < 0 || !(v >= 0) || !isfinite(v)) {
                ret = cli_usage_error(&st, usage_cmp, "expected a tolerance >= 0, got \"%s\"",
                                      optarg);
                goto out;
            }
            *(c == OPT_RTOL ? &co.rtol : c == OPT_ATOL ? &co.atol : &co.rms) = v;
            break;
        case OPT_EXACT: co.exact = 1; break;
        case OPT_HELP: usage_cmp(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_cmp, "bad option"); goto out;
        }
    }
    if (argc - optind != 2) {
        ret = cli_usage_error(&st, usage_cmp, "expected two matrices");
        goto out;
    }
    const char *pa = argv[optind], *pb = argv[optind + 1];
    lumx_source *a = NULL, *b = NULL;
    if ((ret = cli_open_input(&st, pa, &a)) != 0)
        goto out;
    if ((ret = cli_open_input(&st, pb, &b)) != 0) {
        lumx_source_free(a);
        goto out;
    }
    lumx_cmp_result r;
    int rc = lumx_cmp(a, b, &co, &st.opts, &r);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
    } else if (r.dims_differ) {
        const lumx_header *ha = lumx_source_header(a), *hb = lumx_source_header(b);
        if (!st.quiet)
            printf("%s %s: shapes differ: %llu x %llu x %u vs %llu x %llu x %u\n", pa, pb,
                   (unsigned long long)ha->nrows, (unsigned long long)ha->ncols, ha->ncomp,
                   (unsigned long long)hb->nrows, (unsigned long long)hb->ncols, hb->ncomp);
        ret = EXIT_DATA;
    } else {
        if (!st.quiet) {
            printf("%s %s: %s: %llu values, %llu outside tolerance; max |a-b| %.3g, max rel %.3g; "
                   "worst at row %llu col %llu comp %u: %.9g vs %.9g; rel rms %.3g\n",
                   pa, pb, r.pass ? "same" : "differ", (unsigned long long)r.nvalues,
                   (unsigned long long)r.nbad, r.max_abs, r.max_rel, (unsigned long long)r.worst_row,
                   (unsigned long long)r.worst_col, r.worst_comp, r.worst_a, r.worst_b,
                   r.rel_rms);
        }
        ret = r.pass ? EXIT_OK : EXIT_DATA;
    }
    lumx_source_free(a);
    lumx_source_free(b);
out:
    cli_done(&st);
    return ret;
}
