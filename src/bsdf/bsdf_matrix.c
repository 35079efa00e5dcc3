/* SPDX-License-Identifier: MIT */
/*
 * T and R matrices from a Klems BSDF, as Radiance's cm_loadBTDF/cm_loadBRDF
 * build them (src/util/cmbsdf.c on top of src/common/bsdf_m.c;
 * formats/radiance.md §6.4).
 *
 * Radiance's loader takes the smallest value of each block out as a
 * Lambertian ("diffuse") part when it exceeds 0.01/pi, and the T builder
 * adds it back.  The minimum is taken over values perturbed by up to
 * +-3e-4 (a position hash), so entries just above the true minimum end up
 * at the minimum: reproducing that is what makes T agree with rmtxop to
 * float rounding instead of 3e-4.  The diffuse part goes through Radiance's
 * grey (x = y = 1/3) XYZ -> RGB conversion in single precision.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_bsdf.h"

void lumx_bsdf_mopts_init(lumx_bsdf_mopts *mo)
{
    memset(mo, 0, sizeof *mo);
    mo->kind = LUMX_BSDF_T;
    mo->band = LUMX_BSDF_VISIBLE;
    mo->normal[1] = 1;
    mo->up[2] = 1;
}

/* Radiance's xyz2rgbmat (no white balance) for its standard primaries,
 * stored as floats, and the grey Y -> RGB of ccy2rgb(c_dfcolor, Y). */
static void grey_rgb(double Y, float rgb[3])
{
    const double xr = 0.640, yr = 0.330, xg = 0.290, yg = 0.600, xb = 0.150, yb = 0.060;
    const double xw = 1. / 3., yw = 1. / 3.;
    const double CrD = (1. / yw) * (xw * (yg - yb) - yw * (xg - xb) + xg * yb - xb * yg);
    const double CgD = (1. / yw) * (xw * (yb - yr) - yw * (xb - xr) - xr * yb + xb * yr);
    const double CbD = (1. / yw) * (xw * (yr - yg) - yw * (xr - xg) + xr * yg - xg * yr);
    const float m[3][3] = {{(float)((yg - yb - xb * yg + yb * xg) / CrD),
                            (float)((xb - xg - xb * yg + xg * yb) / CrD),
                            (float)((xg * yb - xb * yg) / CrD)},
                           {(float)((yb - yr - yb * xr + yr * xb) / CgD),
                            (float)((xr - xb - xr * yb + xb * yr) / CgD),
                            (float)((xb * yr - xr * yb) / CgD)},
                           {(float)((yr - yg - yr * xg + yg * xr) / CbD),
                            (float)((xg - xr - xg * yr + xr * yg) / CbD),
                            (float)((xr * yg - xg * yr) / CbD)}};
    /* c_dfcolor: (x, y) = (1/3, 1/3) kept as floats */
    const float cx = (float)(1. / 3.), cy = (float)(1. / 3.);
    const double d = (float)(cx / cy);
    const float xyz[3] = {(float)(d * Y), (float)Y, (float)((1. / cy - d - 1.) * Y)};
    /* colortrans() in float, as the reference rmtxop was compiled: with the
     * first product fused into the first addition (fma); the plain float sum
     * differs from rmtxop's red by 2 ulps */
    for (int k = 0; k < 3; k++) {
        float v = fmaf(m[k][0], xyz[0], m[k][1] * xyz[1]) + m[k][2] * xyz[2];
        rgb[k] = v < 0 ? 0 : v; /* clipgamut: never needed for grey */
    }
}

/* subtract_min() of bsdf_m.c for a grey block: returns the diffuse part as
 * a BSDF value (0 if none) and takes it out of v. */
static double take_min(float *v, uint64_t ninc, uint64_t nout)
{
    float mn = 1e10f; /* Radiance's FHUGE */
    for (uint64_t i = 0; i < ninc; i++)
        for (uint64_t o = 0; o < nout; o++) {
            float c = v[o * ninc + i];
            double d = (double)(2 * ninc) / (i + .22545) + (double)(4 * nout) / (o + .70281);
            d -= (double)(int64_t)d;
            c = (float)(c * (1. + 6e-4 * (d - .5)));
            if (c < mn)
                mn = c;
        }
    float ymin = 0;
    ymin += mn;
    if (ymin <= .01 / M_PI)
        return 0;
    for (uint64_t k = 0; k < ninc * nout; k++)
        v[k] -= ymin;
    /* the block keeps cieY = pi ymin; the T builder uses cieY / pi */
    return M_PI * (double)ymin / M_PI;
}

static void klems_axis(lumx_axis *a, const lumx_klems_basis *kb, const lumx_bsdf_mopts *mo)
{
    lumx_axis_init(a);
    a->kind = LUMX_AXIS_KLEMS;
    static const lumx_klems std[3] = {LUMX_KLEMS_FULL, LUMX_KLEMS_HALF, LUMX_KLEMS_QUARTER};
    a->klems = LUMX_KLEMS_NONE;
    for (int i = 0; i < 3; i++) {
        const lumx_klems_basis *s = lumx_klems_std(std[i]);
        if (s->n == kb->n && !strcmp(s->name, kb->name))
            a->klems = std[i];
    }
    a->nbins = (uint64_t)kb->n;
    a->has_frame = 1;
    memcpy(a->normal, mo->normal, sizeof a->normal);
    memcpy(a->up, mo->up, sizeof a->up);
}

int lumx_bsdf_matrix_new(lumx_source **out, const lumx_bsdf *b, const lumx_bsdf_mopts *mo,
                         lumx_bsdf_minfo *info)
{
    *out = NULL;
    lumx_bsdf_minfo tmp;
    if (!info)
        info = &tmp;
    memset(info, 0, sizeof *info);
    lumx_frame fr;
    LUMX_TRY(lumx_frame_make(&fr, mo->normal, mo->up));
    if (mo->band != LUMX_BSDF_VISIBLE && mo->band != LUMX_BSDF_SOLAR)
        return lumx_fail(LUMX_EARG, "bsdf: unknown band");
    const char *band = mo->band == LUMX_BSDF_SOLAR ? "Solar" : "Visible";
    const lumx_bsdf_data *d = NULL;
    int recip = 0;
    switch (mo->kind) {
    case LUMX_BSDF_T:
        d = &b->d[mo->band][LUMX_BSDF_TRANS_FRONT];
        if (!d->present) {
            d = &b->d[mo->band][LUMX_BSDF_TRANS_BACK];
            recip = 1;
        }
        if (!d->present)
            return lumx_fail(LUMX_EFORMAT, "%s: no %s transmission block (\"Transmission Front\" "
                                           "or \"Transmission Back\")",
                             b->name, band);
        break;
    case LUMX_BSDF_R_ROOM:
        d = &b->d[mo->band][LUMX_BSDF_REFL_BACK];
        if (!d->present)
            return lumx_fail(LUMX_EFORMAT, "%s: no %s \"Reflection Back\" block (the room side)",
                             b->name, band);
        break;
    case LUMX_BSDF_R_OUT:
        d = &b->d[mo->band][LUMX_BSDF_REFL_FRONT];
        if (!d->present)
            return lumx_fail(LUMX_EFORMAT, "%s: no %s \"Reflection Front\" block (the outside)",
                             b->name, band);
        break;
    default: return lumx_fail(LUMX_EARG, "bsdf: unknown matrix kind");
    }
    info->reciprocity = recip;
    const uint64_t ni = (uint64_t)d->in.n, no = (uint64_t)d->out.n;
    const lumx_klems_basis *rb = recip ? &d->in : &d->out, *cb = recip ? &d->out : &d->in;
    const uint64_t nr = (uint64_t)rb->n, nc = (uint64_t)cb->n;
    float *v = lumx_malloc_array((size_t)(ni * no), sizeof(float));
    float *m = lumx_malloc_array((size_t)(nr * nc), 3 * sizeof(float));
    if (!v || !m) {
        free(v);
        free(m);
        return LUMX_ENOMEM;
    }
    memcpy(v, d->v, (size_t)(ni * no) * sizeof(float));
    double diff = take_min(v, ni, no);
    info->diffuse = diff;
    float drgb[3] = {0, 0, 0};
    if (diff > 0)
        grey_rgb(diff, drgb);
    for (uint64_t c = 0; c < nc; c++) {
        /* reciprocity: the incident bin of the reversed light is the block's
         * outgoing bin turned by 180 degrees, and vice versa */
        uint64_t ro = recip ? (uint64_t)lumx_klems_rotate180(&d->out, (int)c) : 0;
        double dom = recip ? lumx_klems_lambda(&d->out, (int)ro) : lumx_klems_lambda(cb, (int)c);
        for (uint64_t r = 0; r < nr; r++) {
            float f = recip ? v[ro * ni + (uint64_t)lumx_klems_rotate180(&d->in, (int)r)]
                            : v[r * ni + c];
            float *o = &m[(r * nc + c) * 3];
            if (f <= 0 || dom <= 0) {
                info->nneg += f < -1e-6f;
                f = 0;
            }
            for (int k = 0; k < 3; k++) {
                float x = f + drgb[k];
                o[k] = (float)(x * dom);
            }
        }
    }
    free(v);
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = nr;
    h.ncols = nc;
    h.ncomp = 3;
    h.dtype = LUMX_F32;
    h.units = LUMX_UNITS_COEFF;
    h.comps = LUMX_COMPS_RGB;
    klems_axis(&h.rows, rb, mo);
    klems_axis(&h.cols, cb, mo);
    static const char *const kinds[3] = {"transmission", "reflection room side",
                                         "reflection outside"};
    char meta[128];
    snprintf(meta, sizeof meta, "%s %s%s", kinds[mo->kind], band, recip ? " (reciprocity)" : "");
    int rc = lumx_meta_set(&h.meta, "meta.bsdf", meta);
    if (rc == 0 && b->material[0])
        rc = lumx_meta_set(&h.meta, "meta.material", b->material);
    lumx_header_default_tiles(&h, 0);
    if (rc == 0)
        rc = lumx_header_check(&h);
    if (rc == 0)
        rc = lumx_mem_source_new(out, &h, m, 1, b->name);
    else
        free(m);
    lumx_header_free(&h);
    return rc;
}
