/* SPDX-License-Identifier: MIT */
/* Weather files, the sun, the Perez sky matrix and sky vectors. */
#include "testutil.h"

#include "lumx/lumx_sky.h"

/* ---- building weather files in memory ------------------------------------------- */

static void epw_header(tbuf *b, double lat, double lon, double tz, int per_hour)
{
    tb_printf(b, "LOCATION,Testville,ST,XYZ,TMY3,999999,%g,%g,%g,10.0\n", lat, lon, tz);
    tb_printf(b, "DESIGN CONDITIONS,0\nTYPICAL/EXTREME PERIODS,0\nGROUND TEMPERATURES,0\n"
                 "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0\nCOMMENTS 1,made by test_sky\n"
                 "COMMENTS 2,\nDATA PERIODS,1,%d,Data,Sunday, 1/ 1,12/31\n",
              per_hour);
}

/* One EPW record: 35 fields, dew point, DNI and DHI given as text. */
static void epw_rec(tbuf *b, int year, int mo, int da, int hr, int mi, const char *dew,
                    const char *dni, const char *dhi)
{
    tb_printf(b, "%d,%d,%d,%d,%d,?9?9?9?9E0?9?9?9?9?9?9?9?9?9?9?9?9?9?9?9*9*9?9*9*9,10.0,%s,80,"
                 "101000,0,0,300,0,%s,%s,0,0,0,0,250,2.0,5,5,20.0,77777,9,999999999,100,0.1,0,"
                 "88,0.2,0,1\n",
              year, mo, da, hr, mi, dew, dni, dhi);
}

static int read_text(const tbuf *b, lumx_weather **w, const lumx_weather_opts *wo)
{
    lumx_stream *s;
    assert_ok(lumx_stream_open_mem(&s, b->s, b->n, "t.epw"));
    int rc = lumx_weather_read(w, s, wo, NULL);
    lumx_stream_close(s);
    return rc;
}

/* A day of hourly EPW records with a simple clear-day profile. */
static void epw_day(tbuf *b, int year, int mo, int da, double scale)
{
    for (int h = 1; h <= 24; h++) {
        double x = sin((h - 6.5) * M_PI / 13);
        char dni[32], dhi[32];
        snprintf(dni, sizeof dni, "%.0f", x > 0 ? 800 * x * scale : 0);
        snprintf(dhi, sizeof dhi, "%.0f", x > 0 ? 120 * x * scale : 0);
        epw_rec(b, year, mo, da, h, 0, "8.0", dni, dhi);
    }
}

/* ---- weather files ------------------------------------------------------------------- */

static void test_epw_time_convention(void **state)
{
    (void)state;
    tbuf b = {0};
    epw_header(&b, 37.72, -122.22, -8, 1);
    epw_day(&b, 1999, 1, 1, 1);
    lumx_weather *w;
    assert_ok(read_text(&b, &w, NULL));
    assert_int_equal(w->kind, LUMX_WEATHER_EPW);
    assert_int_equal(w->n, 24);
    assert_near(w->lat, 37.72, 0, 0);
    assert_near(w->lon, -122.22, 0, 0);
    assert_near(w->tz, -8, 0, 0);
    assert_int_equal(w->year, 0);
    /* hour 13 covers 12:00-13:00: stamped and computed at 12:30 */
    assert_near(w->rec[12].hour, 12.5, 0, 0);
    assert_near(w->rec[12].minutes, 12.5 * 60, 0, 0);
    assert_near(w->rec[0].minutes, 30, 0, 0);
    assert_near(w->step, 60, 0, 0);
    assert_int_equal(w->rec[12].line, 8 + 13);
    assert_near(w->rec[12].dew, 8.0, 0, 0);
    lumx_weather_free(w);
    free(b.s);

    /* 4 records per hour: minute 15 of hour 1 covers 00:00-00:15, stamped 00:07:30 */
    b = (tbuf){0};
    epw_header(&b, 10, 20, 1, 4);
    for (int h = 1; h <= 2; h++)
        for (int m = 15; m <= 60; m += 15)
            epw_rec(&b, 2001, 6, 1, h, m, "99.9", "100", "50");
    assert_ok(read_text(&b, &w, NULL));
    assert_int_equal(w->n, 8);
    double day0 = lumx_time_of(0, 6, 1, 0);
    /* exact: half minutes of the year are exact in double */
    assert_near(w->rec[0].minutes - day0, 7.5, 0, 0);
    assert_near(w->rec[3].minutes - day0, 52.5, 0, 0);
    assert_near(w->step, 15, 0, 0);
    assert_true(isnan(w->rec[0].dew)); /* 99.9 is the missing marker */
    lumx_weather_free(w);
    free(b.s);
}

static void test_epw_leap_year(void **state)
{
    (void)state;
    tbuf b = {0};
    epw_header(&b, 40, -105, -7, 1);
    epw_day(&b, 2020, 2, 28, 1);
    epw_day(&b, 2020, 2, 29, 1);
    epw_day(&b, 2020, 3, 1, 1);
    lumx_weather *w;
    assert_ok(read_text(&b, &w, NULL));
    assert_int_equal(w->year, 2020);
    /* Mar 1 00:30 of a leap year is day 60 (0-based) */
    assert_near(w->rec[48].minutes, (60 * 24 + 0.5) * 60, 0, 0); /* exact, as above */
    assert_near(w->step, 60, 0, 0);

    /* gendaymtx: Feb 29 has julian day 60 and every later day one more, so the
     * Mar 1 sky of a leap year is the Mar 2 sky of a common year */
    tbuf c = {0};
    epw_header(&c, 40, -105, -7, 1);
    epw_day(&c, 2019, 3, 2, 1);
    lumx_weather *w2;
    assert_ok(read_text(&c, &w2, NULL));
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    so.dew_point = 8;
    lumx_source *s1, *s2;
    assert_ok(lumx_sky_matrix_new(&s1, w, &so, NULL));
    assert_ok(lumx_sky_matrix_new(&s2, w2, &so, NULL));
    size_t n = 146 * 24 * 3;
    float *a = malloc(n * 4), *d = malloc(n * 4);
    int z;
    assert_ok(lumx_source_read(s1, 0, 48, 146, 24, a, &z));
    assert_ok(lumx_source_read(s2, 0, 0, 146, 24, d, &z));
    assert_memory_equal(a, d, n * 4);
    /* and the Feb 29 sky is not the Mar 1 sky of a common year shifted wrongly:
     * its julian day (60) is Mar 1 of a common year */
    free(a);
    free(d);
    lumx_source_free(s1);
    lumx_source_free(s2);
    lumx_weather_free(w);
    lumx_weather_free(w2);
    free(b.s);
    free(c.s);
}

static void expect_error(const char *text, const lumx_weather_opts *wo, int code,
                         const char *want)
{
    tbuf b = {0};
    tb_printf(&b, "%s", text);
    lumx_weather *w = NULL;
    int rc = read_text(&b, &w, wo);
    if (rc != code || !strstr(lumx_errmsg(), want))
        fail_msg("expected %d with \"%s\", got %d: %s", code, want, rc, lumx_errmsg());
    assert_null(w);
    free(b.s);
}

static void test_weather_bad_values(void **state)
{
    (void)state;
    tbuf b = {0};
    epw_header(&b, 37, -122, -8, 1);
    epw_rec(&b, 1999, 1, 1, 1, 0, "5", "0", "0");
    epw_rec(&b, 1999, 1, 1, 2, 0, "5", "9999", "10");
    char *missing = strdup(b.s);
    free(b.s);
    /* missing marker: an error naming the file and line 10, or 0 and counted */
    expect_error(missing, NULL, LUMX_EFORMAT, "t.epw: line 10: direct normal irradiance is missing");
    lumx_weather_opts fill = {.fill_missing = 1};
    b = (tbuf){0};
    tb_printf(&b, "%s", missing);
    lumx_weather *w;
    assert_ok(read_text(&b, &w, &fill));
    assert_int_equal(w->nfilled, 1);
    assert_near(w->rec[1].dir, 0, 0, 0);
    assert_non_null(strstr(w->first_problem, "line 10"));
    lumx_weather_free(w);
    free(b.s);
    free(missing);

    /* negative and above the solar constant: errors, or clamped and counted */
    const char *wea = "place Here_There\nlatitude 37\nlongitude 122\ntime_zone 120\n"
                      "site_elevation 0\nweather_data_file_units 1\n"
                      "6 21 12.5 -3 100\n6 21 13.5 1500 100\n";
    expect_error(wea, NULL, LUMX_ERANGE, "line 7: direct normal value of -3 W/m2 is impossible");
    lumx_weather_opts clamp = {.clamp = 1};
    b = (tbuf){0};
    tb_printf(&b, "%s", wea);
    assert_ok(read_text(&b, &w, &clamp));
    assert_int_equal(w->nclamped, 2);
    assert_near(w->rec[0].dir, 0, 0, 0);
    assert_true(w->rec[1].dir < 1416 && w->rec[1].dir > 1400);
    lumx_weather_free(w);
    free(b.s);

    /* wrong column count, non-numeric values, time going backwards */
    b = (tbuf){0};
    epw_header(&b, 37, -122, -8, 1);
    tb_printf(&b, "1999,1,1,1,0,flags,10,5,80\n");
    expect_error(b.s, NULL, LUMX_EFORMAT, "line 9: expected 35 fields (at least 32), got 9");
    free(b.s);
    b = (tbuf){0};
    epw_header(&b, 37, -122, -8, 1);
    epw_rec(&b, 1999, 1, 1, 1, 0, "5", "abc", "0");
    expect_error(b.s, NULL, LUMX_EFORMAT, "line 9: direct normal irradiance: expected a number");
    free(b.s);
    b = (tbuf){0};
    epw_header(&b, 37, -122, -8, 1);
    epw_rec(&b, 1999, 1, 2, 1, 0, "5", "0", "0");
    epw_rec(&b, 1999, 1, 1, 1, 0, "5", "0", "0");
    expect_error(b.s, NULL, LUMX_EFORMAT, "line 10: the time 01-01");
    free(b.s);
    expect_error("place x\nlatitude 37\nlongitude 122\ntimezone 120\n", NULL, LUMX_EFORMAT,
                 "line 4: expected \"time_zone <value>\"");
    expect_error("place x\nlatitude 137\nlongitude 122\ntime_zone 120\nsite_elevation 0\n"
                 "weather_data_file_units 1\n",
                 NULL, LUMX_EFORMAT, "latitude outside");
    expect_error("place x\nlatitude 37\nlongitude 122\ntime_zone 120\nsite_elevation 0\n"
                 "weather_data_file_units 1\n1 1 0.5 0\n",
                 NULL, LUMX_EFORMAT, "line 7: expected \"month day hour value value\"");
    expect_error("place x\nlatitude 37\nlongitude 122\ntime_zone 120\nsite_elevation 0\n"
                 "weather_data_file_units 1\n2 30 0.5 0 0\n",
                 NULL, LUMX_EFORMAT, "line 7: bad date");
    expect_error("hello\n", NULL, LUMX_EFORMAT, "line 1: expected \"LOCATION,\"");
    expect_error("LOCATION,a,b,c,d,e,37\n", NULL, LUMX_EFORMAT, "LOCATION needs 10 fields");
}

/* ---- the sun ------------------------------------------------------------------------ */

static void test_sun_position(void **state)
{
    (void)state;
    /* gensky 12 21 15 at its built-in site prints "Local solar time: 14.91" and
     * "Solar altitude and azimuth: 16.3 41.3" (azimuth from south towards west) */
    double lat = 0.66 * 180 / M_PI, lon = -2.13 * 180 / M_PI, alt, azi;
    int jd = lumx_sun_julian(12, 21);
    assert_int_equal(jd, 355);
    lumx_sun_position(lat, lon, -8, jd, 15.0, &alt, &azi);
    /* tolerance: the printed figures have one decimal */
    assert_near(alt * 180 / M_PI, 16.3, 0, 0.05);
    assert_near(azi * 180 / M_PI - 180, 41.3, 0, 0.05);
    /* polar day and night at 89 N: the sun stays up at midnight in June and
     * down at noon in December */
    lumx_sun_position(89, 0, 0, lumx_sun_julian(6, 21), 0.0, &alt, &azi);
    assert_true(alt > 0.3);
    lumx_sun_position(89, 0, 0, lumx_sun_julian(12, 21), 12.0, &alt, &azi);
    assert_true(alt < -0.3);
}

/* ---- the sky matrix ------------------------------------------------------------------ */

static float *matrix(const lumx_weather *w, const lumx_sky_opts *so, unsigned threads,
                     uint32_t tr, uint32_t tc, uint64_t *nr, uint64_t *nc)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = threads;
    o.tile_rows = tr;
    o.tile_cols = tc;
    lumx_source *s;
    assert_ok(lumx_sky_matrix_new(&s, w, so, &o));
    void *data;
    assert_ok(lumx_source_slurp(s, LUMX_F32, &o, &data));
    *nr = lumx_source_header(s)->nrows;
    *nc = lumx_source_header(s)->ncols;
    lumx_source_free(s);
    return data;
}

static void test_sky_threads_and_grids(void **state)
{
    (void)state;
    tbuf b = {0};
    epw_header(&b, 51.5, -0.1, 0, 1);
    for (int d = 1; d <= 5; d++)
        epw_day(&b, 2001, 4, d, 0.3 + 0.2 * d);
    lumx_weather *w;
    assert_ok(read_text(&b, &w, NULL));
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    so.mf = 2;
    uint64_t nr, nc, nr2, nc2;
    float *a = matrix(w, &so, 1, 0, 0, &nr, &nc);
    assert_int_equal(nr, 578);
    assert_int_equal(nc, 120);
    /* other thread counts, banded grids (two evaluations per value) and odd
     * tiles give the same bits */
    const uint32_t grids[4][3] = {{3, 0, 0}, {2, 7, 5}, {1, 578, 1}, {2, 100, 120}};
    for (int g = 0; g < 4; g++) {
        float *x = matrix(w, &so, grids[g][0], grids[g][1], grids[g][2], &nr2, &nc2);
        assert_int_equal(nr2, nr);
        assert_int_equal(nc2, nc);
        assert_memory_equal(a, x, nr * nc * 3 * sizeof(float));
        free(x);
    }
    /* random access reads the same values */
    lumx_source *s;
    assert_ok(lumx_sky_matrix_new(&s, w, &so, NULL));
    float r[5 * 4 * 3];
    int z;
    assert_ok(lumx_source_read(s, 300, 50, 5, 4, r, &z));
    for (int i = 0; i < 5; i++)
        assert_memory_equal(&r[i * 12], &a[((300 + i) * nc + 50) * 3], 12 * sizeof(float));
    assert_int_equal(lumx_source_header(s)->cols.kind, LUMX_AXIS_TIME);
    assert_true(lumx_source_header(s)->cols.has_site);
    assert_near(lumx_source_header(s)->cols.lat, 51.5, 0, 0);
    lumx_source_free(s);

    /* daylight only: night columns are left out, the time axis keeps them */
    so.daylight_only = 1;
    float *dl = matrix(w, &so, 2, 0, 0, &nr2, &nc2);
    assert_true(nc2 < nc && nc2 > nc / 3);
    assert_ok(lumx_sky_matrix_new(&s, w, &so, NULL));
    assert_int_equal(lumx_source_header(s)->cols.nfull, 120);
    assert_int_equal(lumx_axis_count(&lumx_source_header(s)->cols), nc2);
    for (uint64_t j = 0; j < nc2; j++) {
        uint64_t full = lumx_axis_full_index(&lumx_source_header(s)->cols, j);
        assert_near(lumx_axis_time(&lumx_source_header(s)->cols, j), w->rec[full].minutes, 0, 0);
        for (uint64_t i = 0; i < nr; i += 17)
            for (int k = 0; k < 3; k++)
                assert_true(dl[(i * nc2 + j) * 3 + k] == a[(i * nc + full) * 3 + k]);
    }
    lumx_source_free(s);
    free(dl);
    free(a);
    lumx_weather_free(w);
    free(b.s);
}

/* A one-record WEA of the given units. */
static lumx_weather *one_record_u(double lat, double lon_w, int mo, int da, double hr, double dir,
                                  double dif, int units)
{
    tbuf b = {0};
    tb_printf(&b, "place P_Q\nlatitude %g\nlongitude %g\ntime_zone %g\nsite_elevation 0\n"
                  "weather_data_file_units %d\n%d %d %.3f %g %g\n",
              lat, lon_w, 15 * round(lon_w / 15), units, mo, da, hr, dir, dif);
    lumx_weather *w;
    assert_ok(read_text(&b, &w, NULL));
    free(b.s);
    return w;
}

static lumx_weather *one_record(double lat, double lon_w, int mo, int da, double hr, double dir,
                                double dif)
{
    return one_record_u(lat, lon_w, mo, da, hr, dir, dif, 1);
}

static void column(const lumx_weather *w, const lumx_sky_opts *so, float *v)
{
    lumx_source *s;
    assert_ok(lumx_sky_matrix_new(&s, w, so, NULL));
    int z;
    assert_ok(lumx_source_read(s, 0, 0, lumx_source_header(s)->nrows, 1, v, &z));
    lumx_source_free(s);
}

/* Energy bookkeeping of a column, independent of the model's internals:
 * the ground sees (E_dif + E_dir sin(alt)) / 179, the sky patches carry
 * E_dif / 179 over the horizontal, and the sun patches E_dir / 179 on the
 * normal (sky colour 1). */
static void check_energy(const lumx_weather *w, int mf, const char *what)
{
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    so.mf = mf;
    so.skycolor[0] = so.skycolor[1] = so.skycolor[2] = 1;
    so.ground[0] = so.ground[1] = so.ground[2] = 1;
    uint64_t n = lumx_sky_count(mf);
    float *sky = malloc(n * 12), *sun = malloc(n * 12), *all = malloc(n * 12);
    so.sky_only = 1;
    column(w, &so, sky);
    so.sky_only = 0;
    so.sun_only = 1;
    column(w, &so, sun);
    so.sun_only = 0;
    column(w, &so, all);
    double alt, azi;
    lumx_sun_position(w->lat, w->lon, w->tz, lumx_sun_julian(w->rec[0].month, w->rec[0].day),
                      w->rec[0].hour, &alt, &azi);
    double edif = 0, edir = 0;
    for (uint64_t p = 1; p < n; p++) {
        double d[3];
        lumx_sky_patch_dir(mf, p, d);
        double om = lumx_sky_patch_omega(mf, p);
        edif += sky[3 * p + 1] * d[2] * om;
        edir += sun[3 * p + 1] * om;
        for (int k = 0; k < 3; k++) {
            if (!isfinite(all[3 * p + k]) || all[3 * p + k] < 0)
                fail_msg("%s: patch %llu is %g", what, (unsigned long long)p, all[3 * p + k]);
            /* the full sky is the sum of its parts, exactly: both sides add
             * the sun's float share to the sky's float value in float */
            assert_near(all[3 * p + k], sky[3 * p + k] + sun[3 * p + k], 0, 0);
        }
    }
    double ground = all[1] * M_PI, want = edif + (alt > 0 ? edir * sin(alt) : 0);
    /* 1e-3: the sky is normalised with Radiance's 1024-step table sine at
     * patch centres; this check integrates with the exact sine (measured
     * 2.7e-4 over the 13 columns checked, deterministic) */
    assert_near(ground, want, 1e-3, 1e-9);
    assert_near(sky[1] * M_PI, want, 1e-3, 1e-9); /* sky-only keeps the direct on the ground */
    free(sky);
    free(sun);
    free(all);
}

static void test_sky_extremes(void **state)
{
    (void)state;
    lumx_weather *w;
    /* a normal clear day, very clear (clearness clamped at 11.9), very overcast */
    const double cases[][7] = {{37.7, 122.2, 6, 21, 12.5, 800, 100}, {37.7, 122.2, 6, 21, 12.5, 1000, 10},
                               {37.7, 122.2, 6, 21, 12.5, 0, 450}, {37.7, 122.2, 12, 21, 9.5, 3, 600},
                               {-33.9, -151.2, 1, 15, 7.5, 400, 60}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        const double *c = cases[i];
        w = one_record(c[0], c[1], (int)c[2], (int)c[3], c[4], c[5], c[6]);
        char what[64];
        snprintf(what, sizeof what, "case %zu", i);
        check_energy(w, 1, what);
        check_energy(w, 2, what);
        lumx_weather_free(w);
    }
    /* the sun at the horizon and just below: find the hours bracketing sunrise */
    double lo = 4, hi = 8, alt, azi;
    for (int it = 0; it < 60; it++) {
        double mid = (lo + hi) / 2;
        lumx_sun_position(37.7, -122.2, -8, lumx_sun_julian(6, 21), mid, &alt, &azi);
        if (alt > 0)
            hi = mid;
        else
            lo = mid;
    }
    float v[146 * 3];
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    for (int k = -1; k <= 1; k += 2) {
        double hr = hi + k * 0.01; /* 36 s around sunrise: about 0.1 deg */
        w = one_record(37.7, 122.2, 6, 21, hr, 50, 20);
        column(w, &so, v);
        for (int p = 0; p < 146 * 3; p++)
            assert_true(isfinite(v[p]) && v[p] >= 0);
        /* the sun goes into the lowest row either way */
        double top = 0;
        int at = 0;
        for (int p = 1; p < 146; p++)
            if (v[3 * p + 1] > top) {
                top = v[3 * p + 1];
                at = p;
            }
        assert_true(at >= 1 && at <= 30);
        lumx_weather_free(w);
    }
    /* polar day at midnight and polar night at noon (light given anyway) */
    w = one_record(89, 0, 6, 21, 0.5, 300, 100);
    check_energy(w, 1, "polar day");
    lumx_weather_free(w);
    w = one_record(89, 0, 12, 21, 12.5, 0, 5);
    check_energy(w, 1, "polar night");
    so.daylight_only = 0;
    column(w, &so, v);
    for (int p = 0; p < 146 * 3; p++)
        assert_true(isfinite(v[p]) && v[p] >= 0);
    so.daylight_only = 1;
    lumx_source *s;
    assert_fails(lumx_sky_matrix_new(&s, w, &so, NULL), LUMX_EDIM); /* no daylight step */
    lumx_weather_free(w);
    /* illuminance input (units 3): the sky carries the given diffuse
     * illuminance / 179 over the horizontal, and the sun patches the direct
     * normal illuminance / 179 (1e-3: table sine and patch centres, as
     * above, 2.6e-4 measured; 2e-7: the sun's 4 shares are rounded to
     * float twice each, 2^-24 a rounding, 3.4e-8 measured) */
    w = one_record_u(37.7, 122.2, 6, 21, 12.5, 80000, 20000, 3);
    check_energy(w, 1, "illuminance");
    {
        lumx_sky_opts s3;
        lumx_sky_opts_init(&s3);
        s3.skycolor[0] = s3.skycolor[1] = s3.skycolor[2] = 1;
        s3.sky_only = 1;
        column(w, &s3, v);
        double e = 0;
        for (int p = 1; p < 146; p++) {
            double d[3];
            lumx_sky_patch_dir(1, (uint64_t)p, d);
            e += v[3 * p + 1] * d[2] * lumx_sky_patch_omega(1, (uint64_t)p);
        }
        assert_near(e * 179, 20000, 1e-3, 0);
        s3.sky_only = 0;
        s3.sun_only = 1;
        column(w, &s3, v);
        e = 0;
        for (int p = 1; p < 146; p++)
            e += v[3 * p + 1] * lumx_sky_patch_omega(1, (uint64_t)p);
        assert_near(e * 179, 80000, 2e-7, 0);
    }
    lumx_weather_free(w);
    /* direct horizontal input (units 2) is direct normal x sin(altitude) */
    double a2, z2;
    lumx_sun_position(37.7, -122.2, -8, lumx_sun_julian(6, 21), 12.5, &a2, &z2);
    lumx_weather *wn = one_record(37.7, 122.2, 6, 21, 12.5, 700, 100);
    lumx_weather *wh = one_record_u(37.7, 122.2, 6, 21, 12.5, 700 * sin(a2), 100, 2);
    float vn[146 * 3], vh[146 * 3];
    column(wn, &so, vn);
    column(wh, &so, vh);
    for (int p = 0; p < 146 * 3; p++)
        /* 6e-6: the horizontal value went through %g (6 digits: 5e-6
         * relative at most) and float rounding; measured 1.9e-7 */
        assert_near(vh[p], vn[p], 6e-6, 0);
    lumx_weather_free(wn);
    lumx_weather_free(wh);
    /* a column of darkness is all zero */
    w = one_record(37.7, 122.2, 6, 21, 12.5, 0, 0);
    so.daylight_only = 0;
    column(w, &so, v);
    for (int p = 0; p < 146 * 3; p++)
        assert_true(v[p] == 0);
    lumx_weather_free(w);
}

/* ---- sky vectors ------------------------------------------------------------------- */

static void test_skyvec(void **state)
{
    (void)state;
    lumx_skyvec_opts vo;
    lumx_skyvec_opts_init(&vo);
    vo.month = 12;
    vo.day = 21;
    vo.hour = 15;
    vo.mf = 1;
    vo.skycolor[0] = vo.skycolor[1] = vo.skycolor[2] = 1;
    double v[146 * 3];
    lumx_skyvec_info info;
    /* gensky 12 21 15 prints zenith 4.119e+00, ground 6.695e+00 (F2 3.168e-01)
     * and a solar radiance of 4.492e+06 */
    assert_ok(lumx_skyvec_compute(&vo, v, &info));
    assert_near(info.zenith, 4.119, 0, 0);
    assert_near(info.solar_rad, 4.492e6, 0, 0);
    assert_near(info.ground, 6.695, 0, 0);
    assert_near(info.solar_hour, 14.91, 0, 0.005); /* printed with 2 decimals */
    /* the sun's energy: (3 patches) sum of v * omega over the sun patches
     * minus the sky = solar radiance x the sun's solid angle (genskyvec's
     * (d/360)^2 pi^3 with pi = 3.141592654) */
    vo.sun_only = 1;
    assert_ok(lumx_skyvec_compute(&vo, v, &info));
    double e = 0;
    int nsun = 0;
    for (int p = 1; p < 146; p++) {
        e += v[3 * p] * lumx_sky_patch_omega(1, p);
        nsun += v[3 * p] > 0;
    }
    assert_int_equal(nsun, 3);
    /* 6e-9: genskyvec's patch solid angles are printed %.9g (5e-9
     * relative at most); measured 4.5e-10 */
    assert_near(e, 4.492e6 * pow(0.5 / 360, 2) * pow(3.141592654, 3), 6e-9, 0);
    /* uniform sky: the zenith patch is the zenith radiance (the ground blend
     * weighs (2.01)^-20 ~ 1e-6 there) */
    vo.sun_only = 0;
    vo.type = LUMX_SKYVEC_UNIFORM;
    assert_ok(lumx_skyvec_compute(&vo, v, &info));
    assert_near(v[3 * 145], info.zenith, 2e-6, 0);
    /* Perez for one moment is one column of the annual model */
    vo.type = LUMX_SKYVEC_PEREZ;
    vo.month = 6;
    vo.day = 21;
    vo.hour = 10.5;
    vo.lat = 37.72;
    vo.lon = -122.22;
    vo.tz = -8;
    vo.dir = 700;
    vo.dif = 110;
    vo.skycolor[0] = 0.96;
    vo.skycolor[1] = 1.004;
    vo.skycolor[2] = 1.118;
    assert_ok(lumx_skyvec_compute(&vo, v, &info));
    lumx_weather *w = one_record(37.72, 122.22, 6, 21, 10.5, 700, 110);
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    float col[146 * 3];
    column(w, &so, col);
    for (int i = 0; i < 146 * 3; i++)
        assert_true(v[i] == col[i]);
    lumx_weather_free(w);
    /* bad options */
    vo.mf = 0;
    assert_fails(lumx_skyvec_compute(&vo, v, &info), LUMX_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_epw_time_convention), cmocka_unit_test(test_epw_leap_year),
        cmocka_unit_test(test_weather_bad_values),  cmocka_unit_test(test_sun_position),
        cmocka_unit_test(test_sky_threads_and_grids), cmocka_unit_test(test_sky_extremes),
        cmocka_unit_test(test_skyvec),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
