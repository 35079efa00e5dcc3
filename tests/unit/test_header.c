/* SPDX-License-Identifier: MIT */
/* Header, axes and the LMX metadata text form. */
#include "../../src/common/lumx_internal.h"
#include "testutil.h"

static void roundtrip(lumx_header *h, lumx_header *back)
{
    char *text;
    size_t len;
    assert_ok(lumx_header_meta_format(h, &text, &len));
    lumx_header_init(back);
    assert_ok(lumx_header_meta_parse(back, text, len));
    /* formatting the parsed header gives the same text */
    char *again;
    size_t len2;
    assert_ok(lumx_header_meta_format(back, &again, &len2));
    assert_int_equal(len, len2);
    assert_memory_equal(text, again, len);
    free(text);
    free(again);
}

static void test_axes_roundtrip(void **state)
{
    (void)state;
    lumx_header h, b;
    lumx_header_init(&h);
    h.rows.kind = LUMX_AXIS_KLEMS;
    h.rows.klems = LUMX_KLEMS_HALF;
    h.rows.has_frame = 1;
    h.rows.normal[1] = 1;
    h.rows.up[2] = 1;
    h.cols.kind = LUMX_AXIS_TIME;
    h.cols.nfull = 8760;
    h.cols.start = 30;
    h.cols.step = 60;
    h.cols.year = 2023;
    h.cols.has_site = 1;
    h.cols.tz = -8;
    h.cols.lat = 37.72;
    h.cols.lon = -122.22;
    h.cols.elev = 2;
    h.cols.nsel = 2;
    h.cols.sel = calloc(2, sizeof *h.cols.sel);
    h.cols.sel[0] = (lumx_range){7, 11};
    h.cols.sel[1] = (lumx_range){31, 1};
    h.units = LUMX_UNITS_RADIANCE;
    h.comps = LUMX_COMPS_RGB;
    assert_ok(lumx_header_add_history(&h, "lumx sky \"a b\" x\\y"));
    assert_ok(lumx_meta_add(&h.meta, "radiance", "line with\nnewline"));
    assert_ok(lumx_meta_add(&h.meta, "future.key", "kept"));
    roundtrip(&h, &b);
    assert_int_equal(b.rows.kind, LUMX_AXIS_KLEMS);
    assert_int_equal(b.rows.klems, LUMX_KLEMS_HALF);
    assert_true(b.rows.normal[1] == 1 && b.rows.up[2] == 1);
    assert_int_equal(b.cols.kind, LUMX_AXIS_TIME);
    assert_int_equal(lumx_axis_count(&b.cols), 12);
    assert_int_equal(lumx_axis_full_index(&b.cols, 11), 31);
    assert_near(lumx_axis_time(&b.cols, 0), 30 + 7 * 60, 0, 0);
    assert_true(b.cols.lon == -122.22 && b.cols.tz == -8 && b.cols.year == 2023);
    assert_string_equal(lumx_meta_get(&b.meta, "history"), "lumx sky \"a b\" x\\y");
    assert_string_equal(lumx_meta_get(&b.meta, "radiance"), "line with\nnewline");
    assert_string_equal(lumx_meta_get(&b.meta, "future.key"), "kept");
    lumx_header_free(&b);

    /* sky, sensor with points, pixel with view, explicit time list */
    lumx_header_free(&h);
    lumx_header_init(&h);
    h.rows.kind = LUMX_AXIS_SENSOR;
    h.rows.npoints = 2;
    h.rows.points = calloc(12, sizeof(double));
    for (int i = 0; i < 12; i++)
        h.rows.points[i] = i * 0.1;
    h.cols.kind = LUMX_AXIS_SKY;
    h.cols.mf = 4;
    h.cols.ground = LUMX_GROUND_FIRST;
    roundtrip(&h, &b);
    assert_int_equal(lumx_axis_count(&b.rows), 2);
    assert_true(b.rows.points[11] == 11 * 0.1);
    assert_int_equal(lumx_axis_count(&b.cols), 2306);
    lumx_header_free(&b);
    lumx_header_free(&h);
    lumx_header_init(&h);
    h.rows.kind = LUMX_AXIS_PIXEL;
    h.rows.width = 4;
    h.rows.height = 3;
    h.rows.view = strdup("-vtv -vp 2 5 1.2 -vd 0 -1 0 -vh 60 -vv 45");
    h.cols.kind = LUMX_AXIS_TIME;
    h.cols.nfull = 3;
    h.cols.times = calloc(3, sizeof(double));
    h.cols.times[0] = 1;
    h.cols.times[1] = 2.5;
    h.cols.times[2] = 1e5;
    roundtrip(&h, &b);
    assert_int_equal(lumx_axis_count(&b.rows), 12);
    assert_string_equal(b.rows.view, h.rows.view);
    assert_near(lumx_axis_time(&b.cols, 2), 1e5, 0, 0);
    lumx_header_free(&b);
    lumx_header_free(&h);

    /* suns with their directions (and the MF they are patch centres of) chain
     * only with the same directions */
    lumx_header_init(&h);
    h.rows.kind = LUMX_AXIS_INDEX;
    h.cols.kind = LUMX_AXIS_SUN;
    h.cols.nbins = h.cols.npoints = 2;
    h.cols.mf = 6;
    h.cols.points = calloc(6, sizeof(double));
    h.cols.points[2] = 1;
    h.cols.points[3] = 0.6;
    h.cols.points[5] = 0.8;
    h.ncols = 2;
    roundtrip(&h, &b);
    assert_int_equal(b.cols.kind, LUMX_AXIS_SUN);
    assert_int_equal(lumx_axis_count(&b.cols), 2);
    assert_int_equal(b.cols.mf, 6);
    assert_true(b.cols.points[3] == 0.6 && b.cols.points[5] == 0.8);
    assert_ok(lumx_axis_chain(&h.cols, 2, &b.cols, 2));
    b.cols.points[3] = 0.8;
    b.cols.points[5] = 0.6;
    assert_true(lumx_axis_chain(&h.cols, 2, &b.cols, 2) < 0);
    lumx_header_free(&b);
    lumx_header_free(&h);
}

static void test_bad_metadata(void **state)
{
    (void)state;
    const char *bad[] = {
        "rows=klems\n",                      /* no basis */
        "rows=klems basis=full normal=0,1,0\n", /* normal without up */
        "rows=sky mf=0\n",
        "rows=sky mf=4 ground=middle\n",
        "rows=pixel width=0 height=3\n",
        "rows=time n=10 start=02-30T00:00 step=60\n",
        "rows=time n=10 start=01-01T00:00\n", /* no step */
        "rows=warp\n",
        "noequals\n",
        "=value\n",
        "bad key=1\n",
        "k=v",            /* no newline */
        "k=bad\\qescape\n",
        "units=parsecs\n",
        "rows=index\nrows.points=1 2 3\n", /* points on a non-sensor axis */
        "rows=sun\n",                       /* no n= */
        "rows=sun n=2 mf=0\n",
        "rows=sun n=2\nrows.suns=0 0 1\n", /* fewer directions than suns */
        "rows=sensor\nrows.suns=0 0 1\n",  /* suns on a sensor axis */
        "rows=time n=3 start=01-01T00:00 step=60\nrows.select=2-1\n",
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        lumx_header h;
        lumx_header_init(&h);
        int rc = lumx_header_meta_parse(&h, bad[i], strlen(bad[i]));
        if (rc >= 0)
            fail_msg("accepted: %s", bad[i]);
        lumx_header_free(&h);
    }
    /* a NUL inside a line */
    lumx_header h;
    lumx_header_init(&h);
    assert_true(lumx_header_meta_parse(&h, "a=b\0c\n", 6) < 0);
    lumx_header_free(&h);
}

static void test_chain(void **state)
{
    (void)state;
    lumx_axis a, b;
    lumx_axis_init(&a);
    lumx_axis_init(&b);
    a.kind = b.kind = LUMX_AXIS_KLEMS;
    a.klems = b.klems = LUMX_KLEMS_FULL;
    a.has_frame = b.has_frame = 1;
    a.normal[1] = b.normal[1] = 1;
    a.up[2] = b.up[2] = 1;
    assert_ok(lumx_axis_chain(&a, 145, &b, 145));
    b.normal[1] = -1; /* window facing the other way */
    assert_int_equal(lumx_axis_chain(&a, 145, &b, 145), LUMX_EDIM);
    assert_non_null(strstr(lumx_errmsg(), "normal=0,1,0"));
    assert_non_null(strstr(lumx_errmsg(), "normal=0,-1,0"));
    b.kind = LUMX_AXIS_SKY;
    b.mf = 1;
    b.ground = LUMX_GROUND_FIRST;
    assert_int_equal(lumx_axis_chain(&a, 145, &b, 145), LUMX_EDIM);
    b.kind = LUMX_AXIS_INDEX;
    assert_ok(lumx_axis_chain(&a, 145, &b, 145));
    assert_int_equal(lumx_axis_chain(&a, 145, &b, 146), LUMX_EDIM);
    a.kind = LUMX_AXIS_SKY;
    a.mf = 4;
    a.ground = LUMX_GROUND_FIRST;
    b.kind = LUMX_AXIS_SKY;
    b.mf = 1;
    assert_int_equal(lumx_axis_chain(&a, 2306, &b, 2306), LUMX_EDIM);
    b.mf = 4;
    assert_ok(lumx_axis_chain(&a, 2306, &b, 2306));
    /* the same count (2306) with the ground at the other end: each patch
     * would meet its neighbour's sky, so it must not chain */
    b.ground = LUMX_GROUND_LAST;
    assert_int_equal(lumx_axis_chain(&a, 2306, &b, 2306), LUMX_EDIM);
    assert_non_null(strstr(lumx_errmsg(), "ground last"));
    assert_non_null(strstr(lumx_errmsg(), "ground first"));
    a.ground = LUMX_GROUND_LAST;
    assert_ok(lumx_axis_chain(&a, 2306, &b, 2306));
}

static void test_header_check(void **state)
{
    (void)state;
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = 10;
    h.ncols = 145;
    lumx_header_default_tiles(&h, 0);
    assert_ok(lumx_header_check(&h));
    h.rows.kind = LUMX_AXIS_SKY;
    h.rows.mf = 1;
    h.rows.ground = LUMX_GROUND_FIRST;
    assert_int_equal(lumx_header_check(&h), LUMX_EDIM); /* 146 patches vs 10 rows */
    h.rows.kind = LUMX_AXIS_INDEX;
    h.ncomp = 0;
    assert_true(lumx_header_check(&h) < 0);
    h.ncomp = 3;
    h.ncols = LUMX_MAX_DIM + 1;
    assert_true(lumx_header_check(&h) < 0);
    h.ncols = 1u << 20;
    h.nrows = 1u << 30;
    lumx_header_default_tiles(&h, 0);
    assert_ok(lumx_header_check(&h));
    /* a whole row of tiles stays under 16 MiB */
    assert_true((uint64_t)h.tile_rows * h.ncols * 12 <= (16u << 20) || h.tile_rows == 1);
    h.tile_rows = 1u << 20;
    assert_int_equal(lumx_header_check(&h), LUMX_ELIMIT);
    lumx_header_free(&h);
}

/* Numbers in headers in their shortest exact form; files written before
 * (with %.17g) read to the same doubles and are rewritten short. */
static void test_short_numbers(void **state)
{
    (void)state;
    static const char old[] =
        "rows=sensor n=1\n"
        "rows.points=0.10000000000000001 0.20000000000000001 0.80000000000000004 0 0 1\n"
        "cols=time n=2 start=01-01T00:30 step=60 tz=-8 lat=37.719999999999999 "
        "lon=-122.22 elev=2\n"
        "units=radiance\ncomponents=spectral\n"
        "wavelengths=780 588.10000000000002 480 380\n";
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = 1, h.ncols = 2, h.ncomp = 4;
    assert_ok(lumx_header_meta_parse(&h, old, sizeof old - 1));
    assert_true(h.rows.points[2] == 0.8 && h.cols.lat == 37.72 && h.wavelengths[1] == 588.1);
    char *text;
    size_t len;
    assert_ok(lumx_header_meta_format(&h, &text, &len));
    assert_non_null(strstr(text, "rows.points=0.1 0.2 0.8 0 0 1\n"));
    assert_non_null(strstr(text, " lat=37.72 lon=-122.22 elev=2"));
    assert_non_null(strstr(text, "wavelengths=780 588.1 480 380\n"));
    free(text);
    lumx_header_free(&h);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_axes_roundtrip),
        cmocka_unit_test(test_bad_metadata),
        cmocka_unit_test(test_chain),
        cmocka_unit_test(test_header_check),
        cmocka_unit_test(test_short_numbers),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
