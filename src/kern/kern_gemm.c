/* SPDX-License-Identifier: MIT */
/*
 * GEMM on one tile through BLAS, single-threaded: lumx parallelises over
 * tiles itself, so that the bytes of a result do not depend on the number
 * of threads (each tile is computed by the same call whatever runs it).
 * And the mixed-precision policy over it (kern.h): which calls may be
 * float32, the pieces along k summed in float64, the widening of float32
 * factors for a float64 call.  No I/O, no allocation.
 */
#include <cblas.h>
#include <pthread.h>
#include <string.h>

#include "../common/lumx_internal.h"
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

/* ---- the mixed-precision policy --------------------------------------------------- */

/* d[j] += s[j] in float64: the sums of float32 pieces (vectorised; the
 * same additions in the same order as a scalar loop, so the same bytes). */
LUMX_VECTORIZE static void add_f32(double *restrict d, const float *restrict s, size_t n)
{
    for (size_t j = 0; j < n; j++)
        d[j] += s[j];
}

int lumx_kern_gemm_f32(const lumx_kern_gemm *g)
{
    if (g->at != LUMX_F32 || g->bt != LUMX_F32)
        return 0;
    return g->prec == LUMX_PREC_FLOAT || (g->prec == LUMX_PREC_AUTO && g->a_nonneg && g->b_nonneg);
}

/* The scratch of one call, as offsets (multiples of 64 bytes) into one buffer. */
typedef struct gemm_scratch {
    size_t t32, t64, wa, wb, end; /* SIZE_MAX: not needed */
} gemm_scratch;

static size_t up64(size_t n) { return (n + 63) & ~(size_t)63; }

static gemm_scratch scratch_layout(const lumx_kern_gemm *g)
{
    gemm_scratch s = {SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX, 0};
    size_t mn = g->m * g->n;
    if (!g->m || !g->n)
        return s;
    if (lumx_kern_gemm_f32(g)) {
        int pieces = g->prec == LUMX_PREC_AUTO && g->k > LUMX_KERN_PIECE_K;
        if (pieces || g->acc || g->ct != LUMX_F32) {
            s.t32 = s.end;
            s.end += up64(mn * sizeof(float));
        }
        if (pieces && !g->acc) {
            s.t64 = s.end;
            s.end += up64(mn * sizeof(double));
        }
        return s;
    }
    if (g->at == LUMX_F32) {
        s.wa = s.end;
        s.end += up64(g->m * g->k * sizeof(double));
    }
    if (g->bt == LUMX_F32) {
        s.wb = s.end;
        s.end += up64(g->k * g->n * sizeof(double));
    }
    if (!g->acc && g->ct == LUMX_F32) {
        s.t64 = s.end;
        s.end += up64(mn * sizeof(double));
    }
    return s;
}

size_t lumx_kern_gemm_scratch(const lumx_kern_gemm *g) { return scratch_layout(g).end; }

/* C (of type ct, or the float64 accumulator) from a float64 m x n result d. */
static void store64(const lumx_kern_gemm *g, const double *d, size_t ldd)
{
    for (size_t i = 0; i < g->m; i++)
        for (size_t j = 0; j < g->n; j++) {
            if (g->ct == LUMX_F32)
                ((float *)g->c)[i * g->ldc + j] = (float)d[i * ldd + j];
            else
                ((double *)g->c)[i * g->ldc + j] = d[i * ldd + j];
        }
}

int lumx_kern_gemm_run(const lumx_kern_gemm *g, void *scratch)
{
    const size_t m = g->m, n = g->n, k = g->k;
    if (!m || !n)
        return 0;
    gemm_scratch s = scratch_layout(g);
    /* k == 0 needs no scratch and the caller may pass NULL: offsets of 0
     * bytes then land in this block (NULL + 0 is undefined in C) */
    _Alignas(64) uint8_t none[64];
    uint8_t *base = scratch ? scratch : none;
    if (lumx_kern_gemm_f32(g)) {
        const float *a = g->a, *b = g->b;
        if (g->prec == LUMX_PREC_AUTO && k > LUMX_KERN_PIECE_K) {
            float *t32 = (float *)(base + s.t32);
            double *d = g->acc ? g->c : (double *)(base + s.t64);
            size_t ldd = g->acc ? g->ldc : n;
            if (!g->acc)
                for (size_t i = 0; i < m; i++)
                    for (size_t j = 0; j < n; j++)
                        d[i * ldd + j] = 0;
            for (size_t k0 = 0; k0 < k; k0 += LUMX_KERN_PIECE_K) {
                size_t kc = k - k0 < LUMX_KERN_PIECE_K ? k - k0 : LUMX_KERN_PIECE_K;
                lumx_kern_sgemm(m, n, kc, a + k0, g->lda, b + k0 * g->ldb, g->ldb, 0.0f, t32, n);
                for (size_t i = 0; i < m; i++)
                    add_f32(d + i * ldd, t32 + i * n, n);
            }
            if (!g->acc)
                store64(g, d, ldd);
            return 0;
        }
        if (!g->acc && g->ct == LUMX_F32) {
            lumx_kern_sgemm(m, n, k, a, g->lda, b, g->ldb, 0.0f, g->c, g->ldc);
            return 0;
        }
        float *t32 = (float *)(base + s.t32);
        lumx_kern_sgemm(m, n, k, a, g->lda, b, g->ldb, 0.0f, t32, n);
        double *c = g->c;
        for (size_t i = 0; i < m; i++) {
            if (g->acc)
                add_f32(c + i * g->ldc, t32 + i * n, n);
            else
                for (size_t j = 0; j < n; j++)
                    c[i * g->ldc + j] = t32[i * n + j];
        }
        return 0;
    }
    /* float64: float32 factors widened for the call */
    const double *a = g->a, *b = g->b;
    size_t lda = g->lda, ldb = g->ldb;
    if (g->at == LUMX_F32) {
        double *wa = (double *)(base + s.wa);
        for (size_t i = 0; i < m; i++)
            for (size_t j = 0; j < k; j++)
                wa[i * k + j] = ((const float *)g->a)[i * g->lda + j];
        a = wa;
        lda = k;
    }
    if (g->bt == LUMX_F32) {
        double *wb = (double *)(base + s.wb);
        for (size_t i = 0; i < k; i++)
            for (size_t j = 0; j < n; j++)
                wb[i * n + j] = ((const float *)g->b)[i * g->ldb + j];
        b = wb;
        ldb = n;
    }
    if (g->acc) {
        lumx_kern_dgemm(m, n, k, a, lda, b, ldb, 1.0, g->c, g->ldc);
    } else if (g->ct == LUMX_F64) {
        lumx_kern_dgemm(m, n, k, a, lda, b, ldb, 0.0, g->c, g->ldc);
    } else {
        double *t64 = (double *)(base + s.t64);
        lumx_kern_dgemm(m, n, k, a, lda, b, ldb, 0.0, t64, n);
        store64(g, t64, n);
    }
    return 1;
}
