/* SPDX-License-Identifier: MIT */
/* .npy headers (fmt_npy.c) and the shortest number text of CSV (fmt_csv.c). */
#include <float.h>

#include "testutil.h"

#include "../../formats/fmt_npy.h"

/* A header as numpy writes it: version, the dict padded with blanks to a
 * multiple of 64 bytes, '\n'.  Returns its length. */
static size_t mkhdr(uint8_t *buf, unsigned major, const char *dict)
{
    size_t fixed = major == 1 ? 10 : 12, n = strlen(dict);
    size_t total = (fixed + n + 1 + 63) / 64 * 64;
    memcpy(buf, NPY_MAGIC, 6);
    buf[6] = (uint8_t)major;
    buf[7] = 0;
    uint32_t hl = (uint32_t)(total - fixed);
    buf[8] = (uint8_t)hl;
    buf[9] = (uint8_t)(hl >> 8);
    if (major > 1) {
        buf[10] = (uint8_t)(hl >> 16);
        buf[11] = (uint8_t)(hl >> 24);
    }
    memcpy(buf + fixed, dict, n);
    memset(buf + fixed + n, ' ', total - fixed - n - 1);
    buf[total - 1] = '\n';
    return total;
}

static void test_headers_accepted(void **state)
{
    (void)state;
    static const struct {
        unsigned major;
        const char *dict;
        lumx_dtype t;
        uint64_t r, c, k;
    } ok[] = {
        {1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", LUMX_F32, 2, 3, 1},
        {1, "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3, 5), }", LUMX_F64, 2, 3, 5},
        /* any key order, double quotes, no trailing comma, blanks anywhere */
        {2, "{ \"shape\" : ( 7 ,9 ,3 ,) ,\"fortran_order\":False,'descr':'<f4'}", LUMX_F32, 7, 9,
         3},
        {3, "{'descr': '<f8', 'fortran_order': False, 'shape': (0, 4), }", LUMX_F64, 0, 4, 1},
        /* Python 2's long literals */
        {1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2L, 3L), }", LUMX_F32, 2, 3, 1},
        {1, "{'descr': '<f4', 'fortran_order': False, 'shape': (1099511627776, 1), }", LUMX_F32,
         UINT64_C(1) << 40, 1, 1},
    };
    for (size_t i = 0; i < sizeof ok / sizeof *ok; i++) {
        uint8_t buf[256];
        size_t n = mkhdr(buf, ok[i].major, ok[i].dict);
        npy_hdr h;
        if (npy_header_parse(buf, n, "t.npy", &h) < 0)
            fail_msg("%s: %s", ok[i].dict, lumx_errmsg());
        assert_int_equal(h.data_off, n);
        assert_int_equal(h.dtype, ok[i].t);
        assert_int_equal(h.shape[0], ok[i].r);
        assert_int_equal(h.shape[1], ok[i].c);
        assert_int_equal(h.shape[2], ok[i].k);
        /* one byte short of the header is truncated, not a parse error */
        assert_fails(npy_header_parse(buf, n - 1, "t.npy", &h), LUMX_ETRUNC);
    }
}

static void test_headers_refused(void **state)
{
    (void)state;
    static const struct {
        const char *dict, *msg;
        int rc;
    } bad[] = {
        {"{'descr': '>f4', 'fortran_order': False, 'shape': (2, 3), }", "big-endian", LUMX_ENOTSUP},
        {"{'descr': '<i4', 'fortran_order': False, 'shape': (2, 3), }", "dtype '<i4'",
         LUMX_ENOTSUP},
        {"{'descr': '<f2', 'fortran_order': False, 'shape': (2, 3), }", "dtype '<f2'",
         LUMX_ENOTSUP},
        {"{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (2,), }", "structured",
         LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", "Fortran order",
         LUMX_ENOTSUP},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (6,), }", "1 dimension",
         LUMX_ENOTSUP},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (), }", "0 dimensions", LUMX_ENOTSUP},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 3, 4), }", "4 dimensions",
         LUMX_ENOTSUP},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 0), }", "columns 1..2^40",
         LUMX_ELIMIT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (1099511627777, 1), }", "rows 0..2^40",
         LUMX_ELIMIT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 1025), }", "1025 components",
         LUMX_ELIMIT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999, 1), }",
         "dimension too large", LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2 3), }", "expected ',' or ')'",
         LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': False, }", "no 'shape' key", LUMX_EFORMAT},
        {"{'descr': '<f4', 'shape': (2, 3), }", "no 'fortran_order' key", LUMX_EFORMAT},
        {"{'fortran_order': False, 'shape': (2, 3), }", "no 'descr' key", LUMX_EFORMAT},
        {"{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
         "'descr' given twice", LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), 'x': 1}", "unknown key",
         LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': no, 'shape': (2, 3), }", "neither True nor False",
         LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), } x", "bytes after",
         LUMX_EFORMAT},
        {"['descr', '<f4']", "header dictionary", LUMX_EFORMAT},
        {"{'descr: '<f4'}", "expected ':'", LUMX_EFORMAT},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, -3), }", "non-negative",
         LUMX_EFORMAT},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        uint8_t buf[256];
        size_t n = mkhdr(buf, 1, bad[i].dict);
        npy_hdr h;
        int rc = npy_header_parse(buf, n, "t.npy", &h);
        if (rc != bad[i].rc || !strstr(lumx_errmsg(), bad[i].msg) ||
            !strstr(lumx_errmsg(), "t.npy"))
            fail_msg("%s: rc %d (want %d), message \"%s\" (want \"%s\")", bad[i].dict, rc,
                     bad[i].rc, lumx_errmsg(), bad[i].msg);
    }
}

static void test_preamble(void **state)
{
    (void)state;
    size_t total;
    assert_fails(npy_preamble((const uint8_t *)"\x93NUMPY\x01", 7, "t", &total), LUMX_ETRUNC);
    assert_fails(npy_preamble((const uint8_t *)"\x93NUMPY\x02\x00\x10\x00", 10, "t", &total),
                 LUMX_ETRUNC);
    assert_fails(npy_preamble((const uint8_t *)"\x93NUMPX\x01\x00\x10\x00", 10, "t", &total),
                 LUMX_EFORMAT);
    assert_fails(npy_preamble((const uint8_t *)"\x93NUMPY\x04\x00\x10\x00", 10, "t", &total),
                 LUMX_ENOTSUP);
    assert_fails(npy_preamble((const uint8_t *)"\x93NUMPY\x01\x01\x10\x00", 10, "t", &total),
                 LUMX_ENOTSUP);
    assert_fails(npy_preamble((const uint8_t *)"\x93NUMPY\x02\x00\xff\xff\x00\x00", 12, "t",
                              &total),
                 LUMX_ELIMIT);
    assert_ok(npy_preamble((const uint8_t *)"\x93NUMPY\x02\x00\x74\x00\x00\x00", 12, "t",
                           &total));
    assert_int_equal(total, 12 + 0x74);
    assert_ok(npy_preamble((const uint8_t *)"\x93NUMPY\x01\x00\x76\x00", 10, "t", &total));
    assert_int_equal(total, 10 + 0x76);
}

/* Significant digits of a number's text: without sign, exponent, point,
 * leading zeros, and trailing zeros of an integer ("100" has 1). */
static int sig_digits(const char *s)
{
    char d[64];
    int n = 0, point = 0;
    for (; *s && *s != 'e'; s++) {
        if (*s == '.')
            point = 1;
        else if (*s >= '0' && *s <= '9' && (n || *s != '0'))
            d[n++] = *s;
    }
    if (!point)
        while (n > 1 && d[n - 1] == '0')
            n--;
    return n ? n : 1;
}

/* The text reads back, has the fewest significant digits that read back
 * (found here by trying each count in exponent form), and is no longer
 * than that exponent form. */
static void check_shortest(double v, lumx_dtype t)
{
    char buf[48], e[40];
    size_t n = csv_format_number(buf, v, t);
    assert_int_equal(n, strlen(buf));
    double back = strtod(buf, NULL);
    if (t == LUMX_F32 ? (float)back != (float)v : back != v)
        fail_msg("%.17g written as %s does not read back", v, buf);
    int p;
    for (p = 1; p <= 17; p++) {
        snprintf(e, sizeof e, "%.*e", p - 1, v);
        double b = strtod(e, NULL);
        if (t == LUMX_F32 ? (float)b == (float)v : b == v)
            break;
    }
    if (sig_digits(buf) != p || n > strlen(e))
        fail_msg("%.17g written as %s (%d digits), but %s (%d digits) reads back", v, buf,
                 sig_digits(buf), e, p);
}

static void test_shortest_numbers(void **state)
{
    (void)state;
    char buf[48];
    csv_format_number(buf, (float)0.1, LUMX_F32);
    assert_string_equal(buf, "0.1");
    csv_format_number(buf, 0.1, LUMX_F64);
    assert_string_equal(buf, "0.1");
    csv_format_number(buf, (float)0.1, LUMX_F64); /* the float's exact value in float64 */
    assert_string_equal(buf, "0.10000000149011612");
    csv_format_number(buf, 3, LUMX_F32);
    assert_string_equal(buf, "3");
    csv_format_number(buf, 1e-7f, LUMX_F32);
    assert_string_equal(buf, "1e-07");
    csv_format_number(buf, 100, LUMX_F32); /* not "1e+02" */
    assert_string_equal(buf, "100");
    csv_format_number(buf, 0.00025f, LUMX_F32);
    assert_string_equal(buf, "0.00025");
    csv_format_number(buf, 1.5e10f, LUMX_F32);
    assert_string_equal(buf, "1.5e+10");
    csv_format_number(buf, 0.0, LUMX_F32);
    assert_string_equal(buf, "0");
    csv_format_number(buf, -0.0, LUMX_F32);
    assert_string_equal(buf, "-0");
    csv_format_number(buf, NAN, LUMX_F32);
    assert_string_equal(buf, "nan");
    csv_format_number(buf, -INFINITY, LUMX_F64);
    assert_string_equal(buf, "-inf");
    /* float32 needs 9 digits at most, float64 17: the extremes and a
     * deterministic spread of values, powers of two (where the gap below
     * is half the gap above) included */
    const float fx[] = {3.4028235e38f, 1.17549435e-38f, 1.4e-45f, 16777217.0f, 0.3333333f,
                        8388608.0f, 1.0f + 1.1920929e-7f};
    for (size_t i = 0; i < sizeof fx / sizeof *fx; i++)
        check_shortest(fx[i], LUMX_F32);
    check_shortest(DBL_MAX, LUMX_F64);
    check_shortest(4.9e-324, LUMX_F64);
    check_shortest(0.1 + 0.2, LUMX_F64);
    uint64_t x = 88172645463325252u;
    for (int i = 0; i < 2000; i++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        uint32_t u = (uint32_t)x;
        float f;
        memcpy(&f, &u, 4);
        if (isfinite(f))
            check_shortest(f, LUMX_F32);
        double d;
        memcpy(&d, &x, 8);
        if (isfinite(d))
            check_shortest(d, LUMX_F64);
        check_shortest(ldexp((double)(x >> 40), (int)(x % 60) - 30), LUMX_F32);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_headers_accepted),
        cmocka_unit_test(test_headers_refused),
        cmocka_unit_test(test_preamble),
        cmocka_unit_test(test_shortest_numbers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
