/* SPDX-License-Identifier: MIT */
/*
 * lumx trace against Radiance's own D and V of the reference room
 * ($SHARED/reference/room1), within the combined Monte Carlo error.
 *
 * Neither estimate is exact, so the test compares differences with the sum of
 * both error variances:
 *  - lumx's from its batch estimates (per-row RMS and row-sum errors);
 *  - Radiance's from a model of how the reference was made, with its
 *    parameters measured on the reference itself:
 *    D (genklemsamp -c 1000 | rcontrib -ab 1): each of the N = 1000 rays of a
 *      row either reaches the sky directly (a multinomial over patches: its
 *      probabilities are lumx's direct-only D) or hits the ground, whose
 *      reflected contribution has a mean and variance per ray measured from
 *      the spread over the rows that see only ground (those rows all have
 *      the same expectation: the ground sees the same sky everywhere).
 *      Patches are summed per altitude row of the sky so counts are large
 *      enough for a normal approximation.
 *    V (rcontrib -ab 12 -ad 50000): the room, the window and the sensors are
 *      symmetric under x -> 4 - x, which maps Klems bin phi to 180 - phi; the
 *      spread between mirrored bins of the reference measures its noise,
 *      modelled per sensor as a variance proportional to the value (the
 *      spread grows with the brightness of a bin).
 * Radiance's stratified ambient sampling has heavier tails than a normal
 * law (single bins off by 4-5 of its standard errors happen), so the bounds
 * are robust ones: every row sum within 5 standard errors, the median |z|
 * over cells below 1 (0.67 for pure noise; a systematic difference of half a
 * standard error everywhere gives about 0.8), and fewer than 1% of the cells
 * beyond 4 (0.006% for normal noise).  The reference is float32: its sums
 * carry a rounding error of up to ~1e-6 relative, added to the variance.
 */
#include <sys/stat.h>

#include "testutil.h"

static int n_skipped;

static const char *shared_dir(void)
{
    static char buf[1024];
    const char *s = getenv("SHARED");
    struct stat st;
    if (!s || !*s)
        return NULL;
    snprintf(buf, sizeof buf, "%s/reference/room1", s);
    if (stat(buf, &st) != 0)
        return NULL;
    return buf;
}

static lumx_scene *load_scene(const char *dir, const char *const *files)
{
    lumx_scene *s;
    assert_ok(lumx_scene_new(&s));
    for (int i = 0; files[i]; i++) {
        char p[1200];
        snprintf(p, sizeof p, "%s/scene/%s", dir, files[i]);
        assert_ok(lumx_scene_load(s, p, NULL));
    }
    return s;
}

static double *load_ref(const char *dir, const char *name, uint64_t rows, uint64_t cols)
{
    char p[1200];
    snprintf(p, sizeof p, "%s/matrices/%s", dir, name);
    lumx_opts o;
    lumx_opts_init(&o);
    lumx_source *src;
    assert_ok(lumx_open(&src, p, 0, &o));
    assert_int_equal(src->hdr.ncols, cols);
    void *data;
    assert_ok(lumx_source_slurp(src, LUMX_F64, &o, &data));
    assert_int_equal(src->hdr.nrows, rows);
    lumx_source_free(src);
    return data;
}

#define G(m, r, c, ncols) ((m)[((size_t)(r) * (ncols) + (c)) * 3 + 1])

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The robust bounds of the header comment on |z| of n cells. */
static void check_z(double *az, size_t n, const char *what)
{
    assert_true(n > 100);
    qsort(az, n, sizeof *az, cmp_dbl);
    size_t beyond = 0;
    for (size_t i = 0; i < n; i++)
        beyond += az[i] > 4;
    double med = az[n / 2];
    fprintf(stderr, "%s: %zu cells, median |z| %.3f, max |z| %.2f, %zu beyond 4\n", what, n, med,
            az[n - 1], beyond);
    if (!(med < 1))
        fail_msg("%s: median |z| %.3f: a systematic difference", what, med);
    if (beyond * 100 >= n)
        fail_msg("%s: %zu of %zu cells beyond 4 standard errors", what, beyond, n);
}

#define FLOAT_VAR(x) ((1e-6 * (x)) * (1e-6 * (x)))

static void test_daylight_vs_radiance(void **state)
{
    (void)state;
    const char *dir = shared_dir();
    if (!dir) {
        fprintf(stderr, "SKIPPED: $SHARED/reference/room1 is not present; the D comparison with "
                        "Radiance did not run\n");
        n_skipped++;
        skip();
    }
    static const char *const files[] = {"ground.mat", "ground.rad", "sky_glow.rad", "window.rad",
                                        NULL};
    lumx_scene *sc = load_scene(dir, files);
    lumx_window_spec w = {.patterns = "window_glazing"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.mf = 4;
    to.samples = 1024;
    lumx_trace_result *r, *r0;
    assert_ok(lumx_trace_daylight(&r, sc, &w, 1, &to, NULL));
    to.bounces = 0; /* direct sky only: the multinomial probabilities */
    to.seed = 99;
    assert_ok(lumx_trace_daylight(&r0, sc, &w, 1, &to, NULL));
    const uint64_t NR = 145, NC = 2306;
    double *R = load_ref(dir, "window_mf4_nr.dmx", NR, NC);
    const double *L = lumx_trace_data(r, 0), *L0 = lumx_trace_data(r0, 0);
    lumx_trace_stats st;
    lumx_trace_get_stats(r, 0, &st);
    /* altitude row of each patch: 0 ground, 1..28 rows, 29 zenith */
    const int mf = 4, NB = 7 * mf + 2;
    int band[2306];
    double alpha = lumx_sky_alpha(mf);
    band[0] = 0;
    for (uint64_t c = 1; c < NC; c++) {
        double a0, a1, z0, z1;
        assert_ok(lumx_sky_patch_bounds(mf, c, &a0, &a1, &z0, &z1));
        band[c] = (int)floor(a0 / alpha + 0.5) + 1;
        assert_true(band[c] >= 1 && band[c] < NB);
    }
    const double N = 1000; /* rays per row in the reference (-c 1000) */
    double fdown[145];
    for (uint64_t i = 0; i < NR; i++) {
        double s = 0;
        for (uint64_t c = 0; c < NC; c++)
            s += G(L0, i, c, NC);
        fdown[i] = fmax(0, 1 - s);
    }
    /* the ground's reflected contribution per ray: mean and variance by band,
     * from the rows whose rays all hit the ground */
    double gm[32] = {0}, gv[32] = {0}, gtot_m = 0, gtot_v = 0;
    int ng = 0;
    for (uint64_t i = 0; i < NR; i++) {
        if (fdown[i] < 0.999)
            continue;
        double b[32] = {0}, t = 0;
        for (uint64_t c = 0; c < NC; c++)
            b[band[c]] += G(R, i, c, NC);
        for (int k = 0; k < NB; k++) {
            gm[k] += b[k];
            gv[k] += b[k] * b[k];
            t += b[k];
        }
        gtot_m += t;
        gtot_v += t * t;
        ng++;
    }
    assert_true(ng > 30);
    for (int k = 0; k < NB; k++) {
        gm[k] /= ng;
        gv[k] = (gv[k] - ng * gm[k] * gm[k]) / (ng - 1); /* variance of a row mean */
    }
    gtot_m /= ng;
    gtot_v = (gtot_v - ng * gtot_m * gtot_m) / (ng - 1);
    double *az = calloc(NR * 32, sizeof(double)), zrow = 0;
    size_t n = 0;
    for (uint64_t i = 0; i < NR; i++) {
        double A[32] = {0}, B[32] = {0}, P[32] = {0}, cnt[32] = {0};
        for (uint64_t c = 0; c < NC; c++) {
            A[band[c]] += G(L, i, c, NC);
            B[band[c]] += G(R, i, c, NC);
            P[band[c]] += G(L0, i, c, NC);
            cnt[band[c]]++;
        }
        double f = fdown[i];
        double sa = 0, sb = 0, sp = 0;
        for (int k = 0; k < NB; k++) {
            sa += A[k];
            sb += B[k];
            sp += P[k];
            if (A[k] + B[k] < 1e-9)
                continue;
            /* per ray x = [direct in k] + [down] g_k, over N rays */
            double ex = P[k] + f * gm[k];
            double ex2 = P[k] + f * (gm[k] * gm[k] + N * gv[k]);
            double vref = fmax(0, ex2 - ex * ex) / N + FLOAT_VAR(B[k]);
            double vl = cnt[k] * st.row_rms[i] * st.row_rms[i];
            az[n++] = fabs(A[k] - B[k]) / sqrt(vref + vl + 1e-30);
        }
        double ex = sp + f * gtot_m, ex2 = sp + f * (gtot_m * gtot_m + N * gtot_v);
        double vref = fmax(0, ex2 - ex * ex) / N + FLOAT_VAR(sb);
        double vl = st.row_rel[i] * sa * st.row_rel[i] * sa;
        double z = (sa - sb) / sqrt(vref + vl + 1e-30);
        if (fabs(z) > zrow)
            zrow = fabs(z);
        if (fabs(z) > 5)
            fail_msg("D row %llu: sum %.5f vs Radiance %.5f (z %.2f)", (unsigned long long)i, sa,
                     sb, z);
    }
    fprintf(stderr, "D vs Radiance: row sums max |z| %.2f\n", zrow);
    check_z(az, n, "D vs Radiance (sky rows of patches)");
    /* D's reference noise is binomial (independent rays) with a measured
     * ground part, not heavy-tailed: every cell within 5.5 standard errors
     * (a false alarm rate of about 1e-4 over the 2716 cells) */
    for (size_t i = 0; i < n; i++)
        if (az[i] > 5.5)
            fail_msg("D vs Radiance: a cell %.2f standard errors off", az[i]);
    free(az);
    free(R);
    lumx_trace_free(r);
    lumx_trace_free(r0);
    lumx_scene_free(sc);
}

static void test_sensors_vs_radiance(void **state)
{
    (void)state;
    const char *dir = shared_dir();
    if (!dir) {
        fprintf(stderr, "SKIPPED: $SHARED/reference/room1 is not present; the V comparison with "
                        "Radiance did not run\n");
        n_skipped++;
        skip();
    }
    static const char *const files[] = {"room.mat", "room.rad", "southwall.rad", "windowglow.rad",
                                        NULL};
    lumx_scene *sc = load_scene(dir, files);
    char p[1200];
    snprintf(p, sizeof p, "%s/scene/photocells.pts", dir);
    double *pts;
    uint64_t npts;
    assert_ok(lumx_points_read(p, &pts, &npts, NULL));
    assert_int_equal(npts, 6);
    lumx_window_spec w = {.patterns = "windowglow"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.samples = 16384;
    lumx_trace_result *r;
    assert_ok(lumx_trace_sensors(&r, sc, pts, npts, &w, 1, &to, NULL));
    const uint64_t NC = 145;
    double *R = load_ref(dir, "photocells.vmx", npts, NC);
    const double *L = lumx_trace_data(r, 0);
    lumx_trace_stats st;
    lumx_trace_get_stats(r, 0, &st);
    const lumx_klems_basis *kb = lumx_klems_std(LUMX_KLEMS_FULL);
    double *az = calloc(npts * NC, sizeof(double));
    size_t n = 0;
    for (uint64_t i = 0; i < npts; i++) {
        /* the reference's noise from its mirrored bins (phi -> 180 - phi):
         * variance k * value */
        double s2 = 0, sv = 0;
        for (int b = 0; b < kb->nbands; b++) {
            int nb = kb->nphi[b];
            for (int j = 0; j < nb; j++) {
                int jm = ((nb / 2 - j) % nb + nb) % nb;
                if (jm <= j)
                    continue;
                double x = G(R, i, kb->first[b] + j, NC), y = G(R, i, kb->first[b] + jm, NC);
                s2 += (x - y) * (x - y) / 2;
                sv += (x + y) / 2;
            }
        }
        double kv = sv > 0 ? s2 / sv : 0;
        double sa = 0, sb = 0, vsum = 0;
        for (uint64_t c = 0; c < NC; c++) {
            double a = G(L, i, c, NC), b = G(R, i, c, NC);
            sa += a;
            sb += b;
            double v = kv * a + st.row_rms[i] * st.row_rms[i] + FLOAT_VAR(b);
            vsum += kv * a;
            if (!(v > 0) || (a == 0 && b == 0)) {
                assert_near(a, 0, 0, 0); /* the rooftop sensor sees no window */
                assert_near(b, 0, 0, 0);
                continue;
            }
            az[n++] = fabs(a - b) / sqrt(v);
        }
        double v = vsum + (st.row_rel[i] * sa) * (st.row_rel[i] * sa) + FLOAT_VAR(sb);
        if (v > 0) {
            double z = (sa - sb) / sqrt(v);
            fprintf(stderr, "V vs Radiance: sensor %llu: sum %.4f vs %.4f (z %.2f)\n",
                    (unsigned long long)i, sa, sb, z);
            if (fabs(z) > 5)
                fail_msg("V sensor %llu: sum %.5f vs Radiance %.5f (z %.2f)",
                         (unsigned long long)i, sa, sb, z);
        }
    }
    check_z(az, n, "V vs Radiance (sensor x Klems bin)");
    free(az);
    free(R);
    free(pts);
    lumx_trace_free(r);
    lumx_scene_free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_daylight_vs_radiance),
        cmocka_unit_test(test_sensors_vs_radiance),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    /* cmocka counts skips as passes: without the reference this is a skip */
    return rc == 0 && n_skipped ? 77 : rc;
}
