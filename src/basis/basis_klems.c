/* SPDX-License-Identifier: MIT */
/* Klems angular bases and the window frame (formats/radiance.md §5). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_basis.h"

#define DEG (M_PI / 180)

static lumx_klems_basis std_basis[3];
static int std_ready;

static void init_std(void)
{
    static const double tf[] = {0, 5, 15, 25, 35, 45, 55, 65, 75, 90};
    static const int pf[] = {1, 8, 16, 20, 24, 24, 24, 16, 12};
    static const double th[] = {0, 6.5, 19.5, 32.5, 45.5, 58.5, 71.5, 90};
    static const int ph[] = {1, 8, 12, 16, 20, 12, 8};
    static const double tq[] = {0, 9, 27, 45, 63, 90};
    static const int pq[] = {1, 8, 12, 12, 8};
    /* static tables, valid by construction (test_basis checks them) */
    int rc = lumx_klems_make(&std_basis[0], 9, tf, pf, "LBNL/Klems Full");
    rc |= lumx_klems_make(&std_basis[1], 7, th, ph, "LBNL/Klems Half");
    rc |= lumx_klems_make(&std_basis[2], 5, tq, pq, "LBNL/Klems Quarter");
    if (rc)
        abort();
}

const lumx_klems_basis *lumx_klems_std(lumx_klems k)
{
    /* Initialised once; the tables are identical whichever thread builds
     * them, so a race only writes the same bytes twice. */
    if (!__atomic_load_n(&std_ready, __ATOMIC_ACQUIRE)) {
        init_std();
        __atomic_store_n(&std_ready, 1, __ATOMIC_RELEASE);
    }
    switch (k) {
    case LUMX_KLEMS_FULL: return &std_basis[0];
    case LUMX_KLEMS_HALF: return &std_basis[1];
    case LUMX_KLEMS_QUARTER: return &std_basis[2];
    default: return NULL;
    }
}

int lumx_klems_make(lumx_klems_basis *b, int nbands, const double *theta_deg, const int *nphi,
                    const char *name)
{
    if (nbands < 1 || nbands > LUMX_KLEMS_MAX_BANDS)
        return lumx_fail(LUMX_EFORMAT, "Klems basis with %d bands (1..%d)", nbands,
                         LUMX_KLEMS_MAX_BANDS);
    if (theta_deg[0] != 0 || fabs(theta_deg[nbands] - 90) > 1e-6)
        return lumx_fail(LUMX_EFORMAT, "Klems basis: theta must run from 0 to 90 degrees");
    memset(b, 0, sizeof *b);
    b->nbands = nbands;
    int n = 0;
    for (int i = 0; i < nbands; i++) {
        if (!(theta_deg[i + 1] > theta_deg[i]))
            return lumx_fail(LUMX_EFORMAT, "Klems basis: band %d: theta does not increase", i);
        if (nphi[i] < 1 || nphi[i] > 10000)
            return lumx_fail(LUMX_EFORMAT, "Klems basis: band %d has %d azimuths", i, nphi[i]);
        b->theta[i] = theta_deg[i] * DEG;
        b->nphi[i] = nphi[i];
        b->first[i] = n;
        n += nphi[i];
    }
    b->theta[nbands] = M_PI / 2;
    b->n = n;
    snprintf(b->name, sizeof b->name, "%s", name ? name : "custom");
    return 0;
}

static int band_of(const lumx_klems_basis *b, int bin)
{
    int band = 0;
    while (band + 1 < b->nbands && b->first[band + 1] <= bin)
        band++;
    return band;
}

int lumx_klems_bin(const lumx_klems_basis *b, double theta, double phi)
{
    if (!(theta >= 0) || theta > M_PI / 2 + 1e-12)
        return -1;
    int band = b->nbands - 1;
    for (int i = 1; i < b->nbands; i++)
        if (theta < b->theta[i]) {
            band = i - 1;
            break;
        }
    int n = b->nphi[band];
    double w = 2 * M_PI / n;
    double p = fmod(phi, 2 * M_PI);
    if (p < 0)
        p += 2 * M_PI;
    int j = (int)floor((p + w / 2) / w);
    if (j >= n)
        j -= n;
    return b->first[band] + j;
}

void lumx_klems_bin_range(const lumx_klems_basis *b, int bin, double *t0, double *t1,
                          double *phi_c, double *phi_w)
{
    int band = band_of(b, bin);
    int n = b->nphi[band];
    *t0 = b->theta[band];
    *t1 = b->theta[band + 1];
    *phi_w = 2 * M_PI / n;
    *phi_c = (bin - b->first[band]) * *phi_w;
}

double lumx_klems_lambda(const lumx_klems_basis *b, int bin)
{
    int band = band_of(b, bin);
    double c0 = cos(b->theta[band]), c1 = cos(b->theta[band + 1]);
    return M_PI * (c0 * c0 - c1 * c1) / b->nphi[band];
}

int lumx_klems_rotate180(const lumx_klems_basis *b, int bin)
{
    int band = band_of(b, bin);
    int n = b->nphi[band], j = bin - b->first[band];
    return b->first[band] + (j + n / 2) % n;
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= l;
    return l;
}

int lumx_frame_make(lumx_frame *f, const double normal[3], const double up[3])
{
    double z[3] = {normal[0], normal[1], normal[2]}, x[3];
    if (!(norm(z) > 0))
        return lumx_fail(LUMX_EARG, "window frame: zero normal");
    cross(up, z, x);
    double lx = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    double lu = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    if (!(lx > 1e-6 * lu))
        return lumx_fail(LUMX_EARG, "window frame: up %g,%g,%g is parallel to the normal",
                         up[0], up[1], up[2]);
    norm(x);
    memcpy(f->x, x, sizeof x);
    memcpy(f->z, z, sizeof z);
    cross(z, x, f->y);
    return 0;
}

void lumx_frame_default_up(const double n[3], double up[3])
{
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    up[0] = up[1] = up[2] = 0;
    if (l > 0 && fabs(n[2] / l) >= 0.7)
        up[1] = 1;
    else
        up[2] = 1;
}

int lumx_klems_bin_of_dir(const lumx_klems_basis *b, const lumx_frame *f, const double d[3])
{
    double x = d[0] * f->x[0] + d[1] * f->x[1] + d[2] * f->x[2];
    double y = d[0] * f->y[0] + d[1] * f->y[1] + d[2] * f->y[2];
    double z = d[0] * f->z[0] + d[1] * f->z[1] + d[2] * f->z[2];
    if (!(z > 0))
        return -1;
    double theta = atan2(sqrt(x * x + y * y), z);
    return lumx_klems_bin(b, theta, atan2(y, x));
}

static void to_world(const lumx_frame *f, double st, double ct, double phi, double d[3])
{
    double cp = cos(phi), sp = sin(phi);
    for (int i = 0; i < 3; i++)
        d[i] = st * cp * f->x[i] + st * sp * f->y[i] + ct * f->z[i];
}

void lumx_klems_sample(const lumx_klems_basis *b, const lumx_frame *f, int bin, double u1,
                       double u2, double d[3])
{
    double t0, t1, pc, pw;
    lumx_klems_bin_range(b, bin, &t0, &t1, &pc, &pw);
    double c0 = cos(t0), c1 = cos(t1);
    double c2 = c0 * c0 - u1 * (c0 * c0 - c1 * c1);
    double ct = sqrt(fmax(0, c2)), st = sqrt(fmax(0, 1 - c2));
    double phi = pw >= 2 * M_PI - 1e-12 ? 2 * M_PI * u2 : pc + (u2 - 0.5) * pw;
    to_world(f, st, ct, phi, d);
}

void lumx_klems_center(const lumx_klems_basis *b, const lumx_frame *f, int bin, double d[3])
{
    double t0, t1, pc, pw;
    lumx_klems_bin_range(b, bin, &t0, &t1, &pc, &pw);
    double t = t0 == 0 ? 0 : (t0 + t1) / 2;
    to_world(f, sin(t), cos(t), pc, d);
}
