/* SPDX-License-Identifier: MIT */
/* Unit tests of the common module: checksums, parsing, pool, calendar,
 * value kernels, the byte shuffle. */
#include <float.h>
#include <zstd.h>

#include "../../formats/fmt_lmx.h"
#include "testutil.h"

static void test_xxh64_vectors(void **state)
{
    (void)state;
    /* The spec's value for the empty input. */
    assert_true(lumx_xxh64("", 0, 0) == UINT64_C(0xEF46DB3751D8E999));
    /* Independent oracle: a zstd frame with a checksum ends in the low 32
     * bits of XXH64(content, seed 0) (RFC 8878 §3.1.1). */
    uint64_t seed = 7;
    for (size_t n = 0; n < 300; n += (n < 70 ? 1 : 37)) {
        uint8_t buf[300], frame[1024];
        for (size_t i = 0; i < n; i++)
            buf[i] = (uint8_t)test_rand(&seed);
        ZSTD_CCtx *c = ZSTD_createCCtx();
        ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, 1);
        size_t fl = ZSTD_compress2(c, frame, sizeof frame, buf, n);
        ZSTD_freeCCtx(c);
        assert_false(ZSTD_isError(fl));
        uint32_t want = lumx_ld32(frame + fl - 4);
        assert_int_equal((uint32_t)lumx_xxh64(buf, n, 0), want);
        /* streaming in odd pieces gives the same */
        lumx_xxh64_state st;
        lumx_xxh64_init(&st, 0);
        for (size_t i = 0; i < n;) {
            size_t k = 1 + (size_t)(test_rand(&seed) % 40);
            if (k > n - i)
                k = n - i;
            lumx_xxh64_update(&st, buf + i, k);
            i += k;
        }
        assert_true(lumx_xxh64_final(&st) == lumx_xxh64(buf, n, 0));
    }
}

static void test_scan_double(void **state)
{
    (void)state;
    uint64_t seed = 3;
    char buf[64];
    for (int i = 0; i < 200000; i++) {
        double x;
        uint64_t r = test_rand(&seed);
        switch (i % 4) {
        case 0: x = (double)(float)ldexp((double)(r >> 11) * 0x1p-53, (int)(r % 80) - 40); break;
        case 1: x = ldexp((double)(r >> 11), (int)(r % 600) - 400); break;
        case 2: x = (double)(r % 1000000) / 1000.0; break;
        default: x = (double)(r >> 11) * 0x1p-53; break;
        }
        if (r & 1)
            x = -x;
        int prec = 1 + (int)(r >> 60) % 18;
        snprintf(buf, sizeof buf, (r >> 8) & 1 ? "%.*e" : "%.*g", prec, x);
        const char *p = buf;
        double got;
        assert_int_equal(lumx_scan_double(&p, buf + strlen(buf), &got), 1);
        double want = strtod(buf, NULL);
        if (memcmp(&got, &want, sizeof got) != 0)
            fail_msg("\"%s\": got %.17g want %.17g", buf, got, want);
    }
    const char *t = "  1.5\t-2e3\n 7 x9 ";
    const char *end = t + strlen(t), *p = t;
    double v;
    assert_int_equal(lumx_scan_double(&p, end, &v), 1);
    assert_true(v == 1.5);
    assert_int_equal(lumx_scan_double(&p, end, &v), 1);
    assert_true(v == -2000);
    assert_int_equal(lumx_scan_double(&p, end, &v), 1);
    assert_true(v == 7);
    assert_int_equal(lumx_scan_double(&p, end, &v), -1);
    const char *e = "   ";
    p = e;
    assert_int_equal(lumx_scan_double(&p, e + 3, &v), 0);
    const char *bad[] = {"1e", "--1", "1.2.3", ".", "e5", "1,5"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        p = bad[i];
        if (lumx_scan_double(&p, bad[i] + strlen(bad[i]), &v) == 1 && p != bad[i] + strlen(bad[i]))
            continue; /* "1,5": stops at the comma, which the caller rejects */
        if (p == bad[i] + strlen(bad[i]))
            fail_msg("\"%s\" accepted", bad[i]);
    }
}

static void test_parse(void **state)
{
    (void)state;
    size_t s;
    assert_ok(lumx_parse_size("512M", &s));
    assert_int_equal(s, 512u << 20);
    assert_ok(lumx_parse_size("1.5G", &s));
    assert_int_equal(s, (size_t)1536 << 20);
    assert_ok(lumx_parse_size("64k", &s));
    assert_int_equal(s, 65536);
    assert_ok(lumx_parse_size("100", &s));
    assert_int_equal(s, 100);
    assert_true(lumx_parse_size("12Q", &s) < 0);
    assert_true(lumx_parse_size("-1M", &s) < 0);
    uint64_t u;
    assert_true(lumx_parse_u64("12x", &u) < 0);
    assert_true(lumx_parse_u64("-3", &u) < 0);
    assert_true(lumx_parse_u64("99999999999999999999999", &u) < 0);
    assert_ok(lumx_parse_u64(" 42 ", &u));
    assert_int_equal(u, 42);
}

static int square_job(void *arg, size_t i)
{
    double *out = arg;
    if (i == 777)
        return lumx_fail(LUMX_EARG, "index %zu failed", i);
    out[i] = (double)i * (double)i;
    return 0;
}

static void test_pool(void **state)
{
    (void)state;
    for (unsigned w = 0; w <= 3; w++) {
        lumx_pool *p;
        assert_ok(lumx_pool_new(&p, w));
        double out[500];
        assert_ok(lumx_pool_for(p, 500, square_job, out));
        for (size_t i = 0; i < 500; i++)
            assert_true(out[i] == (double)i * (double)i);
        double big[1000];
        assert_int_equal(lumx_pool_for(p, 1000, square_job, big), LUMX_EARG);
        assert_string_equal(lumx_errmsg(), "index 777 failed");
        lumx_pool_free(p);
    }
}

static void test_calendar(void **state)
{
    (void)state;
    assert_true(lumx_is_leap(2024) && lumx_is_leap(2000) && !lumx_is_leap(1900) &&
                !lumx_is_leap(2023) && !lumx_is_leap(0));
    assert_near(lumx_time_of(0, 1, 1, 0.5), 30, 0, 0);
    assert_near(lumx_time_of(0, 3, 1, 0), 59 * 1440.0, 0, 0);
    assert_near(lumx_time_of(2024, 3, 1, 0), 60 * 1440.0, 0, 0);
    assert_near(lumx_time_of(0, 12, 31, 23.5), 8759.5 * 60, 0, 0);
    char b[40];
    lumx_time_format(lumx_time_of(2024, 2, 29, 12.5), 2024, b, sizeof b);
    assert_string_equal(b, "02-29T12:30");
    double m;
    assert_ok(lumx_time_parse("02-29T12:30", 2024, &m));
    assert_near(m, lumx_time_of(2024, 2, 29, 12.5), 0, 0);
    assert_true(lumx_time_parse("02-29T12:30", 2023, &m) < 0);
    assert_ok(lumx_time_parse("12 21 15:00", 0, &m));
    assert_near(m, lumx_time_of(0, 12, 21, 15), 0, 0);
    assert_true(lumx_time_parse("13-01T00:00", 0, &m) < 0);
    assert_true(lumx_time_parse("01-32T00:00", 0, &m) < 0);
    /* every minute of a leap year splits back to itself */
    for (double t = 0; t < 366 * 1440; t += 37) {
        int mo, d;
        double h;
        lumx_time_split(t, 2024, &mo, &d, &h);
        /* minutes -> hours -> minutes rounds twice: measured 1 ulp, allowed 4 */
        assert_near(lumx_time_of(2024, mo, d, h), t, 0x1p-50, 0);
    }
}

static void test_values(void **state)
{
    (void)state;
    double d[6] = {1, -2.5, 1e30, DBL_MIN, 3.4e38, 0};
    float f[6];
    size_t bad;
    assert_ok(lumx_convert_values(f, LUMX_F32, d, LUMX_F64, 6, &bad));
    assert_true(f[1] == -2.5f && f[4] == 3.4e38f);
    d[2] = 1e39;
    assert_int_equal(lumx_convert_values(f, LUMX_F32, d, LUMX_F64, 6, &bad), LUMX_ERANGE);
    assert_int_equal(bad, 2);
    /* FLT_MAX itself and values that round to it are fine */
    d[2] = (double)FLT_MAX * (1 + 1e-9);
    assert_ok(lumx_convert_values(f, LUMX_F32, d, LUMX_F64, 6, &bad));
    float g[3] = {0, NAN, 1};
    assert_int_equal(lumx_find_nonfinite(g, LUMX_F32, 3), 1);
    g[1] = -INFINITY;
    assert_int_equal(lumx_find_nonfinite(g, LUMX_F32, 3), 1);
    g[1] = 2;
    assert_int_equal(lumx_find_nonfinite(g, LUMX_F32, 3), 3);
    float z[4] = {0, 0, 0, 0};
    assert_true(lumx_all_zero(z, LUMX_F32, 4));
    z[2] = -0.0f; /* bitwise: a negative zero must be stored, not dropped */
    assert_false(lumx_all_zero(z, LUMX_F32, 4));
}

static void test_shuffle(void **state)
{
    (void)state;
    uint64_t seed = 11;
    for (size_t es = 4; es <= 8; es += 4)
        for (size_t n = 0; n < 200; n++) {
            uint8_t in[1600], sh[1600], back[1600];
            for (size_t i = 0; i < n * es; i++)
                in[i] = (uint8_t)test_rand(&seed);
            lmx_shuffle(sh, in, n, es);
            for (size_t k = 0; k < n; k++)
                for (size_t b = 0; b < es; b++)
                    assert_int_equal(sh[b * n + k], in[k * es + b]);
            lmx_unshuffle(back, sh, n, es);
            assert_memory_equal(in, back, n * es);
        }
}

static void test_alloc_failure(void **state)
{
    (void)state;
    lumx_alloc_fail_after(1);
    void *p = lumx_malloc(10);
    assert_null(p);
    assert_non_null(strstr(lumx_errmsg(), "out of memory"));
    p = lumx_malloc(10);
    assert_non_null(p);
    free(p);
    assert_null(lumx_malloc_array(SIZE_MAX / 2, 4));
    uint64_t r;
    assert_int_equal(lumx_mul_ok(UINT64_MAX / 2, 3, &r), LUMX_ELIMIT);
}

/* Header numbers: the shortest digits that read back exactly. */
static void test_num_shortest(void **state)
{
    (void)state;
    char b[LUMX_NUM_BUF];
    assert_string_equal(lumx_num_shortest(0.8, b), "0.8");
    assert_string_equal(lumx_num_shortest(0.6, b), "0.6");
    assert_string_equal(lumx_num_shortest(0.1 + 0.2, b), "0.30000000000000004");
    assert_string_equal(lumx_num_shortest(-122.22, b), "-122.22");
    assert_string_equal(lumx_num_shortest(60, b), "60");
    assert_string_equal(lumx_num_shortest(1000, b), "1000");
    assert_string_equal(lumx_num_shortest(1e20, b), "1e+20");
    assert_string_equal(lumx_num_shortest(123456789012, b), "123456789012");
    assert_string_equal(lumx_num_shortest(1e-5, b), "1e-05");
    assert_string_equal(lumx_num_shortest(-0.0, b), "-0");
    assert_string_equal(lumx_num_shortest(1.0 / 3, b), "0.3333333333333333");
    assert_string_equal(lumx_num_shortest(DBL_MAX, b), "1.7976931348623157e+308");
    assert_string_equal(lumx_num_shortest(5e-324, b), "5e-324");
    /* exact for any double: random bit patterns read back bit for bit */
    uint64_t x = 0x9E3779B97F4A7C15u;
    for (int i = 0; i < 100000; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double v;
        memcpy(&v, &x, sizeof v);
        if (!isfinite(v))
            continue;
        double back = strtod(lumx_num_shortest(v, b), NULL);
        assert_memory_equal(&back, &v, sizeof v);
        /* and no digit too many: one fewer does not read back (in
         * exponent form, where the integer-part rule does not apply) */
        if (strchr(b, 'e')) {
            int digits = 0;
            for (const char *q = b; *q && *q != 'e'; q++)
                digits += *q >= '0' && *q <= '9';
            char c[LUMX_NUM_BUF];
            snprintf(c, sizeof c, "%.*e", digits - 2, v);
            if (digits > 1 && strtod(c, NULL) == v)
                fail_msg("%s has a digit too many (%s reads back)", b, c);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xxh64_vectors), cmocka_unit_test(test_scan_double),
        cmocka_unit_test(test_parse),         cmocka_unit_test(test_pool),
        cmocka_unit_test(test_calendar),      cmocka_unit_test(test_values),
        cmocka_unit_test(test_shuffle),       cmocka_unit_test(test_alloc_failure),
        cmocka_unit_test(test_num_shortest),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
