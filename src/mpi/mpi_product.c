/* SPDX-License-Identifier: MIT */
/*
 * Distributed products: the output of a streamed matmul dealt to ranks.
 *
 * Work units are (row block b, column group g) of the output, in the
 * canonical tile order: row blocks of the product's 256 rows (the streamed
 * first operand's blocks), column groups of the LMX tile width (or of 1024
 * columns for Radiance output).  A unit's work is (non-zero rows of the first
 * operand in b) x (non-zero columns of the product in g) x K: night columns
 * and rows that see no window cost nothing.  Every rank counts the non-zero
 * rows of 1/P of the blocks, the counts are exchanged, and the units are
 * dealt in contiguous runs of about equal work (whole row blocks when there
 * are at least 4 a rank, else single column groups: few rows are dealt by
 * timesteps).  A rank computes its runs block by block through the product's
 * own GEMM calls (lumx__matmul_dist_run), so every value is the bytes one
 * process computes, and appends each unit's bytes to its part file: an LMX
 * tile record (compressed as the LMX writer compresses), or the rows of the
 * group as Radiance float/double.
 *
 * The output is one file written by rank 0 from the parts (per-rank parts
 * plus a merge, not MPI-IO): the parts must survive a dead rank anyway (for
 * --resume), LMX tile sizes are known only once compressed, and the merge
 * makes the file appear under its name only when complete, through the same
 * atomic output as one process.  Its cost is one more copy of the (already
 * compressed) output through rank 0; see bench/mpi_model.md.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../formats/fmt_lmx.h"
#include "../common/source_internal.h"
#include "../ops/ops_internal.h"
#include "mpi_internal.h"

typedef struct pctx {
    lumx_source *prod;
    const lumx_header *ph; /* the product's header */
    lumx_format f;
    lumx_dtype out_t; /* element type of the stored bytes */
    uint64_t CW, ncg, N;
    int level;
    const lumx_mpi_opts *mo;
    const lumx_opts *o;
    mwork *w;
    const lumx__mm_unit *seg;
    uint64_t *locs; /* unit, off, len, aux per unit done here */
    size_t nlocs, caplocs;
    uint8_t *tile, *shuf, *rec, *conv;
    size_t tilecap, reccap;
    ZSTD_CCtx *cctx;
    uint64_t hook_count;
    lumx_mpi_stats *st;
    uint64_t in_row_bytes;
} pctx;

/* One unit's bytes: the tile record (LMX) or the group's rows (Radiance). */
static int unit_bytes(pctx *p, const lumx_chunk *blk, uint64_t g, const uint8_t **out,
                      size_t *len)
{
    const lumx_header *h = p->ph;
    uint64_t c0 = g * p->CW, cw = LUMX_MIN(p->CW, p->N - c0);
    size_t es = lumx_dtype_size(h->dtype), el = h->ncomp * es;
    size_t S = (size_t)blk->nrows * cw * el;
    for (uint32_t r = 0; r < blk->nrows; r++)
        memcpy(p->tile + r * cw * el, (const uint8_t *)blk->data + (r * p->N + c0) * el, cw * el);
    if (p->f != LUMX_FMT_LMX) {
        size_t n = (size_t)blk->nrows * cw * h->ncomp, bad;
        if (p->out_t == h->dtype) {
            *out = p->tile;
            *len = S;
            return 0;
        }
        if (lumx_convert_values(p->conv, p->out_t, p->tile, h->dtype, n, &bad) < 0) {
            uint64_t e = bad / h->ncomp;
            return lumx_fail(LUMX_ERANGE, "%s: row %llu column %llu: value overflows float32 "
                                          "(write double instead)",
                             p->prod->name, (unsigned long long)(blk->row0 + e / cw),
                             (unsigned long long)(c0 + e % cw));
        }
        *out = p->conv;
        *len = n * lumx_dtype_size(p->out_t);
        return 0;
    }
    /* as the LMX writer encodes a tile (fmt_lmx_writer.c) */
    int zero = blk->zero || lumx_all_zero(p->tile, h->dtype, S / es);
    if (!zero)
        lmx_shuffle(p->shuf, p->tile, S / es, es);
    lmx_tile_hdr th = {.i = (uint32_t)(blk->row0 / h->tile_rows), .j = (uint32_t)g,
                       .rows = blk->nrows, .cols = (uint32_t)cw};
    size_t reclen = 0;
    LUMX_TRY(lmx_tile_encode(&th, zero, p->shuf, S, es, p->level, p->cctx, p->rec, &reclen));
    *out = p->rec;
    *len = reclen;
    return 0;
}

static int emit_unit(void *ud, size_t i, const lumx_chunk *blk)
{
    pctx *p = ud;
    const lumx__mm_unit *s = &p->seg[i];
    p->st->read_bytes += (uint64_t)blk->nrows * p->in_row_bytes;
    for (uint64_t g = s->col_lo / p->CW; g * p->CW < s->col_hi; g++) {
        const uint8_t *b = NULL;
        size_t n = 0;
        LUMX_TRY(unit_bytes(p, blk, g, &b, &n));
        uint64_t unit = s->block * p->ncg + g, off = 0;
        LUMX_TRY(mwork_put(p->w, unit, 0, b, n, &off));
        p->st->part_bytes += MPART_HDR + n;
        if (p->nlocs + 4 > p->caplocs) {
            size_t cap = p->caplocs ? 2 * p->caplocs : 1024;
            uint64_t *nl = lumx_realloc(p->locs, cap * sizeof *nl);
            if (!nl)
                return LUMX_ENOMEM;
            p->locs = nl;
            p->caplocs = cap;
        }
        p->locs[p->nlocs++] = unit;
        p->locs[p->nlocs++] = off;
        p->locs[p->nlocs++] = n;
        p->locs[p->nlocs++] = (uint64_t)lumx_mpi_rank();
        p->st->units_mine++;
        mhook_unit_done(p->mo, &p->hook_count);
    }
    return 0;
}

/* ---- the merge (rank 0) ------------------------------------------------------------------ */

typedef struct where {
    const char *file;
    mloc l;
} where;

static int merge_lmx(const char *path, const lumx_header *oh, const where *wh, uint64_t U,
                     const lumx_opts *o, uint64_t *moved)
{
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_write(&s, path, o->stream_flags));
    uint8_t *hrec = NULL, *buf = NULL;
    size_t hlen = 0, cap = 0;
    uint64_t *offs = lumx_malloc_array(U + 1, sizeof *offs);
    int rc = offs ? lmx_header_record(oh, 0, &hrec, &hlen) : LUMX_ENOMEM;
    if (rc == 0)
        rc = lumx_stream_write(s, hrec, hlen);
    for (uint64_t u = 0; rc == 0 && u < U; u++) {
        if (wh[u].l.len > cap) {
            uint8_t *nb = lumx_realloc(buf, (size_t)wh[u].l.len);
            if (!nb) {
                rc = LUMX_ENOMEM;
                break;
            }
            buf = nb;
            cap = (size_t)wh[u].l.len;
        }
        if ((rc = mwork_read(wh[u].file, &wh[u].l, buf)) < 0)
            break;
        offs[u] = lumx_stream_tell(s);
        rc = lumx_stream_write(s, buf, (size_t)wh[u].l.len);
        *moved += wh[u].l.len;
    }
    if (rc == 0) {
        uint64_t index_off = lumx_stream_tell(s);
        size_t ilen = LMX_INDEX_FIXED + (size_t)U * 8 + 8;
        uint8_t *ir = lumx_malloc(ilen);
        if (!ir) {
            rc = LUMX_ENOMEM;
        } else {
            memcpy(ir, "LMXI", 4);
            lumx_st32(ir + 4, 0);
            lumx_st64(ir + 8, U);
            for (uint64_t k = 0; k < U; k++)
                lumx_st64(ir + 16 + 8 * k, offs[k]);
            lumx_st64(ir + ilen - 8, lumx_xxh64(ir, ilen - 8, 0));
            rc = lumx_stream_write(s, ir, ilen);
            free(ir);
        }
        uint8_t er[LMX_END_SIZE];
        memcpy(er, "LMXE", 4);
        lumx_st32(er + 4, 0);
        lumx_st64(er + 8, oh->nrows);
        lumx_st64(er + 16, U);
        lumx_st64(er + 24, index_off);
        lumx_st64(er + 32, lumx_xxh64(er, 32, 0));
        memcpy(er + 40, LMX_END_MAGIC, 8);
        if (rc == 0)
            rc = lumx_stream_write(s, er, sizeof er);
    }
    if (rc == 0)
        rc = lumx_stream_commit(s);
    lumx_stream_close(s);
    free(hrec);
    free(buf);
    free(offs);
    return rc;
}

/* The parts of a Radiance output as a source of whole row blocks, for
 * lumx_rad_write (which then writes the header one process writes). */
typedef struct psrc {
    lumx_source base;
    const where *wh;
    uint64_t ncg, CW, nblocks, b;
    uint8_t *blk, *tmp;
    lumx_chunk chunk;
    uint64_t *moved;
} psrc;

static int psrc_next(lumx_source *s, const lumx_chunk **out)
{
    psrc *p = (psrc *)s;
    const lumx_header *h = &s->hdr;
    if (p->b == p->nblocks)
        return 0;
    uint64_t r0 = p->b * h->tile_rows;
    uint32_t nr = (uint32_t)LUMX_MIN(h->tile_rows, h->nrows - r0);
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    for (uint64_t g = 0; g < p->ncg; g++) {
        const where *w = &p->wh[p->b * p->ncg + g];
        uint64_t c0 = g * p->CW, cw = LUMX_MIN(p->CW, h->ncols - c0);
        if (w->l.len != (uint64_t)nr * cw * el)
            return lumx_fail(LUMX_ECORRUPT, "%s: unit %llu has %llu bytes, expected %llu",
                             w->file, (unsigned long long)w->l.unit,
                             (unsigned long long)w->l.len, (unsigned long long)(nr * cw * el));
        LUMX_TRY(mwork_read(w->file, &w->l, p->tmp));
        *p->moved += w->l.len;
        for (uint32_t r = 0; r < nr; r++)
            memcpy(p->blk + (r * h->ncols + c0) * el, p->tmp + r * cw * el, cw * el);
    }
    p->chunk = (lumx_chunk){.row0 = r0, .col0 = 0, .nrows = nr, .ncols = (uint32_t)h->ncols,
                            .ncomp = h->ncomp, .dtype = h->dtype, .data = p->blk};
    p->b++;
    *out = &p->chunk;
    return 1;
}

static void psrc_destroy(lumx_source *s)
{
    psrc *p = (psrc *)s;
    free(p->blk);
    free(p->tmp);
    lumx_source_base_free(s);
    free(p);
}

static const lumx_source_ops psrc_ops = {"mpi-parts", psrc_next, NULL, psrc_destroy};

static int merge_rad(const char *path, const lumx_header *ph, const lumx_header *oh,
                     lumx_format f, lumx_dtype out_t, const where *wh, uint64_t ncg, uint64_t CW,
                     const lumx_opts *o, uint64_t *moved)
{
    psrc *p = lumx_calloc(1, sizeof *p);
    if (!p)
        return LUMX_ENOMEM;
    int rc = lumx_source_base_init(&p->base, &psrc_ops, "product");
    if (rc == 0) {
        lumx_header_free(&p->base.hdr);
        rc = lumx_header_copy(&p->base.hdr, ph);
    }
    lumx_header *h = &p->base.hdr;
    if (rc == 0) {
        h->dtype = out_t;
        h->tile_cols = (uint32_t)h->ncols;
        p->wh = wh;
        p->ncg = ncg;
        p->CW = CW;
        p->nblocks = (h->nrows + h->tile_rows - 1) / h->tile_rows;
        p->moved = moved;
        size_t el = h->ncomp * lumx_dtype_size(out_t);
        p->blk = lumx_malloc_array((size_t)h->tile_rows * h->ncols + 1, el);
        p->tmp = lumx_malloc_array((size_t)h->tile_rows * CW + 1, el);
        if (!p->blk || !p->tmp)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        psrc_destroy(&p->base);
        return rc;
    }
    lumx_stream *s;
    rc = lumx_stream_open_write(&s, path, o->stream_flags);
    if (rc == 0) {
        rc = lumx_rad_write(&p->base, s, oh, f, o);
        if (rc == 0)
            rc = lumx_stream_commit(s);
        lumx_stream_close(s);
    }
    psrc_destroy(&p->base);
    return rc;
}

/* ---- the job ----------------------------------------------------------------------------- */

/* The job's identity: the output header, whose last history entry (this
 * command) loses the options that change how it runs but not its bytes, so
 * that `-v`, `--threads 4` or `--progress` may be added when resuming. */
static int job_text(const lumx_header *oh, lumx_sbuf *b)
{
    lumx_header h;
    LUMX_TRY(lumx_header_copy(&h, oh));
    lumx_kv *last = NULL;
    for (size_t i = 0; i < h.meta.n; i++)
        if (!strcmp(h.meta.v[i].key, LUMX_KEY_HISTORY))
            last = &h.meta.v[i];
    if (last)
        mjob_filter_cmdline(last->val);
    char *meta = NULL;
    size_t mlen = 0;
    int rc = lumx_header_meta_format(&h, &meta, &mlen);
    if (rc == 0)
        lumx_sbuf_add(b, meta, mlen);
    free(meta);
    lumx_header_free(&h);
    return rc;
}

int lumx_mpi_product_write(lumx_source *prod, const char *path, const lumx_header *oh,
                           lumx_format f, const lumx_mpi_opts *mo, const lumx_opts *o,
                           lumx_mpi_stats *st)
{
    lumx_mpi_stats dummy;
    if (!st)
        st = &dummy;
    memset(st, 0, sizeof *st);
    const int P = lumx_mpi_size(), me = lumx_mpi_rank();
    st->ranks = P;
    if ((f != LUMX_FMT_LMX && f != LUMX_FMT_RAD_FLOAT && f != LUMX_FMT_RAD_DOUBLE) ||
        !strcmp(path, "-"))
        return 0;
    double t0 = lumx_now_s();
    lumx__mm_layout lay;
    int rc = lumx__matmul_dist_start(prod, &lay);
    int can = rc == 1;
    rc = lumx_mpi_agree(rc < 0 ? rc : 0);
    if (rc < 0)
        return rc;
    /* every rank decides alike (same inputs), but make sure */
    if (lmpi_max(can ? 0 : 1) > 0)
        return 0;
    const lumx_header *ph = &prod->hdr;
    const uint64_t N = ph->ncols, NB = lay.nblocks;
    uint64_t CW = f == LUMX_FMT_LMX ? oh->tile_cols : 1024;
    if (CW > N)
        CW = N;
    if (f == LUMX_FMT_LMX && (oh->tile_rows != lay.block_rows || oh->tile_cols != ph->tile_cols))
        return lumx_fail(LUMX_EARG, "%s: output grid %ux%u is not the product's", path,
                         oh->tile_rows, oh->tile_cols);
    const uint64_t ncg = (N + CW - 1) / CW, U = NB * ncg;
    uint64_t *nzg = lumx_calloc(ncg + 1, sizeof *nzg);
    uint64_t per = (NB + (uint64_t)P - 1) / (uint64_t)P;
    uint64_t *mine = lumx_calloc(per + 1, sizeof *mine);
    uint64_t *nzr = lumx_calloc(per * (uint64_t)P + 1, sizeof *nzr);
    uint64_t *cost = lumx_malloc_array(U + 1, sizeof *cost);
    uint8_t *done = lumx_calloc(U + 1, 1);
    int *owner = lumx_malloc_array(U + 1, sizeof *owner);
    lumx__mm_unit *segs = lumx_malloc_array(U + 1, sizeof *segs);
    where *wh = NULL;
    mscan sc = {0};
    mwork w = {.fd = -1};
    pctx p = {0};
    int have_work = 0;
    if (!nzg || !mine || !nzr || !cost || !done || !owner || !segs)
        rc = LUMX_ENOMEM;
    for (uint64_t j = 0; rc == 0 && j < lay.nnz; j++)
        nzg[lay.nzcol[j] / CW]++;
    /* the work of each row block: its rows that are not all zero, counted by
     * every rank over 1/P of the blocks */
    for (uint64_t q = 0; rc == 0 && q < per; q++) {
        uint64_t b = (uint64_t)me * per + q;
        uint32_t z = 0;
        if (b < NB)
            rc = lumx__matmul_dist_nonzero_rows(prod, b, &z);
        mine[q] = z;
    }
    rc = lumx_mpi_agree(rc);
    if (rc == 0)
        rc = lmpi_allgather_u64(mine, per, nzr);
    for (uint64_t u = 0; rc == 0 && u < U; u++)
        cost[u] = nzr[u / ncg] * nzg[u % ncg] * lay.K;
    /* the work directory; the job is the output header, format and grid */
    if (rc == 0) {
        lumx_sbuf b;
        lumx_sbuf_init(&b);
        lumx_sbuf_printf(&b, "product %s %llux%llux%u %s %s cw=%llu level=%d\n", path,
                         (unsigned long long)ph->nrows, (unsigned long long)N, ph->ncomp,
                         lumx_dtype_name(ph->dtype), lumx_format_name(f),
                         (unsigned long long)CW, o->level);
        rc = job_text(oh, &b);
        char *sig = lumx_sbuf_take(&b, NULL);
        if (rc == 0 && !sig)
            rc = LUMX_ENOMEM;
        if (rc == 0)
            rc = mwork_open(&w, path, sig, mo, o->stream_flags);
        free(sig);
        rc = lumx_mpi_agree(rc);
        if (rc == 0)
            have_work = 1;
        snprintf(st->workdir, sizeof st->workdir, "%s", w.dir);
    }
    /* units finished by earlier attempts */
    if (rc == 0 && mo && mo->resume && me == 0) {
        rc = mwork_scan(&w, &sc);
        for (size_t i = 0; rc == 0 && i < sc.nloc; i++)
            if (sc.loc[i].unit < U)
                done[sc.loc[i].unit] = 1;
    }
    rc = lumx_mpi_agree(rc);
    if (rc == 0)
        rc = lmpi_bcast(done, (size_t)U, 0);
    for (uint64_t u = 0; rc == 0 && u < U; u++)
        st->units_resumed += done[u];
    st->units = U;
    /* deal the rest, and this rank's runs of units within a row block */
    size_t nseg = 0;
    if (rc == 0) {
        mpart_deal(cost, done, U, ncg, P, owner);
        double tot = 0, my = 0;
        for (uint64_t u = 0; u < U; u++) {
            if (done[u])
                continue;
            tot += (double)cost[u] + 1;
            if (owner[u] != me)
                continue;
            my += (double)cost[u] + 1;
            uint64_t b = u / ncg, g = u % ncg;
            uint64_t lo = g * CW, hi = LUMX_MIN(N, lo + CW);
            if (nseg && segs[nseg - 1].block == b && segs[nseg - 1].col_hi == lo)
                segs[nseg - 1].col_hi = hi;
            else
                segs[nseg++] = (lumx__mm_unit){b, lo, hi};
        }
        st->cost_share = tot > 0 ? my / tot : 0;
    }
    st->seconds_plan = lumx_now_s() - t0;
    double t1 = lumx_now_s();
    /* compute and store this rank's units */
    if (rc == 0 && nseg) {
        p = (pctx){.prod = prod, .ph = ph, .f = f, .CW = CW, .ncg = ncg, .N = N,
                   .level = o->level ? o->level : 1, .mo = mo, .o = o, .w = &w, .seg = segs,
                   .st = st, .in_row_bytes = lay.in_row_bytes};
        p.out_t = f == LUMX_FMT_RAD_FLOAT ? LUMX_F32 : f == LUMX_FMT_RAD_DOUBLE ? LUMX_F64
                                                                              : ph->dtype;
        size_t es = lumx_dtype_size(ph->dtype);
        size_t S = (size_t)lay.block_rows * CW * ph->ncomp * es;
        p.tile = lumx_malloc(S + 1);
        p.shuf = lumx_malloc(S + 1);
        p.conv = lumx_malloc((size_t)lay.block_rows * CW * ph->ncomp * 8 + 1);
        p.rec = lumx_malloc(LMX_TILE_HDR + ZSTD_compressBound(S));
        p.cctx = ZSTD_createCCtx();
        if (!p.tile || !p.shuf || !p.conv || !p.rec || !p.cctx)
            rc = lumx_fail(LUMX_ENOMEM, "out of memory for the output units");
        if (rc == 0)
            rc = lumx__matmul_dist_run(prod, segs, nseg, emit_unit, &p);
    }
    if (have_work) {
        int crc = mwork_close(&w);
        if (rc == 0)
            rc = crc;
    }
    st->seconds_work = lumx_now_s() - t1;
    double t2 = lumx_now_s();
    rc = lumx_mpi_agree(rc);
    st->seconds_wait = lumx_now_s() - t2;
    /* where every unit is, on rank 0 */
    uint64_t *all = NULL;
    size_t nall = 0;
    if (rc == 0)
        rc = lmpi_gatherv_u64(p.locs, p.nlocs, 0, &all, &nall);
    rc = lumx_mpi_agree(rc);
    double t3 = lumx_now_s();
    if (rc == 0 && me == 0) {
        wh = lumx_calloc(U + 1, sizeof *wh);
        char **names = lumx_calloc((size_t)P, sizeof *names);
        if (!wh || !names)
            rc = LUMX_ENOMEM;
        for (int r = 0; rc == 0 && r < P; r++) {
            lumx_sbuf b;
            lumx_sbuf_init(&b);
            lumx_sbuf_printf(&b, "%s/part-%u-%d", w.dir, w.attempt, r);
            if (!(names[r] = lumx_sbuf_take(&b, NULL)))
                rc = LUMX_ENOMEM;
        }
        for (size_t i = 0; rc == 0 && i < sc.nloc; i++)
            if (sc.loc[i].unit < U)
                wh[sc.loc[i].unit] = (where){sc.files[sc.loc[i].file], sc.loc[i]};
        for (size_t i = 0; rc == 0 && i + 3 < nall; i += 4) {
            uint64_t u = all[i];
            if (u >= U || all[i + 3] >= (uint64_t)P) {
                rc = lumx_fail(LUMX_ECORRUPT, "bad unit table from the ranks");
                break;
            }
            wh[u] = (where){names[all[i + 3]], {.unit = u, .off = all[i + 1], .len = all[i + 2]}};
        }
        for (uint64_t u = 0; rc == 0 && u < U; u++)
            if (!wh[u].file)
                rc = lumx_fail(LUMX_ECORRUPT, "%s: unit %llu was computed by no rank", w.dir,
                               (unsigned long long)u);
        if (rc == 0 && f == LUMX_FMT_LMX)
            rc = merge_lmx(path, oh, wh, U, o, &st->merge_bytes);
        else if (rc == 0)
            rc = merge_rad(path, ph, oh, f, f == LUMX_FMT_RAD_FLOAT ? LUMX_F32 : LUMX_F64, wh,
                           ncg, CW, o, &st->merge_bytes);
        if (rc == 0)
            mwork_remove(&w);
        for (int r = 0; names && r < P; r++)
            free(names[r]);
        free(names);
    }
    rc = lumx_mpi_agree(rc);
    st->seconds_merge = lumx_now_s() - t3;
    free(all);
    free(wh);
    mscan_free(&sc);
    free(p.locs);
    free(p.tile);
    free(p.shuf);
    free(p.conv);
    free(p.rec);
    ZSTD_freeCCtx(p.cctx);
    free(nzg);
    free(mine);
    free(nzr);
    free(cost);
    free(done);
    free(owner);
    free(segs);
    return rc < 0 ? rc : 1;
}
