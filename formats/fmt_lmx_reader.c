/* SPDX-License-Identifier: MIT */
/*
 * LMX reader (formats/lmx.md §8) as a source.
 *
 * Sequential: tile records are read in order on the calling thread and
 * verified + decoded on the pool, `nslots` ahead; chunks come back in order.
 * Random access (seekable files): the index is read at open; a region read
 * fetches the tiles it overlaps with positional reads, so it is thread safe
 * and touches only those tiles.
 *
 * Class: chunk-local.  Memory: nslots x (payload + 2 x raw tile) for
 * sequential reading, one such set per concurrent region reader, the index
 * (8 bytes a tile).
 */
#include <pthread.h>
#include <stdlib.h>

#include "../src/common/source_internal.h"
#include "fmt_lmx.h"
#include "lumx/lumx_formats.h"

typedef struct dctx {
    ZSTD_DCtx *z;
    uint8_t *payload, *scratch, *out;
    size_t paycap, outcap;
    struct dctx *next;
} dctx;

typedef struct rslot {
    lumx_job job;
    int busy;
    lmx_tile_hdr th;
    uint8_t hdr[LMX_TILE_HDR];
    uint64_t off;
    size_t S;
    dctx d;
    struct lmx_reader *r;
} rslot;

typedef struct lmx_reader {
    lumx_source base;
    lumx_stream *s;
    size_t es;
    lumx_pool *pool;
    rslot *slots;
    unsigned nslots, head, count;
    int returned; /* the head slot was handed out and must be recycled */
    uint64_t next_i, next_j, ntc;
    int unknown;
    uint32_t block_rows; /* rows of the current row of tiles (unknown-length streams) */
    int short_seen;      /* a short row of tiles was completed: it must be the last */
    int tiles_done, finished;
    uint64_t *seen;
    uint64_t nseen, capseen;
    lumx_chunk chunk;
    /* random access */
    int indexed;
    uint64_t *index, nidx, index_off, hdr_len;
    pthread_mutex_t mu;
    dctx *free_ctx;
    lumx_lmx_info info;
    lumx_opts opts; /* the memory budget, for what grows with the input */
} lmx_reader;

static const char *nm(const lmx_reader *r) { return r->base.name; }

static uint64_t raw_size(const lmx_reader *r, uint32_t rows, uint32_t cols)
{
    return (uint64_t)rows * cols * r->base.hdr.ncomp * r->es;
}

static int dctx_reserve(dctx *d, size_t plen, size_t S)
{
    if (!d->z && !(d->z = ZSTD_createDCtx()))
        return lumx_fail(LUMX_ENOMEM, "out of memory for a zstd context");
    if (plen > d->paycap) {
        void *p = lumx_realloc(d->payload, plen);
        if (!p)
            return LUMX_ENOMEM;
        d->payload = p;
        d->paycap = plen;
    }
    if (S > d->outcap) {
        void *a = lumx_realloc(d->out, S), *b;
        if (!a)
            return LUMX_ENOMEM;
        d->out = a;
        b = lumx_realloc(d->scratch, S);
        if (!b)
            return LUMX_ENOMEM;
        d->scratch = b;
        d->outcap = S;
    }
    return 0;
}

static void dctx_release(dctx *d)
{
    ZSTD_freeDCtx(d->z);
    free(d->payload);
    free(d->scratch);
    free(d->out);
}

/* Check a parsed tile header against what must come at (i, j). */
static int check_tile(lmx_reader *r, const lmx_tile_hdr *t, uint64_t i, uint64_t j, uint64_t off)
{
    const lumx_header *h = &r->base.hdr;
    uint64_t c0 = j * h->tile_cols;
    uint32_t want_c = (uint32_t)LUMX_MIN(h->tile_cols, h->ncols - c0);
    if (t->i != i || t->j != j)
        return lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: tile %u,%u where tile %llu,%llu belongs",
                         nm(r), (unsigned long long)off, t->i, t->j, (unsigned long long)i,
                         (unsigned long long)j);
    int rows_ok;
    if (h->nrows != LUMX_UNKNOWN)
        rows_ok = t->rows == LUMX_MIN(h->tile_rows, h->nrows - i * h->tile_rows);
    else
        rows_ok = t->rows >= 1 && t->rows <= h->tile_rows;
    if (!rows_ok || t->cols != want_c)
        return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu: claims %u x %u, the grid "
                                        "says %s x %u",
                         nm(r), t->i, t->j, (unsigned long long)off, t->rows, t->cols,
                         h->nrows != LUMX_UNKNOWN ? "another" : "<= tile_rows", want_c);
    uint64_t S = raw_size(r, t->rows, t->cols);
    uint64_t bound = t->codec == LMX_CODEC_ZERO ? 0
                     : t->codec == LMX_CODEC_RAW ? S
                                                 : ZSTD_compressBound((size_t)S);
    if ((t->codec == LMX_CODEC_RAW && t->plen != S) || t->plen > bound)
        return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu: payload of %llu bytes is "
                                        "impossible for %llu raw bytes (codec %u)",
                         nm(r), t->i, t->j, (unsigned long long)off,
                         (unsigned long long)t->plen, (unsigned long long)S, t->codec);
    int64_t size = lumx_stream_size(r->s);
    if (size >= 0 && off + LMX_TILE_HDR + t->plen > (uint64_t)size)
        return lumx_fail(LUMX_ETRUNC, "%s: tile %u,%u at byte %llu: payload of %llu bytes runs "
                                      "past the end of the file (%lld bytes)",
                         nm(r), t->i, t->j, (unsigned long long)off,
                         (unsigned long long)t->plen, (long long)size);
    return 0;
}

static void count_codec(lumx_lmx_info *in, const lmx_tile_hdr *t, uint64_t S)
{
    in->ntiles++;
    in->stored_bytes += t->plen;
    in->raw_bytes += S;
    if (t->codec == LMX_CODEC_ZERO)
        in->tiles_zero++;
    else if (t->codec == LMX_CODEC_RAW)
        in->tiles_raw++;
    else
        in->tiles_zstd++;
}

static int decode_job(void *arg)
{
    rslot *sl = arg;
    lmx_reader *r = sl->r;
    return lmx_tile_decode(&sl->th, sl->hdr, sl->d.payload, sl->S, r->es, sl->d.z, sl->d.scratch,
                           sl->d.out, nm(r), sl->off);
}

/* ---- sequential ------------------------------------------------------------------- */

static int read_index_end(lmx_reader *r)
{
    uint64_t off = lumx_stream_tell(r->s);
    uint8_t fixed[LMX_INDEX_FIXED];
    LUMX_TRY(lumx_stream_read_full(r->s, fixed, sizeof fixed, "index record"));
    if (memcmp(fixed, "LMXI", 4) || lumx_ld32(fixed + 4))
        return lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: bad index record", nm(r),
                         (unsigned long long)off);
    uint64_t n = lumx_ld64(fixed + 8);
    if (n != r->nseen)
        return lumx_fail(LUMX_ECORRUPT, "%s: index lists %llu tiles, the file holds %llu", nm(r),
                         (unsigned long long)n, (unsigned long long)r->nseen);
    lumx_xxh64_state st;
    lumx_xxh64_init(&st, 0);
    lumx_xxh64_update(&st, fixed, sizeof fixed);
    uint8_t buf[8 * 512];
    for (uint64_t k = 0; k < n;) {
        size_t m = (size_t)LUMX_MIN(n - k, 512);
        LUMX_TRY(lumx_stream_read_full(r->s, buf, m * 8, "index record"));
        lumx_xxh64_update(&st, buf, m * 8);
        for (size_t q = 0; q < m; q++)
            if (lumx_ld64(buf + 8 * q) != r->seen[k + q])
                return lumx_fail(LUMX_ECORRUPT, "%s: index entry %llu does not match the tile "
                                                "position",
                                 nm(r), (unsigned long long)(k + q));
        k += m;
    }
    uint8_t sum[8];
    LUMX_TRY(lumx_stream_read_full(r->s, sum, 8, "index checksum"));
    if (lumx_ld64(sum) != lumx_xxh64_final(&st))
        return lumx_fail(LUMX_ECORRUPT, "%s: index record at byte %llu: checksum mismatch", nm(r),
                         (unsigned long long)off);
    uint8_t er[LMX_END_SIZE];
    uint64_t eoff = lumx_stream_tell(r->s);
    LUMX_TRY(lumx_stream_read_full(r->s, er, sizeof er, "end record"));
    if (memcmp(er, "LMXE", 4) || lumx_ld32(er + 4) || memcmp(er + 40, LMX_END_MAGIC, 8) ||
        lumx_ld64(er + 32) != lumx_xxh64(er, 32, 0))
        return lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: bad end record", nm(r),
                         (unsigned long long)eoff);
    uint64_t nrows = lumx_ld64(er + 8);
    uint64_t counted = r->next_i == 0 ? 0
                       : r->unknown  ? (r->next_i - 1) * r->base.hdr.tile_rows + r->block_rows
                                     : r->base.hdr.nrows;
    if (lumx_ld64(er + 16) != n || lumx_ld64(er + 24) != off || nrows != counted)
        return lumx_fail(LUMX_ECORRUPT, "%s: end record disagrees with the data (rows %llu, "
                                        "tiles %llu, index at %llu)",
                         nm(r), (unsigned long long)nrows,
                         (unsigned long long)lumx_ld64(er + 16),
                         (unsigned long long)lumx_ld64(er + 24));
    const uint8_t *p;
    size_t avail;
    LUMX_TRY(lumx_stream_peek(r->s, 1, &p, &avail));
    if (avail)
        return lumx_fail(LUMX_ECORRUPT, "%s: trailing bytes after the end record at byte %llu",
                         nm(r), (unsigned long long)lumx_stream_tell(r->s));
    r->base.hdr.nrows = nrows;
    return 0;
}

/* Read the next tile record from the stream into a free slot and queue its
 * decoding; or notice the index record. */
static int prefetch_one(lmx_reader *r)
{
    const lumx_header *h = &r->base.hdr;
    uint64_t off = lumx_stream_tell(r->s);
    const uint8_t *p;
    size_t avail;
    LUMX_TRY(lumx_stream_peek(r->s, 4, &p, &avail));
    if (avail == 4 && !memcmp(p, "LMXI", 4)) {
        int complete = r->unknown ? r->next_j == 0
                                  : r->next_i == lumx_header_tile_nrow(h) && r->next_j == 0;
        if (!complete)
            return lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: index record before tile %llu,%llu",
                             nm(r), (unsigned long long)off, (unsigned long long)r->next_i,
                             (unsigned long long)r->next_j);
        r->tiles_done = 1;
        return 0;
    }
    if (!r->unknown && r->next_i == lumx_header_tile_nrow(h))
        return lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: expected the index record after the last "
                                        "tile",
                         nm(r), (unsigned long long)off);
    rslot *sl = &r->slots[(r->head + r->count) % r->nslots];
    LUMX_TRY(lumx_stream_read_full(r->s, sl->hdr, LMX_TILE_HDR, "tile record"));
    LUMX_TRY(lmx_tile_hdr_parse(sl->hdr, &sl->th, nm(r), off, r->next_i, r->next_j));
    LUMX_TRY(check_tile(r, &sl->th, r->next_i, r->next_j, off));
    if (r->unknown) {
        if (r->next_j == 0) {
            if (r->short_seen)
                return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu follows a short row "
                                                "of tiles",
                                 nm(r), sl->th.i, sl->th.j, (unsigned long long)off);
            r->block_rows = sl->th.rows;
        } else if (sl->th.rows != r->block_rows) {
            return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu: %u rows in a row of "
                                            "tiles of %u",
                             nm(r), sl->th.i, sl->th.j, (unsigned long long)off, sl->th.rows,
                             r->block_rows);
        }
    }
    sl->S = (size_t)raw_size(r, sl->th.rows, sl->th.cols);
    sl->off = off;
    LUMX_TRY(dctx_reserve(&sl->d, (size_t)sl->th.plen, sl->S));
    LUMX_TRY(lumx_stream_read_full(r->s, sl->d.payload, (size_t)sl->th.plen, "tile payload"));
    if (r->nseen == r->capseen) {
        /* a stream of rows unknown in advance can bring any number of tiles,
         * each only 40 bytes when zero: their offsets count against --mem */
        uint64_t cap = r->capseen ? r->capseen * 2 : 256;
        LUMX_TRY(lumx_budget_check(cap * sizeof *r->seen, &r->opts, nm(r), "the tile offsets"));
        uint64_t *ns = lumx_realloc(r->seen, cap * sizeof *ns);
        if (!ns)
            return LUMX_ENOMEM;
        r->seen = ns;
        r->capseen = cap;
    }
    r->seen[r->nseen++] = off;
    if (!r->indexed)
        count_codec(&r->info, &sl->th, sl->S);
    if (++r->next_j == r->ntc) {
        r->next_j = 0;
        r->next_i++;
        if (r->unknown && r->block_rows < h->tile_rows)
            r->short_seen = 1;
    }
    sl->busy = 1;
    r->count++;
    lumx_pool_submit(r->pool, &sl->job, decode_job, sl);
    return 0;
}

static int lmx_next(lumx_source *s, const lumx_chunk **out)
{
    lmx_reader *r = (lmx_reader *)s;
    if (r->finished)
        return 0;
    if (r->returned) {
        r->slots[r->head].busy = 0;
        r->head = (r->head + 1) % r->nslots;
        r->count--;
        r->returned = 0;
    }
    while (r->count < r->nslots && !r->tiles_done)
        LUMX_TRY(prefetch_one(r));
    if (r->count == 0) {
        LUMX_TRY(read_index_end(r));
        r->finished = 1;
        return 0;
    }
    rslot *sl = &r->slots[r->head];
    LUMX_TRY(lumx_pool_wait(r->pool, &sl->job));
    const lumx_header *h = &s->hdr;
    lumx_chunk *c = &r->chunk;
    c->row0 = (uint64_t)sl->th.i * h->tile_rows;
    c->col0 = (uint64_t)sl->th.j * h->tile_cols;
    c->nrows = sl->th.rows;
    c->ncols = sl->th.cols;
    c->ncomp = h->ncomp;
    c->dtype = h->dtype;
    c->zero = sl->th.codec == LMX_CODEC_ZERO;
    c->data = sl->d.out;
    r->returned = 1;
    *out = c;
    return 1;
}

/* ---- random access ------------------------------------------------------------------ */

static dctx *ctx_get(lmx_reader *r)
{
    pthread_mutex_lock(&r->mu);
    dctx *d = r->free_ctx;
    if (d)
        r->free_ctx = d->next;
    pthread_mutex_unlock(&r->mu);
    if (!d)
        d = lumx_calloc(1, sizeof *d);
    return d;
}

static void ctx_put(lmx_reader *r, dctx *d)
{
    pthread_mutex_lock(&r->mu);
    d->next = r->free_ctx;
    r->free_ctx = d;
    pthread_mutex_unlock(&r->mu);
}

/* Read and decode tile (i, j) into d->out. */
static int load_tile(lmx_reader *r, dctx *d, uint64_t i, uint64_t j, lmx_tile_hdr *t)
{
    uint64_t k = i * r->ntc + j;
    uint64_t off = r->index[k];
    uint8_t hdr[LMX_TILE_HDR];
    LUMX_TRY(lumx_stream_pread(r->s, hdr, sizeof hdr, off, "tile record"));
    LUMX_TRY(lmx_tile_hdr_parse(hdr, t, nm(r), off, i, j));
    LUMX_TRY(check_tile(r, t, i, j, off));
    uint64_t limit = k + 1 < r->nidx ? r->index[k + 1] : r->index_off;
    if (off + LMX_TILE_HDR + t->plen != limit)
        return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu: length disagrees with the "
                                        "index",
                         nm(r), t->i, t->j, (unsigned long long)off);
    size_t S = (size_t)raw_size(r, t->rows, t->cols);
    LUMX_TRY(dctx_reserve(d, (size_t)t->plen, S));
    LUMX_TRY(lumx_stream_pread(r->s, d->payload, (size_t)t->plen, off + LMX_TILE_HDR,
                               "tile payload"));
    return lmx_tile_decode(t, hdr, d->payload, S, r->es, d->z, d->scratch, d->out, nm(r), off);
}

static int lmx_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                    void *dst, int *zero)
{
    lmx_reader *r = (lmx_reader *)s;
    const lumx_header *h = &s->hdr;
    size_t el = h->ncomp * r->es;
    *zero = 1;
    if (nr == 0 || nc == 0)
        return 0;
    dctx *d = ctx_get(r);
    if (!d)
        return LUMX_ENOMEM;
    int rc = 0;
    for (uint64_t i = r0 / h->tile_rows; rc == 0 && i <= (r0 + nr - 1) / h->tile_rows; i++)
        for (uint64_t j = c0 / h->tile_cols; rc == 0 && j <= (c0 + nc - 1) / h->tile_cols; j++) {
            lmx_tile_hdr t;
            if ((rc = load_tile(r, d, i, j, &t)) < 0)
                break;
            uint64_t tr0 = i * h->tile_rows, tc0 = j * h->tile_cols;
            uint64_t a0 = LUMX_MAX(r0, tr0), a1 = LUMX_MIN(r0 + nr, tr0 + t.rows);
            uint64_t b0 = LUMX_MAX(c0, tc0), b1 = LUMX_MIN(c0 + nc, tc0 + t.cols);
            for (uint64_t row = a0; row < a1; row++)
                memcpy((uint8_t *)dst + ((row - r0) * nc + (b0 - c0)) * el,
                       d->out + ((row - tr0) * t.cols + (b0 - tc0)) * el, (b1 - b0) * el);
            if (t.codec != LMX_CODEC_ZERO)
                *zero = 0;
        }
    ctx_put(r, d);
    return rc;
}

/* ---- open / close ---------------------------------------------------------------------- */

static void lmx_destroy(lumx_source *s)
{
    lmx_reader *r = (lmx_reader *)s;
    for (unsigned k = 0; r->slots && k < r->nslots; k++)
        if (r->slots[k].busy)
            (void)lumx_pool_wait(r->pool, &r->slots[k].job);
    lumx_pool_free(r->pool);
    for (unsigned k = 0; r->slots && k < r->nslots; k++)
        dctx_release(&r->slots[k].d);
    free(r->slots);
    while (r->free_ctx) {
        dctx *d = r->free_ctx;
        r->free_ctx = d->next;
        dctx_release(d);
        free(d);
    }
    pthread_mutex_destroy(&r->mu);
    free(r->seen);
    free(r->index);
    lumx_stream_close(r->s);
    lumx_source_base_free(s);
    free(r);
}

static const lumx_source_ops lmx_ops = {"lmx", lmx_next, lmx_read, lmx_destroy};
static const lumx_source_ops lmx_seq_ops = {"lmx", lmx_next, NULL, lmx_destroy};

static int parse_header(lmx_reader *r)
{
    lumx_header *h = &r->base.hdr;
    uint8_t fx[LMX_HDR_FIXED];
    LUMX_TRY(lumx_stream_read_full(r->s, fx, sizeof fx, "LMX header"));
    if (memcmp(fx, LMX_MAGIC, 8) != 0)
        return lumx_fail(LUMX_EFORMAT, "%s: not an LMX file (bad magic)", nm(r));
    unsigned major = lumx_ld16(fx + 8), minor = lumx_ld16(fx + 10);
    if (major != 1)
        return lumx_fail(LUMX_ENOTSUP, "%s: LMX version %u.%u; this reader knows 1.x", nm(r),
                         major, minor);
    uint32_t H = lumx_ld32(fx + 12), M = lumx_ld32(fx + 48);
    if (M > LMX_MAX_META || H != LMX_HDR_FIXED + M + 8)
        return lumx_fail(LUMX_ECORRUPT, "%s: header length %u with %u metadata bytes is "
                                        "inconsistent",
                         nm(r), H, M);
    int64_t size = lumx_stream_size(r->s);
    if (size >= 0 && (uint64_t)H > (uint64_t)size)
        return lumx_fail(LUMX_ETRUNC, "%s: header claims %u bytes, the file has %lld", nm(r), H,
                         (long long)size);
    /* From a pipe the claim cannot be checked against a size: grow the
     * buffer as the bytes arrive, so that a truncated stream claiming 16 MiB
     * of metadata costs what it holds, not what it claims. */
    size_t cap = size >= 0 ? H : LUMX_MIN(H, 64u << 10), have = LMX_HDR_FIXED;
    uint8_t *rec = lumx_malloc(cap);
    if (!rec)
        return LUMX_ENOMEM;
    memcpy(rec, fx, sizeof fx);
    int rc = 0;
    while (rc == 0 && have < H) {
        if (have == cap) {
            size_t ncap = LUMX_MIN((size_t)H, cap * 2);
            uint8_t *nrec = lumx_realloc(rec, ncap);
            if (!nrec) {
                rc = LUMX_ENOMEM;
                break;
            }
            rec = nrec;
            cap = ncap;
        }
        rc = lumx_stream_read_full(r->s, rec + have, cap - have, "LMX header metadata");
        have = cap;
    }
    if (rc == 0 && lumx_ld64(rec + LMX_HDR_FIXED + M) != lumx_xxh64(rec, LMX_HDR_FIXED + M, 0))
        rc = lumx_fail(LUMX_ECORRUPT, "%s: header record: checksum mismatch", nm(r));
    if (rc == 0) {
        uint8_t dt = fx[16], flags = fx[17];
        if (dt != 1 && dt != 2)
            rc = lumx_fail(LUMX_ECORRUPT, "%s: unknown element type %u", nm(r), dt);
        else if (flags & ~1u)
            rc = lumx_fail(LUMX_ENOTSUP, "%s: unknown header flags 0x%02x", nm(r), flags);
        else if (lumx_ld16(fx + 18) || lumx_ld32(fx + 52))
            rc = lumx_fail(LUMX_ECORRUPT, "%s: reserved header fields are not zero", nm(r));
        h->dtype = dt == 2 ? LUMX_F64 : LUMX_F32;
        h->ncomp = lumx_ld32(fx + 20);
        h->nrows = lumx_ld64(fx + 24);
        h->ncols = lumx_ld64(fx + 32);
        h->tile_rows = lumx_ld32(fx + 40);
        h->tile_cols = lumx_ld32(fx + 44);
        r->unknown = flags & 1;
        if (rc == 0 && r->unknown && h->nrows != 0)
            rc = lumx_fail(LUMX_ECORRUPT, "%s: rows unknown but nrows=%llu", nm(r),
                           (unsigned long long)h->nrows);
        if (r->unknown)
            h->nrows = LUMX_UNKNOWN;
        if (rc == 0 && h->tile_cols > h->ncols)
            rc = lumx_fail(LUMX_ECORRUPT, "%s: tiles of %u columns in %llu columns", nm(r),
                           h->tile_cols, (unsigned long long)h->ncols);
        if (rc == 0)
            rc = lumx_header_meta_parse(h, (const char *)rec + LMX_HDR_FIXED, M);
        if (rc < 0 && rc != LUMX_ENOMEM && !strstr(lumx_errmsg(), nm(r)))
            lumx_fail_prefix(rc, "%s", nm(r));
        if (rc == 0 && (rc = lumx_header_check(h)) < 0)
            lumx_fail_prefix(rc, "%s", nm(r));
    }
    free(rec);
    r->hdr_len = H;
    r->info.version_major = (uint16_t)major;
    r->info.version_minor = (uint16_t)minor;
    return rc;
}

/* Seekable file: read the end and index records (§8, random access). */
static int load_index(lmx_reader *r)
{
    lumx_header *h = &r->base.hdr;
    int64_t size = lumx_stream_size(r->s);
    if (size < (int64_t)(r->hdr_len + LMX_INDEX_FIXED + 8 + LMX_END_SIZE))
        return lumx_fail(LUMX_ETRUNC, "%s: truncated: %lld bytes, too short for index and end "
                                      "records",
                         nm(r), (long long)size);
    uint8_t er[LMX_END_SIZE];
    LUMX_TRY(lumx_stream_pread(r->s, er, sizeof er, (uint64_t)size - LMX_END_SIZE, "end record"));
    if (memcmp(er, "LMXE", 4) || memcmp(er + 40, LMX_END_MAGIC, 8))
        return lumx_fail(LUMX_ETRUNC, "%s: truncated or unfinished: no end record in the last %u "
                                      "bytes",
                         nm(r), LMX_END_SIZE);
    if (lumx_ld32(er + 4) || lumx_ld64(er + 32) != lumx_xxh64(er, 32, 0))
        return lumx_fail(LUMX_ECORRUPT, "%s: end record: checksum mismatch", nm(r));
    uint64_t nrows = lumx_ld64(er + 8), n = lumx_ld64(er + 16), ioff = lumx_ld64(er + 24);
    if (!r->unknown && nrows != h->nrows)
        return lumx_fail(LUMX_ECORRUPT, "%s: end record says %llu rows, the header %llu", nm(r),
                         (unsigned long long)nrows, (unsigned long long)h->nrows);
    if (nrows > LUMX_MAX_DIM)
        return lumx_fail(LUMX_ECORRUPT, "%s: end record: %llu rows", nm(r),
                         (unsigned long long)nrows);
    uint64_t ntr = (nrows + h->tile_rows - 1) / h->tile_rows, want;
    /* every comparison free of wrap-around: ioff and n come from the file */
    uint64_t iend = (uint64_t)size - LMX_END_SIZE; /* where the index must end */
    if (lumx_mul_ok(ntr, r->ntc, &want) < 0 || n != want || ioff < r->hdr_len || ioff > iend ||
        iend - ioff < LMX_INDEX_FIXED + 8 || n > (iend - ioff - LMX_INDEX_FIXED - 8) / 8 ||
        ioff + LMX_INDEX_FIXED + 8 * n + 8 != iend)
        return lumx_fail(LUMX_ECORRUPT, "%s: end record: %llu tiles with the index at byte %llu do "
                                        "not fit the file",
                         nm(r), (unsigned long long)n, (unsigned long long)ioff);
    size_t ilen = LMX_INDEX_FIXED + (size_t)n * 8 + 8;
    uint8_t *ir = lumx_malloc(ilen);
    if (!ir)
        return LUMX_ENOMEM;
    int rc = lumx_stream_pread(r->s, ir, ilen, ioff, "index record");
    if (rc == 0 && (memcmp(ir, "LMXI", 4) || lumx_ld32(ir + 4) || lumx_ld64(ir + 8) != n))
        rc = lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: bad index record", nm(r),
                       (unsigned long long)ioff);
    if (rc == 0 && lumx_ld64(ir + ilen - 8) != lumx_xxh64(ir, ilen - 8, 0))
        rc = lumx_fail(LUMX_ECORRUPT, "%s: index record: checksum mismatch", nm(r));
    if (rc == 0) {
        r->index = lumx_malloc_array(n ? n : 1, sizeof *r->index);
        if (!r->index)
            rc = LUMX_ENOMEM;
    }
    for (uint64_t k = 0; rc == 0 && k < n; k++) {
        uint64_t o = lumx_ld64(ir + 16 + 8 * k);
        uint64_t lo = k ? r->index[k - 1] + LMX_TILE_HDR : r->hdr_len;
        if ((k == 0 && o != r->hdr_len) || o < lo || o + LMX_TILE_HDR > ioff)
            rc = lumx_fail(LUMX_ECORRUPT, "%s: index entry %llu (byte %llu) is out of order", nm(r),
                           (unsigned long long)k, (unsigned long long)o);
        else
            r->index[k] = o;
    }
    free(ir);
    if (rc < 0)
        return rc;
    r->nidx = n;
    r->index_off = ioff;
    r->indexed = 1;
    if (r->unknown)
        h->nrows = nrows;
    return lumx_axis_check(&h->rows, h->nrows, "rows");
}

int lumx_lmx_open(lumx_source **out, lumx_stream *s, const lumx_opts *o)
{
    *out = NULL;
    lmx_reader *r = lumx_calloc(1, sizeof *r);
    if (!r) {
        lumx_stream_close(s);
        return LUMX_ENOMEM;
    }
    r->s = s;
    lumx_opts_init(&r->opts);
    r->opts.mem = lumx_opts_mem(o); /* only the budget: o is borrowed for the call */
    pthread_mutex_init(&r->mu, NULL);
    int seek = lumx_stream_seekable(s);
    int rc = lumx_source_base_init(&r->base, seek ? &lmx_ops : &lmx_seq_ops, lumx_stream_name(s));
    if (rc == 0)
        rc = parse_header(r);
    if (rc == 0) {
        r->es = lumx_dtype_size(r->base.hdr.dtype);
        r->ntc = lumx_header_tile_ncol(&r->base.hdr);
        if (seek)
            rc = load_index(r);
    }
    if (rc == 0) {
        /* each slot may hold a payload, a scratch and an output tile: as many
         * slots (tiles read ahead) as the budget allows, at least one */
        unsigned threads = lumx_opts_threads(o);
        const lumx_header *h = &r->base.hdr;
        uint64_t S3 = (uint64_t)h->tile_rows * h->tile_cols * h->ncomp * r->es * 3;
        uint64_t fit = lumx_opts_mem(o) / (S3 ? S3 : 1);
        rc = lumx_budget_check(S3, o, nm(r), "one tile");
        r->nslots = (unsigned)LUMX_MIN((uint64_t)threads * 2 + 1, fit ? fit : 1);
    }
    if (rc == 0) {
        unsigned threads = lumx_opts_threads(o);
        rc = lumx_pool_new(&r->pool, threads > 1 ? threads : 0);
    }
    if (rc == 0) {
        r->slots = lumx_calloc(r->nslots, sizeof *r->slots);
        if (!r->slots)
            rc = LUMX_ENOMEM;
        for (unsigned k = 0; rc == 0 && k < r->nslots; k++)
            r->slots[k].r = r;
    }
    if (rc < 0) {
        lmx_destroy(&r->base);
        return rc;
    }
    r->info.file_bytes = seek ? (uint64_t)lumx_stream_size(s) : 0;
    *out = &r->base;
    return 0;
}

int lumx_lmx_info_get(lumx_source *s, lumx_lmx_info *info)
{
    if (s->ops != &lmx_ops && s->ops != &lmx_seq_ops)
        return lumx_fail(LUMX_EARG, "%s: not an LMX reader", s->name);
    lmx_reader *r = (lmx_reader *)s;
    if (r->indexed && r->info.ntiles == 0 && r->nidx) {
        /* from the tile headers, one positional read each */
        for (uint64_t k = 0; k < r->nidx; k++) {
            uint8_t hdr[LMX_TILE_HDR];
            lmx_tile_hdr t;
            LUMX_TRY(lumx_stream_pread(r->s, hdr, sizeof hdr, r->index[k], "tile record"));
            LUMX_TRY(lmx_tile_hdr_parse(hdr, &t, nm(r), r->index[k], k / r->ntc, k % r->ntc));
            count_codec(&r->info, &t, raw_size(r, t.rows, t.cols));
        }
    }
    *info = r->info;
    info->indexed = r->indexed;
    if (!info->file_bytes)
        info->file_bytes = lumx_stream_tell(r->s);
    return 0;
}
