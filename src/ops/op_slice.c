/* SPDX-License-Identifier: MIT */
/*
 * Slicing (rows and columns by index ranges, time steps by date, hour, month
 * or daylight).  Concatenation is op_concat.c.
 *
 * slice — class: chunk-local.  With random access it reads only the kept
 * rectangles; otherwise it streams the input and drops what it does not keep.
 * A source that offers the select hook (a product) takes the selection
 * over, so only the kept rows and columns are computed.  Memory: one output row block.
 */
#include <math.h>
#include <stdlib.h>

#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_ops.h"
#include "ops_internal.h"

static uint64_t range_total(const lumx_range *r, size_t n)
{
    uint64_t t = 0;
    for (size_t i = 0; i < n; i++)
        t += r[i].count;
    return t;
}

static int check_ranges(const lumx_range *r, size_t n, uint64_t dim, const char *what)
{
    uint64_t last = 0;
    for (size_t i = 0; i < n; i++) {
        if (r[i].count == 0 || (i && r[i].first < last) || r[i].first >= dim ||
            r[i].count > dim - r[i].first)
            return lumx_fail(LUMX_EARG, "%s %llu-%llu: outside 0..%llu or not ascending", what,
                             (unsigned long long)r[i].first,
                             (unsigned long long)(r[i].first + r[i].count - 1),
                             (unsigned long long)(dim ? dim - 1 : 0));
        last = r[i].first + r[i].count;
    }
    return 0;
}

/* The axis that describes the kept entries of `a`. */
int lumx_axis_slice(lumx_axis *out, const lumx_axis *a, const lumx_range *r, size_t n)
{
    lumx_axis_init(out);
    if (!r)
        return lumx_axis_copy(out, a);
    if (a->kind == LUMX_AXIS_TIME) {
        LUMX_TRY(lumx_axis_copy(out, a));
        /* compose: the kept entries, as indices into the full series */
        lumx_range *sel = lumx_malloc_array(range_total(r, n) + 1, sizeof *sel);
        if (!sel) {
            lumx_axis_free(out);
            return LUMX_ENOMEM;
        }
        size_t ns = 0;
        for (size_t i = 0; i < n; i++)
            for (uint64_t k = 0; k < r[i].count; k++) {
                uint64_t f = lumx_axis_full_index(a, r[i].first + k);
                if (ns && sel[ns - 1].first + sel[ns - 1].count == f)
                    sel[ns - 1].count++;
                else
                    sel[ns++] = (lumx_range){f, 1};
            }
        free(out->sel);
        out->sel = sel;
        out->nsel = ns;
        return 0;
    }
    if (a->kind == LUMX_AXIS_SENSOR) {
        out->kind = LUMX_AXIS_SENSOR;
        if (a->points) {
            uint64_t t = range_total(r, n);
            out->points = lumx_malloc_array((size_t)t * 6 + 1, sizeof(double));
            if (!out->points)
                return LUMX_ENOMEM;
            uint64_t q = 0;
            for (size_t i = 0; i < n; i++)
                for (uint64_t k = 0; k < r[i].count; k++, q++)
                    memcpy(out->points + q * 6, a->points + (r[i].first + k) * 6, 6 * sizeof(double));
            out->npoints = t;
        }
        return 0;
    }
    return 0; /* a sliced basis is no longer that basis: plain index */
}

typedef struct slice {
    lumx_source base;
    lumx_source *in;
    lumx_range *rows, *cols;
    size_t nrows, ncols;
    int random;
    /* output row block */
    uint8_t *blk, *tile;
    uint64_t blk_row0, next_col;
    uint32_t blk_rows;
    int ended;
    /* random: position in the row ranges */
    size_t ri;
    uint64_t roff;
    /* sequential */
    lumx_rowblocks *rb;
    const lumx_rowblock *cur;
    uint64_t cur_off, in_row;
    uint8_t *tmp;
    lumx_opts o;
    lumx_chunk chunk;
} slice;

static int row_kept(const slice *s, uint64_t r, size_t *hint)
{
    if (!s->rows)
        return 1;
    while (*hint < s->nrows && s->rows[*hint].first + s->rows[*hint].count <= r)
        (*hint)++;
    return *hint < s->nrows && r >= s->rows[*hint].first;
}

/* Copy the kept columns of one input row into an output row. */
static void pick_cols(const slice *s, uint8_t *dst, const uint8_t *src, size_t el)
{
    if (!s->cols) {
        memcpy(dst, src, (size_t)s->in->hdr.ncols * el);
        return;
    }
    for (size_t i = 0; i < s->ncols; i++) {
        memcpy(dst, src + s->cols[i].first * el, (size_t)s->cols[i].count * el);
        dst += s->cols[i].count * el;
    }
}

static int fill_random(slice *s)
{
    const lumx_header *h = &s->base.hdr, *ih = &s->in->hdr;
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    uint32_t got = 0;
    while (got < h->tile_rows) {
        uint64_t r0, run;
        if (s->rows) {
            if (s->ri >= s->nrows)
                break;
            r0 = s->rows[s->ri].first + s->roff;
            run = LUMX_MIN(s->rows[s->ri].count - s->roff, h->tile_rows - got);
        } else {
            r0 = s->roff;
            if (r0 >= ih->nrows)
                break;
            run = LUMX_MIN(ih->nrows - r0, h->tile_rows - got);
        }
        uint8_t *dst = s->blk + (size_t)got * h->ncols * el;
        int z;
        if (!s->cols) {
            LUMX_TRY(lumx_source_read(s->in, r0, 0, run, ih->ncols, dst, &z));
        } else {
            uint64_t c = 0;
            for (size_t i = 0; i < s->ncols; i++) {
                LUMX_TRY(lumx_source_read(s->in, r0, s->cols[i].first, run, s->cols[i].count,
                                          s->tmp, &z));
                for (uint64_t q = 0; q < run; q++)
                    memcpy(dst + (q * h->ncols + c) * el, s->tmp + q * s->cols[i].count * el,
                           (size_t)s->cols[i].count * el);
                c += s->cols[i].count;
            }
        }
        got += (uint32_t)run;
        s->roff += run;
        if (s->rows && s->roff == s->rows[s->ri].count) {
            s->ri++;
            s->roff = 0;
        }
    }
    return (int)got;
}

static int fill_seq(slice *s)
{
    const lumx_header *h = &s->base.hdr, *ih = &s->in->hdr;
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    uint32_t got = 0;
    size_t hint = 0;
    while (got < h->tile_rows) {
        if (!s->cur || s->cur_off == s->cur->nrows) {
            if (s->rows && s->ri >= s->nrows)
                break; /* nothing more is kept: do not read the rest */
            int rc = lumx_rowblocks_next(s->rb, &s->cur);
            if (rc < 0)
                return rc;
            if (rc == 0) {
                s->cur = NULL;
                break;
            }
            s->cur_off = 0;
        }
        uint64_t r = s->cur->row0 + s->cur_off;
        hint = s->ri;
        if (row_kept(s, r, &hint)) {
            pick_cols(s, s->blk + (size_t)got * h->ncols * el,
                      (const uint8_t *)s->cur->data + s->cur_off * ih->ncols * el, el);
            got++;
        }
        s->ri = hint;
        s->cur_off++;
    }
    return (int)got;
}

static int slice_next(lumx_source *s0, const lumx_chunk **out)
{
    slice *s = (slice *)s0;
    lumx_header *h = &s0->hdr;
    if (s->ended)
        return 0;
    if (!s->blk_rows || s->next_col >= h->ncols) {
        s->blk_row0 += s->blk_rows;
        int got = s->random ? fill_random(s) : fill_seq(s);
        if (got < 0)
            return got;
        s->blk_rows = (uint32_t)got;
        s->next_col = 0;
        if (!got) {
            s->ended = 1;
            if (h->nrows == LUMX_UNKNOWN)
                h->nrows = s->blk_row0;
            if (h->nrows != s->blk_row0)
                return lumx_fail(LUMX_ETRUNC, "%s: ended after %llu of the %llu rows kept",
                                 s->in->name, (unsigned long long)s->blk_row0,
                                 (unsigned long long)h->nrows);
            return 0;
        }
    }
    s->next_col += lumx_chunk_cut_rows(&s->chunk, h, s->blk_row0, s->blk_rows, s->next_col,
                                       s->blk, s->tile);
    *out = &s->chunk;
    return 1;
}

static void slice_destroy(lumx_source *s0)
{
    slice *s = (slice *)s0;
    lumx_rowblocks_free(s->rb);
    lumx_source_free(s->in);
    free(s->rows);
    free(s->cols);
    free(s->blk);
    free(s->tile);
    free(s->tmp);
    lumx_source_base_free(s0);
    free(s);
}

static const lumx_source_ops slice_ops = {"slice", slice_next, NULL, slice_destroy};

static lumx_range *dup_ranges(const lumx_range *r, size_t n)
{
    if (!r)
        return NULL;
    lumx_range *d = lumx_malloc_array(n + 1, sizeof *d);
    if (d)
        memcpy(d, r, n * sizeof *d);
    return d;
}

int lumx_slice_new(lumx_source **out, lumx_source *in, const lumx_range *rows, size_t nrows,
                   const lumx_range *cols, size_t ncols, const lumx_opts *o)
{
    *out = NULL;
    const lumx_header *ih = &in->hdr;
    int rc = 0;
    if (rows && ih->nrows != LUMX_UNKNOWN)
        rc = check_ranges(rows, nrows, ih->nrows, "rows");
    if (rc == 0 && cols)
        rc = check_ranges(cols, ncols, ih->ncols, "columns");
    if (rc < 0) {
        lumx_source_free(in);
        return rc;
    }
    /* a source that can (a product) computes only what is kept */
    rc = in->hooks && in->hooks->select ? in->hooks->select(in, rows, nrows, cols, ncols, o) : 0;
    if (rc < 0) {
        lumx_source_free(in);
        return rc;
    }
    if (rc == 1) {
        *out = in;
        return 0;
    }
    slice *s = lumx_calloc(1, sizeof *s);
    if (!s) {
        lumx_source_free(in);
        return LUMX_ENOMEM;
    }
    s->in = in;
    if (o)
        s->o = *o;
    s->random = lumx_source_can_read(in) && ih->nrows != LUMX_UNKNOWN;
    rc = lumx_source_base_init(&s->base, &slice_ops, in->name);
    s->rows = dup_ranges(rows, nrows);
    s->cols = dup_ranges(cols, ncols);
    s->nrows = nrows;
    s->ncols = ncols;
    if ((rows && !s->rows) || (cols && !s->cols))
        rc = LUMX_ENOMEM;
    lumx_header *h = &s->base.hdr;
    if (rc == 0)
        rc = lumx_header_copy(h, ih);
    if (rc == 0) {
        lumx_meta_keep_history(&h->meta);
        lumx_axis_free(&h->rows);
        lumx_axis_free(&h->cols);
        if (rows)
            h->nrows = range_total(rows, nrows);
        if (cols)
            h->ncols = range_total(cols, ncols);
        rc = lumx_axis_slice(&h->rows, &ih->rows, rows, nrows);
        if (rc == 0)
            rc = lumx_axis_slice(&h->cols, &ih->cols, cols, ncols);
    }
    if (rc == 0 && h->ncols == 0)
        rc = lumx_fail(LUMX_EARG, "%s: the slice keeps no column", in->name);
    if (rc == 0) {
        h->tile_rows = ih->tile_rows;
        h->tile_cols = (uint32_t)LUMX_MIN(h->ncols, ih->tile_cols ? ih->tile_cols : 1024);
        if (h->nrows != LUMX_UNKNOWN && h->nrows && h->tile_rows > h->nrows)
            h->tile_rows = (uint32_t)h->nrows;
        rc = lumx_header_check(h);
    }
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    if (rc == 0)
        rc = lumx_budget_check((uint64_t)h->tile_rows * (h->ncols + h->tile_cols + ih->ncols) * el,
                               o, in->name, "slicing a row block");
    if (rc == 0) {
        s->blk = lumx_malloc_array((size_t)h->tile_rows * h->ncols, el);
        s->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols, el);
        s->tmp = lumx_malloc_array((size_t)h->tile_rows * ih->ncols, el);
        if (!s->blk || !s->tile || !s->tmp)
            rc = LUMX_ENOMEM;
    }
    if (rc == 0 && !s->random)
        rc = lumx_rowblocks_new(&s->rb, in, o);
    if (rc < 0) {
        slice_destroy(&s->base);
        return rc;
    }
    *out = &s->base;
    return 0;
}

/* ---- selections -------------------------------------------------------------------- */

static int add_index(lumx_range **r, size_t *n, size_t *cap, uint64_t i)
{
    if (*n && (*r)[*n - 1].first + (*r)[*n - 1].count == i) {
        (*r)[*n - 1].count++;
        return 0;
    }
    if (*n == *cap) {
        size_t c = *cap ? *cap * 2 : 64;
        lumx_range *nr = lumx_realloc(*r, c * sizeof *nr);
        if (!nr)
            return LUMX_ENOMEM;
        *r = nr;
        *cap = c;
    }
    (*r)[(*n)++] = (lumx_range){i, 1};
    return 0;
}

int lumx_nonzero_cols(lumx_source **inp, const lumx_opts *o, lumx_range **out, size_t *n)
{
    *out = NULL;
    *n = 0;
    const lumx_source_hooks *hk = (*inp)->hooks;
    int rc = hk && hk->nonzero_cols ? hk->nonzero_cols(*inp, out, n) : 0;
    if (rc != 0)
        return rc < 0 ? rc : 0;
    /* read twice: once here, once by the caller */
    LUMX_TRY(lumx_spill(inp, *inp, o));
    lumx_source *in = *inp;
    const lumx_header *h = &in->hdr;
    LUMX_TRY(lumx_budget_check(h->ncols, o, in->name, "the column map"));
    uint8_t *nz = lumx_calloc(h->ncols ? h->ncols : 1, 1);
    if (!nz)
        return LUMX_ENOMEM;
    const lumx_chunk *c;
    while ((rc = lumx_source_next(in, &c)) > 0) {
        if (c->zero)
            continue;
        size_t es = lumx_dtype_size(c->dtype);
        for (uint32_t r = 0; r < c->nrows; r++)
            for (uint32_t q = 0; q < c->ncols; q++)
                if (!nz[c->col0 + q] &&
                    !lumx_all_zero((const uint8_t *)c->data + ((size_t)r * c->ncols + q) * c->ncomp * es,
                                   c->dtype, c->ncomp))
                    nz[c->col0 + q] = 1;
    }
    size_t cap = 0;
    for (uint64_t i = 0; rc == 0 && i < h->ncols; i++)
        if (nz[i])
            rc = add_index(out, n, &cap, i);
    free(nz);
    if (rc < 0) {
        free(*out);
        *out = NULL;
        *n = 0;
    }
    return rc;
}

int lumx_time_select(const lumx_axis *a, uint64_t n, lumx_time_pred pred, void *ud,
                     lumx_range **out, size_t *nout)
{
    *out = NULL;
    *nout = 0;
    if (a->kind != LUMX_AXIS_TIME)
        return lumx_fail(LUMX_EARG, "the axis has no time steps (it is \"%s\"); convert with "
                                    "--cols \"time n=... start=... step=...\" to give it one",
                         a->kind == LUMX_AXIS_INDEX ? "index" : "not time");
    size_t cap = 0;
    for (uint64_t i = 0; i < n; i++) {
        double t = lumx_axis_time(a, i);
        int mo, d;
        double hr;
        lumx_time_split(t, a->year, &mo, &d, &hr);
        if (pred(ud, mo, d, hr)) {
            int rc = add_index(out, nout, &cap, i);
            if (rc < 0) {
                free(*out);
                *out = NULL;
                return rc;
            }
        }
    }
    return 0;
}
