/* SPDX-License-Identifier: MIT */
/* gemm_bare M N K [reps]: time a bare cblas_sgemm (OpenBLAS, its own threads)
 * of the given shape and print "gemm_bare: <seconds> s <GFLOP/s>".  The
 * benchmarks use it as the bound lumx's product is compared against. */
#include <cblas.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(int argc, char **argv)
{
    if (argc < 4)
        return 2;
    size_t m = strtoul(argv[1], NULL, 10), n = strtoul(argv[2], NULL, 10),
           k = strtoul(argv[3], NULL, 10);
    int reps = argc > 4 ? atoi(argv[4]) : 3;
    float *a = malloc(m * k * 4), *b = malloc(k * n * 4), *c = malloc(m * n * 4);
    if (!a || !b || !c)
        return 1;
    for (size_t i = 0; i < m * k; i++)
        a[i] = (float)(i % 97) / 97.0f;
    for (size_t i = 0; i < k * n; i++)
        b[i] = (float)(i % 89) / 89.0f;
    double best = 1e30;
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)m, (int)n, (int)k, 1.0f, a,
                    (int)k, b, (int)n, 0.0f, c, (int)n);
        double t = now() - t0;
        if (t < best)
            best = t;
    }
    printf("gemm_bare: %.4f s %.1f GFLOP/s (checksum %g)\n", best, 2.0 * m * n * k / best / 1e9,
           (double)c[m * n / 2]);
    return 0;
}
