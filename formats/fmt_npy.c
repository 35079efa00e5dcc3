/* SPDX-License-Identifier: MIT */
/*
 * NumPy .npy files (format versions 1.0, 2.0 and 3.0, as numpy.lib.format
 * defines them): a header that is a Python dict literal, then the array's
 * bytes.  lumx reads and writes float32 and float64 arrays, little-endian,
 * C order, of shape (rows, cols) for one component or (rows, cols, K) for K
 * components: the layout of a Radiance binary matrix and of an LMX tile's
 * raw content, so both directions are copies.
 *
 * Reader class: chunk-local; memory: one row of tiles (tile_rows x ncols
 * elements) and one tile.  A seekable file also gives random access.
 * Writer: one row of tiles at a time; a source whose row count is unknown
 * (a stream) is spooled to a temporary file first, because the header that
 * comes before the data states the shape.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "../src/common/source_internal.h"
#include "fmt_npy.h"
#include "lumx/lumx_formats.h"

/* ---- header ---------------------------------------------------------------------- */

int npy_preamble(const uint8_t *p, size_t n, const char *name, size_t *total)
{
    *total = 0;
    if (n < NPY_MAGIC_LEN + 2)
        return n >= 1 && memcmp(p, NPY_MAGIC, LUMX_MIN(n, NPY_MAGIC_LEN))
                   ? lumx_fail(LUMX_EFORMAT, "%s: not a .npy file (no \\x93NUMPY magic)", name)
                   : lumx_fail(LUMX_ETRUNC, "%s: truncated .npy header (%zu bytes)", name, n);
    if (memcmp(p, NPY_MAGIC, NPY_MAGIC_LEN))
        return lumx_fail(LUMX_EFORMAT, "%s: not a .npy file (no \\x93NUMPY magic)", name);
    unsigned major = p[6], minor = p[7];
    if (major < 1 || major > 3 || minor != 0)
        return lumx_fail(LUMX_ENOTSUP, "%s: .npy format version %u.%u (lumx reads 1.0, 2.0 and "
                                       "3.0)",
                         name, major, minor);
    size_t fixed = major == 1 ? 10 : 12;
    if (n < fixed)
        return lumx_fail(LUMX_ETRUNC, "%s: truncated .npy header (%zu bytes)", name, n);
    uint64_t len = major == 1 ? lumx_ld16(p + 8) : lumx_ld32(p + 8);
    if (len > NPY_MAX_HEADER)
        return lumx_fail(LUMX_ELIMIT, "%s: .npy header of %llu bytes (lumx reads at most %u)",
                         name, (unsigned long long)len, NPY_MAX_HEADER);
    *total = fixed + (size_t)len;
    return 0;
}

typedef struct cur {
    const uint8_t *p, *s, *e; /* position, start of the header, end */
    const char *name;
} cur;

static int hfail(const cur *c, const char *what)
{
    return lumx_fail(LUMX_EFORMAT, "%s: .npy header, byte %zu: %s", c->name,
                     (size_t)(c->p - c->s), what);
}

static void skip_ws(cur *c)
{
    while (c->p < c->e && (*c->p == ' ' || *c->p == '\t' || *c->p == '\n' || *c->p == '\r'))
        c->p++;
}

/* A quoted string without escapes (numpy never writes them in the keys or
 * the descriptors lumx reads). */
static int parse_str(cur *c, const uint8_t **str, size_t *len)
{
    if (c->p >= c->e || (*c->p != '\'' && *c->p != '"'))
        return hfail(c, "expected a quoted string");
    uint8_t q = *c->p++;
    const uint8_t *a = c->p;
    while (c->p < c->e && *c->p != q) {
        if (*c->p == '\\' || *c->p == '\n')
            return hfail(c, "escape or newline in a string");
        c->p++;
    }
    if (c->p >= c->e)
        return hfail(c, "unterminated string");
    *str = a;
    *len = (size_t)(c->p - a);
    c->p++;
    return 0;
}

static int parse_int(cur *c, uint64_t *v)
{
    if (c->p >= c->e || *c->p < '0' || *c->p > '9')
        return hfail(c, "expected a dimension (a non-negative integer)");
    uint64_t x = 0;
    while (c->p < c->e && *c->p >= '0' && *c->p <= '9') {
        if (x > (UINT64_MAX - 9) / 10)
            return hfail(c, "dimension too large");
        x = x * 10 + (uint64_t)(*c->p++ - '0');
    }
    if (c->p < c->e && (*c->p == 'L' || *c->p == 'l')) /* Python 2's long literals */
        c->p++;
    *v = x;
    return 0;
}

static int str_is(const uint8_t *s, size_t n, const char *lit)
{
    return n == strlen(lit) && !memcmp(s, lit, n);
}

int npy_header_parse(const uint8_t *p, size_t n, const char *name, npy_hdr *h)
{
    memset(h, 0, sizeof *h);
    size_t total;
    LUMX_TRY(npy_preamble(p, n, name, &total));
    if (n < total)
        return lumx_fail(LUMX_ETRUNC, "%s: truncated .npy header (%zu of %zu bytes)", name, n,
                         total);
    h->major = p[6];
    h->minor = p[7];
    h->data_off = total;
    cur c = {p, p, p + total, name};
    c.p = p + (h->major == 1 ? 10 : 12);
    skip_ws(&c);
    if (c.p >= c.e || *c.p != '{')
        return hfail(&c, "expected the header dictionary ('{')");
    c.p++;
    int have_descr = 0, have_fortran = 0, have_shape = 0, fortran = 0;
    const uint8_t *descr = NULL;
    size_t descr_len = 0;
    uint64_t shape[4] = {0};
    unsigned ndim = 0;
    for (;;) {
        skip_ws(&c);
        if (c.p < c.e && *c.p == '}')
            break;
        const uint8_t *key;
        size_t klen;
        LUMX_TRY(parse_str(&c, &key, &klen));
        skip_ws(&c);
        if (c.p >= c.e || *c.p != ':')
            return hfail(&c, "expected ':' after a key");
        c.p++;
        skip_ws(&c);
        if (str_is(key, klen, "descr")) {
            if (have_descr)
                return hfail(&c, "'descr' given twice");
            have_descr = 1;
            if (c.p < c.e && *c.p == '[')
                return hfail(&c, "a structured dtype (a list of fields): lumx reads float32 "
                                 "('<f4') or float64 ('<f8') arrays");
            LUMX_TRY(parse_str(&c, &descr, &descr_len));
        } else if (str_is(key, klen, "fortran_order")) {
            if (have_fortran)
                return hfail(&c, "'fortran_order' given twice");
            have_fortran = 1;
            if (c.e - c.p >= 4 && !memcmp(c.p, "True", 4)) {
                fortran = 1;
                c.p += 4;
            } else if (c.e - c.p >= 5 && !memcmp(c.p, "False", 5)) {
                c.p += 5;
            } else {
                return hfail(&c, "'fortran_order' is neither True nor False");
            }
        } else if (str_is(key, klen, "shape")) {
            if (have_shape)
                return hfail(&c, "'shape' given twice");
            have_shape = 1;
            if (c.p >= c.e || *c.p != '(')
                return hfail(&c, "expected the shape tuple ('(')");
            c.p++;
            for (;;) {
                skip_ws(&c);
                if (c.p < c.e && *c.p == ')')
                    break;
                uint64_t d = 0;
                LUMX_TRY(parse_int(&c, &d));
                if (ndim < 4)
                    shape[ndim] = d;
                ndim++;
                skip_ws(&c);
                if (c.p < c.e && *c.p == ',') {
                    c.p++;
                    continue;
                }
                if (c.p < c.e && *c.p == ')')
                    break;
                return hfail(&c, "expected ',' or ')' in the shape");
            }
            c.p++;
        } else {
            return hfail(&c, "unknown key (a .npy header holds 'descr', 'fortran_order' and "
                             "'shape')");
        }
        skip_ws(&c);
        if (c.p < c.e && *c.p == ',') {
            c.p++;
            continue;
        }
        if (c.p < c.e && *c.p == '}')
            break;
        return hfail(&c, "expected ',' or '}' after a value");
    }
    c.p++;
    skip_ws(&c);
    /* numpy pads with blanks up to its '\n'; older writers with NULs */
    while (c.p < c.e && *c.p == 0)
        c.p++;
    if (c.p != c.e)
        return hfail(&c, "bytes after the header dictionary");
    if (!have_descr || !have_fortran || !have_shape) {
        c.p = c.e;
        return hfail(&c, !have_descr     ? "no 'descr' key"
                         : !have_shape   ? "no 'shape' key"
                                         : "no 'fortran_order' key");
    }
    char dt[24];
    snprintf(dt, sizeof dt, "%.*s", (int)LUMX_MIN(descr_len, 20), (const char *)descr);
    if (str_is(descr, descr_len, "<f4"))
        h->dtype = LUMX_F32;
    else if (str_is(descr, descr_len, "<f8"))
        h->dtype = LUMX_F64;
    else if (str_is(descr, descr_len, ">f4") || str_is(descr, descr_len, ">f8"))
        return lumx_fail(LUMX_ENOTSUP, "%s: big-endian data ('%s'): lumx reads little-endian "
                                       "float32 ('<f4') or float64 ('<f8') (numpy: "
                                       "a.astype('<f%c'))",
                         name, dt, descr[2]);
    else
        return lumx_fail(LUMX_ENOTSUP, "%s: dtype '%s': lumx reads float32 ('<f4') or float64 "
                                       "('<f8') arrays",
                         name, dt);
    if (fortran)
        return lumx_fail(LUMX_ENOTSUP, "%s: the array is in Fortran order (fortran_order: True): "
                                       "lumx reads C order (numpy: np.ascontiguousarray(a))",
                         name);
    if (ndim != 2 && ndim != 3)
        return lumx_fail(LUMX_ENOTSUP, "%s: an array of %u dimension%s: lumx reads (rows, "
                                       "columns) or (rows, columns, components)",
                         name, ndim, ndim == 1 ? "" : "s");
    h->ndim = ndim;
    h->shape[0] = shape[0];
    h->shape[1] = shape[1];
    h->shape[2] = ndim == 3 ? shape[2] : 1;
    if (h->shape[0] > LUMX_MAX_DIM || h->shape[1] > LUMX_MAX_DIM || h->shape[1] == 0)
        return lumx_fail(LUMX_ELIMIT, "%s: shape (%llu, %llu, ...): rows 0..2^40 and columns "
                                      "1..2^40 (formats/lmx.md §2)",
                         name, (unsigned long long)h->shape[0], (unsigned long long)h->shape[1]);
    if (h->shape[2] < 1 || h->shape[2] > LUMX_MAX_NCOMP)
        return lumx_fail(LUMX_ELIMIT, "%s: %llu components (1..%u)", name,
                         (unsigned long long)h->shape[2], LUMX_MAX_NCOMP);
    uint64_t t;
    if (lumx_mul_ok(h->shape[0], h->shape[1], &t) < 0 || lumx_mul_ok(t, h->shape[2], &t) < 0 ||
        lumx_mul_ok(t, lumx_dtype_size(h->dtype), &t) < 0 || t > (UINT64_MAX >> 2))
        return lumx_fail(LUMX_ELIMIT, "%s: shape (%llu, %llu, %llu) is too large", name,
                         (unsigned long long)h->shape[0], (unsigned long long)h->shape[1],
                         (unsigned long long)h->shape[2]);
    return 0;
}

/* ---- reader ---------------------------------------------------------------------- */

typedef struct npy_reader {
    lumx_source base;
    lumx_stream *s;
    npy_hdr nh;
    uint64_t row;   /* rows read so far */
    uint8_t *block; /* a row of tiles */
    uint8_t *tile;
    uint64_t blk_row0;
    uint32_t blk_rows;
    uint64_t next_col;
    int ended;
    lumx_chunk chunk;
} npy_reader;

static int read_block(npy_reader *r)
{
    const lumx_header *h = &r->base.hdr;
    size_t rowbytes = (size_t)(h->ncols * h->ncomp * lumx_dtype_size(h->dtype));
    uint64_t want = LUMX_MIN((uint64_t)h->tile_rows, h->nrows - r->row);
    if (want == 0)
        return 0;
    size_t got;
    LUMX_TRY(lumx_stream_read(r->s, r->block, (size_t)want * rowbytes, &got));
    if (got < want * rowbytes)
        return lumx_fail(LUMX_ETRUNC, "%s: truncated inside row %llu of %llu (byte %llu)",
                         r->base.name, (unsigned long long)(r->row + got / rowbytes),
                         (unsigned long long)h->nrows,
                         (unsigned long long)(r->nh.data_off + r->row * rowbytes + got));
    r->blk_row0 = r->row;
    r->blk_rows = (uint32_t)want;
    r->row += want;
    r->next_col = 0;
    return 1;
}

static int npy_next(lumx_source *s, const lumx_chunk **out)
{
    npy_reader *r = (npy_reader *)s;
    const lumx_header *h = &s->hdr;
    if (r->ended)
        return 0;
    if (r->blk_rows == 0 || r->next_col >= h->ncols) {
        int rc = read_block(r);
        if (rc < 0)
            return rc;
        if (rc == 0) {
            r->ended = 1;
            const uint8_t *p;
            size_t avail;
            LUMX_TRY(lumx_stream_peek(r->s, 1, &p, &avail));
            if (avail)
                return lumx_fail(LUMX_EFORMAT, "%s: data continue after the %llu x %llu x %u "
                                               "array the header announces (byte %llu)",
                                 s->name, (unsigned long long)h->nrows,
                                 (unsigned long long)h->ncols, h->ncomp,
                                 (unsigned long long)lumx_stream_tell(r->s));
            return 0;
        }
    }
    r->next_col += lumx_chunk_cut_rows(&r->chunk, h, r->blk_row0, r->blk_rows, r->next_col,
                                       r->block, r->tile);
    *out = &r->chunk;
    return 1;
}

/* Whole rows are contiguous in the file: one positional read for a region
 * of whole rows, one per row otherwise. */
static int npy_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst,
                    int *zero)
{
    npy_reader *r = (npy_reader *)s;
    const lumx_header *h = &s->hdr;
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    *zero = 0;
    if (nr == 0 || nc == 0)
        return 0;
    if (nc == h->ncols)
        return lumx_stream_pread(r->s, dst, (size_t)(nr * nc * el),
                                 r->nh.data_off + r0 * h->ncols * el, "array data");
    for (uint64_t k = 0; k < nr; k++)
        LUMX_TRY(lumx_stream_pread(r->s, (uint8_t *)dst + k * nc * el, (size_t)(nc * el),
                                   r->nh.data_off + ((r0 + k) * h->ncols + c0) * el,
                                   "array data"));
    return 0;
}

static void npy_destroy(lumx_source *s)
{
    npy_reader *r = (npy_reader *)s;
    free(r->block);
    free(r->tile);
    lumx_stream_close(r->s);
    lumx_source_base_free(s);
    free(r);
}

static const lumx_source_ops npy_ops = {"npy", npy_next, npy_read, npy_destroy};
static const lumx_source_ops npy_seq_ops = {"npy", npy_next, NULL, npy_destroy};

int lumx_npy_source(const lumx_source *s)
{
    return s->ops == &npy_ops || s->ops == &npy_seq_ops;
}

int lumx_npy_open(lumx_source **out, lumx_stream *s, const lumx_opts *o)
{
    *out = NULL;
    const char *name = lumx_stream_name(s);
    const uint8_t *p;
    size_t n, total;
    int rc = lumx_stream_peek(s, 12, &p, &n);
    if (rc == 0)
        rc = npy_preamble(p, n, name, &total);
    if (rc == 0)
        rc = lumx_stream_peek(s, total, &p, &n);
    npy_reader *r = NULL;
    if (rc == 0 && !(r = lumx_calloc(1, sizeof *r)))
        rc = LUMX_ENOMEM;
    if (rc == 0)
        rc = npy_header_parse(p, n, name, &r->nh);
    if (rc == 0)
        rc = lumx_stream_skip(s, r->nh.data_off);
    if (rc < 0) {
        free(r);
        lumx_stream_close(s);
        return rc;
    }
    r->s = s;
    rc = lumx_source_base_init(&r->base, lumx_stream_seekable(s) ? &npy_ops : &npy_seq_ops, name);
    lumx_header *h = &r->base.hdr;
    h->nrows = r->nh.shape[0];
    h->ncols = r->nh.shape[1];
    h->ncomp = (uint32_t)r->nh.shape[2];
    h->dtype = r->nh.dtype;
    size_t el = h->ncomp * lumx_dtype_size(h->dtype);
    int64_t size = lumx_stream_size(s);
    uint64_t data = h->nrows * h->ncols * el; /* bounded by npy_header_parse */
    if (rc == 0 && size >= 0) {
        uint64_t have = (uint64_t)size - r->nh.data_off;
        if ((uint64_t)size < r->nh.data_off || have < data)
            rc = lumx_fail(LUMX_ETRUNC, "%s: truncated: a %llu x %llu x %u %s array needs %llu "
                                        "bytes after the %zu-byte header, the file has %llu (%llu "
                                        "whole rows)",
                           name, (unsigned long long)h->nrows, (unsigned long long)h->ncols,
                           h->ncomp, lumx_dtype_name(h->dtype), (unsigned long long)data,
                           r->nh.data_off, (unsigned long long)have,
                           (unsigned long long)(have / (h->ncols * el)));
        else if (have > data)
            rc = lumx_fail(LUMX_EFORMAT, "%s: %llu bytes follow the %llu x %llu x %u array the "
                                         "header announces",
                           name, (unsigned long long)(have - data), (unsigned long long)h->nrows,
                           (unsigned long long)h->ncols, h->ncomp);
    }
    if (rc == 0) {
        lumx_header_input_tiles(h, o);
        rc = lumx_header_check(h);
        if (rc < 0 && !strstr(lumx_errmsg(), name))
            lumx_fail_prefix(rc, "%s", name);
    }
    if (rc == 0)
        rc = lumx_budget_check(((uint64_t)h->tile_rows * h->ncols + (uint64_t)h->tile_rows *
                                h->tile_cols) * el, o, name, "a row of tiles");
    if (rc == 0) {
        r->block = lumx_malloc_array((size_t)h->tile_rows * h->ncols, el);
        r->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols, el);
        if (!r->block || !r->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        npy_destroy(&r->base);
        return rc;
    }
    *out = &r->base;
    return 0;
}

/* ---- writer ---------------------------------------------------------------------- */

/* The header numpy writes: the dict, blanks, '\n', the whole a multiple of
 * 64 bytes; version 1.0 unless the dict needs more than 65535 bytes (it
 * never does for two or three dimensions). */
static int write_header(lumx_stream *s, const lumx_header *h, uint64_t nrows)
{
    char d[256];
    int n;
    if (h->ncomp == 1)
        n = snprintf(d, sizeof d, "{'descr': '%s', 'fortran_order': False, 'shape': (%llu, %llu), }",
                     h->dtype == LUMX_F64 ? "<f8" : "<f4", (unsigned long long)nrows,
                     (unsigned long long)h->ncols);
    else
        n = snprintf(d, sizeof d,
                     "{'descr': '%s', 'fortran_order': False, 'shape': (%llu, %llu, %u), }",
                     h->dtype == LUMX_F64 ? "<f8" : "<f4", (unsigned long long)nrows,
                     (unsigned long long)h->ncols, h->ncomp);
    uint8_t buf[320];
    size_t len = 10 + (size_t)n + 1;
    len = (len + 63) / 64 * 64;
    memcpy(buf, NPY_MAGIC, NPY_MAGIC_LEN);
    buf[6] = 1;
    buf[7] = 0;
    lumx_st16(buf + 8, (uint16_t)(len - 10));
    memcpy(buf + 10, d, (size_t)n);
    memset(buf + 10 + n, ' ', len - 10 - (size_t)n - 1);
    buf[len - 1] = '\n';
    return lumx_stream_write(s, buf, len);
}

static int fd_write_all(int fd, const void *p, size_t n, const char *dir)
{
    const uint8_t *b = p;
    while (n) {
        ssize_t w = write(fd, b, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            int e = w < 0 ? errno : ENOSPC;
            return lumx_fail(lumx_errno_code(e), "cannot spool to %s: %s", dir, strerror(e));
        }
        b += w;
        n -= (size_t)w;
    }
    return 0;
}

/* A source of unknown length: its rows go to an unlinked temporary file,
 * then the header with the count, then the rows copied back. */
static int write_spooled(lumx_source *src, lumx_stream *s, const lumx_opts *o)
{
    const char *dir = o && o->tmpdir ? o->tmpdir : getenv("TMPDIR");
    if (!dir || !*dir)
        dir = "/tmp";
    int fd;
    LUMX_TRY(lumx_tmpfile(dir, &fd));
    lumx_rowblocks *it;
    int rc = lumx_rowblocks_new(&it, src, o);
    if (rc < 0) {
        close(fd);
        return rc;
    }
    const lumx_rowblock *b;
    uint64_t rows = 0;
    size_t el = src->hdr.ncomp * lumx_dtype_size(src->hdr.dtype);
    while ((rc = lumx_rowblocks_next(it, &b)) > 0) {
        if ((rc = lumx_rowblock_check_finite(src, b, o)) < 0 ||
            (rc = fd_write_all(fd, b->data, (size_t)b->nrows * b->ncols * el, dir)) < 0)
            break;
        rows += b->nrows;
    }
    lumx_rowblocks_free(it);
    if (rc == 0)
        rc = write_header(s, &src->hdr, rows);
    if (rc == 0 && lseek(fd, 0, SEEK_SET) < 0)
        rc = lumx_fail(lumx_errno_code(errno), "cannot read back the spool file in %s: %s", dir,
                       strerror(errno));
    uint8_t *buf = rc == 0 ? lumx_malloc(1u << 20) : NULL;
    if (rc == 0 && !buf)
        rc = LUMX_ENOMEM;
    for (uint64_t left = rows * src->hdr.ncols * el; rc == 0 && left;) {
        ssize_t got = read(fd, buf, (size_t)LUMX_MIN(left, 1u << 20));
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0) {
            int e = got < 0 ? errno : EIO;
            rc = lumx_fail(lumx_errno_code(e), "cannot read back the spool file in %s: %s", dir,
                           got < 0 ? strerror(e) : "it ended early");
            break;
        }
        rc = lumx_stream_write(s, buf, (size_t)got);
        left -= (uint64_t)got;
    }
    free(buf);
    close(fd);
    return rc;
}

int lumx_npy_write(lumx_source *src, lumx_stream *s, const lumx_header *h, const lumx_opts *o)
{
    (void)h; /* a .npy file has no place for axes, units or history */
    const lumx_header *sh = &src->hdr;
    if (sh->nrows == LUMX_UNKNOWN)
        return write_spooled(src, s, o);
    LUMX_TRY(write_header(s, sh, sh->nrows));
    lumx_rowblocks *it;
    LUMX_TRY(lumx_rowblocks_new(&it, src, o));
    const lumx_rowblock *b;
    uint64_t rows = 0;
    int rc;
    size_t el = sh->ncomp * lumx_dtype_size(sh->dtype);
    while ((rc = lumx_rowblocks_next(it, &b)) > 0) {
        if ((rc = lumx_rowblock_check_finite(src, b, o)) < 0 ||
            (rc = lumx_stream_write(s, b->data, (size_t)b->nrows * b->ncols * el)) < 0)
            break;
        rows += b->nrows;
    }
    lumx_rowblocks_free(it);
    if (rc == 0 && rows != sh->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: %llu of %llu rows", src->name, (unsigned long long)rows,
                       (unsigned long long)sh->nrows);
    return rc < 0 ? rc : 0;
}
