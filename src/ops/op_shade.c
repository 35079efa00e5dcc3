/* SPDX-License-Identifier: MIT */
/*
 * Scheduled shades: I[:, t] = sum_b V_b . T_{b, state(b,t)} . D_b . S[:, t].
 * Class: global, one pass over S in its own tile order (a pipe will do).
 *
 * Per band and state a left factor L_bk is formed in memory: V_b.T_k.D_b
 * when V_b has no more rows than the band's Klems basis (sensors: the band
 * is "absorbed" into one shared sum A, V rows x N), else T_k.D_b (image V:
 * the band keeps a Klems x N matrix M_b and V_b . M_b streams at the end).
 * Each tile of S is split by the schedule: for each band and state, the
 * tile's non-zero columns in that state are gathered and L_bk times them is
 * added into those columns of the band's target.  So the work is that of one
 * right product per step, never one per state, and night columns cost
 * nothing.  Numerics those of lumx_matmul, through the same kernel
 * (kern.h: float32 GEMM for calls whose factors are non-negative, in pieces
 * summed in float64; float64 calls otherwise, or throughout in exact mode);
 * one rounding at the end.  Threads take fixed groups of target rows, so the bytes do not
 * depend on --threads.  Memory: the L_bk, A and the M_b in float64 (145 x
 * 8760 x 3 x 8 = 30 MB a band), and one tile of S per thread.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "../kern/kern.h"
#include "lumx/lumx_ops.h"

#define TASK_ROWS 32u /* target rows per task */

/* A matrix held in memory (interleaved components, as sources yield). */
typedef struct held {
    lumx_header h;
    void *d;
    char *name;
} held;

static void held_free(held *x)
{
    lumx_header_free(&x->h);
    free(x->d);
    free(x->name);
    memset(x, 0, sizeof *x);
}

static int hold(held *x, lumx_source *s, lumx_dtype t, const lumx_opts *o)
{
    memset(x, 0, sizeof *x);
    int rc = lumx_source_slurp(s, t, o, &x->d);
    if (rc == 0)
        rc = lumx_header_copy(&x->h, &s->hdr);
    if (rc == 0 && !(x->name = lumx_strdup(s->name)))
        rc = LUMX_ENOMEM;
    if (rc == 0) {
        x->h.dtype = t;
        lumx_header_default_tiles(&x->h, 0);
    }
    lumx_source_free(s);
    if (rc < 0)
        held_free(x);
    return rc;
}

static int view(lumx_source **out, const held *x)
{
    size_t e = lumx_dtype_size(x->h.dtype), n = (size_t)(x->h.nrows * x->h.ncols * x->h.ncomp);
    void *c = lumx_malloc_array(n + 1, e);
    if (!c)
        return LUMX_ENOMEM;
    memcpy(c, x->d, n * e);
    return lumx_mem_source_new(out, &x->h, c, 1, x->name);
}

/* The units of a product: coefficient matrices carry those of what they multiply. */
static lumx_units product_units(lumx_units a, lumx_units b)
{
    if (a == LUMX_UNITS_COEFF)
        return b;
    if (b == LUMX_UNITS_COEFF)
        return a;
    return LUMX_UNITS_UNKNOWN;
}

/* A left factor, planar: component k is rows x cols at d + k*rows*cols. */
typedef struct lfac {
    uint64_t rows, cols;
    uint32_t ncomp;
    int nonneg;
    void *d; /* compute type */
} lfac;

typedef struct band {
    size_t nstates;
    lfac *L;        /* per state */
    int absorbed;   /* L = V.T.D, target A; else L = T.D, target M */
    double *M;      /* planar rows x N x nc (not absorbed) */
    uint64_t mrows;
    held V;         /* not absorbed: multiplied at the end */
    lumx_header mh; /* header of M */
} band;

typedef struct shade {
    band *b;
    size_t nb;
    const uint8_t *sched;
    uint64_t N;
    uint32_t nc;      /* components of the result */
    lumx_dtype ct;    /* compute type */
    lumx_precision prec;
    double *A;        /* planar arows x N x nc, absorbed bands */
    uint64_t arows;
    /* the current tile */
    const lumx_chunk *c;
    uint32_t scomp;
    const uint8_t *colnz;
    /* per task scratch */
    struct task_buf {
        void *g;         /* gathered columns: scomp planes of nr x ncols, compute type */
        uint32_t *idx;   /* columns of the tile in the state */
        double *acc;     /* TASK_ROWS x ncols */
        void *scratch;   /* of the GEMM calls: scratch_bytes() */
        uint64_t calls64;
    } *tb;
    size_t ntasks;
    uint64_t maxrows; /* largest target */
} shade;

static size_t ts(lumx_dtype t) { return lumx_dtype_size(t); }

/* acc (m x n, row stride n) = A (m x k, lda) . B (k x n, ldb), A and B of
 * type ct, under the mixed-precision policy of lumx_matmul (kern.h). */
static void gemm_into(const shade *sh, struct task_buf *tb, size_t m, size_t n, size_t k,
                      const void *a, size_t lda, int a_nonneg, const void *b, size_t ldb,
                      int b_nonneg)
{
    lumx_kern_gemm op = {.prec = sh->prec, .m = m, .n = n, .k = k, .a = a, .at = sh->ct,
                         .lda = lda, .a_nonneg = a_nonneg, .b = b, .bt = sh->ct, .ldb = ldb,
                         .b_nonneg = b_nonneg, .c = tb->acc, .ct = LUMX_F64, .ldc = n};
    tb->calls64 += (uint64_t)lumx_kern_gemm_run(&op, tb->scratch);
}

/* Task q: target rows [q*TASK_ROWS, ...) of every band, over the current tile. */
static int tile_task(void *arg, size_t q)
{
    shade *sh = arg;
    struct task_buf *tb = &sh->tb[q];
    const lumx_chunk *c = sh->c;
    uint64_t i0 = (uint64_t)q * TASK_ROWS, N = sh->N;
    size_t e = ts(sh->ct), se = ts(c->dtype);
    uint32_t nr = c->nrows;
    for (size_t bi = 0; bi < sh->nb; bi++) {
        band *b = &sh->b[bi];
        uint64_t R = b->L[0].rows;
        if (i0 >= R)
            continue;
        size_t m = (size_t)LUMX_MIN(TASK_ROWS, R - i0);
        double *T = b->absorbed ? sh->A : b->M;
        uint64_t TR = b->absorbed ? sh->arows : b->mrows;
        const uint8_t *row = sh->sched + bi * N;
        for (size_t k = 0; k < b->nstates; k++) {
            size_t n = 0;
            for (uint32_t j = 0; j < c->ncols; j++)
                if (sh->colnz[j] && row[c->col0 + j] == k)
                    tb->idx[n++] = j;
            if (!n)
                continue;
            /* gather the state's columns, planar, in the compute type */
            int gnn = 1;
            for (uint32_t s = 0; s < sh->scomp; s++)
                for (uint32_t r = 0; r < nr; r++) {
                    const uint8_t *src = (const uint8_t *)c->data + (size_t)r * c->ncols * sh->scomp * se;
                    size_t base = ((size_t)s * nr + r) * n;
                    for (size_t j = 0; j < n; j++) {
                        size_t at = (size_t)tb->idx[j] * sh->scomp + s;
                        double v = c->dtype == LUMX_F32 ? ((const float *)src)[at]
                                                        : ((const double *)src)[at];
                        gnn &= v >= 0;
                        if (sh->ct == LUMX_F32)
                            ((float *)tb->g)[base + j] = (float)v;
                        else
                            ((double *)tb->g)[base + j] = v;
                    }
                }
            const lfac *L = &b->L[k];
            for (uint32_t comp = 0; comp < sh->nc; comp++) {
                uint32_t lk = L->ncomp == 1 ? 0 : comp, sk = sh->scomp == 1 ? 0 : comp;
                const uint8_t *a = (const uint8_t *)L->d +
                                   ((size_t)lk * L->rows * L->cols + i0 * L->cols + c->row0) * e;
                const uint8_t *g = (const uint8_t *)tb->g + (size_t)sk * nr * n * e;
                gemm_into(sh, tb, m, n, nr, a, (size_t)L->cols, L->nonneg, g, n, gnn);
                double *t = T + ((size_t)comp * TR + i0) * N + c->col0;
                for (size_t i = 0; i < m; i++)
                    for (size_t j = 0; j < n; j++)
                        t[i * N + tb->idx[j]] += tb->acc[i * n + j];
            }
        }
    }
    return 0;
}

/* The left factor of state k: the product of `ops` (2 or 3 held views), planar. */
static int left_factor(lfac *L, lumx_source **ops, size_t nops, lumx_dtype ct,
                       const lumx_matmul_opts *mo, const lumx_opts *o)
{
    lumx_source *p;
    held P;
    LUMX_TRY(lumx_matmul_new(&p, ops, nops, mo, o));
    LUMX_TRY(hold(&P, p, ct, o));
    memset(L, 0, sizeof *L);
    L->rows = P.h.nrows;
    L->cols = P.h.ncols;
    L->ncomp = P.h.ncomp;
    L->nonneg = 1;
    size_t e = ts(ct), n = (size_t)(L->rows * L->cols);
    L->d = lumx_malloc_array(n * L->ncomp + 1, e);
    if (!L->d) {
        held_free(&P);
        return LUMX_ENOMEM;
    }
    for (uint32_t k = 0; k < L->ncomp; k++)
        for (size_t i = 0; i < n; i++) {
            size_t from = i * L->ncomp + k, to = (size_t)k * n + i;
            double v;
            if (ct == LUMX_F32)
                v = ((float *)L->d)[to] = ((float *)P.d)[from];
            else
                v = ((double *)L->d)[to] = ((double *)P.d)[from];
            L->nonneg &= v >= 0;
        }
    held_free(&P);
    return 0;
}

/* A float64 planar target as a source of the output type (one rounding). */
static int target_source(lumx_source **out, double *d, lumx_header *h, lumx_dtype t,
                         const char *name)
{
    size_t n = (size_t)(h->nrows * h->ncols), nc = h->ncomp;
    void *x = lumx_malloc_array(n * nc + 1, ts(t));
    if (!x)
        return LUMX_ENOMEM;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < nc; k++) {
            double v = d[k * n + i];
            if (t == LUMX_F32) {
                if (fabs(v) > FLT_MAX && isfinite(v)) {
                    free(x);
                    return lumx_fail(LUMX_ERANGE,
                                     "%s: the product overflows float32 (use --exact)", name);
                }
                ((float *)x)[i * nc + k] = (float)v;
            } else {
                ((double *)x)[i * nc + k] = v;
            }
        }
    h->dtype = t;
    lumx_header_default_tiles(h, 0);
    return lumx_mem_source_new(out, h, x, 1, name);
}

static int band_setup(band *b, lumx_shade_band *in, lumx_source *sky, lumx_dtype ct,
                      const lumx_matmul_opts *mo, const lumx_opts *o)
{
    held V = {0}, D = {0}, *T = lumx_calloc(in->nstates, sizeof *T);
    int rc = T ? 0 : LUMX_ENOMEM;
    if (rc == 0)
        rc = hold(&V, in->v, ct, o);
    else
        lumx_source_free(in->v);
    if (rc == 0)
        rc = hold(&D, in->d, ct, o);
    else
        lumx_source_free(in->d);
    in->v = in->d = NULL;
    for (size_t k = 0; k < in->nstates; k++) {
        int r2 = rc == 0 ? hold(&T[k], in->t[k], ct, o) : (lumx_source_free(in->t[k]), 0);
        if (rc == 0)
            rc = r2;
        in->t[k] = NULL;
    }
    b->nstates = in->nstates;
    if (rc == 0 && !(b->L = lumx_calloc(b->nstates, sizeof *b->L)))
        rc = LUMX_ENOMEM;
    if (rc == 0)
        b->absorbed = V.h.nrows <= D.h.nrows;
    for (size_t k = 0; rc == 0 && k < b->nstates; k++) {
        lumx_source *ops[3] = {NULL, NULL, NULL};
        size_t n = 0;
        if (b->absorbed)
            rc = view(&ops[n++], &V);
        if (rc == 0)
            rc = view(&ops[n++], &T[k]);
        if (rc == 0)
            rc = view(&ops[n++], &D);
        if (rc == 0) {
            rc = left_factor(&b->L[k], ops, n, ct, mo, o);
        } else {
            for (size_t i = 0; i < n; i++)
                lumx_source_free(ops[i]);
        }
        if (rc == 0 && b->L[k].cols != sky->hdr.nrows)
            rc = lumx_fail(LUMX_EDIM, "%s has %llu rows but the band's D has %llu columns",
                           sky->name, (unsigned long long)sky->hdr.nrows,
                           (unsigned long long)b->L[k].cols);
        if (rc == 0 && k && b->L[k].rows != b->L[0].rows)
            rc = lumx_fail(LUMX_EDIM, "the band's T matrices differ in size");
    }
    if (rc == 0 && !mo->force &&
        lumx_axis_chain(&D.h.cols, D.h.ncols, &sky->hdr.rows, sky->hdr.nrows) < 0)
        rc = lumx_fail_prefix(LUMX_EDIM, "D . %s (use --force-chain to multiply anyway)", sky->name);
    if (rc == 0 && !b->absorbed) {
        /* M's header: T's rows, the sky's columns */
        lumx_header_init(&b->mh);
        b->mrows = b->L[0].rows;
        b->mh.nrows = b->mrows;
        b->mh.ncols = sky->hdr.ncols;
        rc = lumx_axis_copy(&b->mh.rows, &T[0].h.rows);
        if (rc == 0)
            rc = lumx_axis_copy(&b->mh.cols, &sky->hdr.cols);
        b->mh.units = product_units(product_units(T[0].h.units, D.h.units), sky->hdr.units);
        b->V = V;
        memset(&V, 0, sizeof V);
    }
    held_free(&V);
    held_free(&D);
    for (size_t k = 0; T && k < in->nstates; k++)
        held_free(&T[k]);
    free(T);
    return rc;
}

static void band_free(band *b)
{
    for (size_t k = 0; b->L && k < b->nstates; k++)
        free(b->L[k].d);
    free(b->L);
    free(b->M);
    held_free(&b->V);
    lumx_header_free(&b->mh);
}

/* Scratch of the largest call of a task (TASK_ROWS x a tile), whether its
 * factors are signed or not. */
static size_t scratch_bytes(const shade *sh, uint64_t tr, uint64_t tc)
{
    size_t most = 0;
    for (int nn = 0; nn < 2; nn++) {
        lumx_kern_gemm op = {.prec = sh->prec, .m = TASK_ROWS, .n = (size_t)tc, .k = (size_t)tr,
                             .at = sh->ct, .a_nonneg = nn, .bt = sh->ct, .b_nonneg = nn,
                             .ct = LUMX_F64};
        size_t b = lumx_kern_gemm_scratch(&op);
        most = b > most ? b : most;
    }
    return most;
}

/* Stream the sky once, adding every tile into the targets. */
static int run(shade *sh, lumx_source *sky, const lumx_opts *o)
{
    const lumx_header *h = &sky->hdr;
    uint64_t tr = LUMX_MIN(h->nrows, h->tile_rows ? h->tile_rows : h->nrows);
    uint64_t tc = LUMX_MIN(h->ncols, h->tile_cols ? h->tile_cols : h->ncols);
    size_t e = ts(sh->ct);
    sh->scomp = h->ncomp;
    sh->ntasks = (size_t)((sh->maxrows + TASK_ROWS - 1) / TASK_ROWS);
    size_t scratch = scratch_bytes(sh, tr, tc);
    uint64_t per = tr * tc * h->ncomp * e + tc * (4 + 8) * TASK_ROWS + scratch;
    LUMX_TRY(lumx_budget_check(per * sh->ntasks, o, sky->name, "a scheduled shade's tiles"));
    sh->tb = lumx_calloc(sh->ntasks, sizeof *sh->tb);
    uint8_t *colnz = lumx_malloc_array((size_t)tc + 1, 1);
    int rc = sh->tb && colnz ? 0 : LUMX_ENOMEM;
    for (size_t q = 0; rc == 0 && q < sh->ntasks; q++) {
        struct task_buf *b = &sh->tb[q];
        b->g = lumx_malloc_array((size_t)(tr * tc * h->ncomp) + 1, e);
        b->idx = lumx_malloc_array((size_t)tc + 1, sizeof *b->idx);
        b->acc = lumx_malloc_array((size_t)(TASK_ROWS * tc) + 1, 8);
        b->scratch = lumx_malloc(scratch + 1);
        if (!b->g || !b->idx || !b->acc || !b->scratch)
            rc = LUMX_ENOMEM;
    }
    lumx_pool *pool = NULL;
    if (rc == 0)
        rc = lumx_pool_new(&pool, lumx_opts_threads(o) > 1 ? lumx_opts_threads(o) - 1 : 0);
    uint64_t rows = 0;
    while (rc == 0) {
        const lumx_chunk *c;
        int more = lumx_source_next(sky, &c);
        if (more <= 0) {
            rc = more;
            break;
        }
        size_t n = (size_t)c->nrows * c->ncols * c->ncomp, se = ts(c->dtype);
        if (c->col0 + c->ncols >= h->ncols)
            rows += c->nrows;
        if (!c->finite && !o->allow_nonfinite) {
            size_t bad = lumx_find_nonfinite(c->data, c->dtype, n);
            if (bad < n) {
                uint64_t q = bad / c->ncomp;
                rc = lumx_fail(LUMX_ERANGE,
                               "%s: non-finite value at row %llu column %llu component %u (use "
                               "--allow-nonfinite to pass it through)",
                               sky->name, (unsigned long long)(c->row0 + q / c->ncols),
                               (unsigned long long)(c->col0 + q % c->ncols),
                               (unsigned)(bad % c->ncomp));
                break;
            }
        }
        if (c->zero)
            continue;
        /* columns of the tile that are not all zero (night steps are) */
        int any = 0;
        memset(colnz, 0, c->ncols);
        for (uint32_t r = 0; r < c->nrows; r++) {
            const uint8_t *p = (const uint8_t *)c->data + (size_t)r * c->ncols * c->ncomp * se;
            for (uint32_t j = 0; j < c->ncols; j++)
                if (!colnz[j] && !lumx_all_zero(p + (size_t)j * c->ncomp * se, c->dtype, c->ncomp))
                    colnz[j] = 1, any = 1;
        }
        if (!any)
            continue;
        if (c->nrows > tr || c->ncols > tc) {
            rc = lumx_fail(LUMX_EFORMAT, "%s: a tile larger than the header's grid", sky->name);
            break;
        }
        sh->c = c;
        sh->colnz = colnz;
        rc = lumx_pool_for(pool, sh->ntasks, tile_task, sh);
    }
    if (rc == 0 && rows != h->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: %llu of %llu rows", sky->name, (unsigned long long)rows,
                       (unsigned long long)h->nrows);
    lumx_pool_free(pool);
    for (size_t q = 0; sh->tb && q < sh->ntasks; q++) {
        struct task_buf *b = &sh->tb[q];
        free(b->g);
        free(b->idx);
        free(b->acc);
        free(b->scratch);
    }
    free(sh->tb);
    sh->tb = NULL;
    free(colnz);
    return rc;
}

int lumx_shade_new(lumx_source **out, lumx_shade_band *bands, size_t nbands,
                   const uint8_t *sched, lumx_source *sky, const lumx_matmul_opts *mo,
                   const lumx_opts *o)
{
    *out = NULL;
    int rc = 0;
    uint64_t N = sky->hdr.ncols;
    shade sh = {.sched = sched, .N = N, .prec = mo->precision};
    lumx_source **terms = lumx_calloc(nbands + 1, sizeof *terms);
    sh.b = lumx_calloc(nbands ? nbands : 1, sizeof *sh.b);
    if (!terms || !sh.b)
        rc = LUMX_ENOMEM;
    if (rc == 0 && (nbands == 0 || nbands > 256))
        rc = lumx_fail(LUMX_EARG, "%zu bands (1..256)", nbands);
    for (size_t b = 0; rc == 0 && b < nbands; b++)
        for (uint64_t c = 0; rc == 0 && c < N; c++)
            if (sched[b * N + c] >= bands[b].nstates)
                rc = lumx_fail(LUMX_EARG, "schedule: band %zu is in state %u at step %llu but has "
                                          "%zu T matrices",
                               b, sched[b * N + c], (unsigned long long)c, bands[b].nstates);
    /* compute type: float64 for --exact or when any input is float64 */
    int any64 = sky->hdr.dtype == LUMX_F64;
    for (size_t b = 0; b < nbands; b++) {
        any64 |= bands[b].v->hdr.dtype == LUMX_F64 || bands[b].d->hdr.dtype == LUMX_F64;
        for (size_t k = 0; k < bands[b].nstates; k++)
            any64 |= bands[b].t[k]->hdr.dtype == LUMX_F64;
    }
    sh.ct = mo->precision == LUMX_PREC_EXACT || any64 ? LUMX_F64 : LUMX_F32;
    lumx_dtype otype = o->dtype ? o->dtype : any64 ? LUMX_F64 : LUMX_F32;
    lumx_header ah;
    lumx_header_init(&ah);
    uint64_t vrows = bands[0].v ? bands[0].v->hdr.nrows : 0;
    if (rc == 0) {
        ah.nrows = vrows;
        ah.ncols = N;
        rc = lumx_axis_copy(&ah.rows, &bands[0].v->hdr.rows);
        if (rc == 0)
            rc = lumx_axis_copy(&ah.cols, &sky->hdr.cols);
    }
    size_t done = 0;
    for (size_t b = 0; rc == 0 && b < nbands; b++, done++) {
        if (bands[b].v->hdr.nrows != vrows)
            rc = lumx_fail(LUMX_EDIM, "band %zu: V has %llu rows, band 0's has %llu", b,
                           (unsigned long long)bands[b].v->hdr.nrows, (unsigned long long)vrows);
        lumx_units vu = bands[b].v->hdr.units, du = bands[b].d->hdr.units;
        lumx_units tu = bands[b].t[0]->hdr.units;
        int r2 = band_setup(&sh.b[b], &bands[b], sky, sh.ct, mo, o);
        if (rc == 0)
            rc = r2;
        sh.nb = b + 1;
        if (rc < 0)
            break;
        band *bd = &sh.b[b];
        uint32_t lc = bd->L[0].ncomp, sc = sky->hdr.ncomp;
        if (lc != sc && lc != 1 && sc != 1)
            rc = lumx_fail(LUMX_EDIM, "%s: %u components against %u", sky->name, lc, sc);
        uint32_t nc = lc > sc ? lc : sc;
        if (rc == 0 && sh.nc && nc != sh.nc)
            rc = lumx_fail(LUMX_EDIM, "band %zu: %u components, band 0: %u", b, nc, sh.nc);
        sh.nc = nc;
        lumx_units u = product_units(product_units(product_units(vu, tu), du), sky->hdr.units);
        ah.units = b == 0 ? u : ah.units == u ? u : LUMX_UNITS_UNKNOWN;
        uint64_t rows = bd->absorbed ? vrows : bd->mrows;
        if (rows > sh.maxrows)
            sh.maxrows = rows;
        if (rc == 0 && !bd->absorbed) {
            bd->mh.ncomp = nc;
            rc = lumx_budget_check(bd->mrows * N * nc * 8, o, sky->name,
                                   "a band's Klems x time matrix");
            if (rc == 0 && !(bd->M = lumx_calloc((size_t)(bd->mrows * N * nc) + 1, 8)))
                rc = LUMX_ENOMEM;
        }
        if (rc == 0 && bd->absorbed && !sh.A) {
            sh.arows = vrows;
            rc = lumx_budget_check(vrows * N * nc * 8, o, sky->name, "the sum over the bands");
            if (rc == 0 && !(sh.A = lumx_calloc((size_t)(vrows * N * nc) + 1, 8)))
                rc = LUMX_ENOMEM;
        }
    }
    /* what was not consumed */
    for (size_t b = done; b < nbands; b++) {
        lumx_source_free(bands[b].v);
        lumx_source_free(bands[b].d);
        for (size_t k = 0; k < bands[b].nstates; k++)
            lumx_source_free(bands[b].t[k]);
        bands[b].v = bands[b].d = NULL;
    }
    if (rc == 0 && sh.nc > 3)
        rc = lumx_fail(LUMX_EDIM, "%u components (at most 3)", sh.nc);
    if (rc == 0)
        rc = run(&sh, sky, o);
    ah.ncomp = sh.nc;
    ah.comps = sky->hdr.ncomp == sh.nc ? sky->hdr.comps : LUMX_COMPS_UNKNOWN;
    lumx_source_free(sky);
    /* the terms: A, then V_b . M_b for the bands that were not absorbed */
    size_t nt = 0;
    if (rc == 0 && sh.A)
        rc = target_source(&terms[nt++], sh.A, &ah, otype, "the sum over the bands");
    for (size_t b = 0; rc == 0 && b < sh.nb; b++) {
        band *bd = &sh.b[b];
        if (bd->absorbed)
            continue;
        bd->mh.comps = ah.comps;
        lumx_source *ops[2] = {NULL, NULL};
        rc = view(&ops[0], &bd->V);
        if (rc == 0 && (rc = target_source(&ops[1], bd->M, &bd->mh, sh.ct, "band")) < 0)
            lumx_source_free(ops[0]);
        if (rc == 0)
            rc = lumx_matmul_new(&terms[nt++], ops, 2, mo, o);
    }
    if (rc == 0) {
        if (nt == 1) {
            *out = terms[0];
            terms[0] = NULL;
        } else {
            rc = lumx_arith_new(out, LUMX_ADD, terms, nt, NULL, 0, o);
            for (size_t t = 0; t < nt; t++)
                terms[t] = NULL;
        }
    }
    if (rc == 0 && *out)
        (*out)->hdr.units = ah.units;
    for (size_t t = 0; terms && t < nbands + 1; t++)
        lumx_source_free(terms[t]);
    free(terms);
    for (size_t b = 0; sh.b && b < sh.nb; b++)
        band_free(&sh.b[b]);
    free(sh.b);
    free(sh.A);
    lumx_header_free(&ah);
    return rc;
}
