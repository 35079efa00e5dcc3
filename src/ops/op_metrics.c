/* SPDX-License-Identifier: MIT */
/*
 * Annual daylight metrics per sensor and over the grid: DA, cDA (Rogers),
 * UDI bands (Nabil & Mardaljevic, 100-3000 lux with the 300 lux split),
 * sDA300/50% and ASE1000,250 (IES LM-83), over occupied steps.
 * Class: reduction, one pass over row blocks; memory: a row block of each
 * input, one row of results per sensor and one grid mean per step.
 */
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

void lumx_metrics_opts_init(lumx_metrics_opts *mo)
{
    memset(mo, 0, sizeof *mo);
    mo->da = 300;
    mo->udi_lo = 100;
    mo->udi_hi = 3000;
    mo->udi_split = 300;
    mo->sda_frac = 0.5;
    mo->ase_lux = 1000;
    mo->ase_hours = 250;
    mo->occ_h0 = 8;
    mo->occ_h1 = 18;
    mo->keep_row = -1;
}

void lumx_metrics_free(lumx_metrics *m)
{
    free(m->row);
    free(m->grid_mean);
    free(m->kept);
    memset(m, 0, sizeof *m);
}

/* Illuminance of element e of a row block: lux, from 1 component or RGB. */
static inline double lux_of(const lumx_rowblock *b, size_t e)
{
    if (b->ncomp == 1)
        return b->dtype == LUMX_F32 ? (double)((const float *)b->data)[e]
                                    : ((const double *)b->data)[e];
    double r, g, bl;
    if (b->dtype == LUMX_F32) {
        const float *p = (const float *)b->data + e * b->ncomp;
        r = p[0], g = p[1], bl = p[2];
    } else {
        const double *p = (const double *)b->data + e * b->ncomp;
        r = p[0], g = p[1], bl = p[2];
    }
    return LUMX_WHTEFFICACY * (LUMX_CIE_RF * r + LUMX_CIE_GF * g + LUMX_CIE_BF * bl);
}

static int check_input(const lumx_source *s, const char *what)
{
    const lumx_header *h = &s->hdr;
    if (h->ncomp != 1 && h->ncomp != 3)
        return lumx_fail(LUMX_EDIM, "%s: %s has %u components (1: lux, or 3: RGB irradiance)",
                         s->name, what, h->ncomp);
    if (h->units == LUMX_UNITS_RADIANCE || h->units == LUMX_UNITS_LUMINANCE)
        return lumx_fail(LUMX_EDIM, "%s: %s is %s (an image?), not illuminance or irradiance",
                         s->name, what, lumx_units_name(h->units));
    if (h->ncomp == 1 && h->units != LUMX_UNITS_ILLUMINANCE && h->units != LUMX_UNITS_UNKNOWN)
        return lumx_fail(LUMX_EDIM, "%s: %s is in %s, not lux", s->name, what,
                         lumx_units_name(h->units));
    return 0;
}

int lumx_metrics_compute(lumx_source *ill, lumx_source *direct, const lumx_metrics_opts *mo,
                         const lumx_opts *o, lumx_metrics *out)
{
    memset(out, 0, sizeof *out);
    const lumx_header *h = &ill->hdr;
    LUMX_TRY(check_input(ill, "the illuminance"));
    if (direct) {
        LUMX_TRY(check_input(direct, "the direct illuminance"));
        if (direct->hdr.ncols != h->ncols ||
            (direct->hdr.nrows != h->nrows && h->nrows != LUMX_UNKNOWN))
            return lumx_fail(LUMX_EDIM, "%s: %llu x %llu, the illuminance is %llu x %llu",
                             direct->name, (unsigned long long)direct->hdr.nrows,
                             (unsigned long long)direct->hdr.ncols, (unsigned long long)h->nrows,
                             (unsigned long long)h->ncols);
    }
    /* the time of each step: the time axis, or an hourly typical year */
    const lumx_axis *ax = &h->cols;
    lumx_axis hourly;
    lumx_axis_init(&hourly);
    if (ax->kind != LUMX_AXIS_TIME) {
        if (h->ncols != 8760)
            return lumx_fail(LUMX_EARG, "%s: the columns have no time axis (and are not an "
                                        "hourly year of 8760): which steps are occupied is "
                                        "unknown",
                             ill->name);
        hourly.kind = LUMX_AXIS_TIME;
        hourly.nfull = 8760;
        hourly.start = 30;
        hourly.step = 60;
        ax = &hourly;
    }
    uint64_t N = h->ncols;
    LUMX_TRY(lumx_budget_check(N * 9, o, ill->name, "the per-step tables"));
    uint8_t *occ = lumx_calloc(N ? N : 1, 1);
    out->grid_mean = lumx_calloc(N ? N : 1, sizeof *out->grid_mean);
    double *wsum_col = lumx_calloc(N ? N : 1, sizeof(double));
    if (mo->keep_row >= 0)
        out->kept = lumx_calloc(N ? N : 1, sizeof *out->kept);
    int rc = occ && out->grid_mean && wsum_col && (mo->keep_row < 0 || out->kept) ? 0
                                                                                 : LUMX_ENOMEM;
    uint64_t nocc = 0;
    for (uint64_t c = 0; rc == 0 && c < N; c++) {
        double t = lumx_axis_time(ax, c);
        int mo_, d;
        double hr;
        lumx_time_split(t, ax->year, &mo_, &d, &hr);
        occ[c] = hr >= mo->occ_h0 && hr < mo->occ_h1 && (!mo->occ || mo->occ[c]);
        nocc += occ[c];
    }
    /* occupied steps of the axis that the input does not hold (a daylight-
     * only sky drops the dark ones): 0 lux unless told to leave them out */
    uint64_t absent = 0;
    if (rc == 0 && ax->sel && !mo->skip_absent) {
        size_t r = 0;
        for (uint64_t k = 0; k < ax->nfull; k++) {
            while (r < ax->nsel && k >= ax->sel[r].first + ax->sel[r].count)
                r++;
            if (r < ax->nsel && k >= ax->sel[r].first)
                continue; /* present */
            double t = ax->times ? ax->times[k] : ax->start + (double)k * ax->step;
            int mo_, d;
            double hr;
            lumx_time_split(t, ax->year, &mo_, &d, &hr);
            absent += hr >= mo->occ_h0 && hr < mo->occ_h1;
        }
    }
    out->step_hours = ax->times ? 1.0 : ax->step / 60.0;
    out->nsteps = N;
    out->absent = absent;
    nocc += absent;
    out->occupied = nocc;
    if (rc == 0 && nocc == 0)
        rc = lumx_fail(LUMX_EARG, "%s: no occupied time step (occupancy %g-%g h)", ill->name,
                       mo->occ_h0, mo->occ_h1);
    lumx_rowblocks *it = NULL, *dit = NULL;
    if (rc == 0)
        rc = lumx_rowblocks_new(&it, ill, o);
    if (rc == 0 && direct)
        rc = lumx_rowblocks_new(&dit, direct, o);
    size_t cap = 0;
    double wtot = 0, w_sda = 0, w_ase = 0, sum_da = 0;
    const lumx_rowblock *b, *db = NULL;
    uint64_t doff = 0;
    while (rc == 0 && (rc = lumx_rowblocks_next(it, &b)) > 0) {
        rc = 0;
        if (out->nsensors + b->nrows > cap) {
            cap = LUMX_MAX(cap * 2, out->nsensors + b->nrows);
            lumx_metrics_row *nr = lumx_realloc(out->row, cap * sizeof *nr);
            if (!nr) {
                rc = LUMX_ENOMEM;
                break;
            }
            out->row = nr;
        }
        for (uint32_t q = 0; q < b->nrows && rc == 0; q++) {
            uint64_t s = out->nsensors++;
            lumx_metrics_row *r = &out->row[s];
            memset(r, 0, sizeof *r);
            double w = mo->weights ? mo->weights[s] : 1;
            for (uint64_t c = 0; c < N; c++) {
                double e = lux_of(b, (size_t)(q * N + c));
                if (!isfinite(e)) {
                    rc = lumx_fail(LUMX_ERANGE, "%s: non-finite illuminance at row %llu column %llu",
                                   ill->name, (unsigned long long)s, (unsigned long long)c);
                    break;
                }
                out->grid_mean[c] += w * e;
                wsum_col[c] += w;
                if ((int64_t)s == mo->keep_row)
                    out->kept[c] = e;
                if (!occ[c])
                    continue;
                int over = mo->strict ? e > mo->da : e >= mo->da;
                r->da += over;
                r->cda += over ? 1 : e / mo->da;
                r->mean += e;
                /* UDI: fell short < lo <= useful <= hi < exceeded */
                if (e < mo->udi_lo)
                    r->udi_below++;
                else if (e > mo->udi_hi)
                    r->udi_above++;
                else if (e < mo->udi_split)
                    r->udi_s++;
                else
                    r->udi_a++;
            }
            if (rc < 0)
                break;
            if (dit) {
                if (!db || doff == db->nrows) {
                    int dr = lumx_rowblocks_next(dit, &db);
                    if (dr <= 0) {
                        rc = dr < 0 ? dr : lumx_fail(LUMX_EDIM, "%s: fewer rows than %s",
                                                     direct->name, ill->name);
                        break;
                    }
                    doff = 0;
                }
                for (uint64_t c = 0; c < N; c++)
                    if (occ[c]) {
                        double e = lux_of(db, (size_t)(doff * N + c));
                        r->ase_steps += mo->strict ? e > mo->ase_lux : e >= mo->ase_lux;
                    }
                doff++;
            }
            r->udi_below += (double)absent; /* 0 lux falls short */
            double inv = 1.0 / (double)nocc;
            r->da *= inv;
            r->cda *= inv;
            r->mean *= inv;
            r->udi_below *= inv;
            r->udi_s *= inv;
            r->udi_a *= inv;
            r->udi_above *= inv;
            wtot += w;
            sum_da += w * r->da;
            if (r->da >= mo->sda_frac)
                w_sda += w;
            /* LM-83: "more than 250 hours" */
            if (dit && r->ase_steps * out->step_hours > mo->ase_hours)
                w_ase += w;
        }
    }
    lumx_rowblocks_free(it);
    lumx_rowblocks_free(dit);
    for (uint64_t c = 0; rc == 0 && c < N; c++)
        out->grid_mean[c] = wsum_col[c] > 0 ? out->grid_mean[c] / wsum_col[c] : 0;
    if (rc == 0 && mo->keep_row >= 0 && (uint64_t)mo->keep_row >= out->nsensors)
        rc = lumx_fail(LUMX_EARG, "%s: no sensor %lld: the rows are sensors 0 to %llu", ill->name,
                       (long long)mo->keep_row, (unsigned long long)out->nsensors - 1);
    free(occ);
    free(wsum_col);
    if (rc < 0) {
        lumx_metrics_free(out);
        return rc;
    }
    out->sda = wtot > 0 ? w_sda / wtot : 0;
    out->ase = dit || direct ? (wtot > 0 ? w_ase / wtot : 0) : NAN;
    out->mean_da = wtot > 0 ? sum_da / wtot : 0;
    return 0;
}
