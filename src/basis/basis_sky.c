/* SPDX-License-Identifier: MIT */
/* Tregenza / Reinhart MF:n sky patches (formats/radiance.md §4). */
#include <math.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_basis.h"

/* Patches per Tregenza band, horizon up; each band is split into mf rows of
 * mf times as many patches. */
static const int tcount[7] = {30, 30, 24, 24, 18, 12, 6};
static const int tprefix[8] = {0, 30, 60, 84, 108, 126, 138, 144};

uint64_t lumx_sky_count(int mf) { return 144u * (uint64_t)mf * (uint64_t)mf + 2; }

double lumx_sky_alpha(int mf) { return (M_PI / 2) / (7.0 * mf + 0.5); }

/* Patches in a row and the index (from 0, excluding the ground) of its first. */
static void row_info(int mf, int row, int *n, uint64_t *first)
{
    int band = row / mf;
    *n = mf * tcount[band];
    *first = (uint64_t)mf * mf * tprefix[band] + (uint64_t)(row % mf) * mf * tcount[band];
}

uint64_t lumx_sky_patch(int mf, const double d[3])
{
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0) || d[2] <= 0)
        return 0;
    double alt = asin(fmin(1.0, d[2] / len));
    int row = (int)floor(alt / lumx_sky_alpha(mf));
    if (row >= 7 * mf)
        return 144u * (uint64_t)mf * mf + 1;
    int n;
    uint64_t first;
    row_info(mf, row, &n, &first);
    double az = atan2(d[0], d[1]);
    if (az < 0)
        az += 2 * M_PI;
    double inc = 2 * M_PI / n;
    int j = (int)floor((az + inc / 2) / inc);
    if (j >= n)
        j -= n;
    return 1 + first + (uint64_t)j;
}

/* Row and position of a sky patch (1 .. 144 mf^2); row = 7 mf for the zenith. */
static int locate(int mf, uint64_t patch, int *row, int *j)
{
    uint64_t nsky = 144u * (uint64_t)mf * mf;
    if (patch == 0 || patch > nsky + 1)
        return LUMX_EARG;
    if (patch == nsky + 1) {
        *row = 7 * mf;
        *j = 0;
        return 0;
    }
    uint64_t k = patch - 1;
    for (int b = 0; b < 7; b++) {
        uint64_t per_row = (uint64_t)mf * tcount[b], band = per_row * mf;
        if (k < band) {
            *row = b * mf + (int)(k / per_row);
            *j = (int)(k % per_row);
            return 0;
        }
        k -= band;
    }
    return LUMX_EARG;
}

void lumx_sky_patch_dir(int mf, uint64_t patch, double d[3])
{
    int row, j;
    if (locate(mf, patch, &row, &j) < 0) {
        d[0] = d[1] = 0;
        d[2] = -1;
        return;
    }
    if (row == 7 * mf) {
        d[0] = d[1] = 0;
        d[2] = 1;
        return;
    }
    int n;
    uint64_t first;
    row_info(mf, row, &n, &first);
    double alt = (row + 0.5) * lumx_sky_alpha(mf), az = j * 2 * M_PI / n;
    d[0] = cos(alt) * sin(az);
    d[1] = cos(alt) * cos(az);
    d[2] = sin(alt);
}

double lumx_sky_patch_omega(int mf, uint64_t patch)
{
    int row, j;
    if (patch == 0 || locate(mf, patch, &row, &j) < 0)
        return 2 * M_PI;
    double a = lumx_sky_alpha(mf);
    if (row == 7 * mf)
        return 2 * M_PI * (1 - cos(a / 2));
    int n;
    uint64_t first;
    row_info(mf, row, &n, &first);
    return 2 * M_PI * (sin((row + 1) * a) - sin(row * a)) / n;
}

int lumx_sky_patch_bounds(int mf, uint64_t patch, double *alt0, double *alt1, double *az0,
                          double *az1)
{
    int row, j;
    LUMX_TRY(locate(mf, patch, &row, &j));
    double a = lumx_sky_alpha(mf);
    *alt0 = row * a;
    if (row == 7 * mf) {
        *alt1 = M_PI / 2;
        *az0 = 0;
        *az1 = 2 * M_PI;
        return 0;
    }
    *alt1 = (row + 1) * a;
    int n;
    uint64_t first;
    row_info(mf, row, &n, &first);
    double inc = 2 * M_PI / n;
    *az0 = j * inc - inc / 2;
    *az1 = j * inc + inc / 2;
    return 0;
}

/* The integral over azimuth [a0, a1] of max(0, A + B sin az + C cos az),
 * exactly: with R cos(az - phi) = B sin az + C cos az the integrand is
 * positive on the arcs |az - phi - 2 pi k| < t, t = acos(-A / R), and
 * A az + R sin(az - phi) is its antiderivative there. */
static double az_integral(double A, double B, double C, double a0, double a1)
{
    double R = sqrt(B * B + C * C);
    if (R <= fabs(A)) /* one sign over the whole circle */
        return A > 0 ? A * (a1 - a0) + (B * (cos(a0) - cos(a1)) + C * (sin(a1) - sin(a0))) : 0;
    double phi = atan2(B, C), t = acos(-A / R), sum = 0;
    double k0 = floor((a0 - phi - t) / (2 * M_PI)), k1 = ceil((a1 - phi + t) / (2 * M_PI));
    for (double k = k0; k <= k1; k++) {
        double lo = fmax(a0, phi - t + 2 * M_PI * k), hi = fmin(a1, phi + t + 2 * M_PI * k);
        if (hi > lo)
            sum += A * (hi - lo) + R * (sin(hi - phi) - sin(lo - phi));
    }
    return sum;
}

/* One patch: exact in azimuth, the midpoint rule in u = sin(altitude) (the
 * solid angle is du daz), n.w = n_z u + sqrt(1 - u^2) (n_x sin az + n_y cos az). */
static double patch_coeff(const double n[3], double alt0, double alt1, double az0, double az1,
                          int cells)
{
    double u0 = sin(alt0), u1 = sin(alt1), du = (u1 - u0) / cells, sum = 0;
    for (int i = 0; i < cells; i++) {
        double u = u0 + (i + 0.5) * du, c = sqrt(fmax(0, 1 - u * u));
        sum += az_integral(n[2] * u, n[0] * c, n[1] * c, az0, az1);
    }
    return sum * du;
}

int lumx_sky_sensor_coeffs(int mf, const double n0[3], double *out)
{
    if (mf < 1 || mf > 64)
        return lumx_fail(LUMX_EARG, "MF %d: need 1..64", mf);
    double len = sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
    if (!(len > 0) || !isfinite(len))
        return lumx_fail(LUMX_EARG, "sensor direction %g,%g,%g: not a direction", n0[0], n0[1],
                         n0[2]);
    double n[3] = {n0[0] / len, n0[1] / len, n0[2] / len};
    uint64_t np = lumx_sky_count(mf);
    int cells = mf >= 16 ? 4 : 64 / mf;
    for (uint64_t p = 1; p < np; p++) {
        double a0, a1, z0, z1;
        LUMX_TRY(lumx_sky_patch_bounds(mf, p, &a0, &a1, &z0, &z1));
        out[p] = patch_coeff(n, a0, a1, z0, z1, cells);
    }
    /* the ground: the lower hemisphere */
    out[0] = patch_coeff(n, -M_PI / 2, 0, 0, 2 * M_PI, 4096);
    return 0;
}
