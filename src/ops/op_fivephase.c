/* SPDX-License-Identifier: MIT */
/*
 * The five-phase product (Subramaniam's method, after the three-phase one):
 *
 *     I = V.T.D.S - V_d.T.D_d.S_d + C_ds.S_sun
 *
 * the three-phase result less its direct sun, smeared over sky patches and
 * Klems bins, plus the direct sun at sun resolution.  Class: streaming, as
 * its parts: two matmul sources (chunked, within the budget, night columns
 * and zero tiles skipped), the sparse sun product (or a matmul when S_sun
 * is not a sun matrix), combined element by element by arith in float64,
 * one rounding to the output type (C_ds.S_sun is negated first, which is
 * exact, so that one subtraction does it all).  T, the operand both
 * products share, is read once and held in memory for both.
 */
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"

typedef struct five {
    lumx_source base;
    lumx_source *sum;
    void *t; /* T's elements, shared by the two products */
} five;

static int five_next(lumx_source *s, const lumx_chunk **out)
{
    five *f = (five *)s;
    int rc = lumx_source_next(f->sum, out);
    if (rc == 0)
        s->hdr.nrows = f->sum->hdr.nrows;
    return rc;
}

static void five_destroy(lumx_source *s)
{
    five *f = (five *)s;
    lumx_source_free(f->sum);
    free(f->t);
    lumx_source_base_free(s);
    free(f);
}

static const lumx_source_ops five_ops = {"five-phase", five_next, NULL, five_destroy};

/* The columns of b are the time steps of a's columns. */
static int same_steps(const lumx_source *a, const lumx_source *b)
{
    const lumx_header *ha = &a->hdr, *hb = &b->hdr;
    if (ha->ncols != hb->ncols)
        return lumx_fail(LUMX_EDIM, "five-phase: %s has %llu time steps, %s %llu", a->name,
                         (unsigned long long)ha->ncols, b->name, (unsigned long long)hb->ncols);
    if (ha->cols.kind != LUMX_AXIS_TIME || hb->cols.kind != LUMX_AXIS_TIME)
        return 0; /* nothing to compare but the count */
    for (uint64_t c = 0; c < ha->ncols; c++) {
        double ta = lumx_axis_time(&ha->cols, c), tb = lumx_axis_time(&hb->cols, c);
        if (!(fabs(ta - tb) < 0.5))
            return lumx_fail(LUMX_EDIM, "five-phase: column %llu is minute %g of the year in %s, "
                                        "%g in %s: not the same time steps",
                             (unsigned long long)c, ta, a->name, tb, b->name);
    }
    return 0;
}

/* The rows of b are the sensors or pixels of a's rows. */
static int same_rows(const lumx_source *a, const lumx_source *b)
{
    if (a->hdr.nrows != b->hdr.nrows)
        return lumx_fail(LUMX_EDIM, "five-phase: %s has %llu rows, %s %llu", a->name,
                         (unsigned long long)a->hdr.nrows, b->name,
                         (unsigned long long)b->hdr.nrows);
    int rc = lumx_axis_chain(&a->hdr.rows, a->hdr.nrows, &b->hdr.rows, b->hdr.nrows);
    return rc < 0 ? lumx_fail_prefix(rc, "five-phase: the rows of %s and %s", a->name, b->name)
                  : 0;
}

lumx_units lumx_timestep_units(const lumx_header *rows, lumx_units sky)
{
    lumx_axis_kind k = rows->rows.kind;
    if (sky != LUMX_UNITS_RADIANCE || (k != LUMX_AXIS_SENSOR && k != LUMX_AXIS_PIXEL))
        return LUMX_UNITS_UNKNOWN;
    return k == LUMX_AXIS_SENSOR ? LUMX_UNITS_IRRADIANCE : LUMX_UNITS_RADIANCE;
}

int lumx_fivephase_new(lumx_source **out, lumx_source **in, const lumx_matmul_opts *mo,
                       const lumx_opts *o)
{
    *out = NULL;
    enum { V, T, D, S, VD, DD, SD, CDS, SSUN, N5 };
    lumx_source *op[N5];
    for (int i = 0; i < N5; i++)
        op[i] = in[i];
    lumx_source *p[3] = {NULL, NULL, NULL}, *neg = NULL, *sum = NULL;
    void *t = NULL;
    five *f = NULL;
    int rc = same_rows(op[V], op[VD]);
    if (rc == 0)
        rc = same_rows(op[V], op[CDS]);
    if (rc == 0)
        rc = same_steps(op[S], op[SD]);
    if (rc == 0)
        rc = same_steps(op[S], op[SSUN]);
    /* T once, as two borrowing views of one copy */
    lumx_header th;
    lumx_header_init(&th);
    lumx_source *ta = NULL, *tb = NULL;
    if (rc == 0)
        rc = lumx_source_slurp(op[T], op[T]->hdr.dtype, o, &t);
    if (rc == 0)
        rc = lumx_header_copy(&th, &op[T]->hdr);
    if (rc == 0)
        rc = lumx_mem_source_new(&ta, &th, t, 0, op[T]->name);
    if (rc == 0)
        rc = lumx_mem_source_new(&tb, &th, t, 0, op[T]->name);
    lumx_header_free(&th);
    lumx_source_free(op[T]);
    op[T] = NULL;
    if (rc < 0) {
        lumx_source_free(ta);
        lumx_source_free(tb);
        for (int i = 0; i < N5; i++)
            lumx_source_free(op[i]);
        free(t);
        return rc;
    }
    /* the products take their operands, also when they fail; the units
     * rule reads the headers before */
    lumx_units u1 = lumx_timestep_units(&op[V]->hdr, op[S]->hdr.units),
               u2 = lumx_timestep_units(&op[VD]->hdr, op[SD]->hdr.units);
    int rc1 = lumx_matmul_new(&p[0], (lumx_source *[]){op[V], ta, op[D], op[S]}, 4, mo, o);
    int rc2 = lumx_matmul_new(&p[1], (lumx_source *[]){op[VD], tb, op[DD], op[SD]}, 4, mo, o);
    int rc3 = op[SSUN]->hdr.rows.kind == LUMX_AXIS_SUN
                  ? lumx_sun_product_new(&p[2], op[CDS], op[SSUN], o)
                  : lumx_matmul_new(&p[2], (lumx_source *[]){op[CDS], op[SSUN]}, 2, mo, o);
    rc = rc1 < 0 ? rc1 : rc2 < 0 ? rc2 : rc3;
    if (rc == 0 && u1)
        rc = lumx_source_set_units(p[0], u1);
    if (rc == 0 && u2)
        rc = lumx_source_set_units(p[1], u2);
    /* -C_ds.S_sun (exact), then one subtraction; arith takes its inputs */
    const double minus = -1;
    if (rc == 0 && (rc = lumx_arith_new(&neg, LUMX_SCALE, &p[2], 1, &minus, 1, o)) < 0)
        p[2] = NULL;
    if (rc == 0) {
        rc = lumx_arith_new(&sum, LUMX_SUB, (lumx_source *[]){p[0], p[1], neg}, 3, NULL, 0, o);
        p[0] = p[1] = p[2] = NULL;
    }
    if (rc == 0 && !(f = lumx_calloc(1, sizeof *f)))
        rc = LUMX_ENOMEM;
    if (rc == 0 && (rc = lumx_source_base_init(&f->base, &five_ops, "five-phase")) == 0)
        rc = lumx_header_copy(&f->base.hdr, &sum->hdr);
    if (rc < 0) {
        if (f)
            lumx_source_base_free(&f->base);
        free(f);
        lumx_source_free(sum);
        for (int i = 0; i < 3; i++)
            lumx_source_free(p[i]);
        free(t);
        return rc;
    }
    f->sum = sum;
    f->t = t;
    *out = &f->base;
    return 0;
}
