/* SPDX-License-Identifier: MIT */
/* Hardening: limits checked before allocating, inputs that lie about their
 * sizes, "!command" refused below the command line, and the regressions of
 * what fuzzing found in the foundation parsers. */
#include <sys/stat.h>

#include "../../formats/fmt_lmx.h"
#include "../../src/common/lumx_internal.h"
#include "testutil.h"

static int open_mem(const void *buf, size_t n, int seekable, size_t mem, lumx_source **out)
{
    lumx_stream *s;
    int rc = lumx_stream_open_mem(&s, buf, n, "mem");
    if (rc < 0)
        return rc;
    if (!seekable)
        lumx_stream_mem_unseekable(s);
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = mem;
    return lumx_open_stream(out, s, &o);
}

static int drain(lumx_source *s)
{
    const lumx_chunk *c;
    int rc;
    while ((rc = lumx_source_next(s, &c)) > 0)
        ;
    return rc;
}

/* ---- "!command" only from the command line ------------------------------------ */

static void test_no_command_below_cli(void **state)
{
    (void)state;
    char cmd[600];
    const char *marker = tmp_path("pwned");
    snprintf(cmd, sizeof cmd, "!touch %s", marker);
    lumx_stream *s = NULL;
    assert_fails(lumx_stream_open_read(&s, cmd, 0), LUMX_EARG);
    assert_non_null(strstr(lumx_errmsg(), "only when given on the command line"));
    lumx_source *src = NULL;
    assert_fails(lumx_open(&src, cmd, LUMX_STREAM_FSYNC, NULL), LUMX_EARG);
    struct stat st;
    assert_int_not_equal(stat(marker, &st), 0);
    /* with the flag (what the CLI passes for argv) it does run */
    assert_ok(lumx_stream_open_read(&s, cmd, LUMX_STREAM_ALLOW_CMD));
    uint8_t b[4];
    size_t got;
    assert_ok(lumx_stream_read(s, b, sizeof b, &got));
    assert_int_equal(got, 0);
    assert_int_equal(lumx_stream_close(s), 0);
    assert_int_equal(stat(marker, &st), 0);
}

static void test_failing_command_is_an_error(void **state)
{
    (void)state;
    /* a complete-looking prefix, then a failure: not a shorter matrix */
    lumx_source *src;
    const char *cmd = "!printf '#?RADIANCE\\nNCOLS=1\\nNCOMP=1\\nFORMAT=ascii\\n\\n1\\n2\\n'; "
                      "exit 4";
    assert_ok(lumx_open(&src, cmd, LUMX_STREAM_ALLOW_CMD, NULL));
    assert_fails(drain(src), LUMX_EIO);
    assert_non_null(strstr(lumx_errmsg(), "command failed (status 4)"));
    lumx_source_free(src);
}

/* ---- LMX: sizes that point outside the file ------------------------------------- */

/* A header record (no metadata) for rows unknown, ncols x 1 float32 tiles of
 * 1 x tc. */
static size_t lmx_header(uint8_t *b, uint64_t ncols, uint32_t tc)
{
    memset(b, 0, 64);
    memcpy(b, LMX_MAGIC, 8);
    lumx_st16(b + 8, 1);
    lumx_st32(b + 12, 64);
    b[16] = 1;
    b[17] = 1; /* rows unknown */
    lumx_st32(b + 20, 1);
    lumx_st64(b + 32, ncols);
    lumx_st32(b + 40, 1);
    lumx_st32(b + 44, tc);
    lumx_st64(b + 56, lumx_xxh64(b, 56, 0));
    return 64;
}

static void test_index_offset_wraps(void **state)
{
    (void)state;
    /* An end record whose index offset lies past the end of the file and
     * whose tile count makes offset + length wrap around 2^64 to exactly
     * where the index should end: ncols = 2^40 in 1-column tiles gives
     * 2^40 tile columns; 2^21 - 1 rows give n = 2^61 - 2^40 tiles; the
     * offset is the size plus 8 k with k = 2^40 - 9.  Without wrap-free
     * checks the reader would try to allocate 2^64 - 48 - 8 k bytes. */
    uint8_t b[64 + 24 + 48];
    size_t H = lmx_header(b, UINT64_C(1) << 40, 1);
    memset(b + H, 0, 24);
    uint8_t *e = b + H + 24;
    uint64_t size = sizeof b, k = (UINT64_C(1) << 40) - 9;
    memcpy(e, "LMXE", 4);
    lumx_st32(e + 4, 0);
    lumx_st64(e + 8, (UINT64_C(1) << 21) - 1);
    lumx_st64(e + 16, (UINT64_C(1) << 61) - (UINT64_C(1) << 40));
    lumx_st64(e + 24, size + 8 * k);
    lumx_st64(e + 32, lumx_xxh64(e, 32, 0));
    memcpy(e + 40, LMX_END_MAGIC, 8);
    lumx_source *src;
    assert_fails(open_mem(b, sizeof b, 1, 0, &src), LUMX_ECORRUPT);
    assert_non_null(strstr(lumx_errmsg(), "do not fit the file"));
}

static void test_metadata_claim_from_a_pipe(void **state)
{
    (void)state;
    /* 16 MiB of metadata claimed, 100 bytes present, no size to check
     * against: a truncation error (the buffer grows as bytes arrive, so it
     * never held more than 64 KiB) */
    uint8_t b[64 + 100];
    memset(b, 0, sizeof b);
    lmx_header(b, 4, 4);
    lumx_st32(b + 12, 56 + (16u << 20) + 8);
    lumx_st32(b + 48, 16u << 20);
    lumx_source *src;
    assert_fails(open_mem(b, sizeof b, 0, 0, &src), LUMX_ETRUNC);
    /* and from a file, the claim is checked against the size first */
    assert_fails(open_mem(b, sizeof b, 1, 0, &src), LUMX_ETRUNC);
    assert_non_null(strstr(lumx_errmsg(), "the file has"));
}

static void test_tile_offsets_count_against_mem(void **state)
{
    (void)state;
    /* rows unknown, from a pipe: every 1 x 1 tile is a 40-byte zero record,
     * so the offsets the reader must keep grow by 8 bytes per 40 of input;
     * --mem bounds them */
    size_t ntiles = 300000, n = 64 + ntiles * 40;
    uint8_t *b = calloc(1, n);
    assert_non_null(b);
    lmx_header(b, 1, 1);
    for (size_t k = 0; k < ntiles; k++) {
        lmx_tile_hdr t = {.codec = LMX_CODEC_ZERO, .i = (uint32_t)k, .j = 0, .rows = 1, .cols = 1};
        uint8_t *rec = b + 64 + k * 40;
        lmx_tile_hdr_pack(rec, &t);
        lumx_st64(rec + 32, lmx_tile_sum(rec, NULL, 0));
    }
    lumx_source *src;
    assert_ok(open_mem(b, n, 0, 1u << 20, &src));
    assert_fails(drain(src), LUMX_ELIMIT);
    assert_non_null(strstr(lumx_errmsg(), "tile offsets"));
    lumx_source_free(src);
    free(b);
}

/* ---- metadata and headers that take more memory than their size ---------------- */

static void test_metadata_amplification(void **state)
{
    (void)state;
    /* 600k "a=" lines: 1.8 MB of text that would take ~50 MB as entries */
    size_t lines = 600000, n = lines * 3;
    char *t = malloc(n);
    for (size_t i = 0; i < lines; i++)
        memcpy(t + 3 * i, "a=\n", 3);
    lumx_header h;
    lumx_header_init(&h);
    assert_fails(lumx_header_meta_parse(&h, t, n), LUMX_ELIMIT);
    assert_non_null(strstr(lumx_errmsg(), "too much memory"));
    lumx_header_free(&h);
    /* the same as Radiance header lines */
    const char *head = "#?RADIANCE\n";
    size_t hl = strlen(head);
    char *r = malloc(hl + lines * 2 + 64);
    memcpy(r, head, hl);
    for (size_t i = 0; i < lines; i++)
        memcpy(r + hl + 2 * i, "a\n", 2);
    strcpy(r + hl + lines * 2, "NCOLS=1\nFORMAT=ascii\n\n1\n");
    lumx_source *src;
    assert_fails(open_mem(r, strlen(r), 0, 0, &src), LUMX_ELIMIT);
    assert_non_null(strstr(lumx_errmsg(), "too much memory"));
    free(r);
    free(t);
}

static void test_time_selection_wrap(void **state)
{
    (void)state;
    /* first + count wraps to 0 <= n: once accepted, then every lookup of the
     * axis pointed 2^64 - 6 entries into the series */
    const char *m = "cols=time n=10 start=01-01T00:30 step=60\n"
                    "cols.select=18446744073709551610-18446744073709551615\n";
    lumx_header h;
    lumx_header_init(&h);
    assert_ok(lumx_header_meta_parse(&h, m, strlen(m)));
    assert_fails(lumx_axis_check(&h.cols, 6, "columns"), LUMX_EFORMAT);
    lumx_header_free(&h);
}

/* ---- ascii matrices: a number at the edge of the reader's window ------------------ */

static void test_ascii_number_at_window_edge(void **state)
{
    (void)state;
    /* "1", blanks up to 4 bytes before the reader's 1 MiB window ends, then
     * "12345678": once read as 1, 1234, 5678 (the blanks left more than the
     * refill margin, the number was cut at the window's edge) */
    const char *head = "#?RADIANCE\nNCOLS=1\nNCOMP=1\nFORMAT=ascii\n\n";
    size_t hl = strlen(head), win = 1u << 20;
    size_t n = hl + win + 16;
    char *b = malloc(n);
    memcpy(b, head, hl);
    memset(b + hl, ' ', win + 16);
    b[hl] = '1';
    memcpy(b + hl + win - 4, "12345678\n", 9);
    for (int seekable = 0; seekable < 2; seekable++) {
        lumx_source *src;
        assert_ok(open_mem(b, n, seekable, 0, &src));
        lumx_opts o;
        lumx_opts_init(&o);
        void *v;
        assert_ok(lumx_source_slurp(src, LUMX_F64, &o, &v));
        assert_int_equal(lumx_source_header(src)->nrows, 2);
        assert_true(((double *)v)[0] == 1 && ((double *)v)[1] == 12345678);
        free(v);
        lumx_source_free(src);
    }
    free(b);
}

/* ---- regressions of fuzzing finds ----------------------------------------------- */

static void test_time_format_carries(void **state)
{
    (void)state;
    /* fuzz_time: 12-31 23:59:59.5 was formatted "12-31T24:00:59.500000" */
    double m, m2;
    char buf[64];
    assert_ok(lumx_time_parse("12-31 23:59:59.5", 0, &m));
    lumx_time_format(m, 0, buf, sizeof buf);
    assert_string_equal(buf, "12-31T23:59:59.500000");
    /* seconds that round up carry into the minute, the hour, the day */
    lumx_time_format(lumx_time_of(0, 6, 21, 23 + 59 / 60.0 + 59.9999999 / 3600), 0, buf,
                     sizeof buf);
    assert_string_equal(buf, "06-22T00:00");
    /* the end of the year stays in the year */
    assert_ok(lumx_time_parse("12-31T24:00", 2024, &m));
    lumx_time_format(m, 2024, buf, sizeof buf);
    assert_string_equal(buf, "12-31T24:00");
    assert_ok(lumx_time_parse(buf, 2024, &m2));
    assert_true(m2 == m);
    /* what once slipped through: NaN seconds, 24:30, long numbers */
    assert_fails(lumx_time_parse("06-21T10:00:nan", 0, &m), LUMX_EARG);
    assert_fails(lumx_time_parse("06-21T24:30", 0, &m), LUMX_EARG);
    assert_fails(lumx_time_parse("06-21T10:00:", 0, &m), LUMX_EARG);
    assert_fails(lumx_time_parse("99999999999-21T10:00", 0, &m), LUMX_EARG);
    /* any double splits and formats without undefined behaviour (UBSan) */
    const double odd[] = {1e300, -1e300, NAN, INFINITY, -INFINITY, -1.5, 5e8};
    for (size_t i = 0; i < sizeof odd / sizeof *odd; i++) {
        int mo, dd;
        double hh;
        lumx_time_split(odd[i], 0, &mo, &dd, &hh);
        lumx_time_format(odd[i], 0, buf, sizeof buf);
        assert_true(mo >= 1 && mo <= 12);
    }
}

static void test_time_axis_without_step_formats(void **state)
{
    (void)state;
    /* fuzz_meta (fixtures/meta-time-no-step.txt): a time axis without
     * start=/step= formatted as "start=01-01T00:00 step=0", which no longer
     * parsed */
    size_t n;
    char path[600];
    const char *fx = getenv("FIXTURES");
    snprintf(path, sizeof path, "%s/meta-time-no-step.txt", fx ? fx : "fixtures");
    char *t = slurp_file(path, &n);
    if (!t)
        fail_msg("cannot read %s", path);
    lumx_header h, h2;
    lumx_header_init(&h);
    lumx_header_init(&h2);
    assert_ok(lumx_header_meta_parse(&h, t, n));
    char *f;
    size_t fl;
    assert_ok(lumx_header_meta_format(&h, &f, &fl));
    assert_ok(lumx_header_meta_parse(&h2, f, fl));
    /* and such a header is still refused where it matters */
    assert_fails(lumx_axis_check(&h2.cols, 8760, "columns"), LUMX_EFORMAT);
    free(f);
    free(t);
    lumx_header_free(&h);
    lumx_header_free(&h2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_command_below_cli),
        cmocka_unit_test(test_failing_command_is_an_error),
        cmocka_unit_test(test_index_offset_wraps),
        cmocka_unit_test(test_metadata_claim_from_a_pipe),
        cmocka_unit_test(test_tile_offsets_count_against_mem),
        cmocka_unit_test(test_metadata_amplification),
        cmocka_unit_test(test_time_selection_wrap),
        cmocka_unit_test(test_ascii_number_at_window_edge),
        cmocka_unit_test(test_time_format_carries),
        cmocka_unit_test(test_time_axis_without_step_formats),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
