/* SPDX-License-Identifier: MIT */
/* Matrix chain products against a naive float64 reference: shapes at block
 * edges, broadcasting, association orders, zero skipping, precision modes,
 * determinism across threads, stiff and extreme values, bad operands. */
#include <float.h>

#include "../../src/common/lumx_internal.h"
#include "testutil.h"

typedef struct spec {
    uint64_t r, c;
    uint32_t k;
    lumx_random_opts ro;
} spec;

static lumx_source *gen(const spec *s, uint32_t tile_rows)
{
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = s->r;
    h.ncols = s->c;
    h.ncomp = s->k;
    lumx_header_default_tiles(&h, 0);
    if (tile_rows)
        h.tile_rows = tile_rows;
    lumx_source *src;
    assert_ok(lumx_random_new(&src, &h, &s->ro));
    lumx_header_free(&h);
    return src;
}

static double *slurp64(lumx_source *s)
{
    lumx_opts o;
    lumx_opts_init(&o);
    double *d;
    assert_ok(lumx_source_slurp(s, LUMX_F64, &o, (void **)&d));
    return d;
}

/* naive float64 chain product with per-channel broadcasting */
static double *reference(const spec *sp, size_t n, uint32_t *nc_out)
{
    double *acc = NULL;
    uint64_t ar = 0, ac = 0;
    uint32_t anc = 0;
    for (size_t i = 0; i < n; i++) {
        lumx_source *s = gen(&sp[i], 0);
        double *x = slurp64(s);
        lumx_source_free(s);
        if (!acc) {
            acc = x;
            ar = sp[i].r;
            ac = sp[i].c;
            anc = sp[i].k;
            continue;
        }
        uint32_t nc = anc > sp[i].k ? anc : sp[i].k;
        double *y = calloc(ar * sp[i].c * nc, sizeof *y);
        for (uint64_t r = 0; r < ar; r++)
            for (uint64_t c = 0; c < sp[i].c; c++)
                for (uint32_t k = 0; k < nc; k++) {
                    double s2 = 0;
                    for (uint64_t q = 0; q < ac; q++)
                        s2 += acc[(r * ac + q) * anc + (anc == 1 ? 0 : k)] *
                              x[(q * sp[i].c + c) * sp[i].k + (sp[i].k == 1 ? 0 : k)];
                    y[(r * sp[i].c + c) * nc + k] = s2;
                }
        free(acc);
        free(x);
        acc = y;
        ac = sp[i].c;
        anc = nc;
    }
    *nc_out = anc;
    return acc;
}

static lumx_source *product(const spec *sp, size_t n, lumx_precision p, unsigned threads,
                            uint32_t tile_rows)
{
    lumx_source *ops[8];
    for (size_t i = 0; i < n; i++)
        ops[i] = gen(&sp[i], tile_rows);
    lumx_matmul_opts mo = {.precision = p};
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = threads;
    lumx_source *m;
    assert_ok(lumx_matmul_new(&m, ops, n, &mo, &o));
    return m;
}

/* max relative error against the reference, relative to the largest |value|
 * of the result's row (a row-wise scale avoids dividing by near-zero sums) */
static double check(const spec *sp, size_t n, lumx_precision p, unsigned threads, uint32_t tr)
{
    uint32_t nc;
    double *ref = reference(sp, n, &nc);
    lumx_source *m = product(sp, n, p, threads, tr);
    double *got = slurp64(m);
    assert_int_equal(lumx_source_header(m)->ncomp, nc);
    uint64_t R = sp[0].r, C = sp[n - 1].c;
    double worst = 0;
    for (uint64_t i = 0; i < R * C * nc; i++) {
        double scale = fabs(ref[i]);
        double e = fabs(got[i] - ref[i]);
        double rel = scale > 0 ? e / scale : e;
        if (rel > worst)
            worst = rel;
    }
    free(ref);
    free(got);
    lumx_source_free(m);
    return worst;
}

static void test_shapes(void **state)
{
    (void)state;
    /* Non-negative data: the auto mode computes in float32 per call and sums
     * across calls in float64; each result carries a relative error of at
     * most k*2^-24 from the GEMM plus 2^-24 from the final rounding, with k
     * the inner size of one call (<= 256 here): (k + 2) 2^-24 bounds each
     * case whatever the BLAS's summation order (measured 1.6e-9..6.3e-7
     * under OpenBLAS's kernels Prescott to Cooperlake: a quarter of the
     * bound at k = 13, far less at k = 256). */
    const uint64_t dims[][3] = {{1, 1, 1},     {1, 7, 1},    {7, 1, 1},     {255, 13, 3},
                                {256, 13, 3},  {257, 13, 3}, {13, 511, 7},  {3, 513, 5},
                                {97, 101, 89}, {600, 31, 2}};
    for (size_t i = 0; i < sizeof dims / sizeof *dims; i++)
        for (uint32_t nc = 1; nc <= 3; nc += 2) {
            spec sp[2] = {{dims[i][0], dims[i][1], nc, {.seed = i + 1, .lo = 0, .hi = 1}},
                          {dims[i][1], dims[i][2], nc, {.seed = i + 50, .lo = 0, .hi = 1}}};
            double e = check(sp, 2, LUMX_PREC_AUTO, 2, 0);
            if (e > (double)((dims[i][1] < 256 ? dims[i][1] : 256) + 2) * 0x1p-24)
                fail_msg("%llux%llux%llu ncomp %u: rel error %g", (unsigned long long)dims[i][0],
                         (unsigned long long)dims[i][1], (unsigned long long)dims[i][2], nc, e);
        }
}

static void test_chains_and_broadcast(void **state)
{
    (void)state;
    /* V.T.D.S-like, left factor wide, a 1-component operand in the middle */
    spec vtds[4] = {{300, 145, 3, {.seed = 1, .lo = 0, .hi = 1}},
                    {145, 145, 1, {.seed = 2, .lo = 0, .hi = 0.01}},
                    {145, 146, 3, {.seed = 3, .lo = 0, .hi = 1}},
                    {146, 50, 3, {.seed = 4, .lo = 0, .hi = 100, .night = 1}}};
    double e1 = check(vtds, 4, LUMX_PREC_AUTO, 2, 0);
    print_message("vtds auto rel error %.3g\n", e1);
    /* chains: 2e-5 is about the worst case (sum of (k + 2) 2^-24 over the
     * products, k <= 256 a call); typical errors grow as sqrt(k), measured
     * 2.3e-7..8.2e-7 under OpenBLAS's kernels Prescott to Cooperlake: the
     * room is for other BLAS's summation orders */
    assert_true(e1 < 2e-5);
    /* an order that must not start with the first operand: (A.B).C */
    spec abc[3] = {{10, 400, 3, {.seed = 5, .lo = 0, .hi = 1}},
                   {400, 10, 3, {.seed = 6, .lo = 0, .hi = 1}},
                   {10, 400, 3, {.seed = 7, .lo = 0, .hi = 1}}};
    lumx_source *m = product(abc, 3, LUMX_PREC_AUTO, 1, 0);
    const lumx_chunk *c;
    assert_int_equal(lumx_source_next(m, &c), 1);
    lumx_matmul_info mi;
    assert_ok(lumx_matmul_info_get(m, &mi));
    assert_string_equal(mi.order, "((A.B).C)");
    lumx_source_free(m);
    assert_true(check(abc, 3, LUMX_PREC_AUTO, 2, 0) < 2e-5);
    /* 5 operands */
    spec five[5] = {{40, 30, 3, {.seed = 8, .lo = 0, .hi = 1}},
                    {30, 20, 3, {.seed = 9, .lo = 0, .hi = 1}},
                    {20, 60, 3, {.seed = 10, .lo = 0, .hi = 1}},
                    {60, 5, 3, {.seed = 11, .lo = 0, .hi = 1}},
                    {5, 70, 3, {.seed = 12, .lo = 0, .hi = 1}}};
    assert_true(check(five, 5, LUMX_PREC_AUTO, 2, 0) < 2e-5);
    /* exact: one rounding of the float64 result, 2^-24, plus float64 noise
     * (measured 5.93e-8) */
    assert_true(check(five, 5, LUMX_PREC_EXACT, 2, 0) < 1e-7);
}

static void test_zero_skipping(void **state)
{
    (void)state;
    /* night columns, zero sensor rows, zero row blocks: skipped, and still
     * exactly zero in the result */
    spec sp[3] = {{530, 145, 3, {.seed = 1, .lo = 0, .hi = 1, .zero_rows = 0.4}},
                  {145, 600, 3, {.seed = 2, .lo = 0, .hi = 1}},
                  {600, 96, 3, {.seed = 3, .lo = 0, .hi = 1, .night = 1, .zero_rows = 0.5}}};
    /* one row per block, so that zero rows make zero blocks of the
     * accumulated operand */
    double e1 = check(sp, 3, LUMX_PREC_AUTO, 2, 1);
    print_message("zero skipping auto rel error %.3g\n", e1);
    assert_true(e1 < 2e-5);
    lumx_source *m = product(sp, 3, LUMX_PREC_AUTO, 2, 1);
    double *got = slurp64(m);
    lumx_matmul_info mi;
    assert_ok(lumx_matmul_info_get(m, &mi));
    assert_int_equal(mi.cols_skipped, 48); /* 12 of every 24 columns */
    assert_true(mi.rows_skipped > 150 && mi.rows_skipped < 270);
    assert_true(mi.blocks_skipped > 200 && mi.blocks_skipped < 400); /* half of 600 */
    /* work issued is less than the full product's */
    assert_true(mi.macs_done < 0.6 * (mi.macs_planned * 3));
    for (uint64_t r = 0; r < 530; r++)
        for (uint64_t c = 0; c < 96; c++)
            if ((c % 24) < 6 || (c % 24) >= 18)
                for (int k = 0; k < 3; k++)
                    assert_true(got[(r * 96 + c) * 3 + k] == 0);
    free(got);
    lumx_source_free(m);
}

static void test_precision_modes(void **state)
{
    (void)state;
    /* mixed signs: auto switches those calls to float64 */
    spec sp[3] = {{64, 400, 3, {.seed = 1, .lo = -1, .hi = 1}},
                  {400, 2306, 3, {.seed = 2, .lo = -1, .hi = 1}},
                  {2306, 20, 3, {.seed = 3, .lo = -1, .hi = 1}}};
    double ea = check(sp, 3, LUMX_PREC_AUTO, 2, 0), ee = check(sp, 3, LUMX_PREC_EXACT, 2, 0);
    double ef = check(sp, 3, LUMX_PREC_FLOAT, 2, 0);
    print_message("mixed signs, rel error: auto %.3g exact %.3g float %.3g\n", ea, ee, ef);
    /* exact: one float64->float32 rounding of the result */
    assert_true(ee <= FLT_EPSILON);
    /* auto on signed data works in float64, so it matches exact */
    assert_true(ea <= FLT_EPSILON);
    lumx_source *m = product(sp, 3, LUMX_PREC_AUTO, 1, 0);
    double *g = slurp64(m);
    free(g);
    lumx_matmul_info mi;
    assert_ok(lumx_matmul_info_get(m, &mi));
    assert_true(mi.calls_f64 > 0);
    lumx_source_free(m);
}

static void test_stiff(void **state)
{
    (void)state;
    /* A sun patch 1e7 times the sky in a 2306-term sum: D (window->sky) times a
     * sky vector whose patch 1234 holds the sun.  In float32 accumulation
     * the sky terms would vanish below the sun's rounding; the result must
     * equal the float64 sum within float32 rounding. */
    lumx_header hd, hs;
    lumx_header_init(&hd);
    lumx_header_init(&hs);
    hd.nrows = 145;
    hd.ncols = 2306;
    hs.nrows = 2306;
    hs.ncols = 1;
    hd.ncomp = hs.ncomp = 1;
    lumx_header_default_tiles(&hd, 0);
    lumx_header_default_tiles(&hs, 0);
    float *d = malloc(145 * 2306 * 4), *s = malloc(2306 * 4);
    uint64_t seed = 4;
    for (size_t i = 0; i < 145 * 2306; i++)
        d[i] = (float)((double)(test_rand(&seed) >> 11) * 0x1p-53);
    for (size_t i = 0; i < 2306; i++)
        s[i] = (float)(1 + (double)(test_rand(&seed) >> 11) * 0x1p-53);
    s[1234] = 1.5e7f;
    double ref[145];
    for (int r = 0; r < 145; r++) {
        ref[r] = 0;
        for (int q = 0; q < 2306; q++)
            ref[r] += (double)d[r * 2306 + q] * s[q];
    }
    /* auto: float32 calls of at most 256 terms, summed in float64: relative
     * error <= 256 * 2^-24 for these non-negative sums (plus the final
     * rounding); exact: one rounding of the float64 sum, <= 2^-24 */
    for (int mode = 0; mode < 2; mode++) {
        float *dc = malloc(145 * 2306 * 4), *sc = malloc(2306 * 4);
        memcpy(dc, d, 145 * 2306 * 4);
        memcpy(sc, s, 2306 * 4);
        lumx_source *a, *b, *m;
        assert_ok(lumx_mem_source_new(&a, &hd, dc, 1, "D"));
        assert_ok(lumx_mem_source_new(&b, &hs, sc, 1, "S"));
        lumx_source *ops[2] = {a, b};
        lumx_opts o;
        lumx_opts_init(&o);
        lumx_matmul_opts mo = {.precision = mode ? LUMX_PREC_EXACT : LUMX_PREC_AUTO};
        assert_ok(lumx_matmul_new(&m, ops, 2, &mo, &o));
        double *got = slurp64(m);
        double worst = 0;
        for (int r = 0; r < 145; r++)
            worst = fmax(worst, fabs(got[r] - ref[r]) / ref[r]);
        print_message("sun 1e7 x sky, 2306 terms: %s rel error %.3g\n", mode ? "exact" : "auto",
                      worst);
        assert_true(worst <= (mode ? 0x1p-24 : 257 * 0x1p-24));
        free(got);
        lumx_source_free(m);
    }
    free(d);
    free(s);
    lumx_header_free(&hd);
    lumx_header_free(&hs);
}

static void test_extremes(void **state)
{
    (void)state;
    /* near FLT_MAX: the product overflows float32: an error, not Inf */
    spec big[2] = {{4, 8, 1, {.seed = 1, .lo = 1e37, .hi = 2e37}},
                   {8, 4, 1, {.seed = 2, .lo = 10, .hi = 20}}};
    lumx_source *m = product(big, 2, LUMX_PREC_AUTO, 1, 0);
    lumx_opts o;
    lumx_opts_init(&o);
    void *d;
    assert_int_equal(lumx_source_slurp(m, LUMX_F32, &o, &d), LUMX_ERANGE);
    assert_non_null(strstr(lumx_errmsg(), "overflows"));
    lumx_source_free(m);
    /* near FLT_MIN and denormals: exact where float64 would be */
    spec tiny[2] = {{5, 6, 1, {.seed = 1, .lo = 1e-38, .hi = 2e-38}},
                    {6, 3, 1, {.seed = 2, .lo = 0.5, .hi = 1}}};
    /* the results (>= 3e-38) are normal floats: one rounding, 2^-24, as
     * for five above (measured 3.6e-8) */
    assert_true(check(tiny, 2, LUMX_PREC_EXACT, 1, 0) < 1e-7);
    spec den[2] = {{5, 6, 1, {.seed = 1, .lo = 1e-44, .hi = 1e-43}},
                   {6, 3, 1, {.seed = 2, .lo = 1, .hi = 2}}};
    /* denormals carry few bits: compare in absolute terms of the denormal step */
    uint32_t nc;
    double *ref = reference(den, 2, &nc);
    m = product(den, 2, LUMX_PREC_AUTO, 1, 0);
    double *got = slurp64(m);
    for (int i = 0; i < 15; i++)
        assert_near(got[i], ref[i], 0, 6 * 1.4e-45);
    free(ref);
    free(got);
    lumx_source_free(m);
    /* all-zero operands give an all-zero result */
    spec z[2] = {{9, 4, 3, {.seed = 1, .lo = 0, .hi = 0}}, {4, 9, 3, {.seed = 2, .lo = 0, .hi = 1}}};
    m = product(z, 2, LUMX_PREC_AUTO, 2, 0);
    got = slurp64(m);
    for (int i = 0; i < 9 * 9 * 3; i++)
        assert_true(got[i] == 0);
    free(got);
    lumx_source_free(m);
}

static void test_threads_identical(void **state)
{
    (void)state;
    spec sp[3] = {{700, 145, 3, {.seed = 1, .lo = 0, .hi = 1}},
                  {145, 300, 3, {.seed = 2, .lo = 0, .hi = 1}},
                  {300, 1100, 3, {.seed = 3, .lo = 0, .hi = 1, .night = 1}}};
    float *base = NULL;
    for (unsigned t = 1; t <= 3; t++) {
        lumx_source *m = product(sp, 3, LUMX_PREC_AUTO, t, 0);
        lumx_opts o;
        lumx_opts_init(&o);
        float *d;
        assert_ok(lumx_source_slurp(m, LUMX_F32, &o, (void **)&d));
        lumx_source_free(m);
        if (!base)
            base = d;
        else {
            assert_memory_equal(base, d, 700 * 1100 * 3 * 4);
            free(d);
        }
    }
    free(base);
}

static void test_bad_operands(void **state)
{
    (void)state;
    lumx_opts o;
    lumx_opts_init(&o);
    lumx_source *ops[2], *m;
    /* inner dimensions */
    spec a = {3, 4, 3, {.seed = 1, .hi = 1}}, b = {5, 2, 3, {.seed = 2, .hi = 1}};
    ops[0] = gen(&a, 0);
    ops[1] = gen(&b, 0);
    assert_int_equal(lumx_matmul_new(&m, ops, 2, NULL, &o), LUMX_EDIM);
    assert_non_null(strstr(lumx_errmsg(), "4 columns"));
    /* components 3 vs 5 */
    spec c = {4, 2, 5, {.seed = 2, .hi = 1}};
    ops[0] = gen(&a, 0);
    ops[1] = gen(&c, 0);
    assert_int_equal(lumx_matmul_new(&m, ops, 2, NULL, &o), LUMX_EDIM);
    /* bases that do not chain: sky columns against Klems rows */
    lumx_header h1, h2;
    lumx_header_init(&h1);
    lumx_header_init(&h2);
    h1.nrows = 2;
    h1.ncols = 146;
    h1.cols.kind = LUMX_AXIS_SKY;
    h1.cols.mf = 1;
    h1.cols.ground = LUMX_GROUND_FIRST;
    h2.nrows = 146;
    h2.ncols = 3;
    h2.rows.kind = LUMX_AXIS_KLEMS;
    h2.rows.nbins = 146;
    lumx_header_default_tiles(&h1, 0);
    lumx_header_default_tiles(&h2, 0);
    lumx_random_opts ro = {.seed = 1, .hi = 1};
    assert_ok(lumx_random_new(&ops[0], &h1, &ro));
    assert_ok(lumx_random_new(&ops[1], &h2, &ro));
    assert_int_equal(lumx_matmul_new(&m, ops, 2, NULL, &o), LUMX_EDIM);
    assert_non_null(strstr(lumx_errmsg(), "sky tregenza"));
    assert_non_null(strstr(lumx_errmsg(), "klems"));
    /* ... unless forced */
    assert_ok(lumx_random_new(&ops[0], &h1, &ro));
    assert_ok(lumx_random_new(&ops[1], &h2, &ro));
    lumx_matmul_opts mo = {.force = 1};
    assert_ok(lumx_matmul_new(&m, ops, 2, &mo, &o));
    lumx_source_free(m);
    lumx_header_free(&h1);
    lumx_header_free(&h2);
    /* a NaN in an operand is reported with its position */
    lumx_header hn;
    lumx_header_init(&hn);
    hn.nrows = 3;
    hn.ncols = 3;
    hn.ncomp = 1;
    lumx_header_default_tiles(&hn, 0);
    float *v = calloc(9, 4);
    v[5] = NAN;
    assert_ok(lumx_mem_source_new(&ops[0], &hn, v, 1, "A.lmx"));
    float *w = calloc(9, 4);
    assert_ok(lumx_mem_source_new(&ops[1], &hn, w, 1, "B.lmx"));
    assert_ok(lumx_matmul_new(&m, ops, 2, NULL, &o));
    void *d;
    assert_int_equal(lumx_source_slurp(m, LUMX_F32, &o, &d), LUMX_ERANGE);
    assert_non_null(strstr(lumx_errmsg(), "A.lmx: non-finite value at row 1 column 2"));
    lumx_source_free(m);
    lumx_header_free(&hn);
}

/* ---- what is skipped must be exactly what cannot contribute ------------------------------ */

/* A float32 matrix in memory with the given tile grid. */
static lumx_source *mem(uint64_t r, uint64_t c, uint32_t k, uint32_t tr, uint32_t tc, const float *v)
{
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = r;
    h.ncols = c;
    h.ncomp = k;
    h.tile_rows = tr;
    h.tile_cols = tc;
    float *d = malloc(r * c * k * sizeof *d);
    memcpy(d, v, r * c * k * sizeof *d);
    lumx_source *s;
    assert_ok(lumx_mem_source_new(&s, &h, d, 1, "M"));
    lumx_header_free(&h);
    return s;
}

/* naive float64 product of interleaved n-component matrices (same ncomp) */
static double *naive(const float *a, const float *b, uint64_t r, uint64_t q, uint64_t c, uint32_t k)
{
    double *y = calloc(r * c * k, sizeof *y);
    for (uint64_t i = 0; i < r; i++)
        for (uint64_t j = 0; j < c; j++)
            for (uint32_t m = 0; m < k; m++)
                for (uint64_t p = 0; p < q; p++)
                    y[(i * c + j) * k + m] += (double)a[(i * q + p) * k + m] * b[(p * c + j) * k + m];
    return y;
}

static void fill(float *v, size_t n, uint64_t seed, double lo, double hi)
{
    for (size_t i = 0; i < n; i++)
        v[i] = (float)(lo + (hi - lo) * (double)(test_rand(&seed) >> 11) * 0x1p-53);
}

/* every value within float32 rounding (plus the sums' float32 error of k
 * terms, <= k 2^-24 relative, for non-negative factors) of the reference */
static void expect_near(const double *got, const double *want, size_t n, double rtol)
{
    for (size_t i = 0; i < n; i++)
        if (!(fabs(got[i] - want[i]) <= rtol * fabs(want[i]) + 1e-30))
            fail_msg("value %zu: %.9g, expected %.9g", i, got[i], want[i]);
}

/* A column of the right factor that is zero in red only (a tinted glazing,
 * a coloured sky) is not a zero column: its green and blue must come
 * through; only the column zero in every component is dropped. */
static void test_zero_column_components(void **state)
{
    (void)state;
    enum { R = 5, Q = 4, C = 6 };
    float a[R * Q * 3], b[Q * C * 3];
    fill(a, R * Q * 3, 11, 0, 1);
    fill(b, Q * C * 3, 12, 0, 1);
    for (int p = 0; p < Q; p++) {
        b[(p * C + 2) * 3] = 0;                                     /* column 2: no red */
        b[(p * C + 4) * 3] = b[(p * C + 4) * 3 + 1] = b[(p * C + 4) * 3 + 2] = 0; /* column 4: none */
    }
    double *want = naive(a, b, R, Q, C, 3);
    lumx_source *ops[2] = {mem(R, Q, 3, R, Q, a), mem(Q, C, 3, Q, C, b)}, *m;
    assert_ok(lumx_matmul_new(&m, ops, 2, NULL, NULL));
    double *got = slurp64(m);
    /* 4 non-negative terms: float32 rounding, a few 2^-24 */
    expect_near(got, want, R * C * 3, 8 * 0x1p-24);
    for (int i = 0; i < R; i++)
        assert_true(got[(i * C + 2) * 3 + 1] > 0 && got[(i * C + 4) * 3 + 1] == 0);
    lumx_matmul_info mi;
    assert_ok(lumx_matmul_info_get(m, &mi));
    assert_int_equal(mi.cols_skipped, 1);
    free(got);
    free(want);
    lumx_source_free(m);
}

/* A tile of an accumulated operand that is zero except in its last rows is
 * not a zero tile (a sky tile that starts at night); a whole zero tile is. */
static void test_zero_tile_partial(void **state)
{
    (void)state;
    /* A (streamed) . (B . C): C is accumulated tile by tile, 4 rows a tile */
    enum { RA = 300, K1 = 10, K2 = 8, N = 5 };
    float *a = malloc(RA * K1 * 4), b[K1 * K2], c[K2 * N];
    fill(a, RA * K1, 21, 0, 1);
    fill(b, K1 * K2, 22, 0, 1);
    fill(c, K2 * N, 23, 0, 1);
    /* C's first tile (rows 0-3): rows 0-2 zero, row 3 not: not a zero tile */
    for (int i = 0; i < 3 * N; i++)
        c[i] = 0;
    double *bc = naive(b, c, K1, K2, N, 1), *want = calloc(RA * N, sizeof *want);
    for (int i = 0; i < RA; i++)
        for (int j = 0; j < N; j++)
            for (int p = 0; p < K1; p++)
                want[i * N + j] += (double)a[i * K1 + p] * bc[p * N + j];
    lumx_source *ops[3] = {mem(RA, K1, 1, 256, K1, a), mem(K1, K2, 1, K1, K2, b),
                           mem(K2, N, 1, 4, N, c)},
                *m;
    free(a);
    assert_ok(lumx_matmul_new(&m, ops, 3, NULL, NULL));
    double *got = slurp64(m);
    /* at most 10 non-negative terms a sum, twice: a few 2^-24 */
    expect_near(got, want, RA * N, 32 * 0x1p-24);
    lumx_matmul_info mi;
    assert_ok(lumx_matmul_info_get(m, &mi));
    assert_int_equal(mi.blocks_skipped, 0);
    free(got);
    free(want);
    free(bc);
    lumx_source_free(m);
    /* the same with the first tile all zero: skipped, and the result the same */
    for (int i = 0; i < 4 * N; i++)
        c[i] = 0;
    a = malloc(RA * K1 * 4);
    fill(a, RA * K1, 21, 0, 1);
    bc = naive(b, c, K1, K2, N, 1);
    want = calloc(RA * N, sizeof *want);
    for (int i = 0; i < RA; i++)
        for (int j = 0; j < N; j++)
            for (int p = 0; p < K1; p++)
                want[i * N + j] += (double)a[i * K1 + p] * bc[p * N + j];
    lumx_source *ops2[3] = {mem(RA, K1, 1, 256, K1, a), mem(K1, K2, 1, K1, K2, b),
                            mem(K2, N, 1, 4, N, c)};
    free(a);
    assert_ok(lumx_matmul_new(&m, ops2, 3, NULL, NULL));
    got = slurp64(m);
    expect_near(got, want, RA * N, 32 * 0x1p-24);
    assert_ok(lumx_matmul_info_get(m, &mi));
    assert_int_equal(mi.blocks_skipped, 1);
    free(got);
    free(want);
    free(bc);
    lumx_source_free(m);
}

/* auto precision: a call with one signed factor (a signed V against
 * non-negative T, D, S) is computed in float64, like exact; float32 would
 * lose the small results of the cancelling sums. */
static void test_one_signed_factor(void **state)
{
    (void)state;
    spec sp[2] = {{64, 400, 3, {.seed = 5, .lo = -1, .hi = 1}},
                  {400, 30, 3, {.seed = 6, .lo = 0, .hi = 1}}};
    double ea = check(sp, 2, LUMX_PREC_AUTO, 1, 0), ef = check(sp, 2, LUMX_PREC_FLOAT, 1, 0);
    print_message("one signed factor, rel error: auto %.3g float %.3g\n", ea, ef);
    /* one rounding of the float64 result to float32 (relative to each value) */
    assert_true(ea <= FLT_EPSILON);
    /* and float32 is measurably worse here, so the check can fail */
    assert_true(ef > 10 * FLT_EPSILON);
}

/* Slicing a product after it is planned (lumx_nonzero_cols plans it: what
 * timestep -u does) keeps the selection in R: every kept column, day or
 * night, comes out in its place, over several ranges (a month, a day a
 * week).  Keeping only the non-zero columns would not tell: those are then
 * numbered in order anyway. */
static void test_slice_after_planning(void **state)
{
    (void)state;
    spec sp[2] = {{40, 145, 3, {.seed = 7, .lo = 0, .hi = 1}},
                  {145, 96, 3, {.seed = 8, .lo = 0, .hi = 1, .night = 1}}};
    uint32_t nc;
    double *ref = reference(sp, 2, &nc);
    lumx_source *m = product(sp, 2, LUMX_PREC_AUTO, 1, 0);
    lumx_range *nz;
    size_t nnz;
    assert_ok(lumx_nonzero_cols(&m, NULL, &nz, &nnz));
    assert_int_equal(nnz, 4); /* 6..17 of each day */
    free(nz);
    const lumx_range r[3] = {{2, 20}, {28, 16}, {75, 21}};
    lumx_source *sl;
    assert_ok(lumx_slice_new(&sl, m, NULL, 0, r, 3, NULL));
    assert_int_equal(lumx_source_header(sl)->ncols, 57);
    double *got = slurp64(sl);
    uint64_t j = 0;
    for (size_t q = 0; q < 3; q++)
        for (uint64_t c = r[q].first; c < r[q].first + r[q].count; c++, j++)
            for (uint64_t i = 0; i < 40; i++)
                for (int k = 0; k < 3; k++) {
                    double w = ref[(i * 96 + c) * 3 + k], g = got[(i * 57 + j) * 3 + k];
                    /* 145 non-negative terms in float32: <= 145 2^-24 */
                    if (!(fabs(g - w) <= 146 * 0x1p-24 * w))
                        fail_msg("row %llu kept column %llu (column %llu): %.9g, expected %.9g",
                                 (unsigned long long)i, (unsigned long long)j,
                                 (unsigned long long)c, g, w);
                }
    free(got);
    free(ref);
    lumx_source_free(sl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shapes),          cmocka_unit_test(test_chains_and_broadcast),
        cmocka_unit_test(test_zero_skipping),   cmocka_unit_test(test_precision_modes),
        cmocka_unit_test(test_stiff),           cmocka_unit_test(test_extremes),
        cmocka_unit_test(test_threads_identical), cmocka_unit_test(test_bad_operands),
        cmocka_unit_test(test_zero_column_components), cmocka_unit_test(test_zero_tile_partial),
        cmocka_unit_test(test_one_signed_factor), cmocka_unit_test(test_slice_after_planning),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
