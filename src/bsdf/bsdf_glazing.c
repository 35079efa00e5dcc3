/* SPDX-License-Identifier: MIT */
/*
 * A plain specular glazing layer: one uncoated pane.
 *
 * Model: at each face the Fresnel reflectance for s and p polarisation,
 *   r_s = ((cos t - n cos t') / (cos t + n cos t'))^2,
 *   r_p = ((n cos t - cos t') / (n cos t + cos t'))^2,   sin t' = sin t / n;
 * inside, the internal transmittance a(t) = a0^(1 / cos t') of the slanted
 * path; with the reflections between the faces summed,
 *   T = (1 - r)^2 a / (1 - r^2 a^2),   R = r + (1 - r)^2 r a^2 / (1 - r^2 a^2),
 * averaged over the two polarisations.  a0 is chosen so that T(0) = tvis.
 * On a Klems basis the pane keeps directions (bin i -> bin i, in the
 * propagation convention of transmission and in Radiance's convention for
 * reflection), and the bin value is the average of T (R) over the bin's
 * projected solid angle (16-point Gauss-Legendre in t).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_bsdf.h"

static double tau0(double r0, double a) { return (1 - r0) * (1 - r0) * a / (1 - r0 * r0 * a * a); }

int lumx_glazing_init(lumx_glazing *g, double tvis, double n)
{
    if (!(n >= 1.0 && n <= 4.0))
        return lumx_fail(LUMX_EARG, "glazing: refractive index %g outside 1..4", n);
    double r0 = (n - 1) / (n + 1);
    r0 *= r0;
    double top = tau0(r0, 1.0); /* = 2n / (n^2 + 1) */
    if (!(tvis > 0) || tvis > top + 1e-12)
        return lumx_fail(LUMX_EARG,
                         "glazing: a transmittance of %g is outside (0, %.4f], the most a "
                         "lossless pane of index %g transmits",
                         tvis, top, n);
    /* tau0(a) = tvis:  tvis r0^2 a^2 + (1 - r0)^2 a - tvis = 0 */
    double a;
    if (r0 == 0) {
        a = tvis;
    } else {
        double A = tvis * r0 * r0, B = (1 - r0) * (1 - r0);
        a = 2 * tvis / (B + sqrt(B * B + 4 * A * tvis));
    }
    g->tvis = tvis;
    g->n = n;
    g->a0 = a > 1 ? 1 : a;
    return 0;
}

void lumx_glazing_at(const lumx_glazing *g, double theta, double *tau, double *rho)
{
    double c = cos(theta), s = sin(theta), n = g->n;
    if (c <= 0) { /* grazing: everything is reflected */
        *tau = 0;
        *rho = 1;
        return;
    }
    double st = s / n, ct = sqrt(1 - st * st);
    double rs = (c - n * ct) / (c + n * ct), rp = (n * c - ct) / (n * c + ct);
    double a = pow(g->a0, 1 / ct);
    double r[2] = {rs * rs, rp * rp}, T = 0, R = 0;
    for (int k = 0; k < 2; k++) {
        double den = 1 - r[k] * r[k] * a * a;
        if (!(den > 1e-300)) { /* a perfect mirror (grazing incidence) */
            R += 1;
            continue;
        }
        T += (1 - r[k]) * (1 - r[k]) * a / den;
        R += r[k] + (1 - r[k]) * (1 - r[k]) * r[k] * a * a / den;
    }
    *tau = T / 2;
    *rho = R / 2;
}

/* 16-point Gauss-Legendre on [-1, 1]. */
static const double gl_x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                               0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                               0.9445750230732326, 0.9894009349916499};
static const double gl_w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                               0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                               0.0622535239386479, 0.0271524594117541};

/* Mean of tau and rho over a band t0..t1, weighted by cos t dw: Gauss-Legendre
 * in t (tau is smooth in t up to grazing, not in sin^2 t). */
static void band_mean(const lumx_glazing *g, double t0, double t1, double *tm, double *rm)
{
    double h = (t1 - t0) / 2, mid = (t0 + t1) / 2, st = 0, sr = 0, sw = 0;
    for (int i = 0; i < 8; i++)
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double t = mid + sgn * h * gl_x[i], tau, rho, w = gl_w[i] * cos(t) * sin(t);
            lumx_glazing_at(g, t, &tau, &rho);
            st += w * tau;
            sr += w * rho;
            sw += w;
        }
    *tm = st / sw;
    *rm = sr / sw;
}

int lumx_glazing_bsdf(lumx_bsdf **out, const lumx_glazing *g, lumx_klems basis)
{
    *out = NULL;
    const lumx_klems_basis *kb = lumx_klems_std(basis);
    if (!kb)
        return lumx_fail(LUMX_EARG, "glazing: not a standard Klems basis");
    lumx_bsdf *b = lumx_calloc(1, sizeof *b);
    if (!b)
        return LUMX_ENOMEM;
    snprintf(b->name, sizeof b->name, "glazing");
    snprintf(b->material, sizeof b->material, "clear glazing, Tvis %.4g, n %.4g", g->tvis, g->n);
    b->nlayers = b->layer = 1;
    size_t n = (size_t)kb->n;
    double *tm = lumx_malloc_array(n, sizeof(double)), *rm = lumx_malloc_array(n, sizeof(double));
    int rc = tm && rm ? 0 : LUMX_ENOMEM;
    for (int band = 0; rc == 0 && band < kb->nbands; band++) {
        double t, r;
        band_mean(g, kb->theta[band], kb->theta[band + 1], &t, &r);
        for (int j = 0; j < kb->nphi[band]; j++) {
            tm[kb->first[band] + j] = t;
            rm[kb->first[band] + j] = r;
        }
    }
    for (int k = 0; rc == 0 && k < 4; k++) {
        lumx_bsdf_data *d = &b->d[LUMX_BSDF_VISIBLE][k];
        d->present = 1;
        d->in = d->out = *kb;
        d->v = lumx_calloc(n * n, sizeof(float));
        if (!d->v) {
            rc = LUMX_ENOMEM;
            break;
        }
        const double *src = k < 2 ? tm : rm;
        for (size_t i = 0; i < n; i++)
            d->v[i * n + i] = (float)(src[i] / lumx_klems_lambda(kb, (int)i));
    }
    free(tm);
    free(rm);
    if (rc < 0) {
        lumx_bsdf_free(b);
        return rc;
    }
    *out = b;
    return 0;
}
