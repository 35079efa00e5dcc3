/* SPDX-License-Identifier: MIT */
/*
 * Radiance matrices: ascii, float and double (formats/radiance.md §1), read
 * as a source and written from one.
 *
 * Reader class: chunk-local; memory: one row of tiles (tile_rows x ncols
 * elements) plus an ascii window.  A seekable binary file also gives random
 * access (positional reads).  Writer: one row of tiles at a time.
 */
#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../src/common/source_internal.h"
#include "fmt_rad.h"
#include "lumx/lumx_formats.h"

enum { RF_ASCII, RF_FLOAT, RF_DOUBLE };

#define ABUF (1u << 20)
#define AREFILL 256u

typedef struct rad_reader {
    lumx_source base;
    lumx_stream *s;
    int fmt;
    int swap;
    size_t fes; /* element size in the file (binary) */
    int scaled;
    double inv[3];
    uint64_t row; /* rows read so far */
    uint8_t *block, *tile, *fbuf;
    uint64_t blk_row0;
    uint32_t blk_rows;
    uint64_t next_col;
    int ended;
    char *abuf;
    size_t apos, alen;
    int aeof;
    lumx_chunk chunk;
    lumx_format lfmt;
    uint64_t data_off;
} rad_reader;

static const char *nm(const rad_reader *r) { return r->base.name; }

/* ---- ascii ------------------------------------------------------------------------ */

static int ascii_refill(rad_reader *r)
{
    if (r->aeof)
        return 0;
    memmove(r->abuf, r->abuf + r->apos, r->alen - r->apos);
    r->alen -= r->apos;
    r->apos = 0;
    while (r->alen < ABUF && !r->aeof) {
        size_t got;
        LUMX_TRY(lumx_stream_read(r->s, r->abuf + r->alen, ABUF - r->alen, &got));
        if (got == 0)
            r->aeof = 1;
        r->alen += got;
    }
    return 0;
}

/* Read n numbers into dst (as the header's dtype).  *got < n only at the end
 * of the input (checked by the caller). */
static int ascii_values(rad_reader *r, void *dst, uint64_t first, size_t n, size_t *got)
{
    const lumx_header *h = &r->base.hdr;
    float *f = h->dtype == LUMX_F32 ? dst : NULL;
    double *d = h->dtype == LUMX_F64 ? dst : NULL;
    *got = 0;
    for (size_t k = 0; k < n; k++) {
        /* Skip white space first, refilling as it runs out, so that a number
         * starts with at least AREFILL bytes (or the end of the input) after
         * it in the window: else a number after a long run of blanks could
         * be cut at the window's edge and read as two. */
        for (;;) {
            while (r->apos < r->alen && isspace((unsigned char)r->abuf[r->apos]))
                r->apos++;
            if (r->alen - r->apos >= AREFILL || r->aeof)
                break;
            LUMX_TRY(ascii_refill(r));
        }
        const char *p = r->abuf + r->apos, *end = r->abuf + r->alen;
        double v;
        int rc = lumx_scan_double(&p, end, &v);
        if (rc == 0) {
            r->apos = r->alen;
            return 0;
        }
        uint64_t e = first + k, el = e / h->ncomp;
        if (rc < 0) {
            const char *t = r->abuf + r->apos;
            while (t < end && isspace((unsigned char)*t))
                t++;
            int tl = 0;
            while (t + tl < end && tl < 24 && !isspace((unsigned char)t[tl]))
                tl++;
            return lumx_fail(LUMX_EFORMAT,
                             "%s: row %llu, column %llu: \"%.*s\" is not a number (byte %llu)",
                             nm(r), (unsigned long long)(el / h->ncols),
                             (unsigned long long)(el % h->ncols), tl, t,
                             (unsigned long long)(lumx_stream_tell(r->s) - (r->alen - (size_t)(t - r->abuf))));
        }
        r->apos = (size_t)(p - r->abuf);
        if (f) {
            if (fabs(v) > FLT_MAX && isfinite(v) && isinf((float)v))
                return lumx_fail(LUMX_ERANGE,
                                 "%s: row %llu, column %llu: %g overflows float32 (read with "
                                 "--dtype float64)",
                                 nm(r), (unsigned long long)(el / h->ncols),
                                 (unsigned long long)(el % h->ncols), v);
            f[k] = (float)v;
        } else {
            d[k] = v;
        }
        (*got)++;
    }
    return 0;
}

/* After the last row: nothing but white space may follow. */
static int ascii_check_end(rad_reader *r)
{
    for (;;) {
        while (r->apos < r->alen && isspace((unsigned char)r->abuf[r->apos]))
            r->apos++;
        if (r->apos < r->alen)
            return lumx_fail(LUMX_EFORMAT, "%s: data continue after the %llu x %llu matrix the "
                                           "header announces",
                             nm(r), (unsigned long long)r->base.hdr.nrows,
                             (unsigned long long)r->base.hdr.ncols);
        if (r->aeof)
            return 0;
        LUMX_TRY(ascii_refill(r));
        if (r->alen == 0)
            return 0;
    }
}

/* ---- binary ---------------------------------------------------------------------- */

/* Convert nvals file elements in r->fbuf (or in place) into dst. */
static int binary_to_host(rad_reader *r, void *dst, const void *src, size_t nvals, uint64_t first)
{
    const lumx_header *h = &r->base.hdr;
    if (r->swap)
        lumx_bswap_words((void *)src, nvals, r->fes);
    lumx_dtype ft = r->fes == 8 ? LUMX_F64 : LUMX_F32;
    size_t bad;
    if (lumx_convert_values(dst, h->dtype, src, ft, nvals, &bad) < 0) {
        uint64_t el = (first + bad) / h->ncomp;
        return lumx_fail(LUMX_ERANGE, "%s: row %llu, column %llu: value overflows float32 (read "
                                      "with --dtype float64)",
                         nm(r), (unsigned long long)(el / h->ncols),
                         (unsigned long long)(el % h->ncols));
    }
    return 0;
}

static void apply_scale(rad_reader *r, void *p, size_t nvals)
{
    const lumx_header *h = &r->base.hdr;
    for (size_t k = 0; k < nvals; k++) {
        double s = r->inv[h->ncomp == 3 ? k % 3 : 0];
        if (h->dtype == LUMX_F32)
            ((float *)p)[k] = (float)(((float *)p)[k] * s);
        else
            ((double *)p)[k] *= s;
    }
}

/* Fill the row-block buffer with the next rows. */
static int read_block(rad_reader *r)
{
    lumx_header *h = &r->base.hdr;
    size_t es = lumx_dtype_size(h->dtype);
    uint64_t per_row = h->ncols * h->ncomp;
    uint64_t want = h->tile_rows;
    if (h->nrows != LUMX_UNKNOWN)
        want = LUMX_MIN(want, h->nrows - r->row);
    if (want == 0)
        return 0;
    uint64_t first = r->row * per_row;
    size_t nvals = (size_t)(want * per_row), gotv = 0;
    if (r->fmt == RF_ASCII) {
        LUMX_TRY(ascii_values(r, r->block, first, nvals, &gotv));
    } else {
        void *dst = r->fes == es && !r->scaled ? r->block : r->fbuf;
        size_t got;
        LUMX_TRY(lumx_stream_read(r->s, dst, nvals * r->fes, &got));
        gotv = got / r->fes;
        if (got % (r->fes * per_row)) {
            return lumx_fail(LUMX_ETRUNC, "%s: truncated inside row %llu (%zu bytes of a %llu-byte "
                                          "row)",
                             nm(r), (unsigned long long)(r->row + got / (r->fes * per_row)),
                             (size_t)(got % (r->fes * per_row)),
                             (unsigned long long)(r->fes * per_row));
        }
        LUMX_TRY(binary_to_host(r, r->block, dst, gotv, first));
    }
    uint64_t rows = gotv / per_row;
    if (gotv % per_row)
        return lumx_fail(LUMX_ETRUNC, "%s: input ends inside row %llu (%llu of %llu values)",
                         nm(r), (unsigned long long)(r->row + rows),
                         (unsigned long long)(gotv % per_row), (unsigned long long)per_row);
    if (h->nrows != LUMX_UNKNOWN && rows < want)
        return lumx_fail(LUMX_ETRUNC, "%s: truncated: %llu of %llu rows present", nm(r),
                         (unsigned long long)(r->row + rows), (unsigned long long)h->nrows);
    if (r->scaled && rows)
        apply_scale(r, r->block, (size_t)(rows * per_row));
    r->blk_row0 = r->row;
    r->blk_rows = (uint32_t)rows;
    r->row += rows;
    r->next_col = 0;
    (void)es;
    return rows > 0;
}

static int end_checks(rad_reader *r)
{
    if (r->fmt == RF_ASCII)
        return ascii_check_end(r);
    const uint8_t *p;
    size_t avail;
    LUMX_TRY(lumx_stream_peek(r->s, 1, &p, &avail));
    if (avail)
        return lumx_fail(LUMX_EFORMAT, "%s: data continue after the %llu x %llu matrix the header "
                                       "announces",
                         nm(r), (unsigned long long)r->base.hdr.nrows,
                         (unsigned long long)r->base.hdr.ncols);
    return 0;
}

static int rad_next(lumx_source *s, const lumx_chunk **out)
{
    rad_reader *r = (rad_reader *)s;
    lumx_header *h = &s->hdr;
    if (r->ended)
        return 0;
    if (r->blk_rows == 0 || r->next_col >= h->ncols) {
        int rc = read_block(r);
        if (rc < 0)
            return rc;
        if (rc == 0) {
            if (h->nrows == LUMX_UNKNOWN)
                h->nrows = r->row;
            r->ended = 1;
            LUMX_TRY(end_checks(r));
            return 0;
        }
    }
    r->next_col += lumx_chunk_cut_rows(&r->chunk, h, r->blk_row0, r->blk_rows, r->next_col,
                                       r->block, r->tile);
    *out = &r->chunk;
    return 1;
}

/* Random access on a seekable binary file: positional reads, thread safe. */
static int rad_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc,
                    void *dst, int *zero)
{
    rad_reader *r = (rad_reader *)s;
    const lumx_header *h = &s->hdr;
    size_t es = lumx_dtype_size(h->dtype);
    size_t nv = (size_t)(nc * h->ncomp);
    *zero = 0;
    if (nr == 0 || nc == 0)
        return 0;
    /* whole rows are contiguous in the file: one read for all of them */
    int contiguous = nc == h->ncols;
    uint64_t rows_per_read = contiguous ? nr : 1;
    size_t chunk_vals = (size_t)(rows_per_read * nv);
    void *buf = r->fes == es && !r->swap ? NULL : lumx_malloc_array(chunk_vals, r->fes);
    if (r->fes != es && !buf)
        return LUMX_ENOMEM;
    if (r->swap && !buf && !(buf = lumx_malloc_array(chunk_vals, r->fes)))
        return LUMX_ENOMEM;
    int rc = 0;
    for (uint64_t k = 0; rc == 0 && k < nr; k += rows_per_read) {
        uint8_t *out = (uint8_t *)dst + k * nv * es;
        void *in = buf ? buf : out;
        uint64_t off = r->data_off + ((r0 + k) * h->ncols + c0) * h->ncomp * r->fes;
        rc = lumx_stream_pread(r->s, in, chunk_vals * r->fes, off, "matrix data");
        if (rc == 0)
            rc = binary_to_host(r, out, in, chunk_vals, ((r0 + k) * h->ncols + c0) * h->ncomp);
        if (rc == 0 && r->scaled)
            apply_scale(r, out, chunk_vals);
    }
    free(buf);
    return rc;
}

static void rad_destroy(lumx_source *s)
{
    rad_reader *r = (rad_reader *)s;
    free(r->block);
    free(r->tile);
    free(r->fbuf);
    free(r->abuf);
    lumx_stream_close(r->s);
    lumx_source_base_free(s);
    free(r);
}

static const lumx_source_ops rad_ops = {"radiance", rad_next, rad_read, rad_destroy};
static const lumx_source_ops rad_seq_ops = {"radiance", rad_next, NULL, rad_destroy};

lumx_format lumx_rad_source_format(const lumx_source *s)
{
    if (s->ops != &rad_ops && s->ops != &rad_seq_ops)
        return LUMX_FMT_AUTO;
    return ((const rad_reader *)s)->lfmt;
}

/* Restore the structure recorded in lumx.* lines (written by rad_hdr_write). */
static int apply_lumx_lines(lumx_header *h, const lumx_meta *m, const char *name)
{
    if (!m->n)
        return 0;
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    for (size_t i = 0; i < m->n; i++)
        lumx_sbuf_printf(&b, "%s=%s\n", m->v[i].key, m->v[i].val);
    size_t len;
    char *text = lumx_sbuf_take(&b, &len);
    if (!text)
        return LUMX_ENOMEM;
    int rc = lumx_header_meta_parse(h, text, len);
    free(text);
    if (rc < 0)
        return lumx_fail_prefix(rc, "%s: lumx.* header lines", name);
    return 0;
}

int lumx_rad_open(lumx_source **out, lumx_stream *s, const lumx_opts *o)
{
    *out = NULL;
    rad_hdr rh;
    int rc = rad_hdr_read(&rh, s);
    if (rc < 0) {
        rad_hdr_free(&rh);
        lumx_stream_close(s);
        return rc;
    }
    const char *f = rh.have_format ? rh.format : "ascii";
    int fmt;
    lumx_format lf;
    if (!strcmp(f, "ascii")) {
        fmt = RF_ASCII;
        lf = LUMX_FMT_RAD_ASCII;
    } else if (!strcmp(f, "float")) {
        fmt = RF_FLOAT;
        lf = LUMX_FMT_RAD_FLOAT;
    } else if (!strcmp(f, "double")) {
        fmt = RF_DOUBLE;
        lf = LUMX_FMT_RAD_DOUBLE;
    } else if (!strcmp(f, "32-bit_rle_rgbe") || !strcmp(f, "32-bit_rle_xyze")) {
        return lumx_pic_open_rgbe(out, s, &rh, o);
    } else {
        rc = lumx_fail(LUMX_ENOTSUP, "%s: FORMAT=%s is not a matrix format lumx reads (ascii, "
                                     "float, double, 32-bit_rle_rgbe, 32-bit_rle_xyze)",
                       lumx_stream_name(s), f);
        rad_hdr_free(&rh);
        lumx_stream_close(s);
        return rc;
    }
    rad_reader *r = lumx_calloc(1, sizeof *r);
    if (!r) {
        rad_hdr_free(&rh);
        lumx_stream_close(s);
        return LUMX_ENOMEM;
    }
    r->s = s;
    r->fmt = fmt;
    r->lfmt = lf;
    r->data_off = rh.data_offset;
    int seek = lumx_stream_seekable(s) && fmt != RF_ASCII;
    rc = lumx_source_base_init(&r->base, seek ? &rad_ops : &rad_seq_ops, lumx_stream_name(s));
    lumx_header *h = &r->base.hdr;
    if (rc == 0) {
        h->ncomp = rh.have_ncomp ? rh.ncomp : 3;
        if (rh.have_res && !rh.have_ncols) {
            h->ncols = rh.res_x;
            rh.nrows = rh.res_y;
            rh.have_nrows = 1;
        } else if (!rh.have_ncols) {
            rc = lumx_fail(LUMX_EFORMAT, "%s: the header has no NCOLS= (and no resolution string)",
                           nm(r));
        } else {
            h->ncols = rh.ncols;
        }
    }
    if (rc == 0 && h->ncols == 0)
        rc = lumx_fail(LUMX_EFORMAT, "%s: NCOLS=0", nm(r));
    if (rc == 0) {
        r->fes = fmt == RF_DOUBLE ? 8 : 4;
        h->dtype = fmt == RF_DOUBLE ? LUMX_F64 : LUMX_F32;
        if (o && o->dtype)
            h->dtype = o->dtype;
        r->swap = fmt != RF_ASCII && rh.have_endian && rh.big_endian != lumx_host_big_endian();
        h->nrows = rh.have_nrows ? rh.nrows : LUMX_UNKNOWN;
        int64_t size = lumx_stream_size(s);
        uint64_t rowbytes = h->ncols * h->ncomp * r->fes, t;
        if (lumx_mul_ok(h->ncols, h->ncomp * (uint64_t)r->fes, &t) < 0)
            rc = LUMX_ELIMIT;
        else if (fmt != RF_ASCII && size >= 0) {
            uint64_t data = (uint64_t)size - rh.data_offset;
            if (h->nrows == LUMX_UNKNOWN) {
                if (data % rowbytes)
                    rc = lumx_fail(LUMX_EFORMAT, "%s: no NROWS=, and the %llu data bytes are not "
                                                 "whole rows of %llu bytes",
                                   nm(r), (unsigned long long)data, (unsigned long long)rowbytes);
                h->nrows = data / rowbytes;
            } else if (lumx_mul_ok(h->nrows, rowbytes, &t) < 0) {
                rc = LUMX_ELIMIT;
            } else if (data < t) {
                rc = lumx_fail(LUMX_ETRUNC, "%s: truncated: %llu x %llu x %u %s needs %llu data "
                                            "bytes, the file has %llu (%llu whole rows)",
                               nm(r), (unsigned long long)h->nrows, (unsigned long long)h->ncols,
                               h->ncomp, f, (unsigned long long)t, (unsigned long long)data,
                               (unsigned long long)(data / rowbytes));
            } else if (data > t) {
                rc = lumx_fail(LUMX_EFORMAT, "%s: %llu bytes follow the %llu x %llu matrix the "
                                             "header announces",
                               nm(r), (unsigned long long)(data - t), (unsigned long long)h->nrows,
                               (unsigned long long)h->ncols);
            }
        }
    }
    if (rc == 0) {
        h->meta = rh.keep;
        memset(&rh.keep, 0, sizeof rh.keep);
        if (rh.have_wl)
            memcpy(h->wavelengths, rh.wl, sizeof rh.wl);
        if (h->ncomp > 3)
            h->comps = LUMX_COMPS_SPECTRAL;
        rc = apply_lumx_lines(h, &rh.lumx, nm(r));
    }
    if (rc == 0 && (rh.exposure[0] != 1 || rh.exposure[1] != 1 || rh.exposure[2] != 1)) {
        /* Radiance's loaders divide EXPOSURE/COLORCORR out; so does lumx. */
        r->scaled = 1;
        for (int k = 0; k < 3; k++)
            r->inv[k] = 1.0 / rh.exposure[k];
        if (h->ncomp != 3 && (rh.exposure[1] != rh.exposure[0] || rh.exposure[2] != rh.exposure[0]))
            rc = lumx_fail(LUMX_EFORMAT, "%s: COLORCORR with %u components", nm(r), h->ncomp);
    }
    if (rc == 0) {
        lumx_header_input_tiles(h, o);
        rc = lumx_header_check(h);
        if (rc < 0 && !strstr(lumx_errmsg(), nm(r)))
            lumx_fail_prefix(rc, "%s", nm(r));
    }
    if (rc == 0) {
        uint64_t el = h->ncomp * lumx_dtype_size(h->dtype);
        rc = lumx_budget_check((uint64_t)h->tile_rows * h->ncols * (el + h->ncomp * r->fes) +
                                   (uint64_t)h->tile_rows * h->tile_cols * el,
                               o, nm(r), "a row of tiles");
    }
    if (rc == 0) {
        size_t el = h->ncomp * lumx_dtype_size(h->dtype);
        r->block = lumx_malloc_array((size_t)h->tile_rows * h->ncols, el);
        r->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols, el);
        if (fmt != RF_ASCII)
            r->fbuf = lumx_malloc_array((size_t)h->tile_rows * h->ncols, h->ncomp * r->fes);
        if (fmt == RF_ASCII)
            r->abuf = lumx_malloc(ABUF);
        if (!r->block || !r->tile || (fmt != RF_ASCII && !r->fbuf) || (fmt == RF_ASCII && !r->abuf))
            rc = LUMX_ENOMEM;
    }
    rad_hdr_free(&rh);
    if (rc < 0) {
        rad_destroy(&r->base);
        return rc;
    }
    *out = &r->base;
    return 0;
}

/* ---- writer ----------------------------------------------------------------------------- */

/* Format one value the short way: %.9g round-trips float32, %.17g float64. */
static int put_ascii_block(lumx_stream *s, const lumx_rowblock *b)
{
    char line[64];
    for (uint32_t r = 0; r < b->nrows; r++) {
        for (uint64_t c = 0; c < b->ncols; c++) {
            for (uint32_t k = 0; k < b->ncomp; k++) {
                size_t idx = ((size_t)r * b->ncols + c) * b->ncomp + k;
                int n;
                if (b->dtype == LUMX_F32)
                    n = snprintf(line, sizeof line, " %.8e", ((const float *)b->data)[idx]);
                else
                    n = snprintf(line, sizeof line, " %.16e", ((const double *)b->data)[idx]);
                LUMX_TRY(lumx_stream_write(s, line, (size_t)n));
            }
            LUMX_TRY(lumx_stream_write(s, "\t", 1));
        }
        LUMX_TRY(lumx_stream_write(s, "\n", 1));
    }
    return 0;
}

int lumx_rad_write(lumx_source *src, lumx_stream *s, const lumx_header *h, lumx_format f,
                   const lumx_opts *o)
{
    const lumx_header *sh = &src->hdr;
    const char *fmt;
    unsigned align;
    lumx_dtype out_t;
    switch (f) {
    case LUMX_FMT_RAD_ASCII: fmt = "ascii"; align = 1; out_t = sh->dtype; break;
    case LUMX_FMT_RAD_FLOAT: fmt = "float"; align = 4; out_t = LUMX_F32; break;
    case LUMX_FMT_RAD_DOUBLE: fmt = "double"; align = 8; out_t = LUMX_F64; break;
    default: return lumx_fail(LUMX_EARG, "not a Radiance matrix format");
    }
    lumx_sbuf v;
    lumx_sbuf_init(&v);
    if (sh->nrows != LUMX_UNKNOWN)
        lumx_sbuf_printf(&v, "NROWS=%llu\n", (unsigned long long)sh->nrows);
    lumx_sbuf_printf(&v, "NCOLS=%llu\nNCOMP=%u\n", (unsigned long long)sh->ncols, sh->ncomp);
    if (align > 1)
        lumx_sbuf_printf(&v, "BigEndian=%d\n", lumx_host_big_endian());
    if (sh->comps == LUMX_COMPS_SPECTRAL || sh->ncomp > 3) {
        const double *w = sh->wavelengths;
        if (w[0] != 780 || w[1] != 588 || w[2] != 480 || w[3] != 380) {
            lumx_sbuf_puts(&v, "WAVELENGTH_SPLITS=");
            for (int k = 0; k < 4; k++) {
                lumx_sbuf_putc(&v, ' ');
                lumx_sbuf_putnum(&v, w[k]);
            }
            lumx_sbuf_putc(&v, '\n');
        }
    }
    char *vars = lumx_sbuf_take(&v, NULL);
    if (!vars)
        return LUMX_ENOMEM;
    /* The WAVELENGTH_SPLITS line of the input, if preserved, is dropped: the
     * header's own value is written above. */
    lumx_header hh;
    int rc = lumx_header_copy(&hh, h);
    if (rc == 0) {
        for (size_t i = 0; i < hh.meta.n; i++)
            if (!strcmp(hh.meta.v[i].key, LUMX_KEY_RADIANCE) &&
                !strncmp(hh.meta.v[i].val, "WAVELENGTH_SPLITS=", 18))
                hh.meta.v[i].val[0] = 0;
        rc = rad_hdr_write(s, &hh, vars, fmt, align);
        lumx_header_free(&hh);
    }
    free(vars);
    if (rc < 0)
        return rc;
    lumx_rowblocks *it;
    LUMX_TRY(lumx_rowblocks_new(&it, src, o));
    const lumx_rowblock *b;
    void *conv = NULL;
    size_t convcap = 0;
    uint64_t rows = 0;
    while ((rc = lumx_rowblocks_next(it, &b)) > 0) {
        size_t n = (size_t)b->nrows * b->ncols * b->ncomp;
        rows += b->nrows;
        if ((rc = lumx_rowblock_check_finite(src, b, o)) < 0)
            break;
        if (f == LUMX_FMT_RAD_ASCII) {
            if ((rc = put_ascii_block(s, b)) < 0)
                break;
            continue;
        }
        const void *data = b->data;
        if (b->dtype != out_t) {
            size_t need = n * lumx_dtype_size(out_t), bad;
            if (need > convcap) {
                void *nb = lumx_realloc(conv, need);
                if (!nb) {
                    rc = LUMX_ENOMEM;
                    break;
                }
                conv = nb;
                convcap = need;
            }
            if (lumx_convert_values(conv, out_t, b->data, b->dtype, n, &bad) < 0) {
                uint64_t e = bad / b->ncomp;
                rc = lumx_fail(LUMX_ERANGE, "%s: row %llu column %llu: value overflows float32 "
                                            "(write double instead)",
                               src->name, (unsigned long long)(b->row0 + e / b->ncols),
                               (unsigned long long)(e % b->ncols));
                break;
            }
            data = conv;
        }
        if ((rc = lumx_stream_write(s, data, n * lumx_dtype_size(out_t))) < 0)
            break;
    }
    free(conv);
    lumx_rowblocks_free(it);
    if (rc == 0 && sh->nrows != LUMX_UNKNOWN && rows != sh->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: %llu of %llu rows", src->name, (unsigned long long)rows,
                       (unsigned long long)sh->nrows);
    return rc < 0 ? rc : 0;
}
