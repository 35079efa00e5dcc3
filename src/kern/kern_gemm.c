/* SPDX-License-Identifier: MIT */
/*
 * GEMM on one tile through BLAS, single-threaded: lumx parallelises over
 * tiles itself, so that the bytes of a result do not depend on the number
 * of threads (each tile is computed by the same call whatever runs it).
 * No I/O, no allocation.
 */
#include <cblas.h>
#include <pthread.h>

#include "kern.h"

static pthread_once_t blas_once = PTHREAD_ONCE_INIT;

static void blas_init(void)
{
#ifdef OPENBLAS_VERSION
    openblas_set_num_threads(1);
#endif
}

void lumx_kern_blas_init(void) { pthread_once(&blas_once, blas_init); }

void lumx_kern_sgemm(size_t m, size_t n, size_t k, const float *a, size_t lda, const float *b,
                     size_t ldb, float beta, float *c, size_t ldc)
{
    if (!m || !n)
        return;
    if (!k) {
        for (size_t i = 0; i < m; i++)
            for (size_t j = 0; j < n; j++)
                c[i * ldc + j] = beta == 0 ? 0 : beta * c[i * ldc + j];
        return;
    }
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (blasint)m, (blasint)n, (blasint)k, 1.0f,
                a, (blasint)lda, b, (blasint)ldb, beta, c, (blasint)ldc);
}

void lumx_kern_dgemm(size_t m, size_t n, size_t k, const double *a, size_t lda, const double *b,
                     size_t ldb, double beta, double *c, size_t ldc)
{
    if (!m || !n)
        return;
    if (!k) {
        for (size_t i = 0; i < m; i++)
            for (size_t j = 0; j < n; j++)
                c[i * ldc + j] = beta == 0 ? 0 : beta * c[i * ldc + j];
        return;
    }
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (blasint)m, (blasint)n, (blasint)k, 1.0,
                a, (blasint)lda, b, (blasint)ldb, beta, c, (blasint)ldc);
}
