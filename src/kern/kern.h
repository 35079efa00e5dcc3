/* SPDX-License-Identifier: MIT */
/*
 * Pure kernels on one tile: no I/O, no allocation (scratch comes from the
 * caller).  Internal: the operators of src/ops use them.
 */
#ifndef LUMX_KERN_H
#define LUMX_KERN_H

#include <stddef.h>
#include <stdint.h>

#include "lumx/lumx_ops.h"
#include "lumx/lumx_types.h"

/* Make BLAS single-threaded (once): lumx parallelises over tiles itself. */
void lumx_kern_blas_init(void);

/* C = A B + beta C, row-major; A m x k (lda), B k x n (ldb), C m x n (ldc). */
void lumx_kern_sgemm(size_t m, size_t n, size_t k, const float *a, size_t lda, const float *b,
                     size_t ldb, float beta, float *c, size_t ldc);
void lumx_kern_dgemm(size_t m, size_t n, size_t k, const double *a, size_t lda, const double *b,
                     size_t ldb, double beta, double *c, size_t ldc);

/* ---- the mixed-precision product of lumx_matmul and lumx_shade ----------------------
 *
 * One call C = A·B (or C += A·B) under a lumx_precision:
 *  - LUMX_PREC_AUTO: float32 GEMM when both factors are float32 and both are
 *    known non-negative (no cancellation: each result has a relative error of
 *    at most k·2^-24), cut along k into pieces of at most LUMX_KERN_PIECE_K
 *    whose results are summed in float64, so that the bound is
 *    LUMX_KERN_PIECE_K·2^-24 whatever k; float64 GEMM (float32 factors
 *    widened) when a factor may be negative.
 *  - LUMX_PREC_FLOAT: float32 GEMM whenever both factors are float32, in one
 *    call whatever k.
 *  - LUMX_PREC_EXACT: float64 GEMM always.
 * A float32 result is rounded once from what the GEMM gave (float64 when
 * pieces were summed or the call was float64).
 *
 * Matrices are row-major with leading dimensions; C's elements outside
 * m x n (within ldc) are not touched.  The description is a struct so that
 * layouts (interleaved components) and modes can be added without changing
 * every caller. */
#define LUMX_KERN_PIECE_K 256u

typedef struct lumx_kern_gemm {
    lumx_precision prec;
    size_t m, n, k;
    const void *a; /* m x k, row stride lda */
    lumx_dtype at;
    size_t lda;
    int a_nonneg; /* 1: no element of A is negative */
    const void *b; /* k x n, row stride ldb */
    lumx_dtype bt;
    size_t ldb;
    int b_nonneg;
    void *c; /* m x n, row stride ldc */
    lumx_dtype ct;
    size_t ldc;
    int acc; /* 1: C is float64 and gets C += A·B; 0: C = A·B */
} lumx_kern_gemm;

/* Bytes of scratch lumx_kern_gemm_run needs for this call (0 for none). */
size_t lumx_kern_gemm_scratch(const lumx_kern_gemm *g);

/* Run the call with `scratch` of at least lumx_kern_gemm_scratch(g) bytes,
 * aligned for doubles (what malloc returns).  Returns 1 when the
 * product was computed in float64, 0 when in float32.  Thread safe: calls
 * on distinct C and scratch may run concurrently. */
int lumx_kern_gemm_run(const lumx_kern_gemm *g, void *scratch);

/* 1 if the product would be computed in float32 (the policy above). */
int lumx_kern_gemm_f32(const lumx_kern_gemm *g);

#endif
