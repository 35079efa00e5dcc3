/* SPDX-License-Identifier: MIT */
/*
 * A client of liblumx that knows nothing but the installed headers: the
 * product of Radiance matrices (or any inputs lumx reads), written as LMX.
 *
 *   cc $(pkg-config --cflags lumx) matmul.c $(pkg-config --libs lumx) -o matmul
 *   ./matmul A.mtx B.mtx [C.mtx ...] OUT.lmx
 *
 * What `lumx matmul A B -o OUT.lmx` does, without the front end's options:
 * open the operands by content, let the library choose the order of the
 * chain, stream the product into an output that appears under its name only
 * when it is complete.  tests/cli/api_example.sh builds it from an installed
 * tree with pkg-config and checks the numbers it writes.
 */
#include <stdio.h>
#include <stdlib.h>

#include <lumx/lumx.h>
#include <lumx/lumx_formats.h>
#include <lumx/lumx_ops.h>

static int fail(const char *what)
{
    fprintf(stderr, "matmul: %s: %s\n", what, lumx_errmsg());
    return 1;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "Usage: %s A B [C ...] OUT.lmx\n", argv[0]);
        return 2;
    }
    size_t n = (size_t)argc - 2;
    const char *outp = argv[argc - 1];
    lumx_opts o;
    lumx_opts_init(&o);

    lumx_source **ops = calloc(n, sizeof *ops);
    if (!ops)
        return fail("out of memory");
    for (size_t i = 0; i < n; i++) {
        if (lumx_open(&ops[i], argv[1 + i], 0, &o) < 0) {
            int ret = fail(argv[1 + i]);
            for (size_t j = 0; j < i; j++)
                lumx_source_free(ops[j]);
            free(ops);
            return ret;
        }
    }
    /* the product owns its operands from here on, even when it fails */
    lumx_source *prod = NULL;
    lumx_matmul_opts mo = {.precision = LUMX_PREC_AUTO};
    int rc = lumx_matmul_new(&prod, ops, n, &mo, &o);
    free(ops);
    if (rc < 0)
        return fail("product");

    /* the output's header: the product's, and a line saying how it was made */
    lumx_header h;
    lumx_header_init(&h);
    lumx_stream *os = NULL;
    rc = lumx_header_copy(&h, lumx_source_header(prod));
    if (rc == 0)
        rc = lumx_header_add_history(&h, "examples/api/matmul");
    if (rc == 0)
        rc = lumx_stream_open_write(&os, outp, 0);
    if (rc == 0)
        rc = lumx_lmx_write(prod, os, &h, &o);
    if (rc == 0)
        rc = lumx_stream_commit(os);
    if (rc < 0) {
        int ret = fail(outp);
        lumx_stream_close(os); /* an uncommitted output is removed */
        lumx_header_free(&h);
        lumx_source_free(prod);
        return ret;
    }
    lumx_stream_close(os);

    /* the row count of a streamed first operand is known now that it ended */
    const lumx_header *ph = lumx_source_header(prod);
    lumx_matmul_info mi;
    if (lumx_matmul_info_get(prod, &mi) == 0)
        printf("%s: %llu x %llu x %u, order %s, lumx %s\n", outp, (unsigned long long)ph->nrows,
               (unsigned long long)ph->ncols, (unsigned)ph->ncomp, mi.order, lumx_version());
    lumx_header_free(&h);
    lumx_source_free(prod);
    return 0;
}
