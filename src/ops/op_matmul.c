/* SPDX-License-Identifier: MIT */
/*
 * Matrix chain products A1 · A2 · … · An as a source.
 *
 * Class: global.  The association order is chosen by dynamic programming on
 * the dimensions (V·T·D·S costs ~13x less as V·((T·D)·S) than left to
 * right).  When the root of that order is A1 · (rest), A1 is streamed: its
 * rows are read once, in order, in blocks of BLOCK_ROWS, and each output row
 * block is one GEMM per component against the rest, held in memory.
 * Otherwise (or when A1's rows do not dominate) the product is materialised.
 * A materialised product whose right factor is a single operand consumes
 * that operand by row blocks and accumulates, so a 2306 x 8760 sky matrix is
 * read once and never held whole.  Memory: the materialised matrices
 * (checked against --mem before they are made) plus nslots output blocks.
 *
 * Components: n x n multiplies per channel; a 1-component operand
 * broadcasts.  Work that cannot contribute is skipped, not done: all-zero
 * columns of the right factor (night time steps) and all-zero rows of a
 * streamed block (sensors that see no window) drop out of the GEMMs; all-zero
 * row blocks of an accumulated operand are skipped.
 *
 * Numerics (the kernel of src/kern/kern.h, shared with lumx_shade):
 *  - auto (default): float32 GEMM for a call whose two factors are both
 *    non-negative — no cancellation, so each result has a relative error of
 *    at most k·2^-24 for inner size k, k cut into pieces of at most 256 whose
 *    sums are added in float64 — and float64 for a call with a negative
 *    factor; sums across calls are accumulated in float64 and rounded once.
 *  - float: float32 GEMM everywhere (error grows with k and with cancellation).
 *  - exact: float64 throughout, one rounding to the output type.
 * Parallelism: output row blocks (and accumulation column chunks) of fixed
 * size are dealt to threads; each is one single-threaded GEMM, so the output
 * bytes are the same for any --threads.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "../kern/kern.h"
#include "lumx/lumx_ops.h"
#include "ops_internal.h"

#define MAXOPS 64
#define BLOCK_ROWS 256u /* rows of the streamed operand per output block */
#define ACC_K LUMX_KERN_PIECE_K /* rows of an accumulated operand gathered per GEMM call */
#define ACC_COLS 512u   /* columns per accumulation task */
#define OUT_COLS 512u   /* columns of R per GEMM of a streamed block */
/* scratch of one slot: a float32 and a float64 result of one call (the
 * float32 calls of a block need no more) */
#define SLOT_SCRATCH ((size_t)BLOCK_ROWS * OUT_COLS * (4 + 8))

/* An in-memory matrix, planar: component k occupies rows*cols elements. */
typedef struct mat {
    uint64_t rows, cols;
    uint32_t ncomp;
    lumx_dtype t;
    void *d;
    int nonneg;
    uint64_t *nzcol; /* after compact_cols: the columns kept, nnz = cols of them */
    uint64_t nnz;
    uint64_t full_cols; /* columns before compact_cols */
} mat;

typedef struct mslot {
    lumx_job job;
    int busy;
    struct matmul *mm;
    uint64_t row0;
    uint32_t nrows;
    void *in; /* planar block of the streamed operand: in_comp x BLOCK_ROWS x K */
    int in_nonneg;
    uint8_t *out; /* interleaved output block: nrows x N x ncomp */
    int out_zero;
    void *tmp;     /* GEMM results of a column chunk, ncomp x BLOCK_ROWS x OUT_COLS, tmp_t */
    void *scratch; /* of the GEMM calls, SLOT_SCRATCH bytes */
    uint64_t *nzrow;
    double macs;
    uint64_t calls64, rows_skipped;
    uint64_t col_lo, col_hi; /* output columns wanted (distributed runs); 0, N = all */
} mslot;

typedef struct matmul {
    lumx_source base;
    lumx_source *ops[MAXOPS];
    size_t nops;
    lumx_matmul_opts mo;
    lumx_opts o;
    lumx_dtype ct; /* compute type */
    int split[MAXOPS][MAXOPS];
    int planned, stream_left;
    mat R; /* stream_left: the product of ops[1..n-1], columns compacted */
    mat P; /* otherwise: the whole product */
    lumx_dtype tmp_t; /* type of a block's GEMM result */
    lumx_pool *pool;
    /* streaming ops[0] */
    lumx_rowblocks *rb;
    const lumx_rowblock *rbcur;
    uint64_t rboff;
    uint32_t in_comp;
    uint64_t K;
    mslot *slots;
    unsigned nslots, head, count;
    int in_done;
    mslot *cur;
    uint64_t cur_col, emit_row;
    uint8_t *tile;
    lumx_chunk chunk;
    lumx_matmul_info info;
} matmul;

static const char *nm(const matmul *m) { return m->base.name; }
static size_t ts(lumx_dtype t) { return lumx_dtype_size(t); }

/* ---- planning -------------------------------------------------------------------- */

static void plan_order(matmul *m)
{
    size_t n = m->nops;
    double cost[MAXOPS][MAXOPS];
    double d[MAXOPS + 1];
    for (size_t i = 0; i < n; i++)
        d[i] = m->ops[i]->hdr.nrows == LUMX_UNKNOWN ? 1e15 : (double)m->ops[i]->hdr.nrows;
    d[n] = (double)m->ops[n - 1]->hdr.ncols;
    for (size_t i = 0; i < n; i++)
        cost[i][i] = 0;
    for (size_t len = 2; len <= n; len++)
        for (size_t i = 0; i + len <= n; i++) {
            size_t j = i + len - 1;
            cost[i][j] = INFINITY;
            for (size_t k = i; k < j; k++) {
                double c = cost[i][k] + cost[k + 1][j] + d[i] * d[k + 1] * d[j + 1];
                if (c < cost[i][j]) {
                    cost[i][j] = c;
                    m->split[i][j] = (int)k;
                }
            }
        }
    double ltr = 0;
    for (size_t k = 1; k < n; k++)
        ltr += d[0] * d[k] * d[k + 1];
    m->info.macs_planned = cost[0][n - 1];
    m->info.macs_left_to_right = ltr;
}

static void order_string(const matmul *m, size_t i, size_t j, lumx_sbuf *b)
{
    if (i == j) {
        lumx_sbuf_printf(b, "%c", (char)('A' + (int)(i % 26)));
        return;
    }
    int k = m->split[i][j];
    lumx_sbuf_putc(b, '(');
    order_string(m, i, (size_t)k, b);
    lumx_sbuf_putc(b, '.');
    order_string(m, (size_t)k + 1, j, b);
    lumx_sbuf_putc(b, ')');
}

/* ---- matrices and layout kernels --------------------------------------------------- */

static void mat_free(mat *x)
{
    free(x->d);
    free(x->nzcol);
    memset(x, 0, sizeof *x);
}

static int mat_alloc(matmul *m, mat *x, uint64_t rows, uint64_t cols, uint32_t ncomp,
                     lumx_dtype t, const char *what)
{
    uint64_t bytes;
    if (lumx_mul_ok(rows * cols, (uint64_t)ncomp * ts(t), &bytes) < 0)
        return LUMX_ELIMIT;
    LUMX_TRY(lumx_budget_check(bytes, &m->o, nm(m), what));
    memset(x, 0, sizeof *x);
    x->rows = rows;
    x->cols = cols;
    x->ncomp = ncomp;
    x->t = t;
    x->nonneg = 1;
    /* zeroed by writing, not calloc: calloc's untouched pages are the shared
     * zero page, and the first += into each (an accumulator) is then a
     * copy-on-write fault with a TLB shootdown across the threads (measured:
     * 15 % of V.T.D.S's time in page faults) */
    x->d = lumx_malloc(bytes ? (size_t)bytes : 1);
    if (!x->d)
        return LUMX_ENOMEM;
    memset(x->d, 0, bytes ? (size_t)bytes : 1);
    return 0;
}

static inline void *plane(const mat *x, uint32_t k)
{
    uint32_t kk = x->ncomp == 1 ? 0 : k;
    return (uint8_t *)x->d + (size_t)kk * x->rows * x->cols * ts(x->t);
}

static int check_finite(const matmul *m, const lumx_source *s, const void *data, lumx_dtype t,
                        size_t n, uint64_t row0, uint64_t ncols, uint32_t ncomp)
{
    if (m->o.allow_nonfinite)
        return 0;
    size_t bad = lumx_find_nonfinite(data, t, n);
    if (bad == n)
        return 0;
    uint64_t e = bad / ncomp;
    return lumx_fail(LUMX_ERANGE,
                     "%s: non-finite value at row %llu column %llu component %u (use "
                     "--allow-nonfinite to pass it through)",
                     s->name, (unsigned long long)(row0 + e / ncols),
                     (unsigned long long)(e % ncols), (unsigned)(bad % ncomp));
}

/* n elements of ncomp interleaved values (type st) -> ncomp planes of type
 * dt, plane k at dst + k * pstride elements.  Returns 1 if none is negative. */
static int deinterleave(void *dst, lumx_dtype dt, uint64_t pstride, const void *src,
                        lumx_dtype st, size_t n, uint32_t ncomp)
{
    int neg = 0;
    if (dt == LUMX_F32 && st == LUMX_F32) {
        const float *s = src;
        for (uint32_t k = 0; k < ncomp; k++) {
            float *d = (float *)dst + k * pstride;
            for (size_t i = 0; i < n; i++) {
                float v = s[i * ncomp + k];
                neg |= v < 0;
                d[i] = v;
            }
        }
        return !neg;
    }
    for (uint32_t k = 0; k < ncomp; k++)
        for (size_t i = 0; i < n; i++) {
            double v = st == LUMX_F32 ? (double)((const float *)src)[i * ncomp + k]
                                      : ((const double *)src)[i * ncomp + k];
            neg |= v < 0;
            if (dt == LUMX_F32)
                ((float *)dst)[k * pstride + i] = (float)v;
            else
                ((double *)dst)[k * pstride + i] = v;
        }
    return !neg;
}

static int any_negative(const void *p, lumx_dtype t, size_t n)
{
    if (t == LUMX_F32) {
        const float *f = p;
        for (size_t i = 0; i < n; i++)
            if (f[i] < 0)
                return 1;
        return 0;
    }
    const double *d = p;
    for (size_t i = 0; i < n; i++)
        if (d[i] < 0)
            return 1;
    return 0;
}

/* One call of the mixed-precision product (kern.h: float32 where both
 * factors are non-negative, in pieces summed in float64; float64 otherwise),
 * counted.  `scratch` holds `cap` bytes; a call that needs more (a float64
 * call widening its factors) gets its own. */
typedef struct gemm_ctx {
    lumx_precision prec;
    double *macs;
    uint64_t *calls64;
} gemm_ctx;

static int gemm(const gemm_ctx *g, const lumx_kern_gemm *op, void *scratch, size_t cap)
{
    *g->macs += (double)op->m * op->n * op->k;
    size_t need = lumx_kern_gemm_scratch(op);
    void *own = NULL;
    if (need > cap) {
        if (!(own = lumx_malloc(need)))
            return LUMX_ENOMEM;
        scratch = own;
    }
    *g->calls64 += (uint64_t)lumx_kern_gemm_run(op, scratch);
    free(own);
    return 0;
}

/* The storage type of a product: float64 in exact mode, or when auto finds
 * negative values (cancellation is coming), else the compute type. */
static lumx_dtype product_type(const matmul *m, int nonneg)
{
    if (m->ct == LUMX_F64)
        return LUMX_F64;
    return m->mo.precision == LUMX_PREC_AUTO && !nonneg ? LUMX_F64 : LUMX_F32;
}

/* Columns of x that are non-zero somewhere; then drop the others in place. */
static int compact_cols(mat *x)
{
    free(x->nzcol);
    x->nzcol = lumx_malloc_array(x->cols ? x->cols : 1, sizeof *x->nzcol);
    uint8_t *nz = lumx_calloc(x->cols ? x->cols : 1, 1);
    if (!x->nzcol || !nz) {
        free(nz);
        return LUMX_ENOMEM;
    }
    size_t e = ts(x->t);
    for (uint32_t k = 0; k < x->ncomp; k++) {
        const uint8_t *p = plane(x, k);
        for (uint64_t r = 0; r < x->rows; r++)
            for (uint64_t c = 0; c < x->cols; c++) {
                const uint8_t *q = p + (size_t)(r * x->cols + c) * e;
                if (x->t == LUMX_F32 ? *(const float *)q != 0 : *(const double *)q != 0)
                    nz[c] = 1;
            }
    }
    x->nnz = 0;
    for (uint64_t c = 0; c < x->cols; c++)
        if (nz[c])
            x->nzcol[x->nnz++] = c;
    free(nz);
    x->full_cols = x->cols;
    if (x->nnz == x->cols)
        return 0;
    uint8_t *base = x->d;
    for (uint64_t k = 0; k < x->ncomp; k++) {
        const uint8_t *src = base + (size_t)(k * x->rows * x->cols) * e;
        uint8_t *dst = base + (size_t)(k * x->rows * x->nnz) * e;
        for (uint64_t r = 0; r < x->rows; r++)
            for (uint64_t j = 0; j < x->nnz; j++)
                memmove(dst + (size_t)(r * x->nnz + j) * e,
                        src + (size_t)(r * x->cols + x->nzcol[j]) * e, e);
    }
    x->cols = x->nnz; /* planes are now rows x nnz */
    return 0;
}

static int out_ncomp(uint32_t a, uint32_t b, uint32_t *out)
{
    if (a != b && a != 1 && b != 1)
        return LUMX_EDIM;
    *out = a > b ? a : b;
    return 0;
}

/* ---- materialising ------------------------------------------------------------------- */

static int load_leaf(matmul *m, size_t i, mat *x)
{
    lumx_source *s = m->ops[i];
    const lumx_header *h = &s->hdr;
    /* on failure x is freed here: materialize's callers may return at once */
    int rc = mat_alloc(m, x, h->nrows, h->ncols, h->ncomp, m->ct, "an operand in memory");
    lumx_rowblocks *it = NULL;
    if (rc == 0)
        rc = lumx_rowblocks_new(&it, s, &m->o);
    if (rc < 0) {
        mat_free(x);
        return rc;
    }
    const lumx_rowblock *b;
    uint64_t done = 0;
    while ((rc = lumx_rowblocks_next(it, &b)) > 0) {
        size_t n = (size_t)b->nrows * b->ncols;
        if ((rc = check_finite(m, s, b->data, b->dtype, n * h->ncomp, b->row0, h->ncols,
                               h->ncomp)) < 0)
            break;
        x->nonneg &= deinterleave((uint8_t *)x->d + (size_t)(b->row0 * h->ncols) * ts(m->ct),
                                  m->ct, h->nrows * h->ncols, b->data, b->dtype, n, h->ncomp);
        done += b->nrows;
    }
    lumx_rowblocks_free(it);
    if (rc == 0 && done != h->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: %llu of %llu rows", s->name, (unsigned long long)done,
                       (unsigned long long)h->nrows);
    if (rc < 0)
        mat_free(x);
    return rc;
}

/* Accumulating a big right operand: x = L · R, R read tile by tile.
 *
 * Tiles are gathered into a panel (planar, compute type) of R's rows
 * [row0, row0+have) and columns [pc0, pc0+pw), then one GEMM per column chunk
 * adds L[:, row0..] · panel into the float64 accumulator.  When at least two
 * bands of whole rows fit in the panel budget, panels are whole
 * rows gathered across bands until ACC_K rows, or as many as fit (long calls
 * whatever the tile height: a Radiance matrix comes a few rows at a time);
 * otherwise (tall tiles: a sky matrix tiled by columns) a panel is one
 * band over as many whole tiles as fit, so memory stays at the panel, not at a
 * band of the whole width.  A zero band (wide panels) or a zero tile (narrow
 * panels: night columns of a sky) ends a panel and is skipped. */
typedef struct acc_task {
    matmul *m;
    const mat *L;
    mat *acc;            /* float64, M x N */
    const uint8_t *blk;  /* the panel: plane k at k * pstride, row stride ld */
    uint64_t pstride, ld;
    uint64_t have, row0, pc0, pw, N;
    uint32_t nc, bcomp;
    int blk_nn;
    float *tmp32; /* scratch: M x ACC_COLS for each chunk */
    uint64_t calls64;
} acc_task;

static int acc_chunk(void *arg, size_t q)
{
    acc_task *t = arg;
    matmul *m = t->m;
    uint64_t c0 = q * ACC_COLS, cn = LUMX_MIN(ACC_COLS, t->pw - c0);
    size_t e = ts(m->ct), le = ts(t->L->t);
    double macs = 0;
    uint64_t c64 = 0;
    gemm_ctx g = {m->mo.precision, &macs, &c64};
    size_t cap = (size_t)t->L->rows * ACC_COLS * 4;
    float *tmp = t->tmp32 + q * t->L->rows * ACC_COLS;
    for (uint32_t k = 0; k < t->nc; k++) {
        const uint8_t *lk = (const uint8_t *)plane(t->L, k) + t->row0 * le;
        uint32_t kb = t->bcomp == 1 ? 0 : k;
        const uint8_t *bk = t->blk + (size_t)(kb * t->pstride + c0) * e;
        double *ak = (double *)plane(t->acc, k) + t->pc0 + c0;
        lumx_kern_gemm op = {.prec = m->mo.precision, .m = t->L->rows, .n = cn, .k = t->have,
                             .a = lk, .at = t->L->t, .lda = t->L->cols, .a_nonneg = t->L->nonneg,
                             .b = bk, .bt = m->ct, .ldb = t->ld, .b_nonneg = t->blk_nn,
                             .c = ak, .ct = LUMX_F64, .ldc = t->N, .acc = 1};
        LUMX_TRY(gemm(&g, &op, tmp, cap));
    }
    /* multiply-adds are counted by the caller; calls in float64 here */
    __atomic_fetch_add(&t->calls64, c64, __ATOMIC_RELAXED);
    return 0;
}

static int acc_flush(matmul *m, acc_task *t)
{
    int rc = 0;
    if (t->have && t->pw) {
        double before = m->info.macs_done;
        rc = lumx_pool_for(m->pool, (size_t)((t->pw + ACC_COLS - 1) / ACC_COLS), acc_chunk, t);
        m->info.macs_done = before + (double)t->L->rows * t->pw * t->have * t->nc;
    }
    t->have = 0;
    t->pw = 0;
    t->blk_nn = 1;
    return rc;
}

#define PANEL_MAX (16u << 20) /* bytes of a gathered panel (at most a quarter of --mem) */

static int accumulate(matmul *m, const mat *L, size_t j, mat *x)
{
    lumx_source *s = m->ops[j];
    const lumx_header *h = &s->hdr;
    uint32_t nc;
    if (out_ncomp(L->ncomp, h->ncomp, &nc) < 0)
        return lumx_fail(LUMX_EDIM, "%s: %u components against %u", s->name, L->ncomp, h->ncomp);
    uint64_t M = L->rows, N = h->ncols, tr = h->tile_rows, tc = h->tile_cols;
    size_t e = ts(m->ct);
    if (!tr || tr > h->nrows)
        tr = h->nrows;
    if (!tc || tc > N)
        tc = N;
    uint64_t rowb = (uint64_t)h->ncomp * e; /* bytes of one element, all components */
    uint64_t cap = LUMX_MIN((uint64_t)PANEL_MAX, lumx_opts_mem(&m->o) / 4);
    /* wide panels gather bands until kflush rows (at most ACC_K, fewer when
     * whole rows are long), as long as a panel holds at least one band */
    uint64_t rows_fit = cap / (N * rowb);
    uint64_t kflush = rows_fit > tr ? LUMX_MIN((uint64_t)ACC_K, rows_fit - tr) : 0;
    int wide = kflush >= tr;
    uint64_t caprows = wide ? kflush + tr : tr, W = N;
    if (!wide) {
        W = cap / (tr * rowb) / tc * tc;
        W = LUMX_MIN(N, LUMX_MAX(W, tc));
    }
    mat acc = {0};
    LUMX_TRY(mat_alloc(m, &acc, M, N, nc, LUMX_F64, "a product in memory"));
    uint64_t nchunks = (W + ACC_COLS - 1) / ACC_COLS;
    int rc = lumx_budget_check(caprows * W * rowb + nchunks * M * ACC_COLS * 4, &m->o, s->name,
                               "accumulating a product");
    uint8_t *blk = NULL;
    float *tmp = NULL;
    if (rc == 0) {
        blk = lumx_malloc_array((size_t)(caprows * W * h->ncomp), e);
        tmp = lumx_malloc_array((size_t)(nchunks * M * ACC_COLS + 1), 4);
        if (!blk || !tmp)
            rc = LUMX_ENOMEM;
    }
    acc_task t = {.m = m, .L = L, .acc = &acc, .blk = blk, .pstride = caprows * W, .ld = W,
                  .N = N, .nc = nc, .bcomp = h->ncomp, .blk_nn = 1, .tmp32 = tmp};
    uint64_t rows = 0;
    int band_zero = 1;
    size_t se = 0;
    while (rc == 0) {
        const lumx_chunk *c = NULL;
        int more = lumx_source_next(s, &c);
        if (more < 0) {
            rc = more;
            break;
        }
        if (!more) {
            rc = acc_flush(m, &t);
            break;
        }
        se = ts(c->dtype);
        size_t n = (size_t)c->nrows * c->ncols * h->ncomp;
        int zero = c->zero;
        if (!zero && !c->finite && !m->o.allow_nonfinite) {
            size_t bad = lumx_find_nonfinite(c->data, c->dtype, n);
            if (bad < n) {
                uint64_t q = bad / h->ncomp;
                rc = lumx_fail(LUMX_ERANGE,
                               "%s: non-finite value at row %llu column %llu component %u (use "
                               "--allow-nonfinite to pass it through)",
                               s->name, (unsigned long long)(c->row0 + q / c->ncols),
                               (unsigned long long)(c->col0 + q % c->ncols),
                               (unsigned)(bad % h->ncomp));
                break;
            }
        }
        if (!zero)
            zero = lumx_all_zero(c->data, c->dtype, n);
        int band_end = c->col0 + c->ncols >= N;
        if (c->col0 == 0)
            band_zero = 1;
        uint64_t prow = 0; /* panel row of this tile's first row */
        if (wide) {
            if (c->col0 == 0 && t.have == 0) {
                t.row0 = c->row0;
                t.pc0 = 0;
            }
            prow = t.have;
            band_zero &= zero;
        } else if (zero) {
            m->info.blocks_skipped++;
            rc = acc_flush(m, &t);
        } else {
            if (t.pw + c->ncols > W)
                rc = acc_flush(m, &t);
            if (t.pw == 0) {
                t.row0 = c->row0;
                t.pc0 = c->col0;
                t.have = c->nrows;
            }
        }
        if (rc < 0)
            break;
        if (!zero || wide) {
            uint64_t col = c->col0 - t.pc0;
            for (uint32_t r = 0; r < c->nrows; r++)
                t.blk_nn &= deinterleave(blk + (size_t)((prow + r) * W + col) * e, m->ct,
                                         t.pstride,
                                         (const uint8_t *)c->data +
                                             (size_t)r * c->ncols * h->ncomp * se,
                                         c->dtype, c->ncols, h->ncomp);
            if (!wide)
                t.pw += c->ncols;
        }
        if (!band_end)
            continue;
        rows += c->nrows;
        if (wide) {
            if (band_zero) {
                /* the band stays out of the panel, which must be contiguous */
                m->info.blocks_skipped++;
                rc = acc_flush(m, &t);
            } else {
                t.have += c->nrows;
                t.pw = N;
                if (t.have >= kflush)
                    rc = acc_flush(m, &t);
            }
        } else {
            rc = acc_flush(m, &t);
        }
    }
    m->info.calls_f64 += t.calls64;
    free(blk);
    free(tmp);
    if (rc == 0 && rows != h->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: %llu of %llu rows", s->name, (unsigned long long)rows,
                       (unsigned long long)h->nrows);
    if (rc < 0) {
        mat_free(&acc);
        return rc;
    }
    int nonneg = !any_negative(acc.d, LUMX_F64, (size_t)(M * N * nc));
    if (product_type(m, nonneg) == LUMX_F64) {
        *x = acc;
    } else {
        /* round once into float32 */
        rc = mat_alloc(m, x, M, N, nc, LUMX_F32, "a product in memory");
        size_t n = (size_t)(M * N * nc);
        for (size_t q = 0; rc == 0 && q < n; q++) {
            double v = ((double *)acc.d)[q];
            if (fabs(v) > FLT_MAX && isfinite(v))
                rc = lumx_fail(LUMX_ERANGE, "%s: an intermediate product overflows float32 (use "
                                            "--exact)",
                               nm(m));
            ((float *)x->d)[q] = (float)v;
        }
        mat_free(&acc);
        if (rc < 0)
            return rc;
    }
    x->nonneg = nonneg;
    return 0;
}

/* x = L · R, both in memory. */
static int multiply(matmul *m, const mat *L, const mat *R, mat *x)
{
    uint32_t nc;
    if (out_ncomp(L->ncomp, R->ncomp, &nc) < 0)
        return lumx_fail(LUMX_EDIM, "%s: %u components against %u", nm(m), L->ncomp, R->ncomp);
    int nonneg = L->nonneg && R->nonneg;
    LUMX_TRY(mat_alloc(m, x, L->rows, R->cols, nc, product_type(m, nonneg), "a product in memory"));
    gemm_ctx g = {m->mo.precision, &m->info.macs_done, &m->info.calls_f64};
    lumx_kern_gemm op = {.prec = m->mo.precision, .m = L->rows, .n = R->cols, .k = L->cols,
                         .at = L->t, .lda = L->cols, .a_nonneg = L->nonneg, .bt = R->t,
                         .ldb = R->cols, .b_nonneg = R->nonneg, .ct = x->t, .ldc = R->cols};
    /* every component's call has the same shape and types */
    size_t cap = lumx_kern_gemm_scratch(&op);
    void *scratch = lumx_malloc(cap ? cap : 1);
    if (!scratch)
        return LUMX_ENOMEM;
    int rc = 0;
    for (uint32_t k = 0; k < nc && rc == 0; k++) {
        op.a = plane(L, k);
        op.b = plane(R, k);
        op.c = plane(x, k);
        rc = gemm(&g, &op, scratch, cap);
    }
    free(scratch);
    size_t n = (size_t)(x->rows * x->cols * nc);
    if (rc == 0 && lumx_find_nonfinite(x->d, x->t, n) < n)
        rc = lumx_fail(LUMX_ERANGE, "%s: an intermediate product overflows (use --exact)", nm(m));
    x->nonneg = nonneg;
    return rc;
}

static int materialize(matmul *m, size_t i, size_t j, mat *x)
{
    if (i == j)
        return load_leaf(m, i, x);
    size_t k = (size_t)m->split[i][j];
    mat L = {0};
    LUMX_TRY(materialize(m, i, k, &L));
    int rc;
    if (k + 1 == j) {
        rc = accumulate(m, &L, j, x);
    } else {
        mat R = {0};
        rc = materialize(m, k + 1, j, &R);
        if (rc == 0)
            rc = multiply(m, &L, &R, x);
        mat_free(&R);
    }
    mat_free(&L);
    if (rc < 0)
        mat_free(x); /* what accumulate or multiply had made of it */
    return rc;
}

/* ---- streaming: output row block = ops[0] rows · R ------------------------------------ */

/* o[3j + k] = plane k[j]: RGB rows from three component planes. */
LUMX_VECTORIZE static void interleave3(float *restrict o, const float *restrict a,
                                       const float *restrict b, const float *restrict c, size_t n)
{
    for (size_t j = 0; j < n; j++) {
        o[3 * j] = a[j];
        o[3 * j + 1] = b[j];
        o[3 * j + 2] = c[j];
    }
}

static int block_job(void *arg)
{
    mslot *sl = arg;
    matmul *m = sl->mm;
    const mat *R = &m->R;
    const lumx_header *h = &m->base.hdr;
    const uint32_t nc = h->ncomp;
    const uint64_t N = h->ncols, K = m->K, nnz = R->nnz;
    const size_t e = ts(m->ct), oe = lumx_dtype_size(h->dtype);
    const uint64_t pstride = (uint64_t)BLOCK_ROWS * K;
    const lumx_dtype tt = m->tmp_t;
    gemm_ctx g = {m->mo.precision, &sl->macs, &sl->calls64};
    sl->macs = 0;
    sl->calls64 = 0;
    /* rows of the block that are not all zero */
    uint64_t nzr = 0;
    for (uint64_t r = 0; r < sl->nrows; r++) {
        int nz = 0;
        for (uint32_t k = 0; k < m->in_comp && !nz; k++)
            nz = !lumx_all_zero((const uint8_t *)sl->in + (size_t)(k * pstride + r * K) * e,
                                m->ct, (size_t)K);
        if (nz)
            sl->nzrow[nzr++] = r;
    }
    sl->rows_skipped = sl->nrows - nzr;
    sl->out_zero = nzr == 0 || nnz == 0;
    const int part = sl->col_lo > 0 || sl->col_hi < N;
    /* dark columns (nights): the float32 interleave below writes their zeros
     * between the lit ones, so that each output value is written once */
    const int gaps = nnz < N && nnz > 0 && nzr == sl->nrows && !part && tt == LUMX_F32 &&
                     h->dtype == LUMX_F32;
    if ((nzr < sl->nrows || nnz < N || sl->out_zero || part) && !gaps)
        memset(sl->out, 0, (size_t)sl->nrows * N * nc * oe);
    if (sl->out_zero)
        return 0;
    if (nzr < sl->nrows) /* compact the rows, ascending so nothing is overwritten early */
        for (uint32_t k = 0; k < m->in_comp; k++)
            for (uint64_t q = 0; q < nzr; q++)
                if (sl->nzrow[q] != q)
                    memmove((uint8_t *)sl->in + (size_t)(k * pstride + q * K) * e,
                            (uint8_t *)sl->in + (size_t)(k * pstride + sl->nzrow[q] * K) * e,
                            (size_t)K * e);
    /* Column chunks of R: the GEMM results of all components for one chunk
     * stay in cache while they are interleaved into the output, which is
     * then written once. */
    int bad = 0;
    size_t ts_t = ts(tt);
    for (uint64_t c0 = 0; c0 < nnz; c0 += OUT_COLS) {
        uint64_t cn = LUMX_MIN(OUT_COLS, nnz - c0);
        /* a distributed run wants some columns: skip the chunks that hold
         * none of them (the others are the same calls as in one process) */
        if (part) {
            uint64_t first = nnz == N ? c0 : R->nzcol[c0];
            uint64_t last = nnz == N ? c0 + cn - 1 : R->nzcol[c0 + cn - 1];
            if (last < sl->col_lo || first >= sl->col_hi)
                continue;
        }
        for (uint32_t k = 0; k < nc; k++) {
            uint32_t ka = m->in_comp == 1 ? 0 : k;
            const uint8_t *a = (const uint8_t *)sl->in + (size_t)(ka * pstride) * e;
            const uint8_t *b = (const uint8_t *)plane(R, k) + (size_t)c0 * ts(R->t);
            uint8_t *t = (uint8_t *)sl->tmp + (size_t)k * BLOCK_ROWS * OUT_COLS * ts_t;
            lumx_kern_gemm op = {.prec = m->mo.precision, .m = nzr, .n = cn, .k = K, .a = a,
                                 .at = m->ct, .lda = K, .a_nonneg = sl->in_nonneg, .b = b,
                                 .bt = R->t, .ldb = nnz, .b_nonneg = R->nonneg, .c = t, .ct = tt,
                                 .ldc = cn};
            LUMX_TRY(gemm(&g, &op, sl->scratch, SLOT_SCRATCH));
        }
        for (uint64_t q = 0; q < nzr; q++) {
            uint64_t r = sl->nzrow[q];
            if (tt == LUMX_F32 && h->dtype == LUMX_F32) {
                float *o = (float *)sl->out + r * N * nc;
                const float *t0 = (const float *)sl->tmp + q * cn;
                const size_t kst = (size_t)BLOCK_ROWS * OUT_COLS;
                /* the planes checked where they are contiguous, then
                 * interleaved: both loops vectorise */
                for (uint32_t k = 0; k < nc; k++)
                    bad |= lumx_any_nonfinite_f32(t0 + k * kst, (size_t)cn);
                if (nnz == N && nc == 3)
                    interleave3(o + c0 * 3, t0, t0 + kst, t0 + 2 * kst, (size_t)cn);
                else if (gaps) {
                    uint64_t from = c0 == 0 ? 0 : R->nzcol[c0 - 1] + 1;
                    for (uint64_t j = 0; j < cn; j++) {
                        uint64_t col = R->nzcol[c0 + j];
                        for (uint64_t z = from * nc; z < col * nc; z++)
                            o[z] = 0;
                        for (uint32_t k = 0; k < nc; k++)
                            o[col * nc + k] = t0[k * kst + j];
                        from = col + 1;
                    }
                    if (c0 + cn == nnz)
                        for (uint64_t z = from * nc; z < N * nc; z++)
                            o[z] = 0;
                } else
                    for (uint64_t j = 0; j < cn; j++) {
                        uint64_t col = nnz == N ? c0 + j : R->nzcol[c0 + j];
                        for (uint32_t k = 0; k < nc; k++)
                            o[col * nc + k] = t0[k * kst + j];
                    }
            } else {
                for (uint64_t j = 0; j < cn; j++) {
                    uint64_t col = nnz == N ? c0 + j : R->nzcol[c0 + j];
                    for (uint32_t k = 0; k < nc; k++) {
                        size_t ti = (size_t)k * BLOCK_ROWS * OUT_COLS + q * cn + j;
                        double v = tt == LUMX_F32 ? (double)((const float *)sl->tmp)[ti]
                                                  : ((const double *)sl->tmp)[ti];
                        size_t o = (size_t)((r * N + col) * nc + k);
                        if (h->dtype == LUMX_F32) {
                            if (fabs(v) > FLT_MAX && isfinite(v))
                                v = INFINITY; /* an overflow, reported below */
                            ((float *)sl->out)[o] = (float)v;
                        } else {
                            ((double *)sl->out)[o] = v;
                        }
                        bad |= !isfinite(v);
                    }
                }
            }
        }
    }
    if (bad && !m->o.allow_nonfinite) {
        size_t n = (size_t)sl->nrows * N * nc;
        size_t at = lumx_find_nonfinite(sl->out, h->dtype, n);
        uint64_t el = at / nc;
        return lumx_fail(LUMX_ERANGE,
                         "%s: the product overflows %s at row %llu column %llu (use --exact "
                         "--dtype float64)",
                         nm(m), lumx_dtype_name(h->dtype), (unsigned long long)(sl->row0 + el / N),
                         (unsigned long long)(el % N));
    }
    return 0;
}

/* Fill a slot with the next BLOCK_ROWS rows of ops[0] (gathered across its
 * row blocks) and queue its GEMMs.  Returns 1, or 0 at the end. */
static int submit_next(matmul *m)
{
    lumx_source *a = m->ops[0];
    mslot *sl = &m->slots[(m->head + m->count) % m->nslots];
    const size_t e = ts(m->ct);
    const uint64_t pstride = (uint64_t)BLOCK_ROWS * m->K;
    uint32_t got = 0;
    int nn = 1;
    while (got < BLOCK_ROWS) {
        if (!m->rbcur || m->rboff == m->rbcur->nrows) {
            int rc = lumx_rowblocks_next(m->rb, &m->rbcur);
            if (rc < 0)
                return rc;
            if (rc == 0) {
                m->rbcur = NULL;
                m->in_done = 1;
                break;
            }
            m->rboff = 0;
            size_t n = (size_t)m->rbcur->nrows * m->K * m->in_comp;
            LUMX_TRY(check_finite(m, a, m->rbcur->data, m->rbcur->dtype, n, m->rbcur->row0, m->K,
                                  m->in_comp));
        }
        uint64_t take = LUMX_MIN(BLOCK_ROWS - got, m->rbcur->nrows - m->rboff);
        const uint8_t *src = (const uint8_t *)m->rbcur->data +
                             (size_t)(m->rboff * m->K * m->in_comp) * ts(m->rbcur->dtype);
        if (got == 0)
            sl->row0 = m->rbcur->row0 + m->rboff;
        nn &= deinterleave((uint8_t *)sl->in + (size_t)(got * m->K) * e, m->ct, pstride, src,
                           m->rbcur->dtype, (size_t)(take * m->K), m->in_comp);
        got += (uint32_t)take;
        m->rboff += take;
    }
    if (got == 0)
        return 0;
    sl->nrows = got;
    sl->in_nonneg = nn;
    sl->col_lo = 0;
    sl->col_hi = m->base.hdr.ncols;
    sl->busy = 1;
    m->count++;
    lumx_pool_submit(m->pool, &sl->job, block_job, sl);
    return 1;
}

static int yield_tile(matmul *m, const uint8_t *block, uint64_t row0, uint32_t nrows, int zero,
                      const lumx_chunk **out)
{
    lumx_chunk *c = &m->chunk;
    m->cur_col += lumx_chunk_cut_rows(c, &m->base.hdr, row0, nrows, m->cur_col, block, m->tile);
    c->zero = zero;
    /* block_job checked every value (unless non-finite values are allowed) */
    c->finite = !m->o.allow_nonfinite;
    *out = c;
    return 1;
}

/* The whole product in memory: emit it tile by tile, interleaving. */
static int emit_memory(matmul *m, const lumx_chunk **out)
{
    const lumx_header *h = &m->base.hdr;
    if (m->cur_col >= h->ncols) {
        m->emit_row += h->tile_rows;
        m->cur_col = 0;
    }
    if (m->emit_row >= h->nrows)
        return 0;
    uint32_t nr = (uint32_t)LUMX_MIN(h->tile_rows, h->nrows - m->emit_row);
    uint64_t c0 = m->cur_col, ncl = LUMX_MIN(h->tile_cols, h->ncols - c0);
    for (uint32_t r = 0; r < nr; r++)
        for (uint64_t c = 0; c < ncl; c++)
            for (uint32_t k = 0; k < h->ncomp; k++) {
                size_t src = (size_t)((m->emit_row + r) * h->ncols + c0 + c);
                double v = m->P.t == LUMX_F32 ? (double)((const float *)plane(&m->P, k))[src]
                                              : ((const double *)plane(&m->P, k))[src];
                size_t o = (size_t)((r * ncl + c) * h->ncomp + k);
                if (h->dtype == LUMX_F32) {
                    if (fabs(v) > FLT_MAX && isfinite(v))
                        return lumx_fail(LUMX_ERANGE, "%s: the product overflows float32 at row "
                                                      "%llu (use --dtype float64)",
                                         nm(m), (unsigned long long)(m->emit_row + r));
                    ((float *)m->tile)[o] = (float)v;
                } else {
                    ((double *)m->tile)[o] = v;
                }
            }
    m->chunk = (lumx_chunk){.row0 = m->emit_row, .col0 = c0, .nrows = nr, .ncols = (uint32_t)ncl,
                            .ncomp = h->ncomp, .dtype = h->dtype, .data = m->tile,
                            .finite = !m->o.allow_nonfinite &&
                                      lumx_find_nonfinite(m->tile, h->dtype,
                                                          (size_t)nr * ncl * h->ncomp) ==
                                          (size_t)nr * ncl * h->ncomp};
    m->cur_col += ncl;
    *out = &m->chunk;
    return 1;
}

static int start(matmul *m);

static int mm_next(lumx_source *s, const lumx_chunk **out)
{
    matmul *m = (matmul *)s;
    const lumx_header *h = &s->hdr;
    if (!m->planned)
        LUMX_TRY(start(m));
    if (!m->stream_left)
        return emit_memory(m, out);
    if (m->cur && m->cur_col < h->ncols)
        return yield_tile(m, m->cur->out, m->cur->row0, m->cur->nrows, m->cur->out_zero, out);
    if (m->cur) {
        m->cur->busy = 0;
        m->head = (m->head + 1) % m->nslots;
        m->count--;
        m->cur = NULL;
    }
    while (m->count < m->nslots && !m->in_done) {
        int rc = submit_next(m);
        if (rc < 0)
            return rc;
        if (rc == 0)
            break;
    }
    if (m->count == 0) {
        m->base.hdr.nrows = m->ops[0]->hdr.nrows;
        return 0;
    }
    mslot *sl = &m->slots[m->head];
    int rc = lumx_pool_wait(m->pool, &sl->job);
    m->info.macs_done += sl->macs;
    m->info.calls_f64 += sl->calls64;
    m->info.rows_skipped += sl->rows_skipped;
    if (rc < 0) {
        sl->busy = 0;
        return rc;
    }
    m->cur = sl;
    m->cur_col = 0;
    return yield_tile(m, sl->out, sl->row0, sl->nrows, sl->out_zero, out);
}

/* Choose how to run the root (the order, streaming or not). */
static int start_plan(matmul *m)
{
    m->planned = 1;
    lumx_kern_blas_init();
    const lumx_header *h = &m->base.hdr;
    size_t n = m->nops;
    unsigned threads = lumx_opts_threads(&m->o);
    LUMX_TRY(lumx_pool_new(&m->pool, threads > 1 ? threads : 0));
    /* Stream ops[0] when the cheapest order starts with it, and also when the
     * output is too big to hold (then A1 · (rest) is the only way). */
    uint64_t rows = h->nrows == LUMX_UNKNOWN ? UINT64_MAX / 64 : h->nrows;
    double out_bytes = (double)rows * (double)h->ncols * h->ncomp * (double)ts(m->ct);
    m->stream_left = m->split[0][n - 1] == 0 || out_bytes > (double)lumx_opts_mem(&m->o) / 2;
    if (m->stream_left)
        m->split[0][n - 1] = 0;
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    order_string(m, 0, n - 1, &b);
    char *ord = lumx_sbuf_take(&b, NULL);
    if (ord) {
        snprintf(m->info.order, sizeof m->info.order, "%s", ord);
        free(ord);
    }
    return 0;
}

/* Streaming: hold the rest (R), set up the row-block slots. */
static int start_stream(matmul *m)
{
    const lumx_header *h = &m->base.hdr;
    size_t n = m->nops;
    unsigned threads = lumx_opts_threads(&m->o);
    LUMX_TRY(materialize(m, 1, n - 1, &m->R));
    LUMX_TRY(compact_cols(&m->R));
    m->info.cols_skipped = m->R.full_cols - m->R.nnz;
    m->in_comp = m->ops[0]->hdr.ncomp;
    m->K = m->ops[0]->hdr.ncols;
    m->tmp_t = m->ct == LUMX_F64 || h->dtype == LUMX_F64 ? LUMX_F64 : LUMX_F32;
    LUMX_TRY(lumx_rowblocks_new(&m->rb, m->ops[0], &m->o));
    m->nslots = threads + 2;
    uint64_t per = (uint64_t)BLOCK_ROWS * (m->K * m->in_comp * ts(m->ct) +
                                           h->ncols * h->ncomp * lumx_dtype_size(h->dtype) +
                                           OUT_COLS * (h->ncomp * ts(m->tmp_t) + 4 + 8) + 8);
    LUMX_TRY(lumx_budget_check(per * m->nslots, &m->o, nm(m), "the product's row blocks"));
    m->slots = lumx_calloc(m->nslots, sizeof *m->slots);
    if (!m->slots)
        return LUMX_ENOMEM;
    for (unsigned q = 0; q < m->nslots; q++) {
        mslot *sl = &m->slots[q];
        sl->mm = m;
        sl->in = lumx_malloc_array((size_t)BLOCK_ROWS * m->K * m->in_comp + 1, ts(m->ct));
        sl->out = lumx_malloc_array((size_t)BLOCK_ROWS * h->ncols * h->ncomp + 1,
                                    lumx_dtype_size(h->dtype));
        sl->tmp = lumx_malloc_array((size_t)BLOCK_ROWS * OUT_COLS * h->ncomp, ts(m->tmp_t));
        sl->scratch = lumx_malloc(SLOT_SCRATCH);
        sl->nzrow = lumx_malloc_array(BLOCK_ROWS, sizeof *sl->nzrow);
        if (!sl->in || !sl->out || !sl->tmp || !sl->scratch || !sl->nzrow)
            return LUMX_ENOMEM;
    }
    return 0;
}

/* Choose how to run the root; materialise what must be in memory. */
static int start(matmul *m)
{
    LUMX_TRY(start_plan(m));
    if (!m->stream_left)
        return materialize(m, 0, m->nops - 1, &m->P);
    return start_stream(m);
}

static void mm_destroy(lumx_source *s)
{
    matmul *m = (matmul *)s;
    for (unsigned q = 0; m->slots && q < m->nslots; q++)
        if (m->slots[q].busy)
            (void)lumx_pool_wait(m->pool, &m->slots[q].job);
    lumx_pool_free(m->pool);
    for (unsigned q = 0; m->slots && q < m->nslots; q++) {
        free(m->slots[q].in);
        free(m->slots[q].out);
        free(m->slots[q].tmp);
        free(m->slots[q].scratch);
        free(m->slots[q].nzrow);
    }
    free(m->slots);
    lumx_rowblocks_free(m->rb);
    mat_free(&m->R);
    mat_free(&m->P);
    free(m->tile);
    for (size_t i = 0; i < m->nops; i++)
        lumx_source_free(m->ops[i]);
    lumx_source_base_free(s);
    free(m);
}

static int mm_select(lumx_source *s, const lumx_range *rows, size_t nrows,
                     const lumx_range *cols, size_t ncols, const lumx_opts *o);
static int mm_nonzero_cols(lumx_source *s, lumx_range **out, size_t *n);
static const lumx_source_ops mm_ops = {"matmul", mm_next, NULL, mm_destroy};
static const lumx_source_hooks mm_hooks = {mm_select, mm_nonzero_cols};

int lumx_matmul_new(lumx_source **out, lumx_source **ops, size_t n, const lumx_matmul_opts *mo,
                    const lumx_opts *o)
{
    *out = NULL;
    matmul *m = n >= 2 && n <= MAXOPS ? lumx_calloc(1, sizeof *m) : NULL;
    if (!m) {
        for (size_t i = 0; i < n; i++)
            lumx_source_free(ops[i]);
        return n >= 2 && n <= MAXOPS ? LUMX_ENOMEM
                                     : lumx_fail(LUMX_EARG, "matmul needs 2..%d operands, got %zu",
                                                 MAXOPS, n);
    }
    for (size_t i = 0; i < n; i++)
        m->ops[i] = ops[i];
    m->nops = n;
    if (mo)
        m->mo = *mo;
    if (o)
        m->o = *o;
    else
        lumx_opts_init(&m->o);
    int rc = lumx_source_base_init(&m->base, &mm_ops, "matmul");
    m->base.hooks = &mm_hooks;
    lumx_header *h = &m->base.hdr;
    uint32_t nc = 1;
    int any64 = 0;
    for (size_t i = 0; rc == 0 && i < n; i++) {
        const lumx_header *hi = &ops[i]->hdr;
        any64 |= hi->dtype == LUMX_F64;
        if (i > 0 && hi->nrows == LUMX_UNKNOWN)
            rc = lumx_fail(LUMX_EARG, "%s: operand %zu needs a known row count (only the first "
                                      "operand may be a stream of unknown length)",
                           ops[i]->name, i + 1);
        else if (out_ncomp(nc, hi->ncomp, &nc) < 0)
            rc = lumx_fail(LUMX_EDIM, "%s: operand %zu has %u components where the others have "
                                      "%u (n x n multiplies per channel; 1 broadcasts)",
                           ops[i]->name, i + 1, hi->ncomp, nc);
        if (rc == 0 && i > 0) {
            const lumx_header *hp = &ops[i - 1]->hdr;
            if (hp->ncols != hi->nrows)
                rc = lumx_fail(LUMX_EDIM, "operand %zu (%s) has %llu columns but operand %zu (%s) "
                                          "has %llu rows",
                               i, ops[i - 1]->name, (unsigned long long)hp->ncols, i + 1,
                               ops[i]->name, (unsigned long long)hi->nrows);
            else if (!m->mo.force &&
                     lumx_axis_chain(&hp->cols, hp->ncols, &hi->rows, hi->nrows) < 0)
                rc = lumx_fail_prefix(LUMX_EDIM, "%s . %s (use --force-chain to multiply anyway)",
                                      ops[i - 1]->name, ops[i]->name);
        }
    }
    if (rc == 0) {
        m->ct = m->mo.precision == LUMX_PREC_EXACT || any64 ? LUMX_F64 : LUMX_F32;
        const lumx_header *h0 = &ops[0]->hdr, *hl = &ops[n - 1]->hdr;
        h->nrows = h0->nrows;
        h->ncols = hl->ncols;
        h->ncomp = nc;
        h->dtype = m->o.dtype ? m->o.dtype : any64 ? LUMX_F64 : LUMX_F32;
        rc = lumx_axis_copy(&h->rows, &h0->rows);
        if (rc == 0)
            rc = lumx_axis_copy(&h->cols, &hl->cols);
        /* units: coefficient matrices carry the units of what they multiply */
        lumx_units u = LUMX_UNITS_COEFF;
        for (size_t i = 0; i < n; i++) {
            lumx_units ui = ops[i]->hdr.units;
            if (ui == LUMX_UNITS_COEFF)
                continue;
            u = u == LUMX_UNITS_COEFF ? ui : LUMX_UNITS_UNKNOWN;
        }
        h->units = u;
        h->comps = LUMX_COMPS_UNKNOWN;
        for (size_t i = 0; i < n; i++)
            if (ops[i]->hdr.ncomp == nc && ops[i]->hdr.comps != LUMX_COMPS_UNKNOWN)
                h->comps = ops[i]->hdr.comps;
        h->tile_rows = BLOCK_ROWS;
        h->tile_cols = (uint32_t)LUMX_MIN(m->o.tile_cols ? m->o.tile_cols : 1024, h->ncols);
        if (rc == 0 && (rc = lumx_header_check(h)) < 0)
            lumx_fail_prefix(rc, "matmul output");
    }
    if (rc == 0) {
        plan_order(m);
        m->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols * h->ncomp,
                                    lumx_dtype_size(h->dtype));
        if (!m->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        mm_destroy(&m->base);
        return rc;
    }
    *out = &m->base;
    return 0;
}

int lumx_matmul_info_get(const lumx_source *s, lumx_matmul_info *info)
{
    if (s->ops != &mm_ops)
        return lumx_fail(LUMX_EARG, "%s: not a matmul", s->name);
    *info = ((const matmul *)s)->info;
    return 0;
}

/* ---- selections pushed down (the select and nonzero_cols hooks) ------------------------ */

static uint64_t ranges_total(const lumx_range *r, size_t n)
{
    uint64_t t = 0;
    for (size_t i = 0; i < n; i++)
        t += r[i].count;
    return t;
}

/* Position of output column c among the kept ranges, or UINT64_MAX. */
static uint64_t kept_pos(const lumx_range *r, size_t n, uint64_t c)
{
    uint64_t base = 0;
    for (size_t i = 0; i < n; i++) {
        if (c >= r[i].first && c < r[i].first + r[i].count)
            return base + (c - r[i].first);
        base += r[i].count;
    }
    return UINT64_MAX;
}

/* The select hook: push a selection into a product that has not emitted
 * anything (rows into the streamed first operand, columns into the last or
 * the held right factor). */
static int mm_select(lumx_source *s, const lumx_range *rows, size_t nrows,
                     const lumx_range *cols, size_t ncols, const lumx_opts *o)
{
    matmul *m = (matmul *)s;
    lumx_header *h = &s->hdr;
    if (m->cur || m->count || m->emit_row || m->cur_col || (m->planned && !m->stream_left) ||
        (rows && m->rbcur))
        return 0; /* too late, or held whole: an ordinary slice is as good */
    if (rows) {
        lumx_source *w;
        lumx_source *first = m->ops[0];
        m->ops[0] = NULL;
        int rc = lumx_slice_new(&w, first, rows, nrows, NULL, 0, o);
        if (rc < 0)
            return rc; /* the product is unusable now; the caller frees it */
        m->ops[0] = w;
        if (m->rb) {
            lumx_rowblocks_free(m->rb);
            m->rb = NULL;
            LUMX_TRY(lumx_rowblocks_new(&m->rb, w, &m->o));
        }
        h->nrows = w->hdr.nrows;
        lumx_axis_free(&h->rows);
        LUMX_TRY(lumx_axis_copy(&h->rows, &w->hdr.rows));
    }
    if (cols) {
        lumx_axis ax;
        LUMX_TRY(lumx_axis_slice(&ax, &h->cols, cols, ncols));
        lumx_axis_free(&h->cols);
        h->cols = ax;
        if (!m->planned) {
            size_t n = m->nops;
            lumx_source *w, *last = m->ops[n - 1];
            m->ops[n - 1] = NULL;
            int rc = lumx_slice_new(&w, last, NULL, 0, cols, ncols, o);
            if (rc < 0)
                return rc;
            m->ops[n - 1] = w;
        } else {
            /* R is held: keep its columns that are selected, renumbered */
            mat *R = &m->R;
            size_t e = ts(R->t);
            uint64_t nk = 0;
            uint64_t *pos = lumx_malloc_array(R->nnz + 1, sizeof *pos);
            if (!pos)
                return LUMX_ENOMEM;
            for (uint64_t j = 0; j < R->nnz; j++)
                pos[j] = kept_pos(cols, ncols, R->nzcol[j]);
            for (uint64_t j = 0; j < R->nnz; j++)
                nk += pos[j] != UINT64_MAX;
            /* repack plane by plane; writes never overtake reads (nk <= cols) */
            uint8_t *base = R->d;
            for (uint32_t k = 0; k < R->ncomp; k++) {
                const uint8_t *src = base + (size_t)(k * R->rows * R->cols) * e;
                uint8_t *dst = base + (size_t)(k * R->rows * nk) * e;
                for (uint64_t r = 0; r < R->rows; r++)
                    for (uint64_t j = 0; j < R->nnz; j++)
                        if (pos[j] != UINT64_MAX) {
                            memmove(dst, src + (size_t)(r * R->cols + j) * e, e);
                            dst += e;
                        }
            }
            nk = 0;
            for (uint64_t j = 0; j < R->nnz; j++)
                if (pos[j] != UINT64_MAX)
                    R->nzcol[nk++] = pos[j];
            R->nnz = nk;
            R->cols = nk;
            free(pos);
        }
        h->ncols = ranges_total(cols, ncols);
        h->tile_cols = (uint32_t)LUMX_MIN(h->tile_cols, h->ncols);
    }
    if (!m->planned)
        plan_order(m);
    return 1;
}

/* The nonzero_cols hook: from the held right factor, without computing. */
static int mm_nonzero_cols(lumx_source *s, lumx_range **out, size_t *n)
{
    matmul *m = (matmul *)s;
    if (!m->planned)
        LUMX_TRY(start(m));
    *out = NULL;
    *n = 0;
    size_t cap = 0;
    if (m->stream_left) {
        for (uint64_t j = 0; j < m->R.nnz; j++) {
            uint64_t c = m->R.nzcol[j];
            if (*n && (*out)[*n - 1].first + (*out)[*n - 1].count == c) {
                (*out)[*n - 1].count++;
                continue;
            }
            if (*n == cap) {
                cap = cap ? cap * 2 : 64;
                lumx_range *r = lumx_realloc(*out, cap * sizeof *r);
                if (!r) {
                    free(*out);
                    *out = NULL;
                    return LUMX_ENOMEM;
                }
                *out = r;
            }
            (*out)[(*n)++] = (lumx_range){c, 1};
        }
        return 1;
    }
    /* held whole: scan it */
    const mat *P = &m->P;
    for (uint64_t c = 0; c < P->cols; c++) {
        int nz = 0;
        for (uint32_t k = 0; k < P->ncomp && !nz; k++)
            for (uint64_t r = 0; r < P->rows && !nz; r++) {
                size_t q = (size_t)(r * P->cols + c);
                nz = P->t == LUMX_F32 ? ((const float *)plane(P, k))[q] != 0
                                      : ((const double *)plane(P, k))[q] != 0;
            }
        if (!nz)
            continue;
        if (*n && (*out)[*n - 1].first + (*out)[*n - 1].count == c) {
            (*out)[*n - 1].count++;
            continue;
        }
        if (*n == cap) {
            cap = cap ? cap * 2 : 64;
            lumx_range *r = lumx_realloc(*out, cap * sizeof *r);
            if (!r) {
                free(*out);
                *out = NULL;
                return LUMX_ENOMEM;
            }
            *out = r;
        }
        (*out)[(*n)++] = (lumx_range){c, 1};
    }
    return 1;
}

/* ---- distributed runs (src/mpi/mpi_product.c) ------------------------------------------ */

int lumx__matmul_dist_start(lumx_source *s, lumx__mm_layout *lay)
{
    memset(lay, 0, sizeof *lay);
    if (s->ops != &mm_ops)
        return 0;
    matmul *m = (matmul *)s;
    if (m->cur || m->count || m->emit_row || m->rbcur)
        return lumx_fail(LUMX_EARG, "%s: the product has started streaming", nm(m));
    if (!m->planned) {
        LUMX_TRY(start_plan(m));
        if (!m->stream_left || m->ops[0]->hdr.nrows == LUMX_UNKNOWN ||
            !lumx_source_can_read(m->ops[0])) {
            /* not dealt out: leave the product as it was, for mm_next */
            m->planned = 0;
            lumx_pool_free(m->pool);
            m->pool = NULL;
            return 0;
        }
    }
    if (!m->stream_left || m->ops[0]->hdr.nrows == LUMX_UNKNOWN ||
        !lumx_source_can_read(m->ops[0]))
        return 0;
    if (!m->slots)
        LUMX_TRY(start_stream(m));
    lay->nrows = m->base.hdr.nrows;
    lay->block_rows = BLOCK_ROWS;
    lay->nblocks = (lay->nrows + BLOCK_ROWS - 1) / BLOCK_ROWS;
    lay->K = m->K;
    lay->in_row_bytes = m->K * m->in_comp * lumx_dtype_size(m->ops[0]->hdr.dtype);
    lay->nnz = m->R.nnz;
    lay->nzcol = m->R.nzcol;
    lay->ncols = m->base.hdr.ncols;
    return 1;
}

/* Read row block b of the first operand (by random access) into a slot, as
 * submit_next would gather it. */
static int dist_fill(matmul *m, mslot *sl, uint64_t b, uint8_t *stage)
{
    lumx_source *a = m->ops[0];
    const lumx_header *ah = &a->hdr;
    uint64_t r0 = b * BLOCK_ROWS;
    if (r0 >= ah->nrows)
        return lumx_fail(LUMX_EARG, "%s: row block %llu is past the end", nm(m),
                         (unsigned long long)b);
    uint32_t nr = (uint32_t)LUMX_MIN(BLOCK_ROWS, ah->nrows - r0);
    int zero = 0;
    LUMX_TRY(lumx_source_read(a, r0, 0, nr, m->K, stage, &zero));
    size_t n = (size_t)nr * m->K * m->in_comp;
    LUMX_TRY(check_finite(m, a, stage, ah->dtype, n, r0, m->K, m->in_comp));
    sl->in_nonneg = deinterleave(sl->in, m->ct, (uint64_t)BLOCK_ROWS * m->K, stage, ah->dtype,
                                 (size_t)nr * m->K, m->in_comp);
    sl->row0 = r0;
    sl->nrows = nr;
    return 0;
}

int lumx__matmul_dist_nonzero_rows(lumx_source *s, uint64_t b, uint32_t *nzr)
{
    matmul *m = (matmul *)s;
    *nzr = 0;
    if (s->ops != &mm_ops || !m->slots)
        return lumx_fail(LUMX_EARG, "%s: not a distributed product", s->name);
    lumx_source *a = m->ops[0];
    uint64_t r0 = b * BLOCK_ROWS;
    uint32_t nr = (uint32_t)LUMX_MIN(BLOCK_ROWS, a->hdr.nrows - r0);
    size_t row = (size_t)m->K * m->in_comp;
    uint8_t *buf = lumx_malloc_array((size_t)nr * row + 1, lumx_dtype_size(a->hdr.dtype));
    if (!buf)
        return LUMX_ENOMEM;
    int zero = 0;
    int rc = lumx_source_read(a, r0, 0, nr, m->K, buf, &zero);
    for (uint32_t r = 0; rc == 0 && !zero && r < nr; r++)
        *nzr += !lumx_all_zero(buf + (size_t)r * row * lumx_dtype_size(a->hdr.dtype),
                               a->hdr.dtype, row);
    free(buf);
    return rc;
}

int lumx__matmul_dist_run(lumx_source *s, const lumx__mm_unit *u, size_t n, lumx__mm_emit emit,
                          void *ud)
{
    matmul *m = (matmul *)s;
    if (s->ops != &mm_ops || !m->slots)
        return lumx_fail(LUMX_EARG, "%s: not a distributed product", s->name);
    const lumx_header *h = &s->hdr;
    uint8_t *stage = lumx_malloc_array((size_t)BLOCK_ROWS * m->K * m->in_comp + 1,
                                       lumx_dtype_size(m->ops[0]->hdr.dtype));
    if (!stage)
        return LUMX_ENOMEM;
    size_t next = 0, done = 0;
    int rc = 0;
    while (rc == 0 && done < n) {
        while (rc == 0 && m->count < m->nslots && next < n) {
            mslot *sl = &m->slots[(m->head + m->count) % m->nslots];
            if ((rc = dist_fill(m, sl, u[next].block, stage)) < 0)
                break;
            sl->col_lo = LUMX_MIN(u[next].col_lo, h->ncols);
            sl->col_hi = LUMX_MIN(u[next].col_hi, h->ncols);
            sl->busy = 1;
            m->count++;
            next++;
            lumx_pool_submit(m->pool, &sl->job, block_job, sl);
        }
        if (m->count == 0)
            break;
        mslot *sl = &m->slots[m->head];
        int jrc = lumx_pool_wait(m->pool, &sl->job);
        sl->busy = 0;
        m->head = (m->head + 1) % m->nslots;
        m->count--;
        m->info.macs_done += sl->macs;
        m->info.calls_f64 += sl->calls64;
        m->info.rows_skipped += sl->rows_skipped;
        if (rc == 0 && jrc < 0)
            rc = jrc;
        if (rc == 0) {
            lumx_chunk c = {.row0 = sl->row0, .col0 = 0, .nrows = sl->nrows,
                            .ncols = (uint32_t)h->ncols, .ncomp = h->ncomp, .dtype = h->dtype,
                            .zero = sl->out_zero, .finite = !m->o.allow_nonfinite,
                            .data = sl->out};
            rc = emit(ud, done, &c);
        }
        done++;
    }
    /* on an error, let the jobs still queued finish before the caller frees */
    while (m->count) {
        mslot *sl = &m->slots[m->head];
        (void)lumx_pool_wait(m->pool, &sl->job);
        sl->busy = 0;
        m->head = (m->head + 1) % m->nslots;
        m->count--;
    }
    free(stage);
    return rc;
}
