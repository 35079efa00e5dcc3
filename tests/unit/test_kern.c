/* SPDX-License-Identifier: MIT */
/* The mixed-precision GEMM kernel (src/kern/kern.h) against naive references
 * and against the BLAS calls its policy says it makes. */
#include "testutil.h"

#include "../../src/kern/kern.h"

static void fill(void *p, lumx_dtype t, size_t n, double lo, double hi, uint64_t seed)
{
    for (size_t i = 0; i < n; i++) {
        double u = (double)(test_rand(&seed) >> 11) * 0x1p-53;
        double v = lo + (hi - lo) * u;
        if (t == LUMX_F32)
            ((float *)p)[i] = (float)v;
        else
            ((double *)p)[i] = v;
    }
}

static double at_(const void *p, lumx_dtype t, size_t i)
{
    return t == LUMX_F32 ? (double)((const float *)p)[i] : ((const double *)p)[i];
}

/* A (m x k, lda) . B (k x n, ldb) in long double, element (i, j). */
static long double ref(const lumx_kern_gemm *g, size_t i, size_t j)
{
    long double s = 0;
    for (size_t q = 0; q < g->k; q++)
        s += (long double)at_(g->a, g->at, i * g->lda + q) * at_(g->b, g->bt, q * g->ldb + j);
    return s;
}

/* Run g with exactly the scratch it asks for, inside a buffer whose bytes
 * beyond must stay untouched. */
static int run_checked(const lumx_kern_gemm *g)
{
    size_t need = lumx_kern_gemm_scratch(g);
    uint8_t *buf = malloc(need + 256);
    assert_non_null(buf);
    memset(buf + need, 0xA5, 256);
    int f64 = lumx_kern_gemm_run(g, need ? buf : NULL);
    for (size_t i = 0; i < 256; i++)
        if (buf[need + i] != 0xA5)
            fail_msg("scratch overrun at %zu bytes past the %zu asked for", i, need);
    free(buf);
    return f64;
}

static void test_policy(void **state)
{
    (void)state;
    lumx_kern_gemm g = {.m = 2, .n = 2, .k = 2, .at = LUMX_F32, .bt = LUMX_F32, .ct = LUMX_F32};
    struct {
        lumx_precision p;
        int ann, bnn;
        lumx_dtype at;
        int f32;
    } cases[] = {
        {LUMX_PREC_AUTO, 1, 1, LUMX_F32, 1},  {LUMX_PREC_AUTO, 0, 1, LUMX_F32, 0},
        {LUMX_PREC_AUTO, 1, 0, LUMX_F32, 0},  {LUMX_PREC_FLOAT, 0, 0, LUMX_F32, 1},
        {LUMX_PREC_EXACT, 1, 1, LUMX_F32, 0}, {LUMX_PREC_AUTO, 1, 1, LUMX_F64, 0},
        {LUMX_PREC_FLOAT, 1, 1, LUMX_F64, 0},
    };
    float a[4] = {1, 2, 3, 4}, b[4] = {5, 6, 7, 8}, c[4];
    double a64[4] = {1, 2, 3, 4};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        g.prec = cases[i].p;
        g.a_nonneg = cases[i].ann;
        g.b_nonneg = cases[i].bnn;
        g.at = cases[i].at;
        g.a = g.at == LUMX_F32 ? (const void *)a : (const void *)a64;
        g.lda = g.ldb = g.ldc = 2;
        g.b = b;
        g.c = c;
        assert_int_equal(lumx_kern_gemm_f32(&g), cases[i].f32);
        assert_int_equal(run_checked(&g), !cases[i].f32);
        /* small integers: exact either way */
        assert_true(c[0] == 19 && c[1] == 22 && c[2] == 43 && c[3] == 50);
    }
}

/* Auto mode with non-negative float32 factors: pieces of 256 along k, each a
 * float32 GEMM, summed in float64 in order, rounded once. */
static void test_pieces_bits(void **state)
{
    (void)state;
    const size_t m = 7, n = 13, ks[] = {1, 255, 256, 257, 1000};
    for (size_t ki = 0; ki < sizeof ks / sizeof *ks; ki++) {
        size_t k = ks[ki];
        float *a = malloc(m * k * 4), *b = malloc(k * n * 4), *t = malloc(m * n * 4);
        float *c32 = malloc(m * n * 4);
        double *c64 = malloc(m * n * 8), *acc = malloc(m * n * 8), *want = malloc(m * n * 8);
        fill(a, LUMX_F32, m * k, 0, 1, 1 + k);
        fill(b, LUMX_F32, k * n, 0, 1, 2 + k);
        /* the calls the policy describes */
        for (size_t i = 0; i < m * n; i++)
            want[i] = 0;
        for (size_t k0 = 0; k0 < k; k0 += LUMX_KERN_PIECE_K) {
            size_t kc = k - k0 < LUMX_KERN_PIECE_K ? k - k0 : LUMX_KERN_PIECE_K;
            lumx_kern_sgemm(m, n, kc, a + k0, k, b + k0 * n, n, 0.0f, t, n);
            for (size_t i = 0; i < m * n; i++)
                want[i] += t[i];
        }
        lumx_kern_gemm g = {.prec = LUMX_PREC_AUTO, .m = m, .n = n, .k = k, .a = a,
                            .at = LUMX_F32, .lda = k, .a_nonneg = 1, .b = b, .bt = LUMX_F32,
                            .ldb = n, .b_nonneg = 1, .c = c32, .ct = LUMX_F32, .ldc = n};
        assert_int_equal(run_checked(&g), 0);
        for (size_t i = 0; i < m * n; i++)
            if (c32[i] != (float)want[i])
                fail_msg("k %zu: float32 output %zu: %.9g, the pieces give %.9g", k, i,
                         (double)c32[i], (double)(float)want[i]);
        g.c = c64;
        g.ct = LUMX_F64;
        assert_int_equal(run_checked(&g), 0);
        /* k <= 256 is one call, whose float32 result is exact in float64 */
        for (size_t i = 0; i < m * n; i++)
            if (c64[i] != want[i])
                fail_msg("k %zu: float64 output %zu: %.17g, the pieces give %.17g", k, i, c64[i],
                         want[i]);
        /* accumulating: C + piece 1 + piece 2 ..., in that order */
        fill(acc, LUMX_F64, m * n, 0, 100, 3);
        for (size_t i = 0; i < m * n; i++)
            want[i] = acc[i];
        for (size_t k0 = 0; k0 < k; k0 += LUMX_KERN_PIECE_K) {
            size_t kc = k - k0 < LUMX_KERN_PIECE_K ? k - k0 : LUMX_KERN_PIECE_K;
            lumx_kern_sgemm(m, n, kc, a + k0, k, b + k0 * n, n, 0.0f, t, n);
            for (size_t i = 0; i < m * n; i++)
                want[i] += t[i];
        }
        g.c = acc;
        g.acc = 1;
        assert_int_equal(run_checked(&g), 0);
        for (size_t i = 0; i < m * n; i++)
            if (acc[i] != want[i])
                fail_msg("k %zu: accumulated %zu: %.17g, expected %.17g", k, i, acc[i], want[i]);
        /* float mode: one call whatever k */
        g.prec = LUMX_PREC_FLOAT;
        g.acc = 0;
        g.c = c32;
        g.ct = LUMX_F32;
        assert_int_equal(run_checked(&g), 0);
        lumx_kern_sgemm(m, n, k, a, k, b, n, 0.0f, t, n);
        assert_memory_equal(c32, t, m * n * 4);
        free(a);
        free(b);
        free(t);
        free(c32);
        free(c64);
        free(acc);
        free(want);
    }
}

/* max over the elements of |c - ref| / ref */
static double worst_rel(const lumx_kern_gemm *g)
{
    double worst = 0;
    const double *c = g->c;
    for (size_t i = 0; i < g->m; i++)
        for (size_t j = 0; j < g->n; j++) {
            long double r = ref(g, i, j);
            double e = (double)fabsl((c[i * g->ldc + j] - r) / r);
            worst = e > worst ? e : worst;
        }
    return worst;
}

/* Auto mode's error over a long k is that of its float32 pieces of 256
 * summed in float64, whatever order the BLAS kernel sums a piece in (the
 * kernels OpenBLAS picks by OPENBLAS_CORETYPE differ by 7x on random data,
 * so no measured figure is a tolerance).  Two kinds of data:
 *  - random in [0,1): within the pieces' worst-case bound, 256 * 2^-24;
 *  - one 2^40 among ones, the case that tells pieces from one long float32
 *    sum: the spacing of float32 at 2^40 is 2^17, so a float32 sum that
 *    holds the big term loses every 1 added to it, and every partial sum of
 *    up to 2^16 ones (the BLAS adds its k blocks into C in float32 too).
 *    Pieces lose at most the 255 other terms of the big term's piece:
 *    relative error <= 255 / (2^40 + k - 1), 2.3e-10, exactly, in any
 *    summation order.  One float32 call loses about all k - 1 ones,
 *    1.8e-7; it must be at least 8 times the pieces' bound, so that the
 *    data do test the cutting, and a kernel that stops cutting k fails. */
static void test_pieces_error(void **state)
{
    (void)state;
    const size_t m = 4, n = 5, k = 200000;
    float *a = malloc(m * k * 4), *b = malloc(k * n * 4);
    double *c = malloc(m * n * 8);
    fill(a, LUMX_F32, m * k, 0, 1, 5);
    fill(b, LUMX_F32, k * n, 0, 1, 6);
    lumx_kern_gemm g = {.prec = LUMX_PREC_AUTO, .m = m, .n = n, .k = k, .a = a, .at = LUMX_F32,
                        .lda = k, .a_nonneg = 1, .b = b, .bt = LUMX_F32, .ldb = n,
                        .b_nonneg = 1, .c = c, .ct = LUMX_F64, .ldc = n};
    run_checked(&g);
    double e = worst_rel(&g);
    if (!(e <= 256 * 0x1p-24))
        fail_msg("auto mode, random factors: relative error %.3g over k = %zu", e, k);
    /* ones, and in column j one 2^40 at k-index 1000 j + 7 (different pieces,
     * inside them) */
    for (size_t q = 0; q < m * k; q++)
        a[q] = 1;
    for (size_t q = 0; q < k * n; q++)
        b[q] = 1;
    for (size_t j = 0; j < n; j++)
        b[(1000 * j + 7) * n + j] = 0x1p40f;
    double bound = 255.0 / (0x1p40 + (double)(k - 1));
    run_checked(&g);
    double auto_e = worst_rel(&g);
    g.prec = LUMX_PREC_FLOAT;
    run_checked(&g);
    double one_e = worst_rel(&g);
    if (!(auto_e <= bound))
        fail_msg("auto mode: relative error %.3g over k = %zu, above the pieces' %.3g", auto_e, k,
                 bound);
    if (!(one_e >= 8 * bound))
        fail_msg("one float32 call: %.3g, not clearly above the pieces' bound %.3g", one_e,
                 bound);
    free(a);
    free(b);
    free(c);
}

/* A negative factor switches auto mode to float64: no cancellation error. */
static void test_signed_float64(void **state)
{
    (void)state;
    /* 1e8 + 1 - 1e8: 1 in float64, 0 or 8 or ... in float32 */
    float a[3] = {1, 1, 1}, b[3] = {1e8f, 1, -1e8f};
    float c32;
    double c64, acc = 10;
    lumx_kern_gemm g = {.prec = LUMX_PREC_AUTO, .m = 1, .n = 1, .k = 3, .a = a, .at = LUMX_F32,
                        .lda = 3, .a_nonneg = 1, .b = b, .bt = LUMX_F32, .ldb = 1,
                        .b_nonneg = 0, .c = &c32, .ct = LUMX_F32, .ldc = 1};
    assert_int_equal(run_checked(&g), 1);
    assert_true(c32 == 1.0f);
    g.c = &c64;
    g.ct = LUMX_F64;
    assert_int_equal(run_checked(&g), 1);
    assert_true(c64 == 1.0);
    g.c = &acc;
    g.acc = 1;
    assert_int_equal(run_checked(&g), 1);
    assert_true(acc == 11.0);
    /* mixed types: a float32 A against a float64 B is a float64 call */
    double b64[3] = {1e8, 1, -1e8};
    g.b = b64;
    g.bt = LUMX_F64;
    g.b_nonneg = 1;
    g.acc = 0;
    g.c = &c64;
    assert_int_equal(run_checked(&g), 1);
    assert_true(c64 == 1.0);

    /* random signed factors: bit for bit the float64 GEMM of the widened ones */
    const size_t m = 11, n = 17, k = 300, lda = 301, ldb = 19, ldc = 23;
    float *af = malloc(m * lda * 4), *bf = malloc(k * ldb * 4);
    double *aw = malloc(m * k * 8), *bw = malloc(k * n * 8), *want = malloc(m * n * 8);
    float *cf = malloc(m * ldc * 4);
    fill(af, LUMX_F32, m * lda, -1, 1, 7);
    fill(bf, LUMX_F32, k * ldb, 0, 1, 8);
    for (size_t i = 0; i < m; i++)
        for (size_t q = 0; q < k; q++)
            aw[i * k + q] = af[i * lda + q];
    for (size_t q = 0; q < k; q++)
        for (size_t j = 0; j < n; j++)
            bw[q * n + j] = bf[q * ldb + j];
    lumx_kern_dgemm(m, n, k, aw, k, bw, n, 0.0, want, n);
    for (size_t i = 0; i < m * ldc; i++)
        cf[i] = -7;
    lumx_kern_gemm r = {.prec = LUMX_PREC_AUTO, .m = m, .n = n, .k = k, .a = af, .at = LUMX_F32,
                        .lda = lda, .a_nonneg = 0, .b = bf, .bt = LUMX_F32, .ldb = ldb,
                        .b_nonneg = 1, .c = cf, .ct = LUMX_F32, .ldc = ldc};
    assert_int_equal(run_checked(&r), 1);
    for (size_t i = 0; i < m; i++)
        for (size_t j = 0; j < ldc; j++) {
            float v = cf[i * ldc + j];
            if (j >= n ? v != -7 : v != (float)want[i * n + j])
                fail_msg("C[%zu][%zu] = %.9g, expected %.9g", i, j, (double)v,
                         j >= n ? -7.0 : (double)(float)want[i * n + j]);
        }
    free(af);
    free(bf);
    free(aw);
    free(bw);
    free(want);
    free(cf);
}

/* Degenerate shapes: nothing to do for m or n = 0, C = 0 (or unchanged when
 * accumulating) for k = 0, 1 x 1 x 1 in every mode. */
static void test_shapes(void **state)
{
    (void)state;
    float a = 3, b = 5, c;
    double d;
    for (int p = LUMX_PREC_AUTO; p <= LUMX_PREC_EXACT; p++) {
        c = 9;
        d = 9;
        lumx_kern_gemm g = {.prec = (lumx_precision)p, .m = 0, .n = 1, .k = 1, .a = &a,
                            .at = LUMX_F32, .lda = 1, .a_nonneg = 1, .b = &b, .bt = LUMX_F32,
                            .ldb = 1, .b_nonneg = 1, .c = &c, .ct = LUMX_F32, .ldc = 1};
        assert_int_equal(lumx_kern_gemm_scratch(&g), 0);
        assert_int_equal(lumx_kern_gemm_run(&g, NULL), 0);
        assert_true(c == 9);
        g.m = 1;
        g.n = 0;
        assert_int_equal(lumx_kern_gemm_run(&g, NULL), 0);
        assert_true(c == 9);
        g.n = 1;
        g.k = 0;
        run_checked(&g);
        assert_true(c == 0);
        g.c = &d;
        g.ct = LUMX_F64;
        g.acc = 1;
        run_checked(&g);
        assert_true(d == 9);
        g.k = 1;
        run_checked(&g);
        assert_true(d == 24);
        g.acc = 0;
        g.c = &c;
        g.ct = LUMX_F32;
        run_checked(&g);
        assert_true(c == 15);
    }
}

int main(void)
{
    lumx_kern_blas_init();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_policy),        cmocka_unit_test(test_pieces_bits),
        cmocka_unit_test(test_pieces_error),  cmocka_unit_test(test_signed_float64),
        cmocka_unit_test(test_shapes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
