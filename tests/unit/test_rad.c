/* SPDX-License-Identifier: MIT */
/* Radiance matrices: header variants of every writer, byte orders, ascii
 * layouts, missing NROWS, bad input, and the writer's exact layout. */
#include "../../src/common/lumx_internal.h"
#include "testutil.h"

typedef struct buf {
    uint8_t *p;
    size_t n, cap;
} buf;

static void put(buf *b, const void *p, size_t n)
{
    if (n == 0)
        return;
    if (b->n + n > b->cap) {
        b->cap = (b->n + n) * 2 + 64;
        b->p = realloc(b->p, b->cap);
    }
    memcpy(b->p + b->n, p, n);
    b->n += n;
}

static void puts_(buf *b, const char *s) { put(b, s, strlen(s)); }

static int open_buf(const buf *b, int seekable, lumx_source **out)
{
    lumx_stream *s;
    assert_ok(lumx_stream_open_mem(&s, b->p, b->n, "test.mtx"));
    if (!seekable)
        lumx_stream_mem_unseekable(s);
    lumx_opts o;
    lumx_opts_init(&o);
    o.tile_rows = 2; /* several row blocks even for tiny matrices */
    o.tile_cols = 2;
    return lumx_open_stream(out, s, &o);
}

/* Read all values as doubles. */
static int read_values(const buf *b, int seekable, double *out, size_t max, uint64_t *nrows)
{
    lumx_source *s;
    int rc = open_buf(b, seekable, &s);
    if (rc < 0)
        return rc;
    lumx_opts o;
    lumx_opts_init(&o);
    double *d;
    rc = lumx_source_slurp(s, LUMX_F64, &o, (void **)&d);
    if (rc == 0) {
        size_t n = lumx_source_header(s)->nrows * lumx_source_header(s)->ncols * lumx_source_header(s)->ncomp;
        assert_true(n <= max);
        memcpy(out, d, n * sizeof *d);
        free(d);
        *nrows = lumx_source_header(s)->nrows;
    }
    lumx_source_free(s);
    return rc;
}

static void test_binary_orders(void **state)
{
    (void)state;
    for (int dbl = 0; dbl < 2; dbl++)
        for (int big = 0; big < 2; big++)
            for (int nrows_line = 0; nrows_line < 2; nrows_line++) {
                buf b = {0};
                puts_(&b, "#?RADIANCE\nsome history line\n");
                if (nrows_line)
                    puts_(&b, "NROWS=2\n");
                puts_(&b, "NCOLS=3\nNCOMP=1\n");
                puts_(&b, big ? "BigEndian = 1\n" : "BigEndian=0\n");
                puts_(&b, dbl ? "FORMAT=double    \n\n" : "FORMAT=float \n\n");
                for (int i = 0; i < 6; i++) {
                    double v = i * 1.5 - 2;
                    uint8_t w[8];
                    if (dbl) {
                        memcpy(w, &v, 8);
                        if (big)
                            lumx_bswap_words(w, 1, 8);
                        put(&b, w, 8);
                    } else {
                        float f = (float)v;
                        memcpy(w, &f, 4);
                        if (big)
                            lumx_bswap_words(w, 1, 4);
                        put(&b, w, 4);
                    }
                }
                for (int seek = 0; seek < 2; seek++) {
                    double v[6];
                    uint64_t nr;
                    assert_ok(read_values(&b, seek, v, 6, &nr));
                    assert_int_equal(nr, 2);
                    for (int i = 0; i < 6; i++)
                        assert_true(v[i] == i * 1.5 - 2);
                }
                free(b.p);
            }
}

static void test_ascii_layouts(void **state)
{
    (void)state;
    const char *bodies[] = {
        "1 2 3 4 5 6\n7 8 9 10 11 12\n",
        "1\t2\t3\t\n4 5 6\t\n\n7 8 9\n10 11 12\n\n",
        "1\n2\n3\n4\n5\n6\n7\n8\n9\n10\n11\n12",
        "   1.0e0 2 3e+00 4.000 5 6 7 8 9 10 11 12   \n\n\n",
    };
    const char *headers[] = {
        "#?RADIANCE\nNROWS=2\nNCOLS=2\nFORMAT=ascii\n\n", /* NCOMP default 3 */
        "#?RADIANCE\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n", /* rows from the data */
        "NROWS=2\nNCOLS=2\nNCOMP=3\n\n",                  /* no id line, no FORMAT */
        "#?RADIANCE\r\nNROWS=2\r\nNCOLS=2\r\n\r\n",       /* CRLF */
    };
    for (size_t hi = 0; hi < 4; hi++)
        for (size_t bi = 0; bi < 4; bi++) {
            buf b = {0};
            puts_(&b, headers[hi]);
            puts_(&b, bodies[bi]);
            double v[12];
            uint64_t nr;
            for (int seek = 0; seek < 2; seek++) {
                assert_ok(read_values(&b, seek, v, 12, &nr));
                assert_int_equal(nr, 2);
                for (int i = 0; i < 12; i++)
                    assert_true(v[i] == i + 1);
            }
            free(b.p);
        }
}

static void test_exposure(void **state)
{
    (void)state;
    buf b = {0};
    puts_(&b, "#?RADIANCE\nEXPOSURE=2\nEXPOSURE=2\nNROWS=1\nNCOLS=1\nFORMAT=ascii\n\n8 4 2\n");
    double v[3];
    uint64_t nr;
    assert_ok(read_values(&b, 1, v, 3, &nr));
    assert_true(v[0] == 2 && v[1] == 1 && v[2] == 0.5);
    free(b.p);
    b = (buf){0};
    puts_(&b, "#?RADIANCE\nCOLORCORR= 1 2 4\nNROWS=1\nNCOLS=1\nFORMAT=ascii\n\n8 8 8\n");
    assert_ok(read_values(&b, 1, v, 3, &nr));
    assert_true(v[0] == 8 && v[1] == 4 && v[2] == 2);
    free(b.p);
}

static void expect_error(const char *text, size_t len, int seekable, int code, const char *what)
{
    buf b = {0};
    put(&b, text, len);
    double v[64];
    uint64_t nr;
    int rc = read_values(&b, seekable, v, 64, &nr);
    if (rc >= 0)
        fail_msg("accepted (%s): %.60s", seekable ? "file" : "pipe", text);
    if (code && rc != code)
        fail_msg("error %d, expected %d: %s", rc, code, lumx_errmsg());
    if (what && !strstr(lumx_errmsg(), what))
        fail_msg("message \"%s\" lacks \"%s\"", lumx_errmsg(), what);
    free(b.p);
}

#define EXPECT(str, seek, code, what) expect_error(str, sizeof(str) - 1, seek, code, what)

static void test_bad_input(void **state)
{
    (void)state;
    for (int seek = 0; seek < 2; seek++) {
        EXPECT("#?RADIANCE\nNROWS=2\nNCOLS=2\nFORMAT=float\n\n0123456789abcde", seek,
               LUMX_ETRUNC, "trunc");
        EXPECT("#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=float\n\n0123456789", seek, 0, "row");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOLS=1\nNCOMP=1\nFORMAT=float\n\n01234567", seek, 0,
               "header announces");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOMP=1\nFORMAT=float\n\n0123", seek, LUMX_EFORMAT, "NCOLS");
        EXPECT("#?RADIANCE\nNROWS=12abc\nNCOLS=1\n\n1 2 3", seek, LUMX_EFORMAT, "line 2");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOLS=1\nFORMAT=bogus\n\n", seek, LUMX_ENOTSUP, "bogus");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOLS=1\n", seek, LUMX_ETRUNC, "blank line");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOLS=2\n\n1 2 3 4 x 6\n", seek, LUMX_EFORMAT,
               "column 1");
        EXPECT("#?RADIANCE\nNROWS=2\nNCOLS=1\n\n1 2 3 4 5\n", seek, LUMX_ETRUNC, "row 1");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOLS=1\n\n1 2 3 4\n", seek, LUMX_EFORMAT, "header announces");
        EXPECT("#?RADIANCE\nNROWS=1\nNCOLS=1\n\n1e39 2 3\n", seek, LUMX_ERANGE, "float32");
        EXPECT("#?RADIANCE\nNROWS=99999999999999\nNCOLS=99999999999\n\n", seek, 0, NULL);
        EXPECT("#?RADIANCE\nNCOMP=0\nNCOLS=1\n\n", seek, LUMX_EFORMAT, NULL);
        EXPECT("\x01\x02garbage", seek, 0, NULL);
        EXPECT("#?RADIANCE\nNROWS=1\0\nNCOLS=1\n\n1 2 3", seek, LUMX_EFORMAT, "NUL");
        EXPECT("", seek, LUMX_ETRUNC, "empty");
    }
}

static void test_writer_layout(void **state)
{
    (void)state;
    /* float and double outputs: data aligned, header lines kept, values exact */
    buf b = {0};
    puts_(&b, "#?RADIANCE\noconv a b c\nrcontrib -c 1000 -e MF:4\nLATLONG= 37.4 -122.0\n"
              "NROWS=3\nNCOLS=4\nNCOMP=3\nBigEndian=0\nFORMAT=float\n\n");
    float vals[36];
    for (int i = 0; i < 36; i++)
        vals[i] = (float)(i * 0.1 - 1.7);
    vals[5] = -0.0f;
    put(&b, vals, sizeof vals);
    for (int f = 0; f < 3; f++) {
        lumx_source *s;
        assert_ok(open_buf(&b, 1, &s));
        const char *p = tmp_path("w.mtx");
        lumx_stream *os;
        assert_ok(lumx_stream_open_write(&os, p, 0));
        lumx_format fmt = f == 0 ? LUMX_FMT_RAD_FLOAT : f == 1 ? LUMX_FMT_RAD_DOUBLE
                                                               : LUMX_FMT_RAD_ASCII;
        lumx_opts o;
        lumx_opts_init(&o);
        assert_ok(lumx_rad_write(s, os, lumx_source_header(s), fmt, &o));
        assert_ok(lumx_stream_commit(os));
        lumx_stream_close(os);
        lumx_source_free(s);
        size_t n;
        char *out = slurp_file(p, &n);
        char *end = strstr(out, "\n\n");
        assert_non_null(end);
        size_t data0 = (size_t)(end - out) + 2;
        assert_non_null(strstr(out, "\noconv a b c\nrcontrib -c 1000 -e MF:4\nLATLONG= 37.4 -122.0\n"));
        assert_non_null(strstr(out, "NROWS=3\nNCOLS=4\nNCOMP=3\n"));
        if (f == 0) {
            assert_int_equal(data0 % 4, 0);
            assert_int_equal(n - data0, sizeof vals);
            assert_memory_equal(out + data0, vals, sizeof vals);
            assert_non_null(strstr(out, "BigEndian=0\nFORMAT=float"));
        } else if (f == 1) {
            assert_int_equal(data0 % 8, 0);
            for (int i = 0; i < 36; i++) {
                double d;
                memcpy(&d, out + data0 + 8 * i, 8);
                assert_true(d == (double)vals[i]);
            }
        } else {
            /* ascii: read back exactly (9 significant digits for float32) */
            buf t = {0};
            put(&t, out, n);
            double v[36];
            uint64_t nr;
            assert_ok(read_values(&t, 1, v, 36, &nr));
            for (int i = 0; i < 36; i++)
                assert_true((float)v[i] == vals[i]);
            free(t.p);
        }
        free(out);
    }
    free(b.p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_binary_orders), cmocka_unit_test(test_ascii_layouts),
        cmocka_unit_test(test_exposure),      cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_writer_layout),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
