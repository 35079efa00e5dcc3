/* SPDX-License-Identifier: MIT */
/* The streaming filters against naive references on slurped data: element-
 * wise arithmetic, components, reductions, slices (random and sequential),
 * concatenation and transpose, over grids, types, and shapes at tile edges. */
#include <float.h>

#include "../../src/common/lumx_internal.h"
#include "testutil.h"

static lumx_source *gen(uint64_t r, uint64_t c, uint32_t k, lumx_dtype t, uint32_t tr,
                        uint32_t tc, uint64_t seed, double lo, double hi)
{
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = r;
    h.ncols = c;
    h.ncomp = k;
    h.dtype = t;
    h.tile_rows = tr;
    h.tile_cols = tc > c ? (uint32_t)c : tc;
    lumx_random_opts ro = {.seed = seed, .lo = lo, .hi = hi};
    lumx_source *s;
    assert_ok(lumx_random_new(&s, &h, &ro));
    lumx_header_free(&h);
    return s;
}

/* the source seen through a pipe: the same tiles, no random access (a
 * source of the caller's callbacks, lumx_source_new) */
static int seq_next(void *ud, const lumx_chunk **out) { return lumx_source_next(ud, out); }

static void seq_destroy(void *ud) { lumx_source_free(ud); }

static lumx_source *as_stream(lumx_source *in)
{
    static const lumx_source_callbacks cb = {seq_next, NULL, seq_destroy};
    lumx_source *q;
    assert_ok(lumx_source_new(&q, lumx_source_header(in), "pipe", &cb, in));
    return q;
}

/* A source of callbacks: 5 rows of 1 column yielded as tiles of 2 rows,
 * the row count unknown at first; random access counted. */
typedef struct cbs {
    lumx_chunk c;
    float v[2];
    uint64_t next_row;
    int reads, destroyed;
} cbs;

static int cbs_next(void *ud, const lumx_chunk **out)
{
    cbs *q = ud;
    if (q->next_row >= 5)
        return 0;
    uint32_t n = q->next_row + 2 > 5 ? 1 : 2;
    q->v[0] = (float)q->next_row;
    q->v[1] = (float)q->next_row + 1;
    q->c = (lumx_chunk){.row0 = q->next_row, .nrows = n, .ncols = 1, .ncomp = 1,
                        .dtype = LUMX_F32, .finite = 1, .data = q->v};
    q->next_row += n;
    *out = &q->c;
    return 1;
}

static int cbs_read(void *ud, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst,
                    int *zero)
{
    cbs *q = ud;
    (void)c0;
    (void)nc;
    q->reads++;
    for (uint64_t i = 0; i < nr; i++)
        ((float *)dst)[i] = (float)(r0 + i);
    *zero = 0;
    return 0;
}

static void cbs_destroy(void *ud) { ((cbs *)ud)->destroyed++; }

static double *all(lumx_source *s);

/* lumx_source_watch's calls, recorded */
typedef struct seen {
    uint64_t done[8], total[8], last;
    int n;
} seen;

static void on_watch(void *ud, uint64_t done, uint64_t total)
{
    seen *w = ud;
    if (w->n < 8) {
        w->done[w->n] = done;
        w->total[w->n] = total;
    }
    w->last = done;
    w->n++;
}

static void test_source_callbacks(void **state)
{
    (void)state;
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = LUMX_UNKNOWN;
    h.ncols = 1;
    h.ncomp = 1;
    h.dtype = LUMX_F32;
    h.tile_rows = 2;
    h.tile_cols = 1;
    cbs q = {0};
    lumx_source_callbacks cb = {cbs_next, NULL, cbs_destroy};
    lumx_source *s;
    assert_ok(lumx_source_new(&s, &h, "cb", &cb, &q));
    assert_string_equal(lumx_source_name(s), "cb");
    assert_false(lumx_source_can_read(s));
    /* before the first chunk the header may be relabelled; an axis must fit */
    assert_ok(lumx_source_set_units(s, LUMX_UNITS_ILLUMINANCE));
    assert_int_equal(lumx_source_header(s)->units, LUMX_UNITS_ILLUMINANCE);
    lumx_axis ax;
    lumx_axis_init(&ax);
    ax.kind = LUMX_AXIS_KLEMS;
    ax.klems = LUMX_KLEMS_FULL;
    assert_fails(lumx_source_set_axes(s, NULL, &ax), LUMX_EDIM);
    ax.kind = LUMX_AXIS_SENSOR;
    assert_ok(lumx_source_set_axes(s, &ax, NULL));
    assert_int_equal(lumx_source_header(s)->rows.kind, LUMX_AXIS_SENSOR);
    double *d = NULL;
    lumx_opts o;
    lumx_opts_init(&o);
    /* watched: the elements so far after each chunk, the total unknown (0) */
    seen w = {0};
    lumx_source_watch(s, on_watch, &w);
    assert_ok(lumx_source_slurp(s, LUMX_F64, &o, (void **)&d));
    assert_int_equal(w.n, 3);
    assert_true(w.done[0] == 2 && w.done[1] == 4 && w.done[2] == 5);
    assert_true(w.total[0] == 0 && w.total[2] == 0);
    /* the stream's length became known at its end */
    assert_int_equal(lumx_source_header(s)->nrows, 5);
    for (int i = 0; i < 5; i++)
        assert_true(d[i] == i);
    free(d);
    assert_fails(lumx_source_set_units(s, LUMX_UNITS_LUMINANCE), LUMX_EARG);
    assert_int_equal(q.destroyed, 0);
    lumx_source_free(s);
    assert_int_equal(q.destroyed, 1);

    /* random access through the callback, the region checked first */
    h.nrows = 5;
    cb.read = cbs_read;
    cbs r = {0};
    assert_ok(lumx_source_new(&s, &h, NULL, &cb, &r));
    assert_true(lumx_source_can_read(s));
    float v[3];
    int zero = 1;
    assert_ok(lumx_source_read(s, 2, 0, 3, 1, v, &zero));
    assert_true(v[0] == 2 && v[2] == 4 && !zero);
    assert_fails(lumx_source_read(s, 3, 0, 3, 1, v, &zero), LUMX_EARG);
    assert_int_equal(r.reads, 1);
    /* the total known: rows x columns; unwatched: no more calls */
    seen w2 = {0};
    lumx_source_watch(s, on_watch, &w2);
    const lumx_chunk *c;
    assert_int_equal(lumx_source_next(s, &c), 1);
    assert_int_equal(lumx_source_next(s, &c), 1);
    assert_true(w2.n == 2 && w2.done[1] == 4 && w2.total[0] == 5 && w2.total[1] == 5);
    lumx_source_watch(s, NULL, NULL);
    assert_int_equal(lumx_source_next(s, &c), 1);
    assert_int_equal(w2.n, 2);
    lumx_source_free(s);
    /* elements, not rows: 13 x 17 in 4 x 5 tiles, 16 calls (the first band
     * 20, 40, 60, 68), the last at 221 */
    s = gen(13, 17, 3, LUMX_F32, 4, 5, 1, 0, 1);
    seen w3 = {0};
    lumx_source_watch(s, on_watch, &w3);
    d = all(s);
    free(d);
    assert_int_equal(w3.n, 16);
    assert_true(w3.done[0] == 20 && w3.done[3] == 68 && w3.total[0] == 221 && w3.last == 221);
    lumx_source_free(s);

    /* a header that is not valid: refused, and the callbacks' data freed */
    h.ncols = 0;
    cbs bad = {0};
    assert_fails(lumx_source_new(&s, &h, "bad", &cb, &bad), LUMX_ELIMIT);
    assert_null(s);
    assert_int_equal(bad.destroyed, 1);
    lumx_header_free(&h);
}

static double *all(lumx_source *s)
{
    lumx_opts o;
    lumx_opts_init(&o);
    double *d;
    assert_ok(lumx_source_slurp(s, LUMX_F64, &o, (void **)&d));
    return d;
}

static const uint64_t shapes[][4] = {
    /* rows, cols, tile rows, tile cols */
    {1, 1, 1, 1}, {1, 9, 1, 4}, {9, 1, 4, 1}, {13, 17, 4, 5}, {64, 65, 16, 16}, {97, 31, 97, 31},
};

static void test_arith(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof shapes / sizeof *shapes; i++)
        for (int t = 1; t <= 2; t++) {
            uint64_t R = shapes[i][0], C = shapes[i][1];
            for (int op = LUMX_ADD; op <= LUMX_SCALE; op++) {
                /* operands on different grids */
                lumx_source *a = gen(R, C, 3, (lumx_dtype)t, (uint32_t)shapes[i][2],
                                     (uint32_t)shapes[i][3], 1 + i, -2, 3);
                lumx_source *b = gen(R, C, op >= LUMX_MUL ? 1 : 3, LUMX_F32, 3, 7, 50 + i, 0.5, 2);
                lumx_source *c = gen(R, C, 3, LUMX_F32, 5, 2, 90 + i, -1, 1);
                double *A = all(a), *B = all(b), *Cc = all(c);
                lumx_source_free(a);
                lumx_source_free(b);
                lumx_source_free(c);
                lumx_source *in[3] = {
                    gen(R, C, 3, (lumx_dtype)t, (uint32_t)shapes[i][2], (uint32_t)shapes[i][3], 1 + i, -2, 3),
                    gen(R, C, op >= LUMX_MUL ? 1 : 3, LUMX_F32, 3, 7, 50 + i, 0.5, 2),
                    gen(R, C, 3, LUMX_F32, 5, 2, 90 + i, -1, 1)};
                size_t n = op == LUMX_SCALE ? 1 : op >= LUMX_MUL ? 2 : 3;
                for (size_t q = n; q < 3; q++)
                    lumx_source_free(in[q]);
                double f[3] = {2, -0.5, 4};
                lumx_source *r;
                assert_ok(lumx_arith_new(&r, (lumx_arith)op, in, n, f, 3, NULL));
                assert_int_equal(lumx_source_header(r)->dtype, (lumx_dtype)t);
                double *got = all(r);
                for (uint64_t e = 0; e < R * C * 3; e++) {
                    double b1 = op >= LUMX_MUL ? B[e / 3] : B[e];
                    double want = op == LUMX_ADD   ? A[e] + B[e] + Cc[e]
                                  : op == LUMX_SUB ? A[e] - B[e] - Cc[e]
                                  : op == LUMX_MUL ? A[e] * b1
                                  : op == LUMX_DIV ? A[e] / b1
                                                   : A[e] * f[e % 3];
                    /* float64 arithmetic as here, in this order: float64 output
                     * is bit-identical (measured), float32 output one rounding,
                     * 2^-24 relative (measured 0.99998 of it), 2^-150 absolute
                     * where it is subnormal */
                    assert_near(got[e], want, t == 1 ? 0x1p-24 : 0, t == 1 ? 0x1p-150 : 0);
                }
                free(got);
                free(A);
                free(B);
                free(Cc);
                lumx_source_free(r);
            }
        }
}

static void test_reduce(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof shapes / sizeof *shapes; i++) {
        uint64_t R = shapes[i][0], C = shapes[i][1];
        lumx_source *s = gen(R, C, 2, LUMX_F64, (uint32_t)shapes[i][2], (uint32_t)shapes[i][3], i,
                             -1, 1);
        double *X = all(s);
        lumx_source_free(s);
        for (int op = LUMX_RED_SUM; op <= LUMX_RED_MIN; op++)
            for (int ax = 0; ax < 2; ax++) {
                lumx_source *r;
                assert_ok(lumx_reduce_new(&r, gen(R, C, 2, LUMX_F64, (uint32_t)shapes[i][2],
                                                  (uint32_t)shapes[i][3], i, -1, 1),
                                          (lumx_reduce_op)op, (lumx_reduce_axis)ax, NULL));
                double *got = all(r);
                uint64_t n = ax == LUMX_OVER_ROWS ? C : R, m = ax == LUMX_OVER_ROWS ? R : C;
                assert_int_equal(ax == LUMX_OVER_ROWS ? lumx_source_header(r)->ncols : lumx_source_header(r)->nrows, n);
                for (uint64_t p = 0; p < n; p++)
                    for (int k = 0; k < 2; k++) {
                        double a = op == LUMX_RED_MAX ? -INFINITY : op == LUMX_RED_MIN ? INFINITY : 0;
                        for (uint64_t q = 0; q < m; q++) {
                            double v = ax == LUMX_OVER_ROWS ? X[(q * C + p) * 2 + k]
                                                            : X[(p * C + q) * 2 + k];
                            a = op == LUMX_RED_MAX ? fmax(a, v) : op == LUMX_RED_MIN ? fmin(a, v) : a + v;
                        }
                        if (op == LUMX_RED_MEAN)
                            a /= (double)m;
                        /* exact: float64 sums in this loop's order (measured
                         * over every shape and tiling) */
                        assert_near(got[p * 2 + k], a, 0, 0);
                    }
                free(got);
                lumx_source_free(r);
            }
        free(X);
    }
}

static void test_slice_concat_transpose(void **state)
{
    (void)state;
    const uint64_t R = 53, C = 41;
    lumx_source *s = gen(R, C, 3, LUMX_F32, 8, 6, 7, 0, 1);
    double *X = all(s);
    lumx_source_free(s);
    lumx_range rows[] = {{0, 1}, {5, 9}, {52, 1}}, cols[] = {{3, 4}, {11, 1}, {20, 21}};
    for (int mode = 0; mode < 2; mode++) {
        lumx_source *in = gen(R, C, 3, LUMX_F32, 8, 6, 7, 0, 1);
        if (mode)
            in = as_stream(in);
        lumx_source *sl;
        assert_ok(lumx_slice_new(&sl, in, rows, 3, cols, 3, NULL));
        assert_int_equal(lumx_source_header(sl)->nrows, 11);
        assert_int_equal(lumx_source_header(sl)->ncols, 26);
        double *got = all(sl);
        uint64_t q = 0;
        for (int a = 0; a < 3; a++)
            for (uint64_t r = rows[a].first; r < rows[a].first + rows[a].count; r++)
                for (int b = 0; b < 3; b++)
                    for (uint64_t c = cols[b].first; c < cols[b].first + cols[b].count; c++)
                        for (int k = 0; k < 3; k++)
                            assert_true(got[q++] == X[(r * C + c) * 3 + k]);
        free(got);
        lumx_source_free(sl);
    }
    /* concat along rows and columns of pieces on different grids */
    lumx_range top = {0, 20}, bot = {20, 33}, left = {0, 7}, right = {7, 34};
    lumx_source *p[2], *cat;
    assert_ok(lumx_slice_new(&p[0], gen(R, C, 3, LUMX_F32, 8, 6, 7, 0, 1), &top, 1, NULL, 0, NULL));
    assert_ok(lumx_slice_new(&p[1], gen(R, C, 3, LUMX_F32, 3, 9, 7, 0, 1), &bot, 1, NULL, 0, NULL));
    assert_ok(lumx_concat_new(&cat, p, 2, 0, NULL));
    double *got = all(cat);
    assert_memory_equal(got, X, R * C * 3 * 8);
    free(got);
    lumx_source_free(cat);
    assert_ok(lumx_slice_new(&p[0], gen(R, C, 3, LUMX_F32, 8, 6, 7, 0, 1), NULL, 0, &left, 1, NULL));
    assert_ok(lumx_slice_new(&p[1], gen(R, C, 3, LUMX_F32, 3, 9, 7, 0, 1), NULL, 0, &right, 1, NULL));
    assert_ok(lumx_concat_new(&cat, p, 2, 1, NULL));
    got = all(cat);
    assert_memory_equal(got, X, R * C * 3 * 8);
    free(got);
    lumx_source_free(cat);
    /* transpose, with a budget small enough to force narrow strips */
    lumx_opts o;
    lumx_opts_init(&o);
    o.mem = 1u << 20;
    lumx_source *t;
    assert_ok(lumx_transpose_new(&t, gen(R, C, 3, LUMX_F32, 8, 6, 7, 0, 1), &o));
    assert_int_equal(lumx_source_header(t)->nrows, C);
    got = all(t);
    for (uint64_t r = 0; r < R; r++)
        for (uint64_t c = 0; c < C; c++)
            for (int k = 0; k < 3; k++)
                assert_true(got[(c * R + r) * 3 + k] == X[(r * C + c) * 3 + k]);
    free(got);
    lumx_source_free(t);
    free(X);
}

static void test_time_axis_slice(void **state)
{
    (void)state;
    /* a daylight-only selection composes with the time axis: entry i of the
     * slice knows its time */
    lumx_axis a, b;
    lumx_axis_init(&a);
    a.kind = LUMX_AXIS_TIME;
    a.nfull = 48;
    a.start = 30;
    a.step = 60;
    lumx_range keep[] = {{6, 12}, {30, 12}};
    assert_ok(lumx_axis_slice(&b, &a, keep, 2));
    assert_int_equal(lumx_axis_count(&b), 24);
    assert_near(lumx_axis_time(&b, 0), 30 + 6 * 60, 0, 0);
    assert_near(lumx_axis_time(&b, 12), 30 + 30 * 60, 0, 0);
    /* a slice of the slice: positions are relative to the slice */
    lumx_axis c;
    lumx_range again[] = {{11, 2}};
    assert_ok(lumx_axis_slice(&c, &b, again, 1));
    assert_int_equal(lumx_axis_full_index(&c, 0), 17);
    assert_int_equal(lumx_axis_full_index(&c, 1), 30);
    lumx_axis_free(&b);
    lumx_axis_free(&c);
    lumx_axis_free(&a);
}

/* ---- comparison and reductions of non-finite values ------------------------------------ */

/* A 1 x n, 1-component float64 matrix of the given values. */
static lumx_source *row_of(const double *v, uint64_t n)
{
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = 1;
    h.ncols = n;
    h.ncomp = 1;
    h.dtype = LUMX_F64;
    lumx_header_default_tiles(&h, 0);
    double *d = malloc(n * sizeof *d);
    memcpy(d, v, n * sizeof *d);
    lumx_source *s;
    assert_ok(lumx_mem_source_new(&s, &h, d, 1, "row"));
    lumx_header_free(&h);
    return s;
}

static lumx_cmp_result cmp_rows(const double *a, const double *b, uint64_t n)
{
    lumx_cmp_opts co = {.rtol = 1e-6, .atol = 0, .rms = -1};
    lumx_cmp_result res;
    lumx_source *sa = row_of(a, n), *sb = row_of(b, n);
    assert_ok(lumx_cmp(sa, sb, &co, NULL, &res));
    lumx_source_free(sa);
    lumx_source_free(sb);
    return res;
}

/* lumx cmp is what the tests compare outputs with: a NaN matches only a NaN,
 * an infinity only the same infinity, or every output full of NaN passes. */
static void test_cmp_nonfinite(void **state)
{
    (void)state;
    const double a[] = {1, NAN, INFINITY, -INFINITY, 2};
    lumx_cmp_result r = cmp_rows(a, a, 5);
    assert_true(r.pass);
    assert_int_equal(r.nbad, 0);
    const double nan_for_1[] = {1, 1, INFINITY, -INFINITY, 2};
    r = cmp_rows(a, nan_for_1, 5);
    assert_false(r.pass);
    assert_int_equal(r.nbad, 1);
    assert_int_equal(r.worst_col, 1);
    r = cmp_rows(nan_for_1, a, 5); /* either side */
    assert_false(r.pass);
    const double inf_sign[] = {1, NAN, -INFINITY, -INFINITY, 2};
    r = cmp_rows(a, inf_sign, 5);
    assert_false(r.pass);
    assert_int_equal(r.nbad, 1);
    /* within the tolerance (1e-6 relative) passes, beyond it does not */
    const double near[] = {1 + 5e-7, NAN, INFINITY, -INFINITY, 2}, far[] = {1 + 2e-6, NAN, INFINITY, -INFINITY, 2};
    assert_true(cmp_rows(a, near, 5).pass);
    assert_false(cmp_rows(a, far, 5).pass);
}

/* A NaN among the values of a max or min is the result, as in a sum (the
 * writers then refuse it, or pass it with --allow-nonfinite), never skipped
 * for a plausible number. */
static void test_reduce_nan(void **state)
{
    (void)state;
    const double v[] = {3, NAN, 7, -1};
    for (int op = LUMX_RED_SUM; op <= LUMX_RED_MIN; op++) {
        lumx_source *r;
        assert_ok(lumx_reduce_new(&r, row_of(v, 4), (lumx_reduce_op)op, LUMX_OVER_COLS, NULL));
        double *d = all(r);
        if (!isnan(d[0]))
            fail_msg("op %d of {3, NaN, 7, -1}: %g, not NaN", op, d[0]);
        free(d);
        lumx_source_free(r);
    }
}

/* ---- annual metrics at their bounds ------------------------------------------------------ */

/* Illuminance (or RGB irradiance) in memory: nr sensors x nc hourly steps
 * from `start` minutes; v holds nr * nc * ncomp values. */
static lumx_source *ill_of(uint64_t nr, uint64_t nc, uint32_t ncomp, double start, const float *v)
{
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = nr;
    h.ncols = nc;
    h.ncomp = ncomp;
    h.dtype = LUMX_F32;
    h.units = ncomp == 1 ? LUMX_UNITS_ILLUMINANCE : LUMX_UNITS_IRRADIANCE;
    h.comps = ncomp == 1 ? LUMX_COMPS_Y : LUMX_COMPS_RGB;
    h.cols.kind = LUMX_AXIS_TIME;
    h.cols.nfull = nc;
    h.cols.start = start;
    h.cols.step = 60;
    lumx_header_default_tiles(&h, 0);
    size_t n = (size_t)(nr * nc * ncomp);
    float *d = malloc(n * sizeof *d);
    memcpy(d, v, n * sizeof *d);
    lumx_source *s;
    assert_ok(lumx_mem_source_new(&s, &h, d, 1, "ill"));
    lumx_header_free(&h);
    return s;
}

/* The definitions at their edges (values exactly at a bound, counts exactly
 * at a limit): DA and sDA count what reaches the threshold (>=), UDI's useful
 * band includes both bounds (fell short < 100 <= useful <= 3000 < exceeded),
 * ASE (IES LM-83) counts sensors with MORE than 250 hours at 1000 lux or
 * more, and occupancy [8, 18) includes a step stamped at 8:00.  The values
 * are exact in float32, so every comparison is exact. */
static void test_metrics_bounds(void **state)
{
    (void)state;
    lumx_metrics_opts mo;
    lumx_metrics_opts_init(&mo);
    lumx_metrics m;
    /* one day stamped at half past: steps 8..17 are occupied */
    enum { N = 24 };
    float v[4 * N];
    for (int c = 0; c < N; c++) {
        v[c] = 100;                          /* at UDI's lower bound */
        v[N + c] = 3000;                     /* at its upper bound */
        v[2 * N + c] = c < 13 ? 300 : 299;   /* 5 occupied steps at DA's threshold: DA 0.5 */
        v[3 * N + c] = 0;
    }
    lumx_source *s = ill_of(4, N, 1, 30, v);
    assert_ok(lumx_metrics_compute(s, NULL, &mo, NULL, &m));
    lumx_source_free(s);
    assert_int_equal(m.occupied, 10);
    assert_near(m.row[0].udi_below, 0, 0, 0);
    assert_near(m.row[0].udi_s, 1, 0, 0);
    assert_near(m.row[1].udi_above, 0, 0, 0);
    assert_near(m.row[1].udi_a, 1, 0, 0);
    assert_near(m.row[2].da, 0.5, 0, 0);
    assert_near(m.row[2].udi_a, 0.5, 0, 0); /* 300 is autonomous (>= the split) */
    assert_near(m.row[3].udi_below, 1, 0, 0);
    /* sDA300/50%: sensors 1 (DA 1) and 2 (DA exactly 0.5) of 4 */
    assert_near(m.sda, 0.5, 0, 0);
    lumx_metrics_free(&m);

    /* ASE: 26 days (260 occupied hours); direct sun of exactly 1000 lux for
     * the first 250 occupied hours (sensor 0: not more than 250 hours) and
     * 251 (sensor 1) */
    enum { D = 26 * 24 };
    float *dv = calloc(2 * D, sizeof *dv);
    for (int sn = 0; sn < 2; sn++)
        for (int c = 0, k = 0; c < D && k < 250 + sn; c++)
            if (c % 24 >= 8 && c % 24 < 18) {
                dv[sn * D + c] = 1000;
                k++;
            }
    lumx_source *ill = ill_of(2, D, 1, 30, dv), *dir = ill_of(2, D, 1, 30, dv);
    free(dv);
    assert_ok(lumx_metrics_compute(ill, dir, &mo, NULL, &m));
    assert_int_equal(m.occupied, 260);
    assert_near(m.row[0].ase_steps, 250, 0, 0);
    assert_near(m.row[1].ase_steps, 251, 0, 0);
    assert_near(m.ase, 0.5, 0, 0);
    lumx_metrics_free(&m);
    lumx_source_free(ill);
    lumx_source_free(dir);

    /* stamps on the hour: 8:00 is occupied, 18:00 is not (10 steps a day) */
    float z[N] = {0};
    s = ill_of(1, N, 1, 0, z);
    assert_ok(lumx_metrics_compute(s, NULL, &mo, NULL, &m));
    assert_int_equal(m.occupied, 10);
    lumx_metrics_free(&m);
    lumx_source_free(s);

    /* a NaN is refused (it would compare false with every threshold and
     * count as "fell short"), with its place */
    float nv[N];
    for (int c = 0; c < N; c++)
        nv[c] = c == 12 ? NAN : 500;
    s = ill_of(1, N, 1, 30, nv);
    assert_fails(lumx_metrics_compute(s, NULL, &mo, NULL, &m), LUMX_ERANGE);
    assert_non_null(strstr(lumx_errmsg(), "column 12"));
    lumx_source_free(s);
}

/* RGB irradiance becomes lux with 179 lm/W and Radiance's weights: pure red,
 * green and blue of 1 W/m2 each (a grey input would not tell the weights
 * apart). */
static void test_metrics_rgb(void **state)
{
    (void)state;
    enum { N = 24 };
    float v[3 * N * 3] = {0};
    for (int sn = 0; sn < 3; sn++)
        for (int c = 0; c < N; c++)
            v[(sn * N + c) * 3 + sn] = 1;
    lumx_source *s = ill_of(3, N, 3, 30, v);
    lumx_metrics_opts mo;
    lumx_metrics_opts_init(&mo);
    lumx_metrics m;
    assert_ok(lumx_metrics_compute(s, NULL, &mo, NULL, &m));
    const double w[3] = {0.265105820, 0.670105820, 0.064788360};
    for (int sn = 0; sn < 3; sn++)
        /* the mean of 10 equal doubles: a few ulps */
        assert_near(m.row[sn].mean, 179 * w[sn], 1e-14, 0);
    assert_null(m.kept);
    lumx_metrics_free(&m);
    lumx_source_free(s);
    /* one sensor's lux at every step kept (for its heat map); 1e-14: one
     * RGB weighting in double, as the means above */
    mo.keep_row = 1;
    s = ill_of(3, N, 3, 30, v);
    assert_ok(lumx_metrics_compute(s, NULL, &mo, NULL, &m));
    for (int c = 0; c < N; c++)
        assert_near(m.kept[c], 179 * w[1], 1e-14, 0);
    lumx_metrics_free(&m);
    lumx_source_free(s);
    mo.keep_row = 3; /* rows 0..2 */
    s = ill_of(3, N, 3, 30, v);
    assert_fails(lumx_metrics_compute(s, NULL, &mo, NULL, &m), LUMX_EARG);
    assert_non_null(strstr(lumx_errmsg(), "no sensor 3: the rows are sensors 0 to 2"));
    lumx_source_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_source_callbacks),
        cmocka_unit_test(test_arith),
        cmocka_unit_test(test_reduce),
        cmocka_unit_test(test_slice_concat_transpose),
        cmocka_unit_test(test_time_axis_slice),
        cmocka_unit_test(test_cmp_nonfinite),
        cmocka_unit_test(test_reduce_nan),
        cmocka_unit_test(test_metrics_bounds),
        cmocka_unit_test(test_metrics_rgb),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
