/* SPDX-License-Identifier: MIT */
/*
 * Scheduled shades: I[:, t] = sum_b V_b . T_{b, state(b,t)} . D_b . S[:, t].
 * Class: global.  The band matrices (V, D, each state's T) are read into
 * memory; for each band and state, (T.D) times the sky's columns in that
 * state (a column slice of S, read by random access) is scattered into the
 * band's Klems x N matrix M_b; the result streams V_b . M_b, summed over the
 * bands in float64.  Memory: V, D and T of every band, one Klems x N matrix
 * per band (145 x 8760 x 3 float32 = 15 MB), and row blocks of the sum.
 */
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_ops.h"

/* A view of a random-access source that does not own it (for slices). */
typedef struct borrow {
    lumx_source base;
    lumx_source *in;
} borrow;

static int borrow_next(lumx_source *s, const lumx_chunk **out)
{
    (void)out;
    return lumx_fail(LUMX_ENOTSUP, "%s: read by random access only", s->name);
}

static int borrow_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                       void *dst, int *zero)
{
    return lumx_source_read(((borrow *)s)->in, r0, c0, nr, nc, dst, zero);
}

static void borrow_destroy(lumx_source *s)
{
    lumx_source_base_free(s);
    free(s);
}

static const lumx_source_ops borrow_ops = {"borrow", borrow_next, borrow_read, borrow_destroy};

static int borrow_new(lumx_source **out, lumx_source *in)
{
    borrow *b = lumx_calloc(1, sizeof *b);
    if (!b)
        return LUMX_ENOMEM;
    int rc = lumx_source_base_init(&b->base, &borrow_ops, in->name);
    if (rc == 0) {
        lumx_header_free(&b->base.hdr);
        rc = lumx_header_copy(&b->base.hdr, &in->hdr);
    }
    if (rc < 0) {
        borrow_destroy(&b->base);
        return rc;
    }
    b->in = in;
    *out = &b->base;
    return 0;
}

/* A matrix held in memory as float32, and sources that copy it. */
typedef struct held {
    lumx_header h;
    float *d;
} held;

static void held_free(held *x)
{
    lumx_header_free(&x->h);
    free(x->d);
    memset(x, 0, sizeof *x);
}

static int hold(held *x, lumx_source *s, const lumx_opts *o)
{
    memset(x, 0, sizeof *x);
    int rc = lumx_source_slurp(s, LUMX_F32, o, (void **)&x->d);
    if (rc == 0)
        rc = lumx_header_copy(&x->h, &s->hdr);
    if (rc == 0) {
        x->h.dtype = LUMX_F32;
        lumx_header_default_tiles(&x->h, 0);
    }
    lumx_source_free(s);
    if (rc < 0)
        held_free(x);
    return rc;
}

static int view(lumx_source **out, const held *x)
{
    size_t n = (size_t)(x->h.nrows * x->h.ncols * x->h.ncomp);
    float *c = lumx_malloc_array(n + 1, 4);
    if (!c)
        return LUMX_ENOMEM;
    memcpy(c, x->d, n * 4);
    return lumx_mem_source_new(out, &x->h, c, 1, "held");
}

/* The steps of a band in state k, as column ranges. */
static int state_cols(const uint8_t *row, uint64_t n, unsigned k, lumx_range **out, size_t *nout)
{
    size_t cap = 16, m = 0;
    lumx_range *r = lumx_malloc_array(cap, sizeof *r);
    if (!r)
        return LUMX_ENOMEM;
    for (uint64_t c = 0; c < n; c++) {
        if (row[c] != k)
            continue;
        if (m && r[m - 1].first + r[m - 1].count == c) {
            r[m - 1].count++;
            continue;
        }
        if (m == cap) {
            cap *= 2;
            lumx_range *nr = lumx_realloc(r, cap * sizeof *nr);
            if (!nr) {
                free(r);
                return LUMX_ENOMEM;
            }
            r = nr;
        }
        r[m++] = (lumx_range){c, 1};
    }
    *out = r;
    *nout = m;
    return 0;
}

/* A held product of two held matrices, or of a held one and a source. */
static int product(held *out, lumx_source *a, lumx_source *b, const lumx_matmul_opts *mo,
                   const lumx_opts *o)
{
    lumx_source *ops[2] = {a, b}, *p;
    LUMX_TRY(lumx_matmul_new(&p, ops, 2, mo, o));
    return hold(out, p, o);
}

/* M_b: the band's Klems x N matrix for the sky over the schedule row. */
static int band_matrix(const held *D, held *T, size_t nstates, const uint8_t *row,
                       lumx_source *sky, const lumx_matmul_opts *mo, const lumx_opts *o, held *M)
{
    uint64_t K = D->h.nrows, N = sky->hdr.ncols;
    uint32_t nc = sky->hdr.ncomp > D->h.ncomp ? sky->hdr.ncomp : D->h.ncomp;
    memset(M, 0, sizeof *M);
    lumx_header_init(&M->h);
    M->h.nrows = K;
    M->h.ncols = N;
    M->h.ncomp = nc;
    M->h.units = sky->hdr.units;
    M->h.comps = sky->hdr.comps;
    int rc = lumx_axis_copy(&M->h.rows, &T[0].h.rows);
    if (rc == 0)
        rc = lumx_axis_copy(&M->h.cols, &sky->hdr.cols);
    lumx_header_default_tiles(&M->h, 0);
    if (rc == 0)
        rc = lumx_budget_check(K * N * nc * 4, o, sky->name, "a band's Klems x time matrix");
    if (rc == 0 && !(M->d = lumx_calloc((size_t)(K * N * nc), 4)))
        rc = LUMX_ENOMEM;
    for (size_t k = 0; rc == 0 && k < nstates; k++) {
        lumx_range *cols;
        size_t ncols;
        if ((rc = state_cols(row, N, (unsigned)k, &cols, &ncols)) < 0)
            break;
        if (ncols) {
            lumx_source *tv, *dv, *sv, *ss;
            held TD = {0}, P = {0};
            rc = view(&tv, &T[k]);
            if (rc == 0 && (rc = view(&dv, D)) < 0)
                lumx_source_free(tv);
            if (rc == 0)
                rc = product(&TD, tv, dv, mo, o);
            if (rc == 0 && (rc = borrow_new(&sv, sky)) == 0 &&
                (rc = lumx_slice_new(&ss, sv, NULL, 0, cols, ncols, o)) == 0 &&
                (rc = view(&tv, &TD)) < 0)
                lumx_source_free(ss);
            if (rc == 0)
                rc = product(&P, tv, ss, mo, o);
            /* scatter the columns of P (the state's steps, in order) into M */
            uint64_t np = P.h.ncols, j = 0;
            for (size_t q = 0; rc == 0 && q < ncols; q++)
                for (uint64_t c = cols[q].first; c < cols[q].first + cols[q].count; c++, j++)
                    for (uint64_t r = 0; r < K; r++)
                        for (uint32_t e = 0; e < nc; e++)
                            M->d[(r * N + c) * nc + e] =
                                P.d[(r * np + j) * P.h.ncomp + (P.h.ncomp == 1 ? 0 : e)];
            held_free(&TD);
            held_free(&P);
        }
        free(cols);
    }
    if (rc < 0)
        held_free(M);
    return rc;
}

int lumx_shade_new(lumx_source **out, lumx_shade_band *bands, size_t nbands,
                   const uint8_t *sched, lumx_source *sky, const lumx_matmul_opts *mo,
                   const lumx_opts *o)
{
    *out = NULL;
    int rc = 0;
    uint64_t N = sky->hdr.ncols;
    lumx_source **terms = lumx_calloc(nbands ? nbands : 1, sizeof *terms);
    held *V = lumx_calloc(nbands ? nbands : 1, sizeof *V);
    if (!terms || !V)
        rc = LUMX_ENOMEM;
    if (rc == 0 && (nbands == 0 || nbands > 256))
        rc = lumx_fail(LUMX_EARG, "%zu bands (1..256)", nbands);
    if (rc == 0 && !lumx_source_can_read(sky))
        rc = lumx_fail(LUMX_EARG, "%s: a scheduled shade reads the sky by column slices: give a "
                                  "file, not a pipe",
                       sky->name);
    for (size_t b = 0; rc == 0 && b < nbands; b++)
        for (uint64_t c = 0; rc == 0 && c < N; c++)
            if (sched[b * N + c] >= bands[b].nstates)
                rc = lumx_fail(LUMX_EARG, "schedule: band %zu is in state %u at step %llu but has "
                                          "%zu T matrices",
                               b, sched[b * N + c], (unsigned long long)c, bands[b].nstates);
    size_t done = 0;
    for (size_t b = 0; rc == 0 && b < nbands; b++, done++) {
        lumx_shade_band *bd = &bands[b];
        held D = {0}, M = {0}, *T = lumx_calloc(bd->nstates, sizeof *T);
        if (!T) {
            rc = LUMX_ENOMEM;
            break;
        }
        rc = hold(&V[b], bd->v, o);
        bd->v = NULL;
        if (rc == 0)
            rc = hold(&D, bd->d, o);
        else
            lumx_source_free(bd->d);
        bd->d = NULL;
        for (size_t k = 0; k < bd->nstates; k++) {
            int r2 = rc == 0 ? hold(&T[k], bd->t[k], o) : (lumx_source_free(bd->t[k]), 0);
            if (rc == 0)
                rc = r2;
            bd->t[k] = NULL;
        }
        if (rc == 0)
            rc = band_matrix(&D, T, bd->nstates, sched + b * N, sky, mo, o, &M);
        /* V_b . M_b, streamed when the sum is read */
        lumx_source *vs = NULL, *ms = NULL;
        if (rc == 0 && (rc = view(&vs, &V[b])) == 0) {
            rc = lumx_mem_source_new(&ms, &M.h, M.d, 1, "band");
            M.d = NULL;
            if (rc < 0)
                lumx_source_free(vs);
        }
        if (rc == 0) {
            lumx_source *ops[2] = {vs, ms};
            rc = lumx_matmul_new(&terms[b], ops, 2, mo, o);
        }
        held_free(&M);
        held_free(&D);
        for (size_t k = 0; k < bd->nstates; k++)
            held_free(&T[k]);
        free(T);
    }
    /* what was not consumed */
    for (size_t b = done; b < nbands; b++) {
        lumx_source_free(bands[b].v);
        lumx_source_free(bands[b].d);
        for (size_t k = 0; k < bands[b].nstates; k++)
            lumx_source_free(bands[b].t[k]);
    }
    lumx_source_free(sky);
    if (V)
        for (size_t b = 0; b < nbands; b++)
            held_free(&V[b]);
    free(V);
    if (rc == 0) {
        if (nbands == 1) {
            *out = terms[0];
            terms[0] = NULL;
        } else {
            rc = lumx_arith_new(out, LUMX_ADD, terms, nbands, NULL, 0, o);
            for (size_t b = 0; b < nbands; b++)
                terms[b] = NULL;
        }
    }
    if (terms)
        for (size_t b = 0; b < nbands; b++)
            lumx_source_free(terms[b]);
    free(terms);
    return rc;
}
