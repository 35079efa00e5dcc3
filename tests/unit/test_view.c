/* SPDX-License-Identifier: MIT */
/* Radiance views: parsing, validation, rays of every view type against
 * hand-computed geometry, pixel order, aspect rule, view files, and the
 * inverse (locate) of every ray. */
#include "../../src/common/lumx_internal.h"
#include "lumx/lumx_view.h"
#include "testutil.h"

/* Rays are computed in double from a handful of operations: a few ulps of
 * the unit-scale values compared (ulp(1) = 2.2e-16) cover the rounding of
 * tan/sin/cos and of Radiance's first-order normalize (measured 4.4e-16). */
#define TOL 2e-15

static void setup_view(lumx_view *v, const char *opts)
{
    lumx_view_init(v);
    assert_ok(lumx_view_parse(v, opts, 1, "test"));
    assert_ok(lumx_view_setup(v));
}

static void check_ray(const lumx_view *v, double x, double y, double ox, double oy, double oz,
                      double dx, double dy, double dz)
{
    double o[3], d[3];
    assert_int_equal(lumx_view_ray(v, x, y, o, d, NULL), 1);
    assert_near(o[0], ox, TOL, TOL);
    assert_near(o[1], oy, TOL, TOL);
    assert_near(o[2], oz, TOL, TOL);
    assert_near(d[0], dx, TOL, TOL);
    assert_near(d[1], dy, TOL, TOL);
    assert_near(d[2], dz, TOL, TOL);
}

static void test_default(void **state)
{
    (void)state;
    lumx_view v;
    lumx_view_init(&v);
    assert_int_equal(v.type, LUMX_VIEW_PERSPECTIVE);
    assert_ok(lumx_view_setup(&v));
    /* -vd 0 1 0 -vu 0 0 1: right = vd x vu = +x, up = +z, -vh 45 */
    double t = tan(22.5 * M_PI / 180);
    assert_near(v.hvec[0], 2 * t, TOL, TOL);
    assert_near(v.vvec[2], 2 * t, TOL, TOL);
    check_ray(&v, 0.5, 0.5, 0, 0, 0, 0, 1, 0);
    /* the right edge of the image is 22.5 degrees off axis */
    check_ray(&v, 1.0, 0.5, 0, 0, 0, sin(22.5 * M_PI / 180), cos(22.5 * M_PI / 180), 0);
}

static void test_perspective(void **state)
{
    (void)state;
    lumx_view v;
    setup_view(&v, "-vtv -vp 1 2 3 -vd 0 1 0 -vu 0 0 1 -vh 90 -vv 90");
    /* the top-left pixel of a 2x2 picture: x = .25, y = .75 ->
     * (0,1,0) + (-.25)(2,0,0) + (.25)(0,0,2) = (-.5, 1, .5) */
    double n = sqrt(1.5);
    check_ray(&v, 0.25, 0.75, 1, 2, 3, -.5 / n, 1 / n, .5 / n);
    /* a direction given with a length: the same rays, focal distance kept */
    lumx_view w;
    setup_view(&w, "-vp 1 2 3 -vd 0 5 0 -vh 90 -vv 90");
    assert_near(w.vdist, 5, TOL, 0);
    check_ray(&w, 0.25, 0.75, 1, 2, 3, -.5 / n, 1 / n, .5 / n);
    /* shift and lift move the image centre by image widths / heights */
    setup_view(&v, "-vd 0 1 0 -vh 90 -vv 90 -vs 0.5 -vl -0.25");
    check_ray(&v, 0.5, 0.5, 0, 0, 0, 1 / sqrt(2.25), 1 / sqrt(2.25), -.5 / sqrt(2.25));
}

static void test_clipping(void **state)
{
    (void)state;
    lumx_view v;
    setup_view(&v, "-vd 0 1 0 -vh 90 -vv 90 -vo 1 -va 3");
    double o[3], d[3], len;
    assert_int_equal(lumx_view_ray(&v, 0.5, 0.5, o, d, &len), 1);
    assert_near(o[1], 1, TOL, TOL); /* on the fore plane */
    assert_near(len, 2, TOL, TOL);
    /* off axis the planes are farther along the ray: (1,1,0) has length sqrt 2 */
    assert_int_equal(lumx_view_ray(&v, 1.0, 0.5, o, d, &len), 1);
    assert_near(o[0], 1, TOL, TOL);
    assert_near(o[1], 1, TOL, TOL);
    assert_near(len, 2 * sqrt(2), TOL, TOL);
    /* vwrays scales the direction to that length */
    assert_int_equal(lumx_view_pixel_ray(&v, 1, 1, 0, o, d), 1);
    assert_near(d[1], 2, TOL, TOL);
    /* no aft plane: unit direction, length 0 */
    setup_view(&v, "-vd 0 1 0 -vh 90 -vv 90");
    assert_int_equal(lumx_view_ray(&v, 1.0, 0.5, o, d, &len), 1);
    assert_near(len, 0, 0, 0);
    assert_near(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1, TOL, 0);
}

static void test_parallel(void **state)
{
    (void)state;
    lumx_view v;
    setup_view(&v, "-vtl -vp 1 2 3 -vd 0 1 0 -vh 4 -vv 2");
    /* the left edge, half way up: vp + (-.5) * 4 * (1,0,0) */
    check_ray(&v, 0.0, 0.5, -1, 2, 3, 0, 1, 0);
    check_ray(&v, 1.0, 1.0, 3, 2, 4, 0, 1, 0);
    assert_near(lumx_view_aspect(&v), 0.5, TOL, 0);
}

static void test_fisheyes(void **state)
{
    (void)state;
    lumx_view v;
    double o[3], d[3];
    /* angular 180: the right edge centre is 90 degrees off axis */
    setup_view(&v, "-vta -vd 0 1 0 -vh 180 -vv 180");
    check_ray(&v, 0.5, 0.5, 0, 0, 0, 0, 1, 0);
    check_ray(&v, 1.0, 0.5, 0, 0, 0, 1, 0, 0);
    /* a quarter of the way: 45 degrees */
    check_ray(&v, 0.5, 0.75, 0, 0, 0, 0, sqrt(.5), sqrt(.5));
    /* the corners of a 180 degree angular view are 127 degrees off axis */
    assert_int_equal(lumx_view_ray(&v, 0.99, 0.99, o, d, NULL), 1);
    assert_true(d[1] < 0);
    /* angular 360: the edge looks straight back, corners have no ray (zeros) */
    setup_view(&v, "-vta -vd 0 1 0 -vh 360 -vv 360");
    check_ray(&v, 1.0, 0.5, 0, 0, 0, 0, -1, 0);
    assert_int_equal(lumx_view_ray(&v, 0.99, 0.99, o, d, NULL), 0);
    assert_true(o[0] == 0 && d[0] == 0 && d[1] == 0 && d[2] == 0);

    /* hemispherical 180: x offset .25 -> sin(theta) = .25 * 2 */
    setup_view(&v, "-vth -vd 0 1 0 -vh 180 -vv 180");
    check_ray(&v, 0.75, 0.5, 0, 0, 0, 0.5, sqrt(0.75), 0);
    assert_int_equal(lumx_view_ray(&v, 0.9, 0.9, o, d, NULL), 0);

    /* planisphere 180: stereographic, x offset .25 -> r = .5, z = .75/1.25 */
    setup_view(&v, "-vts -vd 0 1 0 -vh 180 -vv 180");
    check_ray(&v, 0.75, 0.5, 0, 0, 0, 0.8, 0.6, 0);
    /* the planisphere has a ray everywhere, even past the 180 degree circle */
    assert_int_equal(lumx_view_ray(&v, 0.99, 0.99, o, d, NULL), 1);

    /* cylinder: -vh 180 puts the right edge at 90 degrees; vertical is
     * perspective */
    setup_view(&v, "-vtc -vd 0 1 0 -vh 180 -vv 90");
    check_ray(&v, 1.0, 0.5, 0, 0, 0, 1, 0, 0);
    check_ray(&v, 0.5, 1.0, 0, 0, 0, 0, sqrt(.5), sqrt(.5));
}

static void test_pixels(void **state)
{
    (void)state;
    double x, y;
    /* vwrays' order: the top scanline first, left to right, pixel centres */
    lumx_view_pixel_pos(3, 2, 0, &x, &y);
    assert_near(x, 1.0 / 6, TOL, 0);
    assert_near(y, 0.75, TOL, 0);
    lumx_view_pixel_pos(3, 2, 5, &x, &y);
    assert_near(x, 5.0 / 6, TOL, 0);
    assert_near(y, 0.25, TOL, 0);
    lumx_view v;
    setup_view(&v, "-vd 0 1 0 -vh 90 -vv 90");
    double o[3], d[3];
    assert_int_equal(lumx_view_pixel_ray(&v, 2, 2, 0, o, d), 1);
    /* top left pixel: up (+z) and left (-x) */
    assert_true(d[0] < 0 && d[2] > 0);
    assert_int_equal(lumx_view_pixel_ray(&v, 2, 2, 3, o, d), 1);
    assert_true(d[0] > 0 && d[2] < 0);
}

static void test_aspect(void **state)
{
    (void)state;
    lumx_view v;
    /* the view of Radiance's own vwrays test: 20 x 20 asked, the view aspect
     * tan(32.5)/tan(40) = .7593 reduces y to floor(15.19 + .5) = 15 */
    setup_view(&v, "-vts -vp 100 50 -75 -vo 10 -va 1000 -vh 160 -vv 130 -vu 0 -1 0 -vd .358 "
                   "-.8851 1.152");
    double va = tan(32.5 * M_PI / 180) / tan(40 * M_PI / 180);
    assert_near(lumx_view_aspect(&v), va, TOL, 0);
    uint32_t w = 20, h = 20;
    double pa = 1;
    assert_ok(lumx_view_resolution(&v, &pa, &w, &h));
    assert_int_equal(w, 20);
    assert_int_equal(h, (uint32_t)floor(20 * va + .5));
    /* a wide request reduces x instead */
    setup_view(&v, "-vh 60 -vv 30");
    va = tan(15 * M_PI / 180) / tan(30 * M_PI / 180);
    w = 512;
    h = 512;
    assert_ok(lumx_view_resolution(&v, &pa, &w, &h));
    assert_int_equal(h, (uint32_t)floor(512 * va + .5));
    assert_int_equal(w, 512);
    w = 100;
    h = 512;
    assert_ok(lumx_view_resolution(&v, &pa, &w, &h));
    assert_int_equal(w, 100);
    assert_int_equal(h, (uint32_t)floor(100 * va + .5));
    /* pixel aspect 0: resolution kept, aspect computed */
    pa = 0;
    w = 300;
    h = 200;
    assert_ok(lumx_view_resolution(&v, &pa, &w, &h));
    assert_int_equal(w, 300);
    assert_near(pa, va * 300 / 200, TOL, 0);
    w = 0;
    assert_fails(lumx_view_resolution(&v, &pa, &w, &h), LUMX_EARG);
}

/* Radiance's test/util/ref/vwrays.txt (vwrays -vts ... -x 20 -y 20, see
 * test_aspect), its first and a middle line, printed %.5e: a check against
 * the real tool of the whole chain (setup, pixel order, planisphere, fore
 * plane, aft scaling).  %.5e leaves 5e-6 relative error. */
static void test_vwrays_reference(void **state)
{
    (void)state;
    lumx_view v;
    setup_view(&v, "-vts -vp 100 50 -75 -vo 10 -va 1000 -vh 160 -vv 130 -vu 0 -1 0 -vd .358 "
                   "-.8851 1.152");
    static const double ref[][6] = {
        {9.13091e+01, 4.51467e+01, -7.59562e+01, -8.60395e+02, -4.80479e+02, -9.46609e+01},
        {9.90066e+01, 4.01116e+01, -7.61105e+01, -9.83508e+01, -9.78948e+02, -1.09943e+02},
    };
    static const uint64_t idx[] = {0, 9};
    for (int i = 0; i < 2; i++) {
        double o[3], d[3];
        assert_int_equal(lumx_view_pixel_ray(&v, 20, 15, idx[i], o, d), 1);
        for (int k = 0; k < 3; k++) {
            assert_near(o[k], ref[i][k], 6e-6, 0);
            assert_near(d[k], ref[i][3 + k], 6e-6, 0);
        }
    }
}

static void test_errors(void **state)
{
    (void)state;
    static const struct {
        const char *opts;
        int parse_rc, setup_rc;
        const char *msg;
    } cases[] = {
        {"-vtv -vh 180", 0, LUMX_EARG, "horizontal"},
        {"-vtv -vv 200", 0, LUMX_EARG, "vertical"},
        {"-vth -vh 181", 0, LUMX_EARG, "horizontal"},
        {"-vta -vh 361", 0, LUMX_EARG, "horizontal"},
        {"-vts -vv 360", 0, LUMX_EARG, "vertical"},
        {"-vtc -vh 400", 0, LUMX_EARG, "horizontal"},
        {"-vtl -vh 0", 0, LUMX_EARG, "horizontal"},
        {"-vh -5", 0, LUMX_EARG, "horizontal"},
        {"-vd 0 0 0", 0, LUMX_EARG, "zero view direction"},
        {"-vu 0 0 0", 0, LUMX_EARG, "zero view up"},
        {"-vd 0 0 1 -vu 0 0 2", 0, LUMX_EARG, "parallel"},
        {"-vo -1", 0, LUMX_EARG, "clipping"},
        {"-vo 2 -va 1", 0, LUMX_EARG, "clipping"},
        {"-vtx", LUMX_EARG, 0, "unknown view type"},
        {"-vp 1 2", LUMX_EARG, 0, "expected 3 numbers"},
        {"-vh nan", LUMX_EARG, 0, "expected 1 number"},
        {"-vh 0x10", LUMX_EARG, 0, "expected 1 number"},
        {"-vh 1e999", LUMX_EARG, 0, "expected 1 number"},
        {"-x 5", LUMX_EARG, 0, "not a view option"},
        {"-vf /nonexistent/file.vf", LUMX_EIO, 0, "nonexistent"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        lumx_view v;
        lumx_view_init(&v);
        lumx_errclear();
        int rc = lumx_view_parse(&v, cases[i].opts, 1, "test");
        if (cases[i].parse_rc) {
            if (rc >= 0 || !strstr(lumx_errmsg(), cases[i].msg))
                fail_msg("%s: parse gave %d \"%s\"", cases[i].opts, rc, lumx_errmsg());
            continue;
        }
        assert_ok(rc);
        rc = lumx_view_setup(&v);
        if (rc != cases[i].setup_rc || !strstr(lumx_errmsg(), cases[i].msg))
            fail_msg("%s: setup gave %d \"%s\"", cases[i].opts, rc, lumx_errmsg());
        assert_int_equal(v.ready, 0);
    }
    /* not strict: other options are skipped, bad numbers still fail */
    lumx_view v;
    lumx_view_init(&v);
    assert_int_equal(lumx_view_parse(&v, "rpict -x 512 -vth -y 512 -vf x.vf -ab 2", 0, NULL), 1);
    assert_int_equal(v.type, LUMX_VIEW_HEMISPHERE);
    assert_true(lumx_view_parse(&v, "rpict -vp 1 x 2", 0, NULL) < 0);
    /* the last option wins, as in Radiance */
    assert_int_equal(lumx_view_parse(&v, "VIEW= -vh 10 -vh 20", 1, NULL), 2);
    assert_near(v.horiz, 20, 0, 0);
    assert_int_equal(lumx_view_parse(&v, "VIEW=-vtl", 1, NULL), 1);
    assert_int_equal(v.type, LUMX_VIEW_PARALLEL);
}

static void test_argv(void **state)
{
    (void)state;
    lumx_view v;
    lumx_view_init(&v);
    char *a1[] = {"-vp", "1", "2", "3", "-x"};
    assert_int_equal(lumx_view_parse_argv(&v, 5, a1), 4);
    assert_near(v.vp[2], 3, 0, 0);
    char *a2[] = {"-x", "5"};
    assert_int_equal(lumx_view_parse_argv(&v, 2, a2), 0);
    char *a3[] = {"-vh"};
    assert_true(lumx_view_parse_argv(&v, 1, a3) < 0);
    assert_non_null(strstr(lumx_errmsg(), "-vh"));
    char *a4[] = {"-vta"};
    assert_int_equal(lumx_view_parse_argv(&v, 1, a4), 1);
    assert_int_equal(v.type, LUMX_VIEW_ANGULAR);
}

static void test_files(void **state)
{
    (void)state;
    const char *vf = tmp_path("room.vf");
    const char txt[] = "rvu -vtv -vp 2 5.5 1.2 -vd 0 -1 -0.05 -vu 0 0 1 -vh 70 -vv 70\n";
    write_file(vf, txt, sizeof txt - 1);
    lumx_view v;
    lumx_view_init(&v);
    int found;
    uint32_t w, h;
    assert_ok(lumx_view_load(&v, vf, &found, &w, &h));
    assert_int_equal(found, 1);
    assert_int_equal(w, 0);
    assert_near(v.vp[1], 5.5, 0, 0);
    assert_near(v.vdir[2], -0.05, 0, 0);
    assert_near(v.vert, 70, 0, 0);
    /* -vf inside options, then an override */
    char opt[600];
    snprintf(opt, sizeof opt, "-vf %s -vh 60", vf);
    lumx_view_init(&v);
    assert_int_equal(lumx_view_parse(&v, opt, 1, NULL), 2);
    assert_near(v.horiz, 60, 0, 0);
    assert_near(v.vert, 70, 0, 0);

    /* a picture header: the view lines apply in order, then the resolution */
    const char *pic = tmp_path("pic.hdr");
    const char ptxt[] = "#?RADIANCE\nrpict -vf old.vf -x 64 -y 32 -vh 50\nSOFTWARE= x\n"
                        "VIEW= -vta -vp 1 1 1 -vh 100 -vv 50\nFORMAT=32-bit_rle_rgbe\n\n"
                        "-Y 32 +X 64\n";
    write_file(pic, ptxt, sizeof ptxt - 1);
    lumx_view_init(&v);
    assert_ok(lumx_view_load(&v, pic, &found, &w, &h));
    assert_int_equal(found, 2);
    assert_int_equal(w, 64);
    assert_int_equal(h, 32);
    assert_int_equal(v.type, LUMX_VIEW_ANGULAR);
    assert_near(v.horiz, 100, 0, 0);

    /* no view at all, a missing file */
    const char *none = tmp_path("none.vf");
    write_file(none, "just words\n-vh 40\n", 18);
    lumx_view_init(&v);
    assert_fails(lumx_view_load(&v, none, &found, NULL, NULL), LUMX_EFORMAT);
    assert_non_null(strstr(lumx_errmsg(), "no view"));
    assert_true(lumx_view_load(&v, tmp_path("missing.vf"), NULL, NULL, NULL) < 0);
    assert_non_null(strstr(lumx_errmsg(), "missing.vf"));
    /* a bad number names the file and line */
    const char *bad = tmp_path("bad.vf");
    write_file(bad, "#?RADIANCE\nrvu -vh abc\n", 23);
    assert_true(lumx_view_load(&v, bad, NULL, NULL, NULL) < 0);
    assert_non_null(strstr(lumx_errmsg(), "bad.vf: line 2"));
}

static void test_format_roundtrip(void **state)
{
    (void)state;
    static const char *views[] = {
        "-vtv -vp 2 5.5 1.2 -vd 0 -1 -0.05 -vu 0 0 1 -vh 70 -vv 70",
        "-vta -vp .1 .2 .3 -vd 1 1 1 -vu 0 0 1 -vh 180 -vv 180 -vs .1 -vl -.2",
        "-vts -vp 100 50 -75 -vo 10 -va 1000 -vh 160 -vv 130 -vu 0 -1 0 -vd .358 -.8851 1.152",
        "-vtl -vp 0 0 10 -vd 0 0 -1 -vu 0 1 0 -vh 20 -vv 10",
        "-vth -vd 0 0 1 -vu 0 1 0 -vh 180 -vv 180",
        "-vtc -vd 1 0 0 -vh 360 -vv 60"};
    for (size_t i = 0; i < sizeof views / sizeof *views; i++) {
        lumx_view a, b;
        setup_view(&a, views[i]);
        char buf[512];
        size_t n = lumx_view_format(&a, buf, sizeof buf);
        assert_true(n < sizeof buf);
        setup_view(&b, buf);
        for (uint64_t p = 0; p < 35; p++) {
            double oa[3], da[3], ob[3], db[3];
            int ra = lumx_view_pixel_ray(&a, 7, 5, p, oa, da);
            int rb = lumx_view_pixel_ray(&b, 7, 5, p, ob, db);
            assert_int_equal(ra, rb);
            for (int k = 0; k < 3; k++) {
                /* 15 significant digits in the text: 5e-15 relative per
                 * parameter, a few times that in a ray (measured exact:
                 * these parameters print exactly) */
                assert_near(oa[k], ob[k], 2e-14, 2e-14);
                assert_near(da[k], db[k], 2e-14, 2e-14);
            }
        }
    }
}

/* lumx_view_locate inverts the rays of every type. */
static void test_locate(void **state)
{
    (void)state;
    static const char *views[] = {
        "-vtv -vp 2 5.5 1.2 -vd 0 -1 -0.05 -vh 70 -vv 50 -vs .1",
        "-vta -vp .1 .2 .3 -vd 1 1 1 -vh 180 -vv 180",
        "-vts -vp 1 2 3 -vd .358 -.8851 1.152 -vh 160 -vv 130 -vu 0 -1 0 -vo 1",
        "-vtl -vp 0 0 10 -vd 0 0 -1 -vu 0 1 0 -vh 20 -vv 10 -vl .2",
        "-vth -vd 0 0 1 -vu 0 1 0 -vh 180 -vv 180",
        "-vtc -vd 1 0 0 -vh 300 -vv 60"};
    uint64_t seed = 7;
    for (size_t i = 0; i < sizeof views / sizeof *views; i++) {
        lumx_view v;
        setup_view(&v, views[i]);
        int tried = 0;
        for (int k = 0; k < 200; k++) {
            double x = 0.02 + 0.96 * (double)(test_rand(&seed) >> 11) / 9007199254740992.0;
            double y = 0.02 + 0.96 * (double)(test_rand(&seed) >> 11) / 9007199254740992.0;
            double o[3], d[3], p[3], ip[3];
            if (!lumx_view_ray(&v, x, y, o, d, NULL))
                continue;
            for (int c = 0; c < 3; c++)
                p[c] = o[c] + 3.0 * d[c];
            assert_int_equal(lumx_view_locate(&v, p, ip), 1);
            /* acos near the axis loses digits, an error of about ulp / angle
             * off the axis; in the fisheyes these points stay > 0.05 rad off
             * it, 4e-15 (measured 3.3e-16 in every view) */
            assert_near(ip[0], x, 0, 1e-14);
            assert_near(ip[1], y, 0, 1e-14);
            tried++;
        }
        assert_true(tried > 100);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default),    cmocka_unit_test(test_perspective),
        cmocka_unit_test(test_clipping),   cmocka_unit_test(test_parallel),
        cmocka_unit_test(test_fisheyes),   cmocka_unit_test(test_pixels),
        cmocka_unit_test(test_aspect),     cmocka_unit_test(test_vwrays_reference),
        cmocka_unit_test(test_errors),     cmocka_unit_test(test_argv),
        cmocka_unit_test(test_files),      cmocka_unit_test(test_format_roundtrip),
        cmocka_unit_test(test_locate),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
