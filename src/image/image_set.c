/* SPDX-License-Identifier: MIT */
/*
 * Image sets and matrices: a set of pictures as one pixels x N matrix (the
 * image view matrices rcontrib writes as window_%03d.hdr), a pixels x N
 * matrix as N pictures (frames), contact sheets, and the spill that gives a
 * streamed source random access.
 *
 * images source — class: chunk-local; memory: one row-block (a few
 *   scanlines x N pictures) plus one scanline per HDR input; EXR inputs are
 *   decoded whole (checked against the budget).
 * frames sink — class: global, blocked by columns: memory is one block of
 *   columns (all rows) within a quarter of the budget, read by random
 *   access; a source without random access is first spilled to a
 *   temporary LMX file.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../../formats/fmt_rad.h"
#include "../common/lumx_internal.h"
#include "../common/source_internal.h"
#include "lumx/lumx_formats.h"
#include "lumx/lumx_image.h"

/* ---- patterns ---------------------------------------------------------------------- */

/* Locate the one integer conversion: [pre, conv) is "%...", conv the
 * letter.  0 or LUMX_EARG. */
static int pattern_find(const char *pat, size_t *start, size_t *conv)
{
    int found = 0;
    for (size_t i = 0; pat[i]; i++) {
        if (pat[i] != '%')
            continue;
        if (pat[i + 1] == '%') {
            i++;
            continue;
        }
        size_t j = i + 1;
        while (pat[j] && strchr("-+ 0#", pat[j]))
            j++;
        while (pat[j] >= '0' && pat[j] <= '9')
            j++;
        if (pat[j] != 'd' && pat[j] != 'i' && pat[j] != 'u')
            return lumx_fail(LUMX_EARG, "pattern \"%s\": only one %%d-style conversion (and %%%%) "
                                        "is allowed",
                             pat);
        if (found++)
            return lumx_fail(LUMX_EARG, "pattern \"%s\" has more than one %%d", pat);
        if (j - i > 8)
            return lumx_fail(LUMX_EARG, "pattern \"%s\": conversion too wide", pat);
        *start = i;
        *conv = j;
        i = j;
    }
    if (!found)
        return lumx_fail(LUMX_EARG, "pattern \"%s\" has no %%d (e.g. frame_%%04d.hdr)", pat);
    return 0;
}

int lumx_pattern_is(const char *name)
{
    for (const char *p = strchr(name, '%'); p; p = strchr(p + 2, '%'))
        if (p[1] != '%')
            return 1;
    return 0;
}

int lumx_pattern_check(const char *pattern)
{
    size_t a, b;
    return pattern_find(pattern, &a, &b);
}

int lumx_pattern_format(const char *pat, uint64_t index, char *buf, size_t size)
{
    size_t a, b;
    LUMX_TRY(pattern_find(pat, &a, &b));
    char spec[16];
    memcpy(spec, pat + a, b - a);
    memcpy(spec + (b - a), "llu", 4);
    char num[64];
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    snprintf(num, sizeof num, spec, (unsigned long long)index);
#pragma GCC diagnostic pop
    /* the literal parts, with %% unescaped */
    lumx_sbuf sb;
    lumx_sbuf_init(&sb);
    for (size_t i = 0; pat[i]; i++) {
        if (i == a) {
            lumx_sbuf_puts(&sb, num);
            i = b;
            continue;
        }
        if (pat[i] == '%' && pat[i + 1] == '%')
            i++;
        lumx_sbuf_putc(&sb, pat[i]);
    }
    size_t len;
    char *s = lumx_sbuf_take(&sb, &len);
    if (!s)
        return LUMX_ENOMEM;
    if (len >= size) {
        free(s);
        return lumx_fail(LUMX_ELIMIT, "pattern \"%s\": name longer than %zu bytes", pat, size);
    }
    memcpy(buf, s, len + 1);
    free(s);
    return 0;
}

void lumx_paths_free(char **paths, size_t n)
{
    if (!paths)
        return;
    for (size_t i = 0; i < n; i++)
        free(paths[i]);
    free(paths);
}

int lumx_pattern_expand(const char *pattern, uint64_t count, char ***paths, size_t *n)
{
    *paths = NULL;
    *n = 0;
    LUMX_TRY(lumx_pattern_check(pattern));
    if (count > 1000000)
        return lumx_fail(LUMX_ELIMIT, "pattern \"%s\": %llu files", pattern,
                         (unsigned long long)count);
    size_t cap = count ? (size_t)count : 64, k = 0;
    char **v = lumx_calloc(cap, sizeof *v);
    if (!v)
        return LUMX_ENOMEM;
    char name[4096];
    int rc = 0;
    for (uint64_t i = 0; count == 0 || i < count; i++) {
        if ((rc = lumx_pattern_format(pattern, i, name, sizeof name)) < 0)
            break;
        struct stat sb;
        if (stat(name, &sb) != 0) {
            if (count || i == 0)
                rc = lumx_fail(LUMX_EIO, i == 0 ? "pattern \"%s\" matches no file (%s: %s)"
                                                : "pattern \"%s\": %s: %s",
                               pattern, name, strerror(errno));
            break;
        }
        if (i >= 1000000) {
            rc = lumx_fail(LUMX_ELIMIT, "pattern \"%s\": more than a million files", pattern);
            break;
        }
        if (k == cap) {
            char **nv = lumx_realloc(v, 2 * cap * sizeof *v);
            if (!nv) {
                rc = LUMX_ENOMEM;
                break;
            }
            memset(nv + cap, 0, cap * sizeof *v);
            v = nv;
            cap *= 2;
        }
        if (!(v[k] = lumx_strdup(name))) {
            rc = LUMX_ENOMEM;
            break;
        }
        k++;
    }
    if (rc < 0) {
        lumx_paths_free(v, k);
        return rc;
    }
    *paths = v;
    *n = k;
    return 0;
}

/* ---- pictures as one matrix ----------------------------------------------------------- */

typedef struct img_in {
    hdr_pic pic;      /* HDR input, read a scanline at a time */
    lumx_image *full; /* EXR input, decoded whole */
} img_in;

typedef struct images_src {
    lumx_source base;
    size_t n;
    img_in *in;
    uint32_t w, h;
    uint32_t lines;   /* scanlines per row-block */
    float *block;     /* lines * w * n * 3 */
    float *row;       /* one scanline, 3 floats a pixel */
    float *tile;
    uint32_t y;       /* next scanline */
    uint32_t blk_lines;
    uint64_t next_col;
    lumx_chunk chunk;
    int ended;
} images_src;

static void images_destroy(lumx_source *s)
{
    images_src *r = (images_src *)s;
    for (size_t i = 0; r->in && i < r->n; i++) {
        hdr_pic_close(&r->in[i].pic);
        lumx_image_free(r->in[i].full);
    }
    free(r->in);
    free(r->block);
    free(r->row);
    free(r->tile);
    lumx_source_base_free(s);
    free(r);
}

static int images_block(images_src *r)
{
    uint32_t k = LUMX_MIN(r->lines, r->h - r->y);
    const size_t n = r->n, w = r->w;
    for (uint32_t l = 0; l < k; l++) {
        for (size_t i = 0; i < n; i++) {
            const float *src;
            if (r->in[i].full) {
                src = r->in[i].full->data + (size_t)(r->y + l) * w * 3;
            } else {
                LUMX_TRY(hdr_pic_read_row(&r->in[i].pic, r->row, 3));
                src = r->row;
            }
            /* pixel p of picture i goes to row (l*w + p), column i */
            float *dst = r->block + ((size_t)l * w * n + i) * 3;
            for (size_t p = 0; p < w; p++)
                memcpy(dst + p * n * 3, src + p * 3, 3 * sizeof(float));
        }
    }
    r->y += k;
    r->blk_lines = k;
    r->next_col = 0;
    return k > 0;
}

static int images_next(lumx_source *s, const lumx_chunk **out)
{
    images_src *r = (images_src *)s;
    const lumx_header *h = &s->hdr;
    if (r->ended)
        return 0;
    if (r->blk_lines == 0 || r->next_col >= h->ncols) {
        int rc = r->y < r->h ? images_block(r) : 0;
        if (rc <= 0) {
            r->ended = 1;
            return rc;
        }
    }
    uint64_t nc = LUMX_MIN(h->tile_cols, h->ncols - r->next_col);
    uint32_t nr = r->blk_lines * r->w;
    lumx_chunk *c = &r->chunk;
    c->row0 = (uint64_t)(r->y - r->blk_lines) * r->w;
    c->col0 = r->next_col;
    c->nrows = nr;
    c->ncols = (uint32_t)nc;
    c->ncomp = 3;
    c->dtype = LUMX_F32;
    c->zero = 0;
    if (nc == h->ncols) {
        c->data = r->block;
    } else {
        for (uint32_t k = 0; k < nr; k++)
            memcpy(r->tile + (size_t)k * nc * 3, r->block + ((size_t)k * h->ncols + r->next_col) * 3,
                   nc * 3 * sizeof(float));
        c->data = r->tile;
    }
    r->next_col += nc;
    *out = c;
    return 1;
}

static const lumx_source_ops images_ops = {"images", images_next, NULL, images_destroy};

int lumx_images_source_new(lumx_source **out, const char *const *paths, size_t n,
                           const lumx_opts *o)
{
    *out = NULL;
    if (n == 0)
        return lumx_fail(LUMX_EARG, "no pictures given");
    images_src *r = lumx_calloc(1, sizeof *r);
    if (!r)
        return LUMX_ENOMEM;
    int rc = lumx_source_base_init(&r->base, &images_ops, paths[0]);
    if (rc < 0) {
        free(r);
        return rc;
    }
    r->n = n;
    r->in = lumx_calloc(n, sizeof *r->in);
    if (!r->in)
        rc = LUMX_ENOMEM;
    int first_xyz = 0;
    const char *first_view = NULL;
    lumx_units units = LUMX_UNITS_UNKNOWN;
    for (size_t i = 0; i < n && rc == 0; i++) {
        lumx_stream *s;
        if ((rc = lumx_stream_open_read(&s, paths[i], 0)) < 0)
            break;
        const uint8_t *p;
        size_t got;
        uint32_t w = 0, h = 0;
        int xyz = 0;
        rc = lumx_stream_peek(s, 4, &p, &got);
        if (rc == 0 && got == 4 && p[0] == 0x76 && p[1] == 0x2f && p[2] == 0x31 && p[3] == 0x01) {
            rc = lumx_exr_read(&r->in[i].full, s, o);
            lumx_stream_close(s);
            if (rc == 0 && r->in[i].full->ncomp != 3)
                rc = lumx_fail(LUMX_EDIM, "%s: a Y-only EXR in a set of RGB pictures", paths[i]);
            if (rc == 0) {
                w = r->in[i].full->width;
                h = r->in[i].full->height;
                xyz = r->in[i].full->comps == LUMX_COMPS_XYZ;
                if (i == 0) {
                    first_view = r->in[i].full->view;
                    units = r->in[i].full->units;
                }
            }
        } else if (rc == 0) {
            rc = hdr_pic_open(&r->in[i].pic, s);
            if (rc < 0) {
                lumx_stream_close(s);
                break;
            }
            w = r->in[i].pic.width;
            h = r->in[i].pic.height;
            xyz = r->in[i].pic.xyz;
            if (i == 0) {
                first_view = r->in[i].pic.view;
                units = r->in[i].pic.units;
            }
        } else {
            lumx_stream_close(s);
        }
        if (rc < 0)
            break;
        if (i == 0) {
            r->w = w;
            r->h = h;
            first_xyz = xyz;
        } else if (w != r->w || h != r->h) {
            rc = lumx_fail(LUMX_EDIM, "%s: picture is %u x %u, but %s is %u x %u", paths[i], w, h,
                           paths[0], r->w, r->h);
        } else if (xyz != first_xyz) {
            rc = lumx_fail(LUMX_EDIM, "%s: %s picture in a set of %s pictures", paths[i],
                           xyz ? "XYZE" : "RGBE", first_xyz ? "XYZE" : "RGBE");
        }
    }
    lumx_header *hd = &r->base.hdr;
    if (rc == 0) {
        hd->nrows = (uint64_t)r->w * r->h;
        hd->ncols = n;
        hd->ncomp = 3;
        hd->dtype = LUMX_F32;
        hd->comps = first_xyz ? LUMX_COMPS_XYZ : LUMX_COMPS_RGB;
        hd->units = units;
        hd->rows.kind = LUMX_AXIS_PIXEL;
        hd->rows.width = r->w;
        hd->rows.height = r->h;
        if (first_view && !(hd->rows.view = lumx_strdup(first_view)))
            rc = LUMX_ENOMEM;
        hd->tile_cols = (uint32_t)LUMX_MIN(n, 1024);
        uint64_t per_line = (uint64_t)r->w * n * 12;
        r->lines = (uint32_t)LUMX_MAX(1, LUMX_MIN((uint64_t)r->h, (1u << 20) / per_line));
        if (o && o->tile_rows && o->tile_rows >= r->w)
            r->lines = (uint32_t)LUMX_MIN((uint64_t)r->h, o->tile_rows / r->w);
        hd->tile_rows = r->lines * r->w;
    }
    if (rc == 0)
        rc = lumx_header_check(hd);
    if (rc == 0)
        rc = lumx_budget_check((uint64_t)r->lines * r->w * n * 12 * 2 + (uint64_t)r->w * 12, o,
                               paths[0], "a block of scanlines of every picture");
    if (rc == 0) {
        r->block = lumx_malloc_array((size_t)r->lines * r->w * n, 3 * sizeof(float));
        r->row = lumx_malloc_array(r->w, 3 * sizeof(float));
        r->tile = lumx_malloc_array((size_t)r->lines * r->w * hd->tile_cols, 3 * sizeof(float));
        if (!r->block || !r->row || !r->tile)
            rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        images_destroy(&r->base);
        return rc;
    }
    *out = &r->base;
    return 0;
}

/* ---- columns as pictures -------------------------------------------------------------- */

static int pixel_dims(const lumx_source *src, uint32_t width, uint32_t height, uint32_t *w,
                      uint32_t *h)
{
    const lumx_header *hd = &src->hdr;
    if (!width && hd->rows.kind == LUMX_AXIS_PIXEL) {
        width = hd->rows.width;
        height = hd->rows.height;
    }
    if (!width || !height)
        return lumx_fail(LUMX_EDIM, "%s: the rows are not pixels (no pixel axis): give the "
                                    "picture size",
                         src->name);
    if (hd->nrows != (uint64_t)width * height)
        return lumx_fail(LUMX_EDIM, "%s: %llu rows are not a %u x %u picture", src->name,
                         (unsigned long long)hd->nrows, width, height);
    if (hd->ncomp != 3 && hd->ncomp != 1)
        return lumx_fail(LUMX_EDIM, "%s: %u components (pictures have 1 or 3)", src->name,
                         hd->ncomp);
    *w = width;
    *h = height;
    return 0;
}

/* Copy column j of a block (nrows x nc x ncomp of dtype) into im. */
static void column_to_image(lumx_image *im, const void *blk, lumx_dtype dt, uint64_t nc,
                            uint64_t j)
{
    size_t np = (size_t)im->width * im->height, k = im->ncomp;
    for (size_t p = 0; p < np; p++)
        for (size_t c = 0; c < k; c++) {
            size_t at = (p * nc + j) * k + c;
            im->data[p * k + c] = dt == LUMX_F64 ? (float)((const double *)blk)[at]
                                                 : ((const float *)blk)[at];
        }
}

static int image_like(lumx_image **out, const lumx_source *src, const char *history, uint32_t w,
                      uint32_t h, const lumx_opts *o)
{
    const lumx_header *hd = &src->hdr;
    LUMX_TRY(lumx_image_new(out, w, h, hd->ncomp, o));
    lumx_image *im = *out;
    im->units = hd->units;
    if (hd->ncomp == 3 && hd->comps == LUMX_COMPS_XYZ)
        im->comps = LUMX_COMPS_XYZ;
    if (hd->rows.kind == LUMX_AXIS_PIXEL && hd->rows.view)
        LUMX_TRY(lumx_image_set_view(im, hd->rows.view));
    for (size_t i = 0; i < hd->meta.n; i++)
        if (!strcmp(hd->meta.v[i].key, LUMX_KEY_HISTORY))
            LUMX_TRY(lumx_meta_add(&im->meta, LUMX_KEY_HISTORY, hd->meta.v[i].val));
    if (history)
        LUMX_TRY(lumx_meta_add(&im->meta, LUMX_KEY_HISTORY, history));
    return 0;
}

int lumx_image_from_column(lumx_image **out, lumx_source *src, uint64_t col, uint32_t width,
                           uint32_t height, const lumx_opts *o)
{
    *out = NULL;
    uint32_t w, h;
    LUMX_TRY(pixel_dims(src, width, height, &w, &h));
    if (col >= src->hdr.ncols)
        return lumx_fail(LUMX_EARG, "%s: column %llu of %llu", src->name, (unsigned long long)col,
                         (unsigned long long)src->hdr.ncols);
    if (!lumx_source_can_read(src))
        return lumx_fail(LUMX_ENOTSUP, "%s: no random access (spill it first)", src->name);
    lumx_image *im;
    LUMX_TRY(image_like(&im, src, NULL, w, h, o));
    size_t n = (size_t)w * h * src->hdr.ncomp;
    void *buf = lumx_malloc_array(n, lumx_dtype_size(src->hdr.dtype));
    int zero, rc = buf ? 0 : LUMX_ENOMEM;
    if (rc == 0)
        rc = lumx_source_read(src, 0, col, src->hdr.nrows, 1, buf, &zero);
    if (rc == 0)
        column_to_image(im, buf, src->hdr.dtype, 1, 0);
    free(buf);
    if (rc < 0) {
        lumx_image_free(im);
        return rc;
    }
    *out = im;
    return 0;
}

static uint64_t frame_number(const lumx_source *src, const lumx_frames_opts *fo, uint64_t col)
{
    if (fo->number_full && src->hdr.cols.kind == LUMX_AXIS_TIME)
        return lumx_axis_full_index(&src->hdr.cols, col);
    return col;
}

static int write_one(const char *path, const lumx_image *im, lumx_image_format f,
                     const lumx_frames_opts *fo, const lumx_opts *o)
{
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_write(&s, path, o ? o->stream_flags : 0));
    int rc = lumx_image_write(s, im, f, &fo->w, &fo->png, o);
    if (rc == 0)
        rc = lumx_stream_commit(s);
    lumx_stream_close(s);
    return rc;
}

int lumx_frames_write(lumx_source *src, const lumx_frames_opts *fo, const lumx_opts *o,
                      uint64_t *nwritten)
{
    if (nwritten)
        *nwritten = 0;
    lumx_image_format f = fo->format ? fo->format : lumx_image_format_from_name(fo->pattern);
    if (f == LUMX_IMG_AUTO)
        return lumx_fail(LUMX_EARG, "%s: name the pictures .hdr, .exr, .png, .svg or .pdf",
                         fo->pattern);
    if (fo->multipart && f != LUMX_IMG_EXR)
        return lumx_fail(LUMX_EARG, "%s: a multi-part file is an EXR", fo->pattern);
    if (!fo->multipart)
        LUMX_TRY(lumx_pattern_check(fo->pattern));
    uint32_t w, h;
    if (!lumx_source_can_read(src) || src->hdr.nrows == LUMX_UNKNOWN)
        return lumx_fail(LUMX_ENOTSUP, "%s: writing pictures needs random access (use "
                                       "lumx_spill_tiled)",
                         src->name);
    LUMX_TRY(pixel_dims(src, fo->width, fo->height, &w, &h));
    const lumx_header *hd = &src->hdr;
    /* the selected columns */
    lumx_range all = {0, hd->ncols};
    const lumx_range *sel = fo->sel ? fo->sel : &all;
    size_t nsel = fo->sel ? fo->nsel : 1;
    uint64_t total = 0;
    for (size_t i = 0; i < nsel; i++) {
        if (sel[i].first + sel[i].count > hd->ncols || sel[i].first + sel[i].count < sel[i].first)
            return lumx_fail(LUMX_EARG, "%s: columns %llu..%llu selected, the matrix has %llu",
                             src->name, (unsigned long long)sel[i].first,
                             (unsigned long long)(sel[i].first + sel[i].count - 1),
                             (unsigned long long)hd->ncols);
        total += sel[i].count;
    }
    if (total == 0)
        return lumx_fail(LUMX_EARG, "%s: no column selected", src->name);
    size_t esz = lumx_dtype_size(hd->dtype);
    uint64_t colbytes = hd->nrows * hd->ncomp * esz;
    uint64_t mem = lumx_opts_mem(o);
    uint64_t cb = LUMX_MAX(1, mem / 4 / colbytes);
    if (cb > 4096)
        cb = 4096;
    LUMX_TRY(lumx_budget_check(cb * colbytes + (uint64_t)w * h * hd->ncomp * 4 * 2, o, src->name,
                               "a block of columns"));
    lumx_image **parts = NULL;
    char **names = NULL;
    if (fo->multipart) {
        LUMX_TRY(lumx_budget_check(total * (uint64_t)w * h * hd->ncomp * 4 * 2 + cb * colbytes, o,
                                   src->name, "every picture of a multi-part EXR"));
        parts = lumx_calloc((size_t)total, sizeof *parts);
        names = lumx_calloc((size_t)total, sizeof *names);
        if (!parts || !names) {
            free(parts);
            free(names);
            return LUMX_ENOMEM;
        }
    }
    void *blk = lumx_malloc_array((size_t)(cb * hd->nrows * hd->ncomp), esz);
    int rc = blk ? 0 : LUMX_ENOMEM;
    uint64_t done = 0;
    lumx_image *im = NULL;
    if (rc == 0 && !fo->multipart)
        rc = image_like(&im, src, fo->history, w, h, o);
    for (size_t i = 0; i < nsel && rc == 0; i++)
        for (uint64_t c0 = sel[i].first; c0 < sel[i].first + sel[i].count && rc == 0; c0 += cb) {
            uint64_t nc = LUMX_MIN(cb, sel[i].first + sel[i].count - c0);
            int zero;
            rc = lumx_source_read(src, 0, c0, hd->nrows, nc, blk, &zero);
            for (uint64_t j = 0; j < nc && rc == 0; j++) {
                uint64_t col = c0 + j, num = frame_number(src, fo, col);
                if (fo->multipart) {
                    rc = image_like(&parts[done], src, fo->history, w, h, o);
                    if (rc < 0)
                        break;
                    column_to_image(parts[done], blk, hd->dtype, nc, j);
                    char nm[64];
                    if (hd->cols.kind == LUMX_AXIS_TIME)
                        lumx_time_format(lumx_axis_time(&hd->cols, col), hd->cols.year, nm,
                                         sizeof nm);
                    else
                        snprintf(nm, sizeof nm, "col%llu", (unsigned long long)col);
                    if (!(names[done] = lumx_strdup(nm)))
                        rc = LUMX_ENOMEM;
                } else {
                    column_to_image(im, blk, hd->dtype, nc, j);
                    lumx_meta_del(&im->meta, LUMX_KEY_RADIANCE);
                    char fr[48], path[4096];
                    snprintf(fr, sizeof fr, "FRAME=%llu", (unsigned long long)num);
                    rc = lumx_meta_add(&im->meta, LUMX_KEY_RADIANCE, fr);
                    if (rc == 0)
                        rc = lumx_pattern_format(fo->pattern, num, path, sizeof path);
                    if (rc == 0)
                        rc = write_one(path, im, f, fo, o);
                }
                if (rc == 0) {
                    done++;
                    if (nwritten && !fo->multipart)
                        *nwritten = done;
                }
                if (o && o->progress)
                    o->progress(o->progress_ud, done, total);
            }
        }
    if (rc == 0 && fo->multipart) {
        lumx_stream *s;
        rc = lumx_stream_open_write(&s, fo->pattern, o ? o->stream_flags : 0);
        if (rc == 0) {
            rc = lumx_exr_write_parts(s, (const lumx_image *const *)parts, (size_t)done,
                                      (const char *const *)names, &fo->w, o);
            if (rc == 0)
                rc = lumx_stream_commit(s);
            lumx_stream_close(s);
        }
        if (rc == 0 && nwritten)
            *nwritten = 1;
    }
    if (parts)
        for (uint64_t k = 0; k < total; k++) {
            lumx_image_free(parts[k]);
            free(names[k]);
        }
    free(parts);
    free(names);
    lumx_image_free(im);
    free(blk);
    return rc;
}

/* ---- contact sheets ----------------------------------------------------------------------- */

int lumx_sheet_make(lumx_image **out, lumx_png_panels *layout, lumx_source *src,
                    const uint64_t *cols, size_t n, uint32_t width, uint32_t height,
                    uint32_t across, uint32_t shrink, uint32_t gap, const lumx_opts *o)
{
    *out = NULL;
    uint32_t w, h;
    LUMX_TRY(pixel_dims(src, width, height, &w, &h));
    if (n == 0)
        return lumx_fail(LUMX_EARG, "%s: no column for the contact sheet", src->name);
    if (shrink == 0)
        shrink = 1;
    if (shrink > w || shrink > h)
        return lumx_fail(LUMX_EARG, "%s: shrinking a %u x %u picture by %u", src->name, w, h,
                         shrink);
    if (across == 0)
        across = (uint32_t)ceil(sqrt((double)n));
    if (across > n)
        across = (uint32_t)n;
    uint64_t down = (n + across - 1) / across;
    uint32_t sw = w / shrink, sh = h / shrink;
    uint64_t W = (uint64_t)across * sw + (uint64_t)(across - 1) * gap;
    uint64_t H = down * sh + (down - 1) * gap;
    if (W > LUMX_IMAGE_MAX_DIM || H > LUMX_IMAGE_MAX_DIM)
        return lumx_fail(LUMX_ELIMIT, "%s: contact sheet of %llu x %llu pixels", src->name,
                         (unsigned long long)W, (unsigned long long)H);
    lumx_image *sheet;
    LUMX_TRY(image_like(&sheet, src, NULL, (uint32_t)W, (uint32_t)H, o));
    int rc = lumx_image_set_view(sheet, NULL); /* a mosaic is not the view */
    const uint32_t k = src->hdr.ncomp;
    for (size_t i = 0; i < n && rc == 0; i++) {
        lumx_image *im;
        rc = lumx_image_from_column(&im, src, cols[i], w, h, o);
        if (rc < 0)
            break;
        uint64_t ox = (i % across) * (uint64_t)(sw + gap), oy = (i / across) * (uint64_t)(sh + gap);
        double inv = 1.0 / ((double)shrink * shrink);
        for (uint32_t y = 0; y < sh; y++)
            for (uint32_t x = 0; x < sw; x++)
                for (uint32_t c = 0; c < k; c++) {
                    double sum = 0;
                    for (uint32_t dy = 0; dy < shrink; dy++)
                        for (uint32_t dx = 0; dx < shrink; dx++)
                            sum += im->data[(((size_t)y * shrink + dy) * w + (size_t)x * shrink + dx) *
                                                k + c];
                    sheet->data[(((size_t)oy + y) * W + ox + x) * k + c] = (float)(sum * inv);
                }
        lumx_image_free(im);
    }
    if (rc < 0) {
        lumx_image_free(sheet);
        return rc;
    }
    if (layout)
        *layout = (lumx_png_panels){n, across, sw, sh, gap, NULL};
    *out = sheet;
    return 0;
}
