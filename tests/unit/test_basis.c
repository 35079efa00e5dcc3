/* SPDX-License-Identifier: MIT */
/* Sky patches and Klems bins against the tables of formats/radiance.md §4.1, §5.1, §5.2. */
#include "testutil.h"

static void test_tregenza_table(void **state)
{
    (void)state;
    /* first index (ground = 0) and solid angle of each Tregenza row */
    const uint64_t first[] = {1, 31, 61, 85, 109, 127, 139, 145};
    const double omega[] = {0.04354492, 0.04164180, 0.04739842, 0.04067304,
                            0.04289341, 0.04452219, 0.04551684, 0.03441995};
    assert_int_equal(lumx_sky_count(1), 146);
    assert_int_equal(lumx_sky_count(2), 578);
    assert_int_equal(lumx_sky_count(4), 2306);
    assert_int_equal(lumx_sky_count(6), 5186);
    /* 5e-9: the table's 8 decimals (half a unit in the last place) */
    for (int r = 0; r < 8; r++)
        assert_near(lumx_sky_patch_omega(1, first[r]), omega[r], 0, 5e-9);
    /* row starts: the patch centred on north at 6 deg altitude is index 1 */
    double d[3] = {0, 1, tan(6 * M_PI / 180)};
    assert_int_equal(lumx_sky_patch(1, d), 1);
    /* the second patch is east of north (a morning sun), not west */
    double e[3] = {sin(12 * M_PI / 180), cos(12 * M_PI / 180), 0.1};
    assert_int_equal(lumx_sky_patch(1, e), 2);
    double w[3] = {-sin(12 * M_PI / 180), cos(12 * M_PI / 180), 0.1};
    assert_int_equal(lumx_sky_patch(1, w), 30);
    double z[3] = {0, 0, 1};
    assert_int_equal(lumx_sky_patch(1, z), 145);
    assert_int_equal(lumx_sky_patch(4, z), 2305);
    double g[3] = {0.3, 0.2, -0.1};
    assert_int_equal(lumx_sky_patch(4, g), 0);
}

static void test_sky_consistency(void **state)
{
    (void)state;
    for (int mf = 1; mf <= 6; mf++) {
        uint64_t n = lumx_sky_count(mf);
        double sum = 0;
        for (uint64_t p = 1; p < n; p++) {
            sum += lumx_sky_patch_omega(mf, p);
            double d[3];
            lumx_sky_patch_dir(mf, p, d);
            assert_int_equal(lumx_sky_patch(mf, d), p);
            double a0, a1, z0, z1;
            assert_ok(lumx_sky_patch_bounds(mf, p, &a0, &a1, &z0, &z1));
            /* a point just inside each corner is in the patch */
            for (int c = 0; c < 4; c++) {
                double alt = c & 1 ? a1 - 1e-7 : a0 + 1e-7;
                double az = c & 2 ? z1 - 1e-7 : z0 + 1e-7;
                if (p == n - 1)
                    az = 1.0;
                double q[3] = {cos(alt) * sin(az), cos(alt) * cos(az), sin(alt)};
                assert_int_equal(lumx_sky_patch(mf, q), p);
            }
        }
        /* a sum of n - 1 solid angles (n = 146..5186): at most n roundings
         * of 2^-53 each (measured at most 1.6e-14) */
        assert_near(sum, 2 * M_PI, (double)n * 0x1p-53, 0);
        assert_near(lumx_sky_patch_omega(mf, 0), 2 * M_PI, 0, 0);
    }
}

/* Unobstructed sensor coefficients: an upward sensor gets the exact
 * integral of sin(alt) over each patch and nothing from the ground; any
 * sensor's row sums to pi (the whole sphere, half of it behind); a
 * downward sensor sees only the ground; a vertical one half of each. */
static void test_sensor_coeffs(void **state)
{
    (void)state;
    static double c[2306];
    const double up[3] = {0, 0, 2}, down[3] = {0, 0, -1}, south[3] = {0, -1, 0};
    const double odd[4][3] = {{1, 1, 1}, {0.3, -0.2, -1}, {0.9, 0, 0.05}, {-0.2, 0.7, 0.1}};
    for (int mf = 1; mf <= 4; mf *= 2) {
        uint64_t n = lumx_sky_count(mf);
        assert_int_equal(lumx_sky_sensor_coeffs(mf, up, c), 0);
        assert_true(c[0] == 0);
        double sum = 0;
        for (uint64_t p = 1; p < n; p++) {
            double a0, a1, z0, z1;
            assert_int_equal(lumx_sky_patch_bounds(mf, p, &a0, &a1, &z0, &z1), 0);
            double exact = (sin(a1) * sin(a1) - sin(a0) * sin(a0)) / 2 * (z1 - z0);
            /* both sides difference sines below 1 times an azimuth width
             * below 2 pi: a few ulps of 1 absolute (measured 8e-17) */
            assert_near(c[p], exact, 0, 0x1p-51);
            sum += c[p];
        }
        /* 146 or 2306 terms in double, each a few ulps off: measured
         * 5.2e-14, deterministic */
        assert_near(sum, M_PI, 0, 2e-13);
        assert_int_equal(lumx_sky_sensor_coeffs(mf, down, c), 0);
        /* straight down the integrand is linear in sin(alt): the midpoint
         * rule is exact, only the rounding of 4096 terms is left (measured
         * 1 ulp of pi, deterministic) */
        assert_near(c[0], M_PI, 0, 4e-15);
        for (uint64_t p = 1; p < n; p++)
            assert_true(c[p] == 0);
        assert_int_equal(lumx_sky_sensor_coeffs(mf, south, c), 0);
        /* a vertical sensor: the midpoint rule over the 4096 ground cells
         * meets sqrt(1 - u^2) at u = -1, an h^1.5 error: 6.6e-7 measured,
         * deterministic (no random input) */
        assert_near(c[0], M_PI / 2, 0, 1e-6);
        sum = 0;
        for (uint64_t p = 1; p < n; p++)
            sum += c[p];
        /* the same midpoint-rule error, summed over the lowest patch rows:
         * 1.6e-6 measured */
        assert_near(sum, M_PI / 2, 0, 2e-6);
        /* symmetric about the sensor's plane: patch 1 (north) gets nothing */
        assert_true(c[1] == 0);
        for (int k = 0; k < 4; k++) {
            assert_int_equal(lumx_sky_sensor_coeffs(mf, odd[k], c), 0);
            sum = 0;
            for (uint64_t p = 0; p < n; p++) {
                assert_true(c[p] >= 0);
                sum += c[p];
            }
            assert_near(sum, M_PI, 0, 2e-6); /* as above: 1.4e-6 measured */
        }
    }
    const double zero[3] = {0, 0, 0};
    assert_int_equal(lumx_sky_sensor_coeffs(1, zero, c), LUMX_EARG);
}

static void test_klems_tables(void **state)
{
    (void)state;
    const lumx_klems_basis *f = lumx_klems_std(LUMX_KLEMS_FULL);
    const lumx_klems_basis *h = lumx_klems_std(LUMX_KLEMS_HALF);
    const lumx_klems_basis *q = lumx_klems_std(LUMX_KLEMS_QUARTER);
    assert_int_equal(f->n, 145);
    assert_int_equal(h->n, 77);
    assert_int_equal(q->n, 41);
    const int ff[] = {0, 1, 9, 25, 45, 69, 93, 117, 133};
    const double fl[] = {0.02386393, 0.02332286, 0.02191632, 0.02362222, 0.02238517,
                         0.02238517, 0.01968518, 0.02191632, 0.01753723};
    /* 5e-9: the tables' 8 decimals (half a unit in the last place) */
    for (int b = 0; b < 9; b++) {
        assert_int_equal(f->first[b], ff[b]);
        assert_near(lumx_klems_lambda(f, ff[b]), fl[b], 0, 5e-9);
    }
    const int hf[] = {0, 1, 9, 21, 37, 57, 69};
    const double hl[] = {0.04025941, 0.03872486, 0.04640757, 0.04320384,
                         0.03428562, 0.04511393, 0.03953783};
    for (int b = 0; b < 7; b++) {
        assert_int_equal(h->first[b], hf[b]);
        assert_near(lumx_klems_lambda(h, hf[b]), hl[b], 0, 5e-9);
    }
    const double ql[] = {0.07688024, 0.07132815, 0.07694091, 0.07694091, 0.08093818};
    const int qf[] = {0, 1, 9, 21, 33};
    for (int b = 0; b < 5; b++)
        assert_near(lumx_klems_lambda(q, qf[b]), ql[b], 0, 5e-9);
    const lumx_klems_basis *all[] = {f, h, q};
    for (int k = 0; k < 3; k++) {
        double s = 0;
        for (int i = 0; i < all[k]->n; i++) {
            s += lumx_klems_lambda(all[k], i);
            /* rotating twice is the identity; once moves by half a band */
            int r = lumx_klems_rotate180(all[k], i);
            assert_int_equal(lumx_klems_rotate180(all[k], r), i);
        }
        /* 41..145 terms in double: measured 5.7e-16, a few ulps */
        assert_near(s, M_PI, 2e-15, 0);
    }
    assert_int_equal(lumx_klems_rotate180(f, 1), 5);
    assert_int_equal(lumx_klems_rotate180(f, 0), 0);
}

static void test_frame_and_sampling(void **state)
{
    (void)state;
    const lumx_klems_basis *f = lumx_klems_std(LUMX_KLEMS_FULL);
    lumx_frame fr;
    /* kbinS: normal into the room +Y (south wall), up +Z: X = up x N = -X (west) */
    double n[3] = {0, 1, 0}, up[3] = {0, 0, 1};
    assert_ok(lumx_frame_make(&fr, n, up));
    /* exact: cross products and lengths of unit axis vectors */
    assert_near(fr.x[0], -1, 0, 0);
    assert_near(fr.y[2], 1, 0, 0);
    /* light going straight into the room is bin 0; light going in and
     * downward (from a high sun) is phi = -90 deg, from the X axis towards -Y */
    double in[3] = {0, 1, 0};
    assert_int_equal(lumx_klems_bin_of_dir(f, &fr, in), 0);
    double down[3] = {0, 1, -0.2};
    int b = lumx_klems_bin_of_dir(f, &fr, down);
    double t0, t1, pc, pw;
    lumx_klems_bin_range(f, b, &t0, &t1, &pc, &pw);
    assert_near(pc, 1.5 * M_PI, 0, 4e-15); /* a few ulps of 4.7 (8.9e-16); measured 0 */
    double out[3] = {0, -1, 0};
    assert_int_equal(lumx_klems_bin_of_dir(f, &fr, out), -1);
    double par[3] = {0, 2, 0};
    assert_true(lumx_frame_make(&fr, n, par) < 0);
    /* samples fall in their bins, at any orientation */
    double n2[3] = {0.3, -0.8, 0.52}, u2[3];
    lumx_frame_default_up(n2, u2);
    assert_ok(lumx_frame_make(&fr, n2, u2));
    uint64_t seed = 1;
    for (int bin = 0; bin < 145; bin++) {
        double c[3];
        lumx_klems_center(f, &fr, bin, c);
        assert_int_equal(lumx_klems_bin_of_dir(f, &fr, c), bin);
        for (int s = 0; s < 50; s++) {
            double u = (double)(test_rand(&seed) >> 11) * 0x1p-53;
            double v = (double)(test_rand(&seed) >> 11) * 0x1p-53;
            double d[3];
            lumx_klems_sample(f, &fr, bin, u * 0.999999 + 5e-7, v * 0.999999 + 5e-7, d);
            assert_int_equal(lumx_klems_bin_of_dir(f, &fr, d), bin);
        }
    }
    /* cosine weighting: the mean of cos(theta) over the hemisphere is 2/3 */
    double sum = 0;
    int cnt = 0;
    for (int bin = 0; bin < 145; bin++)
        for (int s = 0; s < 200; s++) {
            double d[3];
            double u = (double)(test_rand(&seed) >> 11) * 0x1p-53;
            double v = (double)(test_rand(&seed) >> 11) * 0x1p-53;
            lumx_klems_sample(f, &fr, bin, u, v, d);
            double w = lumx_klems_lambda(f, bin);
            sum += w * (d[0] * n2[0] + d[1] * n2[1] + d[2] * n2[2]) / sqrt(0.09 + 0.64 + 0.2704);
            cnt++;
        }
    /* Monte Carlo over 29000 samples: sigma 3.4e-4 relative (rms over 60
     * seeds), 2e-3 is 6 sigma */
    assert_near(sum / (cnt / 145.0) / M_PI, 2.0 / 3.0, 2e-3, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tregenza_table),
        cmocka_unit_test(test_sky_consistency),
        cmocka_unit_test(test_sensor_coeffs),
        cmocka_unit_test(test_klems_tables),
        cmocka_unit_test(test_frame_and_sampling),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
