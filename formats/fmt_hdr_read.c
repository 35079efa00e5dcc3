/* SPDX-License-Identifier: MIT */
/*
 * Radiance pictures (RGBE / XYZE) read as matrices (formats/radiance.md §2):
 * rows are scanlines top to bottom, columns pixels left to right, 3
 * components, decoded exactly as Radiance does: (byte + 0.5) * 2^(E - 136),
 * zero when E = 0.  Flat and run-length scanlines are told apart per scanline
 * by the 2,2,hi,lo marker, never from the file size.
 *
 * Class: chunk-local; memory: one row of tiles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../src/common/source_internal.h"
#include "fmt_rad.h"
#include "lumx/lumx_formats.h"
#include "lumx/lumx_image.h"
#include "lumx/lumx_view.h"

typedef struct pic_reader {
    lumx_source base;
    lumx_stream *s;
    float table[256]; /* 2^(E-136) */
    uint8_t *line;    /* one scanline of RGBE bytes (4 x width) */
    float *block, *tile;
    uint64_t row, blk_row0, next_col;
    uint32_t blk_rows;
    int ended;
    double inv[3];
    int scaled;
    lumx_chunk chunk;
    lumx_format lfmt;
} pic_reader;

typedef struct scan_ctx {
    lumx_stream *s;
    const char *name;
    uint64_t row;
} scan_ctx;

static int pfail(const scan_ctx *x, const char *what)
{
    return lumx_fail(LUMX_EFORMAT, "%s: scanline %llu: %s", x->name, (unsigned long long)x->row,
                     what);
}

static int getb(const scan_ctx *x, uint8_t *b)
{
    size_t got;
    LUMX_TRY(lumx_stream_read(x->s, b, 1, &got));
    if (!got)
        return lumx_fail(LUMX_ETRUNC, "%s: truncated in scanline %llu", x->name,
                         (unsigned long long)x->row);
    return 0;
}

/* Read one scanline of w pixels (4 bytes each) into line. */
int lumx_hdr_read_scanline(lumx_stream *s, uint8_t *line, uint64_t w, const char *name,
                           uint64_t row);
int lumx_hdr_read_scanline(lumx_stream *s, uint8_t *line, uint64_t w, const char *name,
                           uint64_t row)
{
    const scan_ctx x = {s, name, row}, *r = &x;
    uint8_t p[4];
    LUMX_TRY(lumx_stream_read_full(s, p, 4, "scanline"));
    /* Radiance's freadcolrs: only scanlines of 17 .. 32767 pixels may be
     * run-length encoded; shorter or longer ones are always flat. */
    if (w >= 17 && w <= 0x7fff && p[0] == 2 && p[1] == 2 && !(p[2] & 0x80)) {
        if (((uint64_t)p[2] << 8 | p[3]) != w)
            return pfail(r, "run-length scanline of the wrong length");
        for (int plane = 0; plane < 4; plane++) {
            uint64_t i = 0;
            while (i < w) {
                uint8_t code, val;
                LUMX_TRY(getb(r, &code));
                if (code > 128) {
                    uint64_t n = code & 127u;
                    if (n > w - i)
                        return pfail(r, "run overflows the scanline");
                    LUMX_TRY(getb(r, &val));
                    for (uint64_t k = 0; k < n; k++)
                        line[4 * (i + k) + plane] = val;
                    i += n;
                } else {
                    if (code > w - i)
                        return pfail(r, "literal overflows the scanline");
                    for (uint64_t k = 0; k < code; k++) {
                        LUMX_TRY(getb(r, &val));
                        line[4 * (i + k) + plane] = val;
                    }
                    i += code;
                }
            }
        }
        return 0;
    }
    /* flat pixels, with old-style (1,1,1,n) repeats */
    uint64_t i = 0;
    int shift = 0;
    for (;;) {
        if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
            if (i == 0)
                return pfail(r, "repeat marker without a pixel to repeat");
            if (shift > 24)
                return pfail(r, "repeat count overflows");
            uint64_t n = (uint64_t)p[3] << shift;
            if (n > w - i)
                return pfail(r, "repeat overflows the scanline");
            for (uint64_t k = 0; k < n; k++)
                memcpy(line + 4 * (i + k), line + 4 * (i - 1), 4);
            i += n;
            shift += 8;
        } else {
            memcpy(line + 4 * i, p, 4);
            i++;
            shift = 0;
        }
        if (i >= w)
            break;
        LUMX_TRY(lumx_stream_read_full(s, p, 4, "scanline"));
    }
    return 0;
}

static int pic_block(pic_reader *r)
{
    const lumx_header *h = &r->base.hdr;
    uint64_t want = LUMX_MIN(h->tile_rows, h->nrows - r->row);
    if (want == 0)
        return 0;
    for (uint64_t k = 0; k < want; k++) {
        LUMX_TRY(lumx_hdr_read_scanline(r->s, r->line, h->ncols, r->base.name, r->row));
        float *out = r->block + k * h->ncols * 3;
        for (uint64_t x = 0; x < h->ncols; x++) {
            const uint8_t *q = r->line + 4 * x;
            if (q[3] == 0) {
                out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = 0;
                continue;
            }
            float f = r->table[q[3]];
            for (int c = 0; c < 3; c++) {
                float v = ((float)q[c] + 0.5f) * f;
                out[3 * x + c] = r->scaled ? (float)(v * r->inv[c]) : v;
            }
        }
        r->row++;
    }
    r->blk_row0 = r->row - want;
    r->blk_rows = (uint32_t)want;
    r->next_col = 0;
    return 1;
}

static int pic_next(lumx_source *s, const lumx_chunk **out)
{
    pic_reader *r = (pic_reader *)s;
    const lumx_header *h = &s->hdr;
    if (r->ended)
        return 0;
    if (r->blk_rows == 0 || r->next_col >= h->ncols) {
        int rc = pic_block(r);
        if (rc <= 0) {
            r->ended = 1;
            return rc;
        }
    }
    uint64_t nc = LUMX_MIN(h->tile_cols, h->ncols - r->next_col);
    lumx_chunk *c = &r->chunk;
    c->row0 = r->blk_row0;
    c->col0 = r->next_col;
    c->nrows = r->blk_rows;
    c->ncols = (uint32_t)nc;
    c->ncomp = 3;
    c->dtype = LUMX_F32;
    c->zero = 0;
    if (nc == h->ncols) {
        c->data = r->block;
    } else {
        for (uint32_t k = 0; k < r->blk_rows; k++)
            memcpy(r->tile + k * nc * 3, r->block + (k * h->ncols + r->next_col) * 3,
                   nc * 3 * sizeof(float));
        c->data = r->tile;
    }
    r->next_col += nc;
    *out = c;
    return 1;
}

static void pic_destroy(lumx_source *s)
{
    pic_reader *r = (pic_reader *)s;
    free(r->line);
    free(r->block);
    free(r->tile);
    lumx_stream_close(r->s);
    lumx_source_base_free(s);
    free(r);
}

static const lumx_source_ops pic_ops = {"picture", pic_next, NULL, pic_destroy};

lumx_format lumx_pic_source_format(const lumx_source *s)
{
    return s->ops == &pic_ops ? ((const pic_reader *)s)->lfmt : LUMX_FMT_AUTO;
}

int lumx_pic_open_rgbe(lumx_source **out, lumx_stream *s, rad_hdr *rh, const lumx_opts *o)
{
    *out = NULL;
    pic_reader *r = lumx_calloc(1, sizeof *r);
    int rc = r ? 0 : LUMX_ENOMEM;
    if (rc == 0)
        rc = lumx_source_base_init(&r->base, &pic_ops, lumx_stream_name(s));
    if (rc < 0) {
        free(r);
        rad_hdr_free(rh);
        lumx_stream_close(s);
        return rc;
    }
    r->s = s;
    lumx_header *h = &r->base.hdr;
    int xyz = !strcmp(rh->format, "32-bit_rle_xyze");
    r->lfmt = xyz ? LUMX_FMT_RAD_XYZE : LUMX_FMT_RAD_RGBE;
    if (!rh->have_res)
        rc = lumx_fail(LUMX_EFORMAT, "%s: picture without a resolution string", r->base.name);
    else if (rh->have_ncomp && rh->ncomp != 3)
        rc = lumx_fail(LUMX_EFORMAT, "%s: %s with NCOMP=%u", r->base.name, rh->format, rh->ncomp);
    if (rc == 0) {
        h->nrows = rh->res_y;
        h->ncols = rh->res_x;
        h->ncomp = 3;
        h->dtype = LUMX_F32;
        h->comps = xyz ? LUMX_COMPS_XYZ : LUMX_COMPS_RGB;
        /* the units lumx wrote (lumx.units=), as the picture reader keeps them */
        const char *u = lumx_meta_get(&rh->lumx, "units");
        if (!u || lumx_units_parse(u, &h->units) < 0)
            h->units = LUMX_UNITS_UNKNOWN;
        h->rows.kind = LUMX_AXIS_INDEX;
        h->meta = rh->keep;
        memset(&rh->keep, 0, sizeof rh->keep);
        for (int e = 0; e < 256; e++)
            r->table[e] = (float)ldexp(1.0, e - 136);
        if (rh->exposure[0] != 1 || rh->exposure[1] != 1 || rh->exposure[2] != 1) {
            r->scaled = 1;
            for (int k = 0; k < 3; k++)
                r->inv[k] = 1.0 / rh->exposure[k];
        }
        lumx_header_input_tiles(h, o);
        rc = lumx_header_check(h);
    }
    if (rc == 0)
        rc = lumx_budget_check((uint64_t)h->ncols * 4 + (uint64_t)h->tile_rows * h->ncols * 12 +
                                   (uint64_t)h->tile_rows * h->tile_cols * 12,
                               o, r->base.name, "a row of tiles");
    if (rc == 0) {
        r->line = lumx_malloc_array(h->ncols, 4);
        r->block = lumx_malloc_array((size_t)h->tile_rows * h->ncols, 3 * sizeof(float));
        r->tile = lumx_malloc_array((size_t)h->tile_rows * h->tile_cols, 3 * sizeof(float));
        if (!r->line || !r->block || !r->tile)
            rc = LUMX_ENOMEM;
    }
    rad_hdr_free(rh);
    if (rc < 0) {
        pic_destroy(&r->base);
        return rc;
    }
    *out = &r->base;
    return 0;
}

/* ---- whole pictures: the internal picture reader (fmt_rad.h) ---------------- */

/* Take VIEW=, PIXASPECT= and PRIMARIES= out of the kept lines (Radiance
 * applies VIEW= lines in order and multiplies PIXASPECT). */
static int take_picture_vars(hdr_pic *pic, lumx_meta *keep, const char *name)
{
    lumx_view v;
    lumx_view_init(&v);
    int nview = 0;
    double aspect = 1;
    int have_aspect = 0;
    size_t out = 0;
    int rc = 0;
    for (size_t i = 0; i < keep->n; i++) {
        lumx_kv *kv = &keep->v[i];
        const char *l = kv->val;
        int drop = 1;
        if (rc < 0) {
            drop = 0;
        } else if (!strncmp(l, "VIEW=", 5)) {
            char where[300];
            snprintf(where, sizeof where, "%s: VIEW= line", name);
            int n = lumx_view_parse(&v, l, 0, where);
            if (n < 0)
                rc = n;
            nview += n > 0;
        } else if (!strncmp(l, "PIXASPECT=", 10)) {
            double a;
            if (lumx_parse_double(l + 10, &a) < 0 || !(a > 0) || !isfinite(a))
                rc = lumx_fail(LUMX_EFORMAT, "%s: bad PIXASPECT line \"%.60s\"", name, l);
            aspect *= a;
            have_aspect = 1;
        } else if (!strncmp(l, "PRIMARIES=", 10)) {
            double p[8];
            if (sscanf(l + 10, "%lf %lf %lf %lf %lf %lf %lf %lf", &p[0], &p[1], &p[2], &p[3],
                       &p[4], &p[5], &p[6], &p[7]) != 8)
                rc = lumx_fail(LUMX_EFORMAT, "%s: bad PRIMARIES line \"%.60s\"", name, l);
            memcpy(pic->primaries, p, sizeof p);
            pic->has_primaries = 1;
        } else {
            drop = 0;
        }
        if (drop) {
            free(kv->key);
            free(kv->val);
        } else {
            keep->v[out++] = *kv;
        }
    }
    keep->n = out;
    if (rc < 0)
        return rc;
    if (have_aspect)
        pic->pixaspect = aspect;
    if (nview) {
        char buf[512];
        lumx_view_format(&v, buf, sizeof buf);
        if (!(pic->view = lumx_strdup(buf)))
            return LUMX_ENOMEM;
    }
    return 0;
}

void hdr_pic_close(hdr_pic *p)
{
    if (!p)
        return;
    lumx_stream_close(p->s);
    free(p->line);
    free(p->view);
    lumx_meta_free(&p->meta);
    memset(p, 0, sizeof *p);
}

int hdr_pic_open(hdr_pic *p, lumx_stream *s)
{
    memset(p, 0, sizeof *p);
    p->s = s;
    rad_hdr rh;
    const char *name = lumx_stream_name(s);
    int rc = rad_hdr_read(&rh, s);
    if (rc == 0 && !(rh.have_format && (!strcmp(rh.format, "32-bit_rle_rgbe") ||
                                        !strcmp(rh.format, "32-bit_rle_xyze"))))
        rc = lumx_fail(LUMX_EFORMAT, "%s: not a Radiance picture (FORMAT=%s, expected "
                                     "32-bit_rle_rgbe or 32-bit_rle_xyze)",
                       name, rh.have_format ? rh.format : "(none)");
    if (rc == 0 && !rh.have_res)
        rc = lumx_fail(LUMX_EFORMAT, "%s: picture without a resolution string", name);
    if (rc == 0 && rh.have_ncomp && rh.ncomp != 3)
        rc = lumx_fail(LUMX_EFORMAT, "%s: %s with NCOMP=%u", name, rh.format, rh.ncomp);
    if (rc == 0) {
        p->width = (uint32_t)rh.res_x;
        p->height = (uint32_t)rh.res_y;
        p->xyz = !strcmp(rh.format, "32-bit_rle_xyze");
        for (int k = 0; k < 3; k++)
            p->inv[k] = 1.0 / rh.exposure[k];
        p->scaled = rh.exposure[0] != 1 || rh.exposure[1] != 1 || rh.exposure[2] != 1;
        const char *u = lumx_meta_get(&rh.lumx, "units");
        if (!u || lumx_units_parse(u, &p->units) < 0)
            p->units = LUMX_UNITS_UNKNOWN;
        rc = take_picture_vars(p, &rh.keep, name);
    }
    if (rc == 0) {
        p->meta = rh.keep;
        memset(&rh.keep, 0, sizeof rh.keep);
        if (!(p->line = lumx_malloc_array(p->width, 4)))
            rc = LUMX_ENOMEM;
    }
    rad_hdr_free(&rh);
    if (rc < 0) {
        p->s = NULL; /* still the caller's on failure */
        hdr_pic_close(p);
        return rc;
    }
    return 0;
}

int hdr_pic_read_row(hdr_pic *p, float *out, uint32_t stride)
{
    const char *name = lumx_stream_name(p->s);
    if (p->row >= p->height)
        return lumx_fail(LUMX_EARG, "%s: read past the last scanline", name);
    int rc = lumx_hdr_read_scanline(p->s, p->line, p->width, name, p->row);
    if (rc == LUMX_ETRUNC)
        return lumx_fail(LUMX_ETRUNC, "%s: truncated in scanline %llu of %u", name,
                         (unsigned long long)p->row, p->height);
    LUMX_TRY(rc);
    for (uint32_t x = 0; x < p->width; x++) {
        float *o = out + (size_t)x * stride;
        lumx_rgbe_decode(p->line + 4 * (size_t)x, o);
        if (p->scaled)
            for (int k = 0; k < 3; k++)
                o[k] = (float)(o[k] * p->inv[k]);
    }
    p->row++;
    return 0;
}

int lumx_hdr_read(lumx_image **out, lumx_stream *s, const lumx_opts *o)
{
    *out = NULL;
    hdr_pic p;
    LUMX_TRY(hdr_pic_open(&p, s));
    lumx_image *im;
    int rc = lumx_image_new(&im, p.width, p.height, 3, o);
    if (rc < 0) {
        if (!strstr(lumx_errmsg(), lumx_stream_name(s)))
            lumx_fail_prefix(rc, "%s", lumx_stream_name(s));
        p.s = NULL; /* the caller's */
        hdr_pic_close(&p);
        return rc;
    }
    im->comps = p.xyz ? LUMX_COMPS_XYZ : LUMX_COMPS_RGB;
    im->units = p.units;
    im->pixaspect = p.pixaspect;
    im->has_primaries = p.has_primaries;
    memcpy(im->primaries, p.primaries, sizeof im->primaries);
    im->view = p.view;
    p.view = NULL;
    im->meta = p.meta;
    memset(&p.meta, 0, sizeof p.meta);
    for (uint32_t y = 0; y < im->height && rc == 0; y++)
        rc = hdr_pic_read_row(&p, im->data + (size_t)y * im->width * 3, 3);
    p.s = NULL; /* the caller closes its stream */
    hdr_pic_close(&p);
    if (rc < 0) {
        lumx_image_free(im);
        return rc;
    }
    *out = im;
    return 0;
}
