/* SPDX-License-Identifier: MIT */
/* The LMX container: round trips over shapes, types and grids; random
 * access; determinism across threads; corruption and truncation. */
#include "../../src/common/lumx_internal.h"
#include "testutil.h"

static void make_header(lumx_header *h, uint64_t nr, uint64_t nc, uint32_t k, lumx_dtype t,
                        uint32_t tr, uint32_t tc)
{
    lumx_header_init(h);
    h->nrows = nr;
    h->ncols = nc;
    h->ncomp = k;
    h->dtype = t;
    h->tile_rows = tr;
    h->tile_cols = tc;
}

static void write_lmx(const char *path, const lumx_header *h, const lumx_random_opts *ro,
                      unsigned threads)
{
    lumx_source *src;
    assert_ok(lumx_random_new(&src, h, ro));
    lumx_stream *s;
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = threads;
    assert_ok(lumx_stream_open_write(&s, path, 0));
    assert_ok(lumx_lmx_write(src, s, lumx_source_header(src), &o));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    lumx_source_free(src);
}

/* Read everything sequentially and compare with the generator. */
static void check_against(lumx_source *s, const lumx_header *h, const lumx_random_opts *ro)
{
    lumx_source *ref;
    assert_ok(lumx_random_new(&ref, h, ro));
    lumx_opts o;
    lumx_opts_init(&o);
    void *a, *b;
    assert_ok(lumx_source_slurp(s, h->dtype, &o, &a));
    assert_ok(lumx_source_slurp(ref, h->dtype, &o, &b));
    assert_int_equal(lumx_source_header(s)->nrows, h->nrows);
    assert_memory_equal(a, b, h->nrows * h->ncols * h->ncomp * lumx_dtype_size(h->dtype));
    free(a);
    free(b);
    lumx_source_free(ref);
}

static void test_roundtrip_shapes(void **state)
{
    (void)state;
    const uint64_t dims[][5] = {
        /* rows, cols, comps, tile rows, tile cols */
        {1, 1, 1, 1, 1},     {1, 17, 3, 4, 5},    {17, 1, 3, 4, 1},    {13, 29, 3, 5, 7},
        {64, 64, 3, 64, 64}, {63, 65, 3, 16, 16}, {65, 63, 3, 16, 16}, {97, 101, 5, 97, 101},
        {200, 7, 1, 1, 7},   {0, 5, 3, 4, 5},
    };
    for (size_t i = 0; i < sizeof dims / sizeof *dims; i++)
        for (int t = 1; t <= 2; t++) {
            lumx_header h;
            make_header(&h, dims[i][0], dims[i][1], (uint32_t)dims[i][2], (lumx_dtype)t,
                        (uint32_t)dims[i][3], (uint32_t)dims[i][4]);
            lumx_random_opts ro = {.seed = i * 10 + (uint64_t)t, .lo = -3, .hi = 1e5,
                                   .zero_rows = 0.3};
            const char *p = tmp_path("shape.lmx");
            write_lmx(p, &h, &ro, 2);
            lumx_opts o;
            lumx_opts_init(&o);
            lumx_source *s;
            assert_ok(lumx_open(&s, p, 0, &o));
            assert_int_equal(lumx_source_header(s)->tile_rows, h.tile_rows);
            check_against(s, &h, &ro);
            lumx_source_free(s);
            /* the same through a pipe (sequential reader) */
            char cmd[600];
            snprintf(cmd, sizeof cmd, "!cat %s", p);
            assert_ok(lumx_open(&s, cmd, LUMX_STREAM_ALLOW_CMD, &o));
            assert_false(lumx_source_can_read(s));
            check_against(s, &h, &ro);
            lumx_source_free(s);
            lumx_header_free(&h);
        }
}

static void test_random_access(void **state)
{
    (void)state;
    lumx_header h;
    make_header(&h, 150, 230, 3, LUMX_F32, 16, 6);
    lumx_random_opts ro = {.seed = 5, .lo = 0, .hi = 1, .night = 1};
    const char *p = tmp_path("ra.lmx");
    write_lmx(p, &h, &ro, 1);
    lumx_opts o;
    lumx_opts_init(&o);
    lumx_source *s, *ref;
    assert_ok(lumx_open(&s, p, 0, &o));
    assert_ok(lumx_random_new(&ref, &h, &ro));
    assert_true(lumx_source_can_read(s));
    uint64_t seed = 9;
    float *a = malloc(150 * 230 * 3 * 4), *b = malloc(150 * 230 * 3 * 4);
    for (int i = 0; i < 300; i++) {
        uint64_t r0 = test_rand(&seed) % 150, c0 = test_rand(&seed) % 230;
        uint64_t nr = 1 + test_rand(&seed) % (150 - r0), nc = 1 + test_rand(&seed) % (230 - c0);
        int z1, z2;
        assert_ok(lumx_source_read(s, r0, c0, nr, nc, a, &z1));
        assert_ok(lumx_source_read(ref, r0, c0, nr, nc, b, &z2));
        assert_memory_equal(a, b, nr * nc * 12);
    }
    /* a night-only window is made of zero tiles and says so */
    int z;
    assert_ok(lumx_source_read(s, 0, 0, 150, 6, a, &z));
    assert_true(z);
    assert_ok(lumx_source_read(s, 3, 18, 100, 12, a, &z));
    assert_true(z);
    assert_ok(lumx_source_read(s, 3, 17, 100, 2, a, &z));
    assert_false(z);
    /* outside the matrix */
    assert_int_equal(lumx_source_read(s, 140, 0, 11, 1, a, &z), LUMX_EARG);
    free(a);
    free(b);
    lumx_lmx_info li;
    assert_ok(lumx_lmx_info_get(s, &li));
    assert_int_equal(li.ntiles, 10 * 39);
    assert_true(li.tiles_zero > 0);
    lumx_source_free(s);
    lumx_source_free(ref);
    lumx_header_free(&h);
}

static void test_threads_identical(void **state)
{
    (void)state;
    lumx_header h;
    make_header(&h, 300, 500, 3, LUMX_F32, 37, 64);
    lumx_random_opts ro = {.seed = 77, .lo = 0, .hi = 100, .night = 1};
    char p1[600], p2[600];
    snprintf(p1, sizeof p1, "%s", tmp_path("t1.lmx"));
    snprintf(p2, sizeof p2, "%s", tmp_path("t2.lmx"));
    write_lmx(p1, &h, &ro, 1);
    write_lmx(p2, &h, &ro, 2);
    size_t n1, n2;
    void *a = slurp_file(p1, &n1), *b = slurp_file(p2, &n2);
    assert_int_equal(n1, n2);
    assert_memory_equal(a, b, n1);
    free(a);
    free(b);
    lumx_header_free(&h);
}

/* Open a memory image and read it completely, both ways. */
static int read_all(const void *buf, size_t n, int seekable)
{
    lumx_stream *s;
    int rc = lumx_stream_open_mem(&s, buf, n, "mem.lmx");
    if (rc < 0)
        return rc;
    if (!seekable)
        lumx_stream_mem_unseekable(s);
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    lumx_source *src;
    rc = lumx_lmx_open(&src, s, &o);
    if (rc < 0)
        return rc;
    const lumx_chunk *c;
    while ((rc = lumx_source_next(src, &c)) > 0)
        ;
    if (rc == 0 && seekable) {
        /* and every tile by random access */
        const lumx_header *h = lumx_source_header(src);
        float *tmp = malloc(h->nrows * h->ncols * h->ncomp * 8 + 8);
        int z;
        rc = lumx_source_read(src, 0, 0, h->nrows, h->ncols, tmp, &z);
        free(tmp);
    }
    lumx_source_free(src);
    return rc;
}

/* Open a seekable memory image and read the whole matrix by random access
 * only (no sequential pass first, so that the region reader meets the
 * damage itself). */
static int read_random(const void *buf, size_t n)
{
    lumx_stream *s;
    int rc = lumx_stream_open_mem(&s, buf, n, "mem.lmx");
    if (rc < 0)
        return rc;
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    lumx_source *src;
    if ((rc = lumx_lmx_open(&src, s, &o)) < 0)
        return rc;
    const lumx_header *h = lumx_source_header(src);
    float *tmp = malloc(h->nrows * h->ncols * h->ncomp * 8 + 8);
    int z;
    rc = lumx_source_read(src, 0, 0, h->nrows, h->ncols, tmp, &z);
    free(tmp);
    lumx_source_free(src);
    return rc;
}

/* Which tile record (canonical index) holds byte `at` of an LMX image, or
 * -1 outside the tile records. */
static long tile_of_byte(const uint8_t *img, size_t n, size_t at)
{
    size_t off = lumx_ld32(img + 12); /* header length */
    for (long k = 0; off + 40 <= n && !memcmp(img + off, "LMXT", 4); k++) {
        size_t end = off + 40 + (size_t)lumx_ld64(img + off + 24);
        if (at >= off && at < end)
            return k;
        off = end;
    }
    return -1;
}

static void test_every_bit_flip(void **state)
{
    (void)state;
    lumx_header h;
    make_header(&h, 7, 9, 3, LUMX_F32, 3, 4);
    h.rows.kind = LUMX_AXIS_SENSOR;
    assert_ok(lumx_header_add_history(&h, "lumx gen"));
    lumx_random_opts ro = {.seed = 2, .lo = 0, .hi = 1, .zero_rows = 0.3};
    const char *p = tmp_path("flip.lmx");
    write_lmx(p, &h, &ro, 1);
    size_t n;
    uint8_t *img = slurp_file(p, &n);
    assert_ok(read_all(img, n, 1));
    assert_ok(read_all(img, n, 0));
    uint64_t missed = 0, in_tiles = 0, unnamed = 0;
    const uint64_t ntc = (h.ncols + h.tile_cols - 1) / h.tile_cols;
    for (size_t bit = 0; bit < n * 8; bit++) {
        /* the tile structure of the pristine file says where the bit is */
        long k = tile_of_byte(img, n, bit / 8);
        img[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        char want[32] = "";
        if (k >= 0)
            snprintf(want, sizeof want, "tile %llu,%llu", (unsigned long long)(k / ntc),
                     (unsigned long long)(k % ntc));
        int rc[3];
        rc[0] = read_all(img, n, 1);
        int named = k < 0 || strstr(lumx_errmsg(), want) != NULL;
        rc[1] = read_all(img, n, 0);
        named &= k < 0 || strstr(lumx_errmsg(), want) != NULL;
        /* random access alone: the damage may be in a tile, or in the
         * header, index or end records that the open checks */
        rc[2] = read_random(img, n);
        named &= k < 0 || strstr(lumx_errmsg(), want) != NULL;
        if (rc[0] >= 0 || rc[1] >= 0 || rc[2] >= 0) {
            missed++;
            print_message("undetected flip of bit %zu (byte %zu)\n", bit % 8, bit / 8);
        } else if (!named) {
            unnamed++;
            print_message("flip of bit %zu of byte %zu (in %s) reported without the tile: %s\n",
                          bit % 8, bit / 8, want, lumx_errmsg());
        }
        in_tiles += k >= 0;
        img[bit / 8] ^= (uint8_t)(1u << (bit % 8));
    }
    print_message("bit flips: %zu tried on a %zu-byte file (%llu inside tile records), %llu "
                  "undetected, %llu in a tile reported without naming it\n",
                  n * 8, n, (unsigned long long)in_tiles, (unsigned long long)missed,
                  (unsigned long long)unnamed);
    assert_int_equal(missed, 0);
    assert_int_equal(unnamed, 0);
    /* every truncation */
    for (size_t len = 0; len < n; len++) {
        if (read_all(img, len, 1) >= 0 || read_all(img, len, 0) >= 0)
            fail_msg("truncation to %zu bytes not detected", len);
    }
    /* trailing garbage */
    uint8_t *longer = malloc(n + 1);
    memcpy(longer, img, n);
    longer[n] = 0;
    assert_true(read_all(longer, n + 1, 1) < 0);
    assert_true(read_all(longer, n + 1, 0) < 0);
    free(longer);
    free(img);
    lumx_header_free(&h);
}

static void test_lies(void **state)
{
    (void)state;
    /* A tile that claims a huge payload: refused before any allocation. */
    lumx_header h;
    make_header(&h, 4, 4, 3, LUMX_F32, 4, 4);
    lumx_random_opts ro = {.seed = 1, .lo = 0, .hi = 1};
    const char *p = tmp_path("lie.lmx");
    write_lmx(p, &h, &ro, 1);
    size_t n;
    uint8_t *img = slurp_file(p, &n);
    uint32_t H = lumx_ld32(img + 12);
    uint8_t *t = img + H; /* first tile record */
    assert_memory_equal(t, "LMXT", 4);
    lumx_st64(t + 24, UINT64_C(1) << 40);
    lumx_alloc_fail_after(0);
    int rc = read_all(img, n, 0);
    assert_true(rc == LUMX_ECORRUPT || rc == LUMX_ETRUNC);
    assert_non_null(strstr(lumx_errmsg(), "tile 0,0"));
    /* a header that claims 2^40 rows of 2^40 columns */
    free(img);
    img = slurp_file(p, &n);
    lumx_st64(img + 24, UINT64_C(1) << 40);
    lumx_st64(img + 32, UINT64_C(1) << 40);
    uint32_t M = lumx_ld32(img + 48);
    lumx_st64(img + 56 + M, lumx_xxh64(img, 56 + M, 0)); /* a "valid" checksum */
    rc = read_all(img, n, 0);
    assert_true(rc < 0);
    free(img);
    lumx_header_free(&h);
}

static void test_unknown_rows(void **state)
{
    (void)state;
    /* A Radiance float stream without NROWS, read through a pipe, written as
     * LMX: the header says "unknown", the end record gives the count. */
    const char *rp = tmp_path("norows.mtx");
    FILE *f = fopen(rp, "wb");
    fprintf(f, "#?RADIANCE\nNCOLS=5\nNCOMP=3\nFORMAT=float\n\n");
    float v[23 * 15];
    for (int i = 0; i < 23 * 15; i++)
        v[i] = (float)i * 0.25f;
    fwrite(v, sizeof v, 1, f);
    fclose(f);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "!cat %s", rp);
    lumx_opts o;
    lumx_opts_init(&o);
    o.tile_rows = 4;
    o.tile_cols = 2;
    lumx_source *s;
    assert_ok(lumx_open(&s, cmd, LUMX_STREAM_ALLOW_CMD, &o));
    assert_true(lumx_source_header(s)->nrows == LUMX_UNKNOWN);
    const char *lp = tmp_path("norows.lmx");
    lumx_stream *os;
    assert_ok(lumx_stream_open_write(&os, lp, 0));
    assert_ok(lumx_lmx_write(s, os, lumx_source_header(s), &o));
    assert_ok(lumx_stream_commit(os));
    lumx_stream_close(os);
    lumx_source_free(s);
    for (int pipe = 0; pipe < 2; pipe++) {
        snprintf(cmd, sizeof cmd, pipe ? "!cat %s" : "%s", lp);
        assert_ok(lumx_open(&s, cmd, LUMX_STREAM_ALLOW_CMD, &o));
        if (!pipe)
            assert_int_equal(lumx_source_header(s)->nrows, 23);
        float *back;
        assert_ok(lumx_source_slurp(s, LUMX_F32, &o, (void **)&back));
        assert_int_equal(lumx_source_header(s)->nrows, 23);
        assert_memory_equal(back, v, sizeof v);
        free(back);
        lumx_source_free(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_shapes), cmocka_unit_test(test_random_access),
        cmocka_unit_test(test_threads_identical), cmocka_unit_test(test_every_bit_flip),
        cmocka_unit_test(test_lies),              cmocka_unit_test(test_unknown_rows),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
