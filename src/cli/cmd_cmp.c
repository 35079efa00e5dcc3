/* SPDX-License-Identifier: MIT */
/* lumx cmp: compare two matrices within tolerances (the role of radcompare). */
#include <math.h>
#include <stdlib.h>

#include "cli.h"

#define TOLERANCE(name, member, arg, help)                                                    \
    {name, 0, CLI_DOUBLE, CLI_AT(lumx_cmp_opts, member), arg, help, .lo = 0, .hi = HUGE_VAL,    \
     .expect = "a tolerance >= 0"}

static const cli_opt cmp_opts[] = {
    CLI_COL(13),
    TOLERANCE("rtol", rtol, "R", "relative tolerance per value [1e-6]"),
    TOLERANCE("atol", atol, "A", "absolute tolerance per value [0]"),
    TOLERANCE("rms", rms, "X", "bound on the relative RMS difference [off]"),
    {"exact", 0, CLI_FLAG, CLI_AT(lumx_cmp_opts, exact), NULL,
     "values must be bit-identical (-0 differs from +0)"},
    {0}};

void usage_cmp(FILE *f)
{
    fputs("Usage: lumx cmp [options] A B\n\n"
          "Compare two matrices (any formats lumx reads) value by value.  A value\n"
          "passes when |a-b| <= atol + rtol*max(|a|,|b|); NaN matches only NaN and an\n"
          "infinity only the same infinity.  With --rms, the relative RMS difference\n"
          "sqrt(sum (a-b)^2 / sum (a^2+b^2)/2) must also stay within the bound.\n"
          "Prints one line about the worst value.  Exit status as cmp(1) and diff(1):\n"
          "0 the matrices agree, 1 they differ, 2 trouble (an input that cannot be\n"
          "read, a usage error).\n\n"
          "Options:\n",
          f);
    cli_help(f, cmp_opts);
}

/* As cmp(1) and diff(1): 0 same, 1 different, 2 trouble, so that a script
 * tells a changed result from a file it could not read. */
enum { CMP_SAME = 0, CMP_DIFFER = 1, CMP_TROUBLE = 2 };

int cmd_cmp(int argc, char **argv)
{
    cli_state st;
    lumx_cmp_opts co = {.rtol = 1e-6, .atol = 0, .rms = -1};
    int ret = cli_start(&st, "cmp", cmp_opts, &co, usage_cmp, argc, argv);
    if (ret || st.done) {
        ret = ret ? CMP_TROUBLE : 0;
        goto out;
    }
    if (st.nops != 2) {
        ret = cli_usage_error(&st, usage_cmp, "expected two matrices");
        goto out;
    }
    const char *pa = st.ops[0], *pb = st.ops[1];
    lumx_source *a = NULL, *b = NULL;
    if (cli_open_input(&st, pa, &a) != 0) {
        ret = CMP_TROUBLE;
        goto out;
    }
    if (cli_open_input(&st, pb, &b) != 0) {
        lumx_source_free(a);
        ret = CMP_TROUBLE;
        goto out;
    }
    lumx_cmp_result r;
    int rc = lumx_cmp(a, b, &co, &st.opts, &r);
    if (rc < 0) {
        cli_fail(&st, rc);
        ret = CMP_TROUBLE;
    } else if (r.dims_differ) {
        const lumx_header *ha = lumx_source_header(a), *hb = lumx_source_header(b);
        if (!st.quiet)
            printf("%s %s: shapes differ: %llu x %llu x %u vs %llu x %llu x %u\n", pa, pb,
                   (unsigned long long)ha->nrows, (unsigned long long)ha->ncols, ha->ncomp,
                   (unsigned long long)hb->nrows, (unsigned long long)hb->ncols, hb->ncomp);
        ret = CMP_DIFFER;
    } else {
        if (!st.quiet) {
            printf("%s %s: %s: %llu values, %llu outside tolerance; max |a-b| %.3g, max rel %.3g; "
                   "worst at row %llu col %llu comp %u: %.9g vs %.9g; rel rms %.3g\n",
                   pa, pb, r.pass ? "same" : "differ", (unsigned long long)r.nvalues,
                   (unsigned long long)r.nbad, r.max_abs, r.max_rel, (unsigned long long)r.worst_row,
                   (unsigned long long)r.worst_col, r.worst_comp, r.worst_a, r.worst_b,
                   r.rel_rms);
        }
        ret = r.pass ? CMP_SAME : CMP_DIFFER;
    }
    lumx_source_free(a);
    lumx_source_free(b);
out:
    cli_done(&st);
    return ret;
}
