/* SPDX-License-Identifier: MIT */
/* Unit tests of the public parsers (lumx/lumx_parse.h, and the output
 * patterns of lumx/lumx_image.h), through the installed headers alone: what
 * each accepts, what it refuses and says. */
#include "testutil.h"

/* s parses to the ranges want[0..nwant) (first, count pairs). */
static void ranges_ok(const char *s, const uint64_t *want, size_t nwant)
{
    lumx_range *r = NULL;
    size_t n = 99;
    assert_ok(lumx_ranges_parse(s, &r, &n));
    if (n != nwant)
        fail_msg("\"%s\": %zu ranges, expected %zu", s, n, nwant);
    for (size_t i = 0; i < n; i++)
        if (r[i].first != want[2 * i] || r[i].count != want[2 * i + 1])
            fail_msg("\"%s\": range %zu is %llu+%llu, expected %llu+%llu", s, i,
                     (unsigned long long)r[i].first, (unsigned long long)r[i].count,
                     (unsigned long long)want[2 * i], (unsigned long long)want[2 * i + 1]);
    free(r);
}

/* s is refused with LUMX_EARG, *out NULL and *n 0, and the message quotes s
 * and contains why. */
static void ranges_bad(const char *s, const char *why)
{
    static lumx_range poison;
    lumx_range *r = &poison;
    size_t n = 99;
    lumx_errclear();
    assert_fails(lumx_ranges_parse(s, &r, &n), LUMX_EARG);
    assert_null(r);
    assert_int_equal(n, 0);
    char quoted[256];
    snprintf(quoted, sizeof quoted, "\"%s\"", s);
    if (!strstr(lumx_errmsg(), quoted) || !strstr(lumx_errmsg(), why))
        fail_msg("\"%s\": message \"%s\", expected it to quote the list and say \"%s\"", s,
                 lumx_errmsg(), why);
}

static void test_ranges(void **state)
{
    (void)state;
    ranges_ok("7", (const uint64_t[]){7, 1}, 1);
    ranges_ok("0-99,200", (const uint64_t[]){0, 100, 200, 1}, 2);
    /* adjacent ranges are not an overlap */
    ranges_ok("0-4,5,6-9", (const uint64_t[]){0, 5, 5, 1, 6, 4}, 3);
    /* more than the first allocation holds */
    ranges_ok("0,2,4,6,8,10,12,14,16,18",
              (const uint64_t[]){0, 1, 2, 1, 4, 1, 6, 1, 8, 1, 10, 1, 12, 1, 14, 1, 16, 1, 18, 1},
              10);
    /* the largest index; bounds against a dimension are the caller's */
    ranges_ok("18446744073709551610-18446744073709551615",
              (const uint64_t[]){UINT64_C(18446744073709551610), 6}, 1);
    ranges_bad("", "expected an index");
    ranges_bad("5-3", "ends before it starts");
    ranges_bad("0-4,4", "ascend without overlap");
    ranges_bad("5,3", "ascend without overlap");
    ranges_bad("1,,2", "expected an index");
    ranges_bad("1,", "expected an index");
    ranges_bad("1-", "expected an index");
    ranges_bad("1;2", "expected a comma");
    ranges_bad(" 1", "expected an index");
    ranges_bad("+1", "expected an index");
    ranges_bad("-1", "expected an index");
    ranges_bad("1 ", "expected a comma");
    ranges_bad("18446744073709551616", "expected an index");
    ranges_bad("0-18446744073709551615", "too many");
}

static void test_numbers(void **state)
{
    (void)state;
    uint64_t u = 5;
    int i = 5;
    double d = 5;
    size_t z = 5;
    assert_ok(lumx_parse_u64(" 18446744073709551615 ", &u));
    assert_true(u == UINT64_MAX);
    assert_fails(lumx_parse_u64("18446744073709551616", &u), LUMX_EARG);
    assert_fails(lumx_parse_u64("+3", &u), LUMX_EARG);
    assert_fails(lumx_parse_u64("3 4", &u), LUMX_EARG);
    assert_non_null(strstr(lumx_errmsg(), "\"3 4\""));
    assert_true(u == UINT64_MAX); /* untouched */
    assert_ok(lumx_parse_int("-2147483647", &i));
    assert_int_equal(i, -2147483647);
    assert_fails(lumx_parse_int("2147483648", &i), LUMX_EARG);
    assert_fails(lumx_parse_int("", &i), LUMX_EARG);
    assert_non_null(strstr(lumx_errmsg(), "an integer"));
    assert_ok(lumx_parse_double("\t-1.5e3\n", &d));
    assert_true(d == -1500);
    assert_ok(lumx_parse_double("inf", &d)); /* finiteness is the caller's */
    assert_true(isinf(d));
    assert_fails(lumx_parse_double("1e400", &d), LUMX_EARG);
    assert_fails(lumx_parse_double("1,5", &d), LUMX_EARG);
    assert_non_null(strstr(lumx_errmsg(), "\"1,5\""));
    assert_ok(lumx_parse_size("1.5GiB", &z));
    assert_true(z == (size_t)3 << 29);
    assert_ok(lumx_parse_size("64k", &z));
    assert_int_equal(z, 65536);
    assert_fails(lumx_parse_size("2X", &z), LUMX_EARG);
    assert_non_null(strstr(lumx_errmsg(), "\"2X\""));
    assert_int_equal(z, 65536);
}

static void test_patterns(void **state)
{
    (void)state;
    /* a plain name, "%%" included, is not a pattern */
    assert_int_equal(lumx_pattern_is("step.mtx"), 0);
    assert_int_equal(lumx_pattern_is("100%%.mtx"), 0);
    assert_int_equal(lumx_pattern_is("step_%04d.mtx"), 1);
    assert_int_equal(lumx_pattern_is("%%%d"), 1);
    assert_int_equal(lumx_pattern_is("x%s"), 1);
    assert_int_equal(lumx_pattern_is("end%"), 1);
    const char *good[] = {"f_%d.hdr", "f_%04d.exr", "%-5u", "%+i", "100%%_%03d"};
    for (size_t i = 0; i < sizeof good / sizeof *good; i++)
        assert_ok(lumx_pattern_check(good[i]));
    const char *bad[] = {"x%s%d", "%d_%d", "%ld", "%.3d", "%0000000012d", "end%", "plain"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        if (lumx_pattern_check(bad[i]) != LUMX_EARG)
            fail_msg("accepted: %s", bad[i]);
        assert_non_null(strstr(lumx_errmsg(), bad[i]));
    }
    /* an index beyond 2^32 is written whole, not cut to an int */
    char name[64];
    assert_ok(lumx_pattern_format("s_%04d_%%.mtx", UINT64_C(4294967301), name, sizeof name));
    assert_string_equal(name, "s_4294967301_%.mtx");
    assert_ok(lumx_pattern_format("s_%04d.mtx", 7, name, sizeof name));
    assert_string_equal(name, "s_0007.mtx");
    assert_fails(lumx_pattern_format("s_%04d.mtx", 7, name, 8), LUMX_ELIMIT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_ranges),
                                       cmocka_unit_test(test_numbers),
                                       cmocka_unit_test(test_patterns)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
