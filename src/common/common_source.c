/* SPDX-License-Identifier: MIT */
/* The source protocol, in-memory sources, row-block gathering and re-tiling. */
#include <stdlib.h>

#include "lumx_internal.h"
#include "source_internal.h"

void lumx_opts_init(lumx_opts *o)
{
    memset(o, 0, sizeof *o);
    o->level = 1;
}

unsigned lumx_opts_threads(const lumx_opts *o)
{
    unsigned n = o && o->threads ? o->threads : lumx_ncpu();
    return n < 1 ? 1 : n > 256 ? 256 : n;
}

size_t lumx_opts_mem(const lumx_opts *o)
{
    if (o && o->mem)
        return o->mem;
    uint64_t ram = lumx_physmem();
    uint64_t m = ram ? ram / 8 : (UINT64_C(512) << 20);
    if (m < (UINT64_C(256) << 20))
        m = UINT64_C(256) << 20;
    if (m > (UINT64_C(4) << 30))
        m = UINT64_C(4) << 30;
    return (size_t)m;
}

int lumx_budget_check(uint64_t bytes, const lumx_opts *o, const char *name, const char *what)
{
    size_t budget = lumx_opts_mem(o);
    if (bytes > budget)
        return lumx_fail(LUMX_ELIMIT, "%s: %llu MiB for %s, over the memory budget of %zu MiB "
                                      "(--mem)",
                         name, (unsigned long long)(bytes >> 20), what, budget >> 20);
    return 0;
}

/* ---- protocol ----------------------------------------------------------------- */

int lumx_source_base_init(lumx_source *s, const lumx_source_ops *ops, const char *name)
{
    s->ops = ops;
    s->hooks = NULL;
    s->watch = NULL;
    s->watch_ud = NULL;
    s->watched = 0;
    lumx_header_init(&s->hdr);
    s->err = 0;
    s->name = lumx_strdup(name ? name : ops->kind);
    return s->name ? 0 : LUMX_ENOMEM;
}

void lumx_source_base_free(lumx_source *s)
{
    lumx_header_free(&s->hdr);
    free(s->name);
    s->name = NULL;
}

int lumx_source_next(lumx_source *s, const lumx_chunk **out)
{
    if (s->err)
        return lumx_fail(s->err, "%s: source already failed", s->name);
    s->started = 1;
    int rc = s->ops->next(s, out);
    if (rc < 0)
        s->err = rc;
    if (rc > 0 && s->watch) {
        s->watched += (uint64_t)(*out)->nrows * (*out)->ncols;
        uint64_t total = s->hdr.nrows == LUMX_UNKNOWN ? 0 : s->hdr.nrows * s->hdr.ncols;
        s->watch(s->watch_ud, s->watched, total);
    }
    return rc;
}

void lumx_source_watch(lumx_source *s, lumx_progress_fn fn, void *ud)
{
    s->watch = fn;
    s->watch_ud = ud;
    s->watched = 0;
}

int lumx_source_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                     void *dst, int *zero)
{
    if (!s->ops->read)
        return lumx_fail(LUMX_ENOTSUP, "%s: no random access", s->name);
    if (s->err)
        return lumx_fail(s->err, "%s: source already failed", s->name);
    if (s->hdr.nrows == LUMX_UNKNOWN || r0 > s->hdr.nrows || nr > s->hdr.nrows - r0 ||
        c0 > s->hdr.ncols || nc > s->hdr.ncols - c0)
        return lumx_fail(LUMX_EARG, "%s: region %llu+%llu x %llu+%llu outside %llu x %llu",
                         s->name, (unsigned long long)r0, (unsigned long long)nr,
                         (unsigned long long)c0, (unsigned long long)nc,
                         (unsigned long long)s->hdr.nrows, (unsigned long long)s->hdr.ncols);
    int z = 0;
    s->started = 1;
    int rc = s->ops->read(s, r0, c0, nr, nc, dst, &z);
    if (zero)
        *zero = z;
    /* read errors do not poison sequential use: the region call is independent */
    return rc;
}

int lumx_source_can_read(const lumx_source *s) { return s->ops->read != NULL; }
const lumx_header *lumx_source_header(const lumx_source *s) { return &s->hdr; }
const char *lumx_source_name(const lumx_source *s) { return s->name; }

void lumx_source_free(lumx_source *s)
{
    if (s)
        s->ops->destroy(s);
}

int lumx_source_set_units(lumx_source *s, lumx_units units)
{
    if (s->started)
        return lumx_fail(LUMX_EARG, "%s: the units of a source that has yielded data", s->name);
    if ((unsigned)units > LUMX_UNITS_COEFF)
        return lumx_fail(LUMX_EARG, "%s: units %d", s->name, (int)units);
    s->hdr.units = units;
    return 0;
}

int lumx_source_set_axes(lumx_source *s, const lumx_axis *rows, const lumx_axis *cols)
{
    if (s->started)
        return lumx_fail(LUMX_EARG, "%s: the axes of a source that has yielded data", s->name);
    lumx_axis r, c;
    lumx_axis_init(&r);
    lumx_axis_init(&c);
    int rc = lumx_axis_copy(&r, rows ? rows : &s->hdr.rows);
    if (rc == 0)
        rc = lumx_axis_copy(&c, cols ? cols : &s->hdr.cols);
    if (rc == 0) /* a stream of unknown length: checked by the writer at its end */
        rc = lumx_axis_check(&r, s->hdr.nrows, "rows");
    if (rc == 0)
        rc = lumx_axis_check(&c, s->hdr.ncols, "columns");
    if (rc < 0) {
        lumx_axis_free(&r);
        lumx_axis_free(&c);
        return rc == LUMX_ENOMEM ? rc : lumx_fail_prefix(rc, "%s", s->name);
    }
    lumx_axis_free(&s->hdr.rows);
    lumx_axis_free(&s->hdr.cols);
    s->hdr.rows = r;
    s->hdr.cols = c;
    return 0;
}

/* ---- sources of the caller's callbacks ------------------------------------------------ */

typedef struct cb_source {
    lumx_source base;
    lumx_source_callbacks cb;
    void *ud;
    uint64_t rows; /* rows yielded, for a stream of unknown length */
} cb_source;

static int cb_next(lumx_source *s, const lumx_chunk **out)
{
    cb_source *c = (cb_source *)s;
    int rc = c->cb.next(c->ud, out);
    if (rc == 1 && (*out)->col0 == 0 && (*out)->row0 + (*out)->nrows > c->rows)
        c->rows = (*out)->row0 + (*out)->nrows;
    if (rc == 0 && s->hdr.nrows == LUMX_UNKNOWN)
        s->hdr.nrows = c->rows;
    return rc;
}

static int cb_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                   void *dst, int *zero)
{
    cb_source *c = (cb_source *)s;
    return c->cb.read(c->ud, r0, c0, nr, nc, dst, zero);
}

static void cb_destroy(lumx_source *s)
{
    cb_source *c = (cb_source *)s;
    if (c->cb.destroy)
        c->cb.destroy(c->ud);
    lumx_source_base_free(s);
    free(c);
}

static const lumx_source_ops cb_ops = {"callbacks", cb_next, cb_read, cb_destroy};
static const lumx_source_ops cb_ops_seq = {"callbacks", cb_next, NULL, cb_destroy};

int lumx_source_new(lumx_source **out, const lumx_header *h, const char *name,
                    const lumx_source_callbacks *cb, void *ud)
{
    *out = NULL;
    if (!cb || !cb->next) {
        if (cb && cb->destroy)
            cb->destroy(ud);
        return lumx_fail(LUMX_EARG, "%s: a source needs a next callback", name ? name : "source");
    }
    cb_source *c = lumx_calloc(1, sizeof *c);
    if (!c) {
        if (cb->destroy)
            cb->destroy(ud);
        return LUMX_ENOMEM;
    }
    c->cb = *cb;
    c->ud = ud;
    int rc = lumx_source_base_init(&c->base, cb->read ? &cb_ops : &cb_ops_seq, name);
    if (rc == 0)
        rc = lumx_header_copy(&c->base.hdr, h);
    if (rc == 0 && (rc = lumx_header_check(&c->base.hdr)) < 0)
        lumx_fail_prefix(rc, "%s", c->base.name);
    if (rc < 0) {
        cb_destroy(&c->base);
        return rc;
    }
    *out = &c->base;
    return 0;
}

/* Copy a rectangle between row-major, component-interleaved buffers. */
static void copy_rect(uint8_t *dst, size_t dst_stride, const uint8_t *src, size_t src_stride,
                      uint64_t nr, size_t rowbytes)
{
    for (uint64_t r = 0; r < nr; r++)
        memcpy(dst + r * dst_stride, src + r * src_stride, rowbytes);
}

/* ---- in-memory source ---------------------------------------------------------- */

typedef struct mem_source {
    lumx_source base;
    void *data;
    int own;
    uint64_t ti, tj; /* next tile */
    void *tile;
    lumx_chunk chunk;
} mem_source;

static int mem_next(lumx_source *s, const lumx_chunk **out)
{
    mem_source *m = (mem_source *)s;
    const lumx_header *h = &s->hdr;
    if (m->ti * h->tile_rows >= h->nrows)
        return 0;
    uint64_t r0 = m->ti * h->tile_rows, c0 = m->tj * h->tile_cols;
    uint64_t nr = LUMX_MIN(h->tile_rows, h->nrows - r0), nc = LUMX_MIN(h->tile_cols, h->ncols - c0);
    size_t es = h->ncomp * lumx_dtype_size(h->dtype);
    const uint8_t *src = (const uint8_t *)m->data + (r0 * h->ncols + c0) * es;
    lumx_chunk *c = &m->chunk;
    c->row0 = r0;
    c->col0 = c0;
    c->nrows = (uint32_t)nr;
    c->ncols = (uint32_t)nc;
    c->ncomp = h->ncomp;
    c->dtype = h->dtype;
    c->zero = 0;
    if (nc == h->ncols) {
        c->data = (void *)src; /* whole rows are contiguous: no copy */
    } else {
        copy_rect(m->tile, nc * es, src, h->ncols * es, nr, nc * es);
        c->data = m->tile;
    }
    if (++m->tj * h->tile_cols >= h->ncols) {
        m->tj = 0;
        m->ti++;
    }
    *out = c;
    return 1;
}

static int mem_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                    void *dst, int *zero)
{
    mem_source *m = (mem_source *)s;
    const lumx_header *h = &s->hdr;
    size_t es = h->ncomp * lumx_dtype_size(h->dtype);
    copy_rect(dst, nc * es, (const uint8_t *)m->data + (r0 * h->ncols + c0) * es, h->ncols * es,
              nr, nc * es);
    *zero = 0;
    return 0;
}

static void mem_destroy(lumx_source *s)
{
    mem_source *m = (mem_source *)s;
    if (m->own)
        free(m->data);
    free(m->tile);
    lumx_source_base_free(s);
    free(m);
}

static const lumx_source_ops mem_ops = {"memory", mem_next, mem_read, mem_destroy};

int lumx_mem_source_new(lumx_source **out, const lumx_header *h, void *data, int own,
                        const char *name)
{
    *out = NULL;
    mem_source *m = lumx_calloc(1, sizeof *m);
    if (!m) {
        if (own)
            free(data);
        return LUMX_ENOMEM;
    }
    int rc = lumx_source_base_init(&m->base, &mem_ops, name ? name : "memory");
    m->data = data;
    m->own = own;
    if (rc == 0) {
        lumx_header_free(&m->base.hdr);
        rc = lumx_header_copy(&m->base.hdr, h);
    }
    if (rc == 0 && h->nrows == LUMX_UNKNOWN)
        rc = lumx_fail(LUMX_EARG, "in-memory matrix with unknown rows");
    if (rc == 0 && (!m->base.hdr.tile_rows || !m->base.hdr.tile_cols))
        lumx_header_default_tiles(&m->base.hdr, 0);
    if (rc == 0) {
        const lumx_header *hh = &m->base.hdr;
        m->tile = lumx_malloc_array((size_t)hh->tile_rows * hh->tile_cols,
                                    hh->ncomp * lumx_dtype_size(hh->dtype));
        if (!m->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        mem_destroy(&m->base);
        return rc;
    }
    *out = &m->base;
    return 0;
}

/* ---- row-blocks ------------------------------------------------------------------ */

struct lumx_rowblocks {
    lumx_source *src;
    lumx_rowblock blk;
    void *buf;
    size_t bufcap;
    int done;
};

int lumx_rowblocks_new(lumx_rowblocks **out, lumx_source *src, const lumx_opts *o)
{
    const lumx_header *h = &src->hdr;
    uint64_t need;
    if (lumx_mul_ok((uint64_t)h->tile_rows * h->ncomp * lumx_dtype_size(h->dtype), h->ncols,
                    &need) < 0)
        return LUMX_ELIMIT;
    if (need > lumx_opts_mem(o))
        return lumx_fail(LUMX_ELIMIT,
                         "%s: a row of tiles (%u x %llu) needs %llu MiB, over the memory "
                         "budget; use smaller tiles",
                         src->name, h->tile_rows, (unsigned long long)h->ncols,
                         (unsigned long long)(need >> 20));
    lumx_rowblocks *it = lumx_calloc(1, sizeof *it);
    if (!it)
        return LUMX_ENOMEM;
    it->src = src;
    *out = it;
    return 0;
}

int lumx_rowblocks_next(lumx_rowblocks *it, const lumx_rowblock **out)
{
    if (it->done)
        return 0;
    lumx_source *s = it->src;
    const lumx_chunk *c;
    int rc0 = lumx_source_next(s, &c);
    if (rc0 <= 0) {
        it->done = 1;
        return rc0;
    }
    const lumx_header *h = &s->hdr;
    size_t es = h->ncomp * lumx_dtype_size(h->dtype);
    lumx_rowblock *b = &it->blk;
    b->row0 = c->row0;
    b->nrows = c->nrows;
    b->ncols = h->ncols;
    b->ncomp = h->ncomp;
    b->dtype = h->dtype;
    if (c->col0 != 0)
        return lumx_fail(LUMX_ECORRUPT, "%s: tile at column %llu where a row of tiles starts",
                         s->name, (unsigned long long)c->col0);
    if (c->ncols == h->ncols) {
        b->data = c->data; /* one tile spans the row: no copy */
        b->zero = c->zero;
        b->finite = c->finite || c->zero;
        *out = b;
        return 1;
    }
    size_t need = (size_t)c->nrows * h->ncols * es;
    if (need > it->bufcap) {
        void *nb = lumx_realloc(it->buf, need);
        if (!nb)
            return LUMX_ENOMEM;
        it->buf = nb;
        it->bufcap = need;
    }
    b->data = it->buf;
    b->zero = 1;
    b->finite = 1;
    uint64_t col = 0;
    for (;;) {
        if (c->col0 != col || c->row0 != b->row0 || c->nrows != b->nrows)
            return lumx_fail(LUMX_ECORRUPT, "%s: tiles out of order at row %llu column %llu",
                             s->name, (unsigned long long)c->row0, (unsigned long long)c->col0);
        copy_rect((uint8_t *)it->buf + col * es, h->ncols * es, c->data, c->ncols * es, c->nrows,
                  c->ncols * es);
        b->zero &= c->zero;
        b->finite &= c->finite || c->zero;
        col += c->ncols;
        if (col >= h->ncols)
            break;
        int rc = lumx_source_next(s, &c);
        if (rc < 0)
            return rc;
        if (rc == 0)
            return lumx_fail(LUMX_ETRUNC, "%s: stream ended inside a row of tiles", s->name);
    }
    *out = b;
    return 1;
}

void lumx_rowblocks_free(lumx_rowblocks *it)
{
    if (!it)
        return;
    free(it->buf);
    free(it);
}

/* ---- re-tiling ------------------------------------------------------------------- */

typedef struct retile {
    lumx_source base;
    lumx_source *in;
    lumx_rowblocks *rb;
    const lumx_rowblock *cur; /* input block being consumed */
    uint64_t cur_off;         /* rows of cur already consumed */
    uint8_t *ob;              /* output row-block: tile_rows x ncols */
    uint64_t ob_row0;
    uint32_t ob_rows;
    uint64_t next_col; /* next output tile column within ob, or ncols when empty */
    uint8_t *tile;
    lumx_chunk chunk;
    int in_done;
} retile;

static int retile_fill(retile *t)
{
    lumx_header *h = &t->base.hdr;
    size_t es = h->ncomp * lumx_dtype_size(h->dtype);
    size_t rowbytes = h->ncols * es;
    t->ob_row0 += t->ob_rows;
    t->ob_rows = 0;
    while (t->ob_rows < h->tile_rows) {
        if (!t->cur || t->cur_off == t->cur->nrows) {
            if (t->in_done)
                break;
            int rc = lumx_rowblocks_next(t->rb, &t->cur);
            if (rc < 0)
                return rc;
            if (rc == 0) {
                t->in_done = 1;
                t->cur = NULL;
                break;
            }
            t->cur_off = 0;
        }
        uint64_t take = LUMX_MIN(t->cur->nrows - t->cur_off, h->tile_rows - t->ob_rows);
        memcpy(t->ob + t->ob_rows * rowbytes, (const uint8_t *)t->cur->data + t->cur_off * rowbytes,
               take * rowbytes);
        t->ob_rows += (uint32_t)take;
        t->cur_off += take;
    }
    t->next_col = 0;
    return t->ob_rows > 0;
}

static int retile_next(lumx_source *s, const lumx_chunk **out)
{
    retile *t = (retile *)s;
    lumx_header *h = &s->hdr;
    if (t->next_col >= h->ncols) {
        int rc = retile_fill(t);
        if (rc < 0)
            return rc;
        if (rc == 0) {
            h->nrows = t->in->hdr.nrows;
            return 0;
        }
    }
    size_t es = h->ncomp * lumx_dtype_size(h->dtype);
    uint64_t nc = LUMX_MIN(h->tile_cols, h->ncols - t->next_col);
    lumx_chunk *c = &t->chunk;
    c->row0 = t->ob_row0;
    c->col0 = t->next_col;
    c->nrows = t->ob_rows;
    c->ncols = (uint32_t)nc;
    c->ncomp = h->ncomp;
    c->dtype = h->dtype;
    c->zero = 0;
    if (nc == h->ncols) {
        c->data = t->ob;
    } else {
        copy_rect(t->tile, nc * es, t->ob + t->next_col * es, h->ncols * es, t->ob_rows, nc * es);
        c->data = t->tile;
    }
    t->next_col += nc;
    *out = c;
    return 1;
}

static int retile_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                       void *dst, int *zero)
{
    retile *t = (retile *)s;
    return lumx_source_read(t->in, r0, c0, nr, nc, dst, zero);
}

static void retile_destroy(lumx_source *s)
{
    retile *t = (retile *)s;
    lumx_rowblocks_free(t->rb);
    lumx_source_free(t->in);
    free(t->ob);
    free(t->tile);
    lumx_source_base_free(s);
    free(t);
}

static const lumx_source_ops retile_ops = {"retile", retile_next, retile_read, retile_destroy};
static const lumx_source_ops retile_seq_ops = {"retile", retile_next, NULL, retile_destroy};

int lumx_retile_new(lumx_source **out, lumx_source *in, uint32_t tile_rows, uint32_t tile_cols,
                    const lumx_opts *o)
{
    *out = NULL;
    retile *t = lumx_calloc(1, sizeof *t);
    if (!t) {
        lumx_source_free(in);
        return LUMX_ENOMEM;
    }
    int rc = lumx_source_base_init(&t->base, lumx_source_can_read(in) ? &retile_ops : &retile_seq_ops,
                                   in->name);
    t->in = in;
    if (rc == 0) {
        lumx_header_free(&t->base.hdr);
        rc = lumx_header_copy(&t->base.hdr, &in->hdr);
    }
    lumx_header *h = &t->base.hdr;
    if (rc == 0) {
        h->tile_rows = tile_rows ? tile_rows : in->hdr.tile_rows;
        h->tile_cols = tile_cols ? tile_cols : in->hdr.tile_cols;
        if (h->tile_cols > h->ncols)
            h->tile_cols = (uint32_t)h->ncols;
        rc = lumx_header_check(h);
    }
    if (rc == 0)
        rc = lumx_rowblocks_new(&t->rb, in, o);
    size_t es = h->ncomp * lumx_dtype_size(h->dtype);
    if (rc == 0) {
        t->ob = lumx_malloc_array((size_t)h->tile_rows * h->ncols, es);
        t->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols, es);
        if (!t->ob || !t->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        retile_destroy(&t->base);
        return rc;
    }
    t->next_col = h->ncols; /* empty: fill on first call */
    *out = &t->base;
    return 0;
}

/* ---- slurp ----------------------------------------------------------------------- */

int lumx_source_slurp(lumx_source *s, lumx_dtype dtype, const lumx_opts *o, void **data)
{
    *data = NULL;
    const lumx_header *h = &s->hdr;
    size_t es_out = h->ncomp * lumx_dtype_size(dtype);
    size_t budget = lumx_opts_mem(o);
    uint64_t rows_cap = h->nrows != LUMX_UNKNOWN ? h->nrows : 0, have = 0, t;
    uint8_t *buf = NULL;
    if (rows_cap) {
        if (lumx_mul_ok(rows_cap * h->ncols, es_out, &t) < 0)
            return LUMX_ELIMIT;
        if (t > budget)
            return lumx_fail(LUMX_ELIMIT,
                             "%s: %llu x %llu x %u needs %llu MiB in memory, over the budget of "
                             "%zu MiB (--mem)",
                             s->name, (unsigned long long)h->nrows, (unsigned long long)h->ncols,
                             h->ncomp, (unsigned long long)(t >> 20), budget >> 20);
        buf = lumx_malloc((size_t)t);
        if (!buf)
            return LUMX_ENOMEM;
    }
    lumx_rowblocks *it;
    int rc = lumx_rowblocks_new(&it, s, o);
    if (rc < 0) {
        free(buf);
        return rc;
    }
    const lumx_rowblock *b;
    while ((rc = lumx_rowblocks_next(it, &b)) > 0) {
        if (h->nrows != LUMX_UNKNOWN && have + b->nrows > h->nrows) {
            rc = lumx_fail(LUMX_ECORRUPT, "%s: more rows than the %llu announced", s->name,
                           (unsigned long long)h->nrows);
            break;
        }
        if (have + b->nrows > rows_cap) {
            uint64_t nc = LUMX_MAX(rows_cap * 2, have + b->nrows);
            if (lumx_mul_ok(nc * h->ncols, es_out, &t) < 0 ||
                (have + b->nrows) * h->ncols * es_out > budget) {
                rc = lumx_fail(LUMX_ELIMIT, "%s: matrix exceeds the memory budget of %zu MiB",
                               s->name, budget >> 20);
                break;
            }
            if (t > budget)
                t = budget;
            uint8_t *nb = lumx_realloc(buf, (size_t)t);
            if (!nb) {
                rc = LUMX_ENOMEM;
                break;
            }
            buf = nb;
            rows_cap = t / (h->ncols * es_out);
        }
        size_t n = (size_t)b->nrows * h->ncols * h->ncomp;
        size_t bad = 0;
        if (dtype == h->dtype) {
            memcpy(buf + have * h->ncols * es_out, b->data, n * lumx_dtype_size(h->dtype));
        } else if ((rc = lumx_convert_values(buf + have * h->ncols * es_out, dtype, b->data,
                                             h->dtype, n, &bad)) < 0) {
            uint64_t e = bad / h->ncomp;
            rc = lumx_fail(LUMX_ERANGE, "%s: row %llu column %llu: value overflows float32",
                           s->name, (unsigned long long)(b->row0 + e / h->ncols),
                           (unsigned long long)(e % h->ncols));
            break;
        }
        have += b->nrows;
    }
    lumx_rowblocks_free(it);
    if (rc < 0) {
        free(buf);
        return rc;
    }
    if (h->nrows != LUMX_UNKNOWN && have != h->nrows) {
        free(buf);
        return lumx_fail(LUMX_ETRUNC, "%s: %llu rows read, %llu expected", s->name,
                         (unsigned long long)have, (unsigned long long)h->nrows);
    }
    s->hdr.nrows = have;
    *data = buf;
    return 0;
}

/* ---- element-type cast ------------------------------------------------------------ */

typedef struct cast {
    lumx_source base;
    lumx_source *in;
    void *buf;
    size_t cap;
    lumx_chunk chunk;
} cast;

static int cast_values(cast *c, void *dst, const void *src, size_t n, uint64_t r0, uint64_t c0,
                       uint64_t ncols)
{
    size_t bad;
    if (lumx_convert_values(dst, c->base.hdr.dtype, src, c->in->hdr.dtype, n, &bad) < 0) {
        uint64_t e = bad / c->base.hdr.ncomp;
        return lumx_fail(LUMX_ERANGE, "%s: row %llu column %llu: value overflows float32",
                         c->base.name, (unsigned long long)(r0 + e / ncols),
                         (unsigned long long)(c0 + e % ncols));
    }
    return 0;
}

static int cast_next(lumx_source *s, const lumx_chunk **out)
{
    cast *c = (cast *)s;
    const lumx_chunk *ic;
    int rc = lumx_source_next(c->in, &ic);
    if (rc <= 0) {
        s->hdr.nrows = c->in->hdr.nrows;
        return rc;
    }
    size_t n = (size_t)ic->nrows * ic->ncols * ic->ncomp;
    size_t need = n * lumx_dtype_size(s->hdr.dtype);
    if (need > c->cap) {
        void *nb = lumx_realloc(c->buf, need);
        if (!nb)
            return LUMX_ENOMEM;
        c->buf = nb;
        c->cap = need;
    }
    LUMX_TRY(cast_values(c, c->buf, ic->data, n, ic->row0, ic->col0, ic->ncols));
    c->chunk = *ic;
    c->chunk.dtype = s->hdr.dtype;
    c->chunk.data = c->buf;
    *out = &c->chunk;
    return 1;
}

static int cast_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                     void *dst, int *zero)
{
    cast *c = (cast *)s;
    size_t n = (size_t)(nr * nc * s->hdr.ncomp);
    void *tmp = lumx_malloc_array(n, lumx_dtype_size(c->in->hdr.dtype));
    if (!tmp)
        return LUMX_ENOMEM;
    int rc = lumx_source_read(c->in, r0, c0, nr, nc, tmp, zero);
    if (rc == 0)
        rc = cast_values(c, dst, tmp, n, r0, c0, nc);
    free(tmp);
    return rc;
}

static void cast_destroy(lumx_source *s)
{
    cast *c = (cast *)s;
    lumx_source_free(c->in);
    free(c->buf);
    lumx_source_base_free(s);
    free(c);
}

static const lumx_source_ops cast_ops = {"cast", cast_next, cast_read, cast_destroy};
static const lumx_source_ops cast_seq_ops = {"cast", cast_next, NULL, cast_destroy};

int lumx_cast_new(lumx_source **out, lumx_source *in, lumx_dtype t)
{
    *out = NULL;
    cast *c = lumx_calloc(1, sizeof *c);
    if (!c) {
        lumx_source_free(in);
        return LUMX_ENOMEM;
    }
    int rc = lumx_source_base_init(&c->base, lumx_source_can_read(in) ? &cast_ops : &cast_seq_ops,
                                   in->name);
    c->in = in;
    if (rc == 0) {
        lumx_header_free(&c->base.hdr);
        rc = lumx_header_copy(&c->base.hdr, &in->hdr);
    }
    if (rc < 0) {
        cast_destroy(&c->base);
        return rc;
    }
    c->base.hdr.dtype = t;
    /* keep the tile raw size bound: a float32 grid may be too big in float64 */
    if (lumx_header_check(&c->base.hdr) < 0) {
        cast_destroy(&c->base);
        return lumx_fail(LUMX_ELIMIT, "%s: tiles too large for %s", in->name, lumx_dtype_name(t));
    }
    *out = &c->base;
    return 0;
}

/* ---- row reader ------------------------------------------------------------------- */

struct lumx_rowreader {
    lumx_source *src;
    lumx_rowblocks *it;
    const lumx_rowblock *b;
    uint64_t off; /* rows of b consumed */
    int done;
};

int lumx_rowreader_new(lumx_rowreader **out, lumx_source *src, const lumx_opts *o)
{
    lumx_rowreader *rr = lumx_calloc(1, sizeof *rr);
    if (!rr)
        return LUMX_ENOMEM;
    rr->src = src;
    int rc = lumx_rowblocks_new(&rr->it, src, o);
    if (rc < 0) {
        free(rr);
        return rc;
    }
    *out = rr;
    return 0;
}

int lumx_rowreader_read(lumx_rowreader *rr, uint64_t n, lumx_dtype t, void *dst, uint64_t *got)
{
    const lumx_header *h = &rr->src->hdr;
    size_t per = (size_t)(h->ncols * h->ncomp);
    uint64_t have = 0;
    while (have < n && !rr->done) {
        if (!rr->b || rr->off == rr->b->nrows) {
            int rc = lumx_rowblocks_next(rr->it, &rr->b);
            if (rc < 0)
                return rc;
            if (rc == 0) {
                rr->done = 1;
                rr->b = NULL;
                break;
            }
            rr->off = 0;
        }
        uint64_t k = LUMX_MIN(n - have, rr->b->nrows - rr->off);
        const uint8_t *src = (const uint8_t *)rr->b->data + rr->off * per * lumx_dtype_size(rr->b->dtype);
        size_t bad;
        if (lumx_convert_values((uint8_t *)dst + have * per * lumx_dtype_size(t), t, src,
                                rr->b->dtype, (size_t)k * per, &bad) < 0) {
            uint64_t e = bad / h->ncomp;
            return lumx_fail(LUMX_ERANGE, "%s: row %llu column %llu: value overflows float32",
                             rr->src->name,
                             (unsigned long long)(rr->b->row0 + rr->off + e / h->ncols),
                             (unsigned long long)(e % h->ncols));
        }
        have += k;
        rr->off += k;
    }
    *got = have;
    return 0;
}

void lumx_rowreader_free(lumx_rowreader *rr)
{
    if (!rr)
        return;
    lumx_rowblocks_free(rr->it);
    free(rr);
}

uint32_t lumx_chunk_cut_rows(lumx_chunk *c, const lumx_header *h, uint64_t row0,
                             uint32_t nrows, uint64_t col0, const uint8_t *block,
                             uint8_t *tile)
{
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    uint32_t nc = (uint32_t)LUMX_MIN(h->tile_cols, h->ncols - col0);
    c->row0 = row0;
    c->col0 = col0;
    c->nrows = nrows;
    c->ncols = nc;
    c->ncomp = h->ncomp;
    c->dtype = h->dtype;
    c->zero = 0;
    c->finite = 0;
    if (nc == h->ncols) {
        c->data = (void *)block;
    } else {
        for (uint32_t k = 0; k < nrows; k++)
            memcpy(tile + k * nc * el, block + (k * h->ncols + col0) * el, nc * el);
        c->data = tile;
    }
    return nc;
}

int lumx_rowblock_check_finite(const lumx_source *src, const lumx_rowblock *b,
                               const lumx_opts *o)
{
    if ((o && o->allow_nonfinite) || b->finite)
        return 0;
    size_t n = (size_t)b->nrows * b->ncols * b->ncomp;
    size_t bad = lumx_find_nonfinite(b->data, b->dtype, n);
    if (bad == n)
        return 0;
    uint64_t e = bad / b->ncomp;
    return lumx_fail(LUMX_ERANGE,
                     "%s: non-finite value at row %llu column %llu component %llu (use "
                     "--allow-nonfinite to keep it)",
                     src->name, (unsigned long long)(b->row0 + e / b->ncols),
                     (unsigned long long)(e % b->ncols), (unsigned long long)(bad % b->ncomp));
}
