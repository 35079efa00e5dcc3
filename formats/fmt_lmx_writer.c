/* SPDX-License-Identifier: MIT */
/*
 * LMX writer: drains a source, compressing tiles on a pool and writing them in
 * canonical order (lmx.md §5), then the index and end records.
 *
 * Class: chunk-local.  Memory: `nslots` tiles in flight, each holding the
 * shuffled tile and its compressed record (about 2 x raw tile size), plus the
 * offset table (8 bytes a tile).  Output bytes do not depend on the number of
 * threads: every tile is compressed on its own with the same parameters.
 */
#include <stdlib.h>

#include "../src/common/source_internal.h"
#include "fmt_lmx.h"
#include "lumx/lumx_formats.h"

typedef struct wslot {
    lumx_job job;
    int busy;
    int zero;
    lmx_tile_hdr th;
    size_t S, es;
    int level;
    uint8_t *shuf; /* shuffled raw tile */
    uint8_t *rec;  /* record: header + payload */
    size_t reclen;
    ZSTD_CCtx *cctx;
} wslot;

static int encode_job(void *arg)
{
    wslot *w = arg;
    return lmx_tile_encode(&w->th, w->zero, w->shuf, w->S, w->es, w->level, w->cctx, w->rec,
                           &w->reclen);
}

typedef struct writer {
    lumx_stream *s;
    lumx_pool *pool;
    wslot *slots;
    unsigned nslots;
    unsigned head, count; /* ring of in-flight slots */
    uint64_t *offsets;
    uint64_t noff, capoff;
    size_t maxS;
} writer;

int lmx_header_record(const lumx_header *h, int unknown_rows, uint8_t **out, size_t *len)
{
    char *meta;
    size_t mlen;
    LUMX_TRY(lumx_header_meta_format(h, &meta, &mlen));
    if (mlen > LMX_MAX_META) {
        free(meta);
        return lumx_fail(LUMX_ELIMIT, "metadata of %zu bytes exceeds 16 MiB", mlen);
    }
    size_t H = LMX_HDR_FIXED + mlen + 8;
    uint8_t *r = lumx_calloc(1, H);
    if (!r) {
        free(meta);
        return LUMX_ENOMEM;
    }
    memcpy(r, LMX_MAGIC, 8);
    lumx_st16(r + 8, 1);
    lumx_st16(r + 10, 0);
    lumx_st32(r + 12, (uint32_t)H);
    r[16] = h->dtype == LUMX_F64 ? 2 : 1;
    r[17] = unknown_rows ? 1 : 0;
    lumx_st32(r + 20, h->ncomp);
    lumx_st64(r + 24, unknown_rows ? 0 : h->nrows);
    lumx_st64(r + 32, h->ncols);
    lumx_st32(r + 40, h->tile_rows);
    lumx_st32(r + 44, h->tile_cols);
    lumx_st32(r + 48, (uint32_t)mlen);
    memcpy(r + LMX_HDR_FIXED, meta, mlen);
    free(meta);
    lumx_st64(r + LMX_HDR_FIXED + mlen, lumx_xxh64(r, LMX_HDR_FIXED + mlen, 0));
    *out = r;
    *len = H;
    return 0;
}

static int add_offset(writer *w, uint64_t off)
{
    if (w->noff == w->capoff) {
        uint64_t cap = w->capoff ? w->capoff * 2 : 1024;
        uint64_t *o = lumx_realloc(w->offsets, cap * sizeof *o);
        if (!o)
            return LUMX_ENOMEM;
        w->offsets = o;
        w->capoff = cap;
    }
    w->offsets[w->noff++] = off;
    return 0;
}

/* Wait for the oldest in-flight tile and write it. */
static int retire(writer *w)
{
    wslot *sl = &w->slots[w->head];
    int rc = lumx_pool_wait(w->pool, &sl->job);
    sl->busy = 0;
    w->head = (w->head + 1) % w->nslots;
    w->count--;
    if (rc < 0)
        return rc;
    LUMX_TRY(add_offset(w, lumx_stream_tell(w->s)));
    return lumx_stream_write(w->s, sl->rec, sl->reclen);
}

static void writer_free(writer *w)
{
    /* drain anything still running before freeing its buffers */
    for (unsigned k = 0; k < w->nslots; k++)
        if (w->slots && w->slots[k].busy)
            (void)lumx_pool_wait(w->pool, &w->slots[k].job);
    lumx_pool_free(w->pool);
    for (unsigned k = 0; w->slots && k < w->nslots; k++) {
        free(w->slots[k].shuf);
        free(w->slots[k].rec);
        ZSTD_freeCCtx(w->slots[k].cctx);
    }
    free(w->slots);
    free(w->offsets);
}

int lumx_lmx_write(lumx_source *src, lumx_stream *s, const lumx_header *h, const lumx_opts *o)
{
    const lumx_header *sh = &src->hdr;
    if (h->tile_rows != sh->tile_rows || h->tile_cols != sh->tile_cols || h->ncols != sh->ncols ||
        h->ncomp != sh->ncomp || h->dtype != sh->dtype)
        return lumx_fail(LUMX_EARG, "LMX writer: header does not match the source's layout");
    LUMX_TRY(lumx_header_check(h));
    int unknown = sh->nrows == LUMX_UNKNOWN;
    uint8_t *hrec = NULL;
    size_t hlen = 0;
    LUMX_TRY(lmx_header_record(h, unknown, &hrec, &hlen));
    int rc = lumx_stream_write(s, hrec, hlen);
    free(hrec);
    if (rc < 0)
        return rc;

    writer w = {0};
    w.s = s;
    unsigned threads = lumx_opts_threads(o);
    w.nslots = threads * 2 + 1;
    size_t es = lumx_dtype_size(h->dtype);
    w.maxS = (size_t)h->tile_rows * h->tile_cols * h->ncomp * es;
    int level = o && o->level ? o->level : 1;
    /* Each slot holds a shuffled tile and its compressed record: fewer
     * tiles in flight when the budget is small, an error only when one
     * tile does not fit. */
    uint64_t per_slot = (uint64_t)w.maxS + LMX_TILE_HDR + ZSTD_compressBound(w.maxS);
    rc = lumx_budget_check(per_slot, o, src->name, "an LMX tile being written");
    if (rc == 0 && (uint64_t)w.nslots * per_slot > lumx_opts_mem(o))
        w.nslots = (unsigned)LUMX_MAX(1, lumx_opts_mem(o) / per_slot);
    if (rc == 0)
        rc = lumx_pool_new(&w.pool, threads > 1 ? threads : 0);
    if (rc == 0) {
        w.slots = lumx_calloc(w.nslots, sizeof *w.slots);
        rc = w.slots ? 0 : LUMX_ENOMEM;
    }
    for (unsigned k = 0; rc == 0 && k < w.nslots; k++) {
        wslot *sl = &w.slots[k];
        sl->shuf = lumx_malloc(w.maxS);
        sl->rec = lumx_malloc(LMX_TILE_HDR + ZSTD_compressBound(w.maxS));
        sl->cctx = ZSTD_createCCtx();
        if (!sl->shuf || !sl->rec || !sl->cctx)
            rc = lumx_fail(LUMX_ENOMEM, "out of memory for LMX tile buffers");
    }
    uint64_t ntc = lumx_header_tile_ncol(h), ti = 0, tj = 0, last_rows = h->tile_rows;
    const lumx_chunk *c;
    while (rc == 0 && (rc = lumx_source_next(src, &c)) > 0) {
        rc = 0;
        uint64_t r0 = ti * h->tile_rows, c0 = tj * h->tile_cols;
        uint64_t want_c = LUMX_MIN(h->tile_cols, h->ncols - c0);
        uint64_t want_r = unknown ? c->nrows : LUMX_MIN(h->tile_rows, h->nrows - r0);
        if (c->row0 != r0 || c->col0 != c0 || c->ncols != want_c || c->nrows != want_r ||
            c->nrows == 0 || c->nrows > h->tile_rows || (tj > 0 && c->nrows != last_rows) ||
            (unknown && tj == 0 && last_rows < h->tile_rows)) {
            rc = lumx_fail(LUMX_ECORRUPT,
                           "%s: tile %llu,%llu: source yielded %u x %u at %llu,%llu; expected "
                           "the grid's tile at %llu,%llu",
                           src->name, (unsigned long long)ti, (unsigned long long)tj, c->nrows,
                           c->ncols, (unsigned long long)c->row0, (unsigned long long)c->col0,
                           (unsigned long long)r0, (unsigned long long)c0);
            break;
        }
        if (!(o && o->allow_nonfinite) && !c->finite && !c->zero) {
            size_t n = (size_t)c->nrows * c->ncols * c->ncomp;
            size_t bad = lumx_find_nonfinite(c->data, c->dtype, n);
            if (bad < n) {
                uint64_t e = bad / c->ncomp;
                rc = lumx_fail(LUMX_ERANGE,
                               "%s: non-finite value at row %llu column %llu component %llu "
                               "(use --allow-nonfinite to keep it)",
                               src->name, (unsigned long long)(c->row0 + e / c->ncols),
                               (unsigned long long)(c->col0 + e % c->ncols),
                               (unsigned long long)(bad % c->ncomp));
                break;
            }
        }
        if (w.count == w.nslots && (rc = retire(&w)) < 0)
            break;
        wslot *sl = &w.slots[(w.head + w.count) % w.nslots];
        sl->S = (size_t)c->nrows * c->ncols * c->ncomp * es;
        sl->es = es;
        sl->level = level;
        sl->zero = c->zero || lumx_all_zero(c->data, c->dtype, sl->S / es);
        if (!sl->zero && level == LUMX_LEVEL_RAW)
            memcpy(sl->shuf, c->data, sl->S);
        else if (!sl->zero)
            lmx_shuffle(sl->shuf, c->data, sl->S / es, es);
        sl->th = (lmx_tile_hdr){.i = (uint32_t)ti, .j = (uint32_t)tj, .rows = c->nrows,
                                .cols = c->ncols};
        sl->busy = 1;
        w.count++;
        lumx_pool_submit(w.pool, &sl->job, encode_job, sl);
        last_rows = c->nrows;
        if (++tj == ntc) {
            tj = 0;
            ti++;
        }
    }
    while (rc == 0 && w.count)
        rc = retire(&w);
    uint64_t nrows = unknown ? src->hdr.nrows : h->nrows;
    if (rc == 0 && tj != 0)
        rc = lumx_fail(LUMX_ETRUNC, "%s: ended inside a row of tiles", src->name);
    if (rc == 0 && !unknown && ti * h->tile_rows < h->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: ended after %llu of %llu rows", src->name,
                       (unsigned long long)LUMX_MIN(ti * h->tile_rows, h->nrows),
                       (unsigned long long)h->nrows);
    if (rc == 0 && unknown) {
        uint64_t counted = ti ? (ti - 1) * h->tile_rows + last_rows : 0;
        if (nrows == LUMX_UNKNOWN)
            nrows = counted;
        if (nrows != counted)
            rc = lumx_fail(LUMX_ECORRUPT, "%s: source reports %llu rows, yielded %llu", src->name,
                           (unsigned long long)nrows, (unsigned long long)counted);
    }
    if (rc == 0) {
        /* index record (§6) */
        uint64_t index_off = lumx_stream_tell(s);
        size_t ilen = LMX_INDEX_FIXED + (size_t)w.noff * 8 + 8;
        uint8_t *ir = lumx_malloc(ilen);
        if (!ir) {
            rc = LUMX_ENOMEM;
        } else {
            memcpy(ir, "LMXI", 4);
            lumx_st32(ir + 4, 0);
            lumx_st64(ir + 8, w.noff);
            for (uint64_t k = 0; k < w.noff; k++)
                lumx_st64(ir + 16 + 8 * k, w.offsets[k]);
            lumx_st64(ir + ilen - 8, lumx_xxh64(ir, ilen - 8, 0));
            rc = lumx_stream_write(s, ir, ilen);
            free(ir);
        }
        /* end record (§7) */
        uint8_t er[LMX_END_SIZE];
        memcpy(er, "LMXE", 4);
        lumx_st32(er + 4, 0);
        lumx_st64(er + 8, nrows);
        lumx_st64(er + 16, w.noff);
        lumx_st64(er + 24, index_off);
        lumx_st64(er + 32, lumx_xxh64(er, 32, 0));
        memcpy(er + 40, LMX_END_MAGIC, 8);
        if (rc == 0)
            rc = lumx_stream_write(s, er, sizeof er);
    }
    writer_free(&w);
    return rc < 0 ? rc : 0;
}
