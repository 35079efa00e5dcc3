/* SPDX-License-Identifier: MIT */
/* Pure kernels on one tile: no I/O, no allocation.  Internal. */
#ifndef LUMX_KERN_H
#define LUMX_KERN_H

#include <stddef.h>
#include <stdint.h>

/* Make BLAS single-threaded (once). */
void lumx_kern_blas_init(void);

/* C = A B + beta C, row-major; A m x k (lda), B k x n (ldb), C m x n (ldc). */
void lumx_kern_sgemm(size_t m, size_t n, size_t k, const float *a, size_t lda, const float *b,
                     size_t ldb, float beta, float *c, size_t ldc);
void lumx_kern_dgemm(size_t m, size_t n, size_t k, const double *a, size_t lda, const double *b,
                     size_t ldb, double beta, double *c, size_t ldc);

#endif
