/* SPDX-License-Identifier: MIT */
/*
 * OpenEXR pictures through the OpenEXRCore C API.
 *
 * Files are built in and read from memory through custom read/write
 * callbacks: OpenEXRCore writes the chunk offset table last, at a position
 * inside the file, so a pipe cannot take the bytes as they come; building in
 * memory (checked against the budget) lets the result go to any lumx_stream
 * and appear atomically under its name.
 *
 * Channel layout written: B, G, R (OpenEXR sorts channels by name) or Y,
 * half (default) or float.  Half conversion rounds to nearest even and
 * clamps finite values beyond 65504 to 65504 (an overflow to infinity would
 * poison every later sum).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <openexr.h>

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_image.h"

static _Thread_local char exr_msg[256];

static void exr_err_cb(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    snprintf(exr_msg, sizeof exr_msg, "%s (%s)", msg ? msg : "", exr_get_error_code_as_string(code));
}

static int xfail(exr_result_t r, const char *name, const char *what)
{
    int code = r == EXR_ERR_OUT_OF_MEMORY                        ? LUMX_ENOMEM
               : r == EXR_ERR_INVALID_ARGUMENT || r == EXR_ERR_ARGUMENT_OUT_OF_RANGE ? LUMX_EARG
               : r == EXR_ERR_READ_IO || r == EXR_ERR_WRITE_IO || r == EXR_ERR_FILE_ACCESS
                   ? LUMX_EIO
                   : LUMX_EFORMAT;
    return lumx_fail(code, "%s: OpenEXR: %s: %s", name, what,
                     exr_msg[0] ? exr_msg : exr_get_default_error_message(r));
}

int lumx_exr_compression_parse(const char *s, lumx_exr_compression *out)
{
    static const char *names[] = {"none", "rle",  "zips", "zip",  "piz",
                                  "pxr24", "b44", "b44a", "dwaa", "dwab"};
    for (int i = 0; i < 10; i++)
        if (!strcmp(s, names[i])) {
            *out = (lumx_exr_compression)i;
            return 0;
        }
    return lumx_fail(LUMX_EARG, "unknown EXR compression \"%s\" (none, rle, zips, zip, piz, "
                                "pxr24, b44, b44a, dwaa, dwab)",
                     s);
}

/* ---- half floats ------------------------------------------------------------------ */

static uint16_t float_to_half(float f)
{
    uint32_t x;
    memcpy(&x, &f, 4);
    uint16_t sign = (uint16_t)((x >> 16) & 0x8000);
    uint32_t ax = x & 0x7fffffffu;
    if (ax >= 0x7f800000u) /* Inf or NaN */
        return (uint16_t)(sign | 0x7c00 | (ax > 0x7f800000u ? 0x200 : 0));
    if (ax >= 0x477fe000u) /* rounds to >= 65520: clamp to the largest half */
        return (uint16_t)(sign | 0x7bff);
    if (ax < 0x38800000u) { /* subnormal half or zero */
        if (ax < 0x33000000u)
            return sign;
        uint32_t m = (ax & 0x7fffff) | 0x800000;
        int e = (int)(ax >> 23);
        int shift = 126 - e; /* value / 2^-24 = m * 2^(e - 126) */
        uint32_t h = m >> shift;
        uint32_t rem = m & ((1u << shift) - 1), half = 1u << (shift - 1);
        if (rem > half || (rem == half && (h & 1)))
            h++;
        return (uint16_t)(sign | h);
    }
    uint32_t h = ((ax - 0x38000000u) >> 13);
    uint32_t rem = ax & 0x1fff;
    if (rem > 0x1000 || (rem == 0x1000 && (h & 1)))
        h++;
    return (uint16_t)(sign | h);
}

/* ---- memory streams for OpenEXRCore ---------------------------------------------- */

typedef struct membuf {
    uint8_t *p;
    uint64_t len, cap, limit;
    int failed;
} membuf;

static int64_t mem_write(exr_const_context_t ctxt, void *ud, const void *buf, uint64_t sz,
                         uint64_t off, exr_stream_error_func_ptr_t ecb)
{
    membuf *m = ud;
    if (off + sz > m->limit || off + sz < off) {
        m->failed = 1;
        if (ecb)
            ecb(ctxt, EXR_ERR_WRITE_IO, "file larger than the memory budget");
        return -1;
    }
    if (off + sz > m->cap) {
        uint64_t cap = LUMX_MAX(off + sz, m->cap * 2);
        if (cap > m->limit)
            cap = m->limit;
        uint8_t *q = realloc(m->p, (size_t)cap);
        if (!q) {
            m->failed = 1;
            if (ecb)
                ecb(ctxt, EXR_ERR_OUT_OF_MEMORY, "out of memory");
            return -1;
        }
        m->p = q;
        m->cap = cap;
    }
    if (off > m->len)
        memset(m->p + m->len, 0, (size_t)(off - m->len));
    memcpy(m->p + off, buf, (size_t)sz);
    if (off + sz > m->len)
        m->len = off + sz;
    return (int64_t)sz;
}

static int64_t mem_read(exr_const_context_t ctxt, void *ud, void *buf, uint64_t sz, uint64_t off,
                        exr_stream_error_func_ptr_t ecb)
{
    (void)ctxt;
    (void)ecb;
    const membuf *m = ud;
    if (off >= m->len)
        return 0;
    uint64_t n = LUMX_MIN(sz, m->len - off);
    memcpy(buf, m->p + off, (size_t)n);
    return (int64_t)n;
}

static int64_t mem_size(exr_const_context_t ctxt, void *ud)
{
    (void)ctxt;
    return (int64_t)((const membuf *)ud)->len;
}

/* ---- writing ------------------------------------------------------------------------ */

static const char *comps_attr(lumx_comps c)
{
    return c == LUMX_COMPS_XYZ ? "xyz" : c == LUMX_COMPS_Y ? "y" : "rgb";
}

static int define_part(exr_context_t ctx, int part, const lumx_image *im,
                       const lumx_image_wopts *wo, const char *name)
{
    exr_result_t r;
    int ny = wo->luminance || im->ncomp == 1;
    exr_pixel_type_t pt = wo->exr_float ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    r = exr_initialize_required_attr_simple(ctx, part, (int32_t)im->width, (int32_t)im->height,
                                            (exr_compression_t)wo->compression);
    if (r == EXR_ERR_SUCCESS && im->pixaspect > 0)
        r = exr_set_pixel_aspect_ratio(ctx, part, (float)im->pixaspect);
    if (r == EXR_ERR_SUCCESS && wo->tile)
        r = exr_set_tile_descriptor(ctx, part, wo->tile, wo->tile, EXR_TILE_ONE_LEVEL,
                                    EXR_TILE_ROUND_DOWN);
    const char *chans[3] = {"B", "G", "R"};
    for (int c = 0; c < (ny ? 1 : 3) && r == EXR_ERR_SUCCESS; c++)
        r = exr_add_channel(ctx, part, ny ? "Y" : chans[c], pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (r == EXR_ERR_SUCCESS && im->view && *im->view)
        r = exr_attr_set_string(ctx, part, "lumx.view", im->view);
    if (r == EXR_ERR_SUCCESS && im->units != LUMX_UNITS_UNKNOWN)
        r = exr_attr_set_string(ctx, part, "lumx.units", lumx_units_name(im->units));
    if (r == EXR_ERR_SUCCESS)
        r = exr_attr_set_string(ctx, part, "lumx.components",
                                ny ? "y" : comps_attr(im->comps));
    /* whiteLuminance: cd/m2 of RGB (1,1,1); Radiance's watts carry 179 lm/W */
    if (r == EXR_ERR_SUCCESS &&
        (im->units == LUMX_UNITS_RADIANCE || im->units == LUMX_UNITS_IRRADIANCE))
        r = exr_attr_set_float(ctx, part, "whiteLuminance", 179.0f);
    if (r == EXR_ERR_SUCCESS && (im->has_primaries || im->comps == LUMX_COMPS_XYZ)) {
        exr_attr_chromaticities_t ch;
        double p[8] = {1, 0, 0, 1, 0, 0, 1.0 / 3, 1.0 / 3};
        if (im->has_primaries && im->comps != LUMX_COMPS_XYZ)
            memcpy(p, im->primaries, sizeof p);
        ch.red_x = (float)p[0];
        ch.red_y = (float)p[1];
        ch.green_x = (float)p[2];
        ch.green_y = (float)p[3];
        ch.blue_x = (float)p[4];
        ch.blue_y = (float)p[5];
        ch.white_x = (float)p[6];
        ch.white_y = (float)p[7];
        r = exr_attr_set_chromaticities(ctx, part, "chromaticities", &ch);
    }
    if (r == EXR_ERR_SUCCESS && wo->dwa_level > 0)
        r = exr_set_dwa_compression_level(ctx, part, wo->dwa_level);
    if (r != EXR_ERR_SUCCESS)
        return xfail(r, name, "defining the picture");
    return 0;
}

/* Channel planes for one part: converted to the file's pixel type, in the
 * layout the encoder reads (pixel stride = element size). */
typedef struct planes {
    void *p[3]; /* B, G, R or Y */
    int n;
    size_t esize;
} planes;

static void planes_free(planes *pl)
{
    for (int c = 0; c < 3; c++)
        free(pl->p[c]);
}

static int planes_make(planes *pl, const lumx_image *im, const lumx_image_wopts *wo)
{
    memset(pl, 0, sizeof *pl);
    int ny = wo->luminance || im->ncomp == 1;
    pl->n = ny ? 1 : 3;
    pl->esize = wo->exr_float ? 4 : 2;
    size_t np = (size_t)im->width * im->height;
    for (int c = 0; c < pl->n; c++) {
        pl->p[c] = lumx_malloc_array(np, pl->esize);
        if (!pl->p[c]) {
            planes_free(pl);
            return LUMX_ENOMEM;
        }
    }
    for (size_t i = 0; i < np; i++) {
        const float *px = im->data + i * im->ncomp;
        float v[3];
        if (ny) {
            /* Y from RGB with Radiance's CIE weights (formats/radiance.md §10) */
            v[0] = im->ncomp == 1 ? px[0]
                   : im->comps == LUMX_COMPS_XYZ
                       ? px[1]
                       : (float)(0.265105820 * px[0] + 0.670105820 * px[1] + 0.064788360 * px[2]);
        } else {
            v[0] = px[2]; /* B */
            v[1] = px[1];
            v[2] = px[0];
        }
        for (int c = 0; c < pl->n; c++) {
            if (pl->esize == 4)
                ((float *)pl->p[c])[i] = v[c];
            else
                ((uint16_t *)pl->p[c])[i] = float_to_half(v[c]);
        }
    }
    return 0;
}

static int write_part_data(exr_context_t ctx, int part, const lumx_image *im,
                           const lumx_image_wopts *wo, const char *name)
{
    planes pl;
    LUMX_TRY(planes_make(&pl, im, wo));
    exr_encode_pipeline_t enc;
    memset(&enc, 0, sizeof enc);
    int have = 0;
    exr_result_t r = EXR_ERR_SUCCESS;
    uint32_t tw = wo->tile ? wo->tile : im->width;
    int32_t lpc = 1;
    if (!wo->tile)
        r = exr_get_scanlines_per_chunk(ctx, part, &lpc);
    uint32_t th = wo->tile ? wo->tile : (uint32_t)lpc;
    uint32_t ntx = (im->width + tw - 1) / tw, nty = (im->height + th - 1) / th;
    for (uint32_t ty = 0; ty < nty && r == EXR_ERR_SUCCESS; ty++)
        for (uint32_t tx = 0; tx < ntx && r == EXR_ERR_SUCCESS; tx++) {
            exr_chunk_info_t ci;
            if (wo->tile)
                r = exr_write_tile_chunk_info(ctx, part, (int)tx, (int)ty, 0, 0, &ci);
            else
                r = exr_write_scanline_chunk_info(ctx, part, (int)(ty * th), &ci);
            if (r != EXR_ERR_SUCCESS)
                break;
            r = have ? exr_encoding_update(ctx, part, &ci, &enc)
                     : exr_encoding_initialize(ctx, part, &ci, &enc);
            if (r != EXR_ERR_SUCCESS)
                break;
            have = 1;
            size_t x0 = (size_t)tx * tw, y0 = (size_t)ty * th;
            for (int c = 0; c < enc.channel_count; c++) {
                exr_coding_channel_info_t *ch = &enc.channels[c];
                int k = pl.n == 1 ? 0 : ch->channel_name[0] == 'B' ? 0 : ch->channel_name[0] == 'G' ? 1 : 2;
                ch->user_bytes_per_element = (int16_t)pl.esize;
                ch->user_data_type = pl.esize == 4 ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
                ch->user_pixel_stride = (int32_t)pl.esize;
                ch->user_line_stride = (int32_t)(pl.esize * im->width);
                ch->encode_from_ptr =
                    (const uint8_t *)pl.p[k] + (y0 * im->width + x0) * pl.esize;
            }
            r = exr_encoding_choose_default_routines(ctx, part, &enc);
            if (r == EXR_ERR_SUCCESS)
                r = exr_encoding_run(ctx, part, &enc);
        }
    if (have)
        exr_encoding_destroy(ctx, &enc);
    planes_free(&pl);
    if (r != EXR_ERR_SUCCESS)
        return xfail(r, name, "encoding pixels");
    return 0;
}

int lumx_exr_write_parts(lumx_stream *s, const lumx_image *const *ims, size_t n,
                         const char *const *names, const lumx_image_wopts *wo, const lumx_opts *o)
{
    const char *name = lumx_stream_name(s);
    lumx_image_wopts dflt;
    memset(&dflt, 0, sizeof dflt);
    if (!wo)
        wo = &dflt;
    if (n == 0 || n > 100000)
        return lumx_fail(LUMX_EARG, "%s: %zu parts (1 .. 100000)", name, n);
    if ((unsigned)wo->compression > LUMX_EXR_DWAB)
        return lumx_fail(LUMX_EARG, "%s: bad EXR compression", name);
    if (wo->compression == LUMX_EXR_DWAA || wo->compression == LUMX_EXR_DWAB) {
        /* OpenEXRCore before 3.2 declares DWA but cannot encode it */
        int maj, min, pat;
        exr_get_library_version(&maj, &min, &pat, NULL);
        if (maj < 3 || (maj == 3 && min < 2))
            return lumx_fail(LUMX_ENOTSUP, "%s: DWA compression is not implemented by this "
                                           "OpenEXRCore (%d.%d.%d; it needs 3.2 or later): use "
                                           "zip or piz",
                             name, maj, min, pat);
    }
    if (wo->tile > 65536)
        return lumx_fail(LUMX_EARG, "%s: tile size %u", name, wo->tile);
    uint64_t raw = 0;
    for (size_t i = 0; i < n; i++) {
        if (ims[i]->width != ims[0]->width || ims[i]->height != ims[0]->height)
            return lumx_fail(LUMX_EDIM, "%s: part %zu is %u x %u, part 0 %u x %u", name, i,
                             ims[i]->width, ims[i]->height, ims[0]->width, ims[0]->height);
        if (ims[i]->ncomp != 1 && ims[i]->ncomp != 3)
            return lumx_fail(LUMX_EDIM, "%s: a picture needs 1 or 3 components", name);
        raw += (uint64_t)ims[i]->width * ims[i]->height * 3 * (wo->exr_float ? 4 : 2);
    }
    /* the file (at worst a little more than raw) plus one part's planes */
    membuf m = {NULL, 0, 0, 0, 0};
    m.limit = raw + raw / 8 + 65536 + 64 * (uint64_t)n;
    LUMX_TRY(lumx_budget_check(m.limit + raw / n, o, name, "the EXR file in memory"));
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_err_cb;
    init.user_data = &m;
    init.write_fn = mem_write;
    exr_context_t ctx = NULL;
    exr_msg[0] = 0;
    exr_result_t r = exr_start_write(&ctx, name, EXR_WRITE_FILE_DIRECTLY, &init);
    int rc = r == EXR_ERR_SUCCESS ? 0 : xfail(r, name, "starting to write");
    for (size_t i = 0; i < n && rc == 0; i++) {
        char pname[64];
        const char *pn = names ? names[i] : NULL;
        if (!pn && n > 1) {
            snprintf(pname, sizeof pname, "frame%zu", i);
            pn = pname;
        }
        int idx;
        r = exr_add_part(ctx, pn ? pn : "", wo->tile ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE,
                         &idx);
        if (r != EXR_ERR_SUCCESS)
            rc = xfail(r, name, "adding a part");
        else
            rc = define_part(ctx, idx, ims[i], wo, name);
    }
    if (rc == 0 && (r = exr_write_header(ctx)) != EXR_ERR_SUCCESS)
        rc = xfail(r, name, "writing the header");
    for (size_t i = 0; i < n && rc == 0; i++)
        rc = write_part_data(ctx, (int)i, ims[i], wo, name);
    if (ctx) {
        r = exr_finish(&ctx);
        if (rc == 0 && r != EXR_ERR_SUCCESS)
            rc = xfail(r, name, "finishing the file");
    }
    if (rc == 0 && m.failed)
        rc = lumx_fail(LUMX_ELIMIT, "%s: the EXR file outgrew its memory budget", name);
    if (rc == 0)
        rc = lumx_stream_write(s, m.p, (size_t)m.len);
    free(m.p);
    return rc;
}

int lumx_exr_write(lumx_stream *s, const lumx_image *im, const lumx_image_wopts *wo,
                   const lumx_opts *o)
{
    const lumx_image *one[1] = {im};
    return lumx_exr_write_parts(s, one, 1, NULL, wo, o);
}

/* ---- reading ------------------------------------------------------------------------ */

static int slurp_stream(lumx_stream *s, const lumx_opts *o, membuf *m)
{
    const char *name = lumx_stream_name(s);
    memset(m, 0, sizeof *m);
    int64_t size = lumx_stream_size(s);
    uint64_t budget = lumx_opts_mem(o);
    if (size >= 0)
        LUMX_TRY(lumx_budget_check((uint64_t)size, o, name, "the EXR file in memory"));
    uint64_t cap = size >= 0 ? (uint64_t)size + 1 : 1u << 20;
    for (;;) {
        if (m->len + 1 > m->cap) {
            uint64_t nc = LUMX_MAX(cap, m->cap * 2);
            if (nc > budget) {
                free(m->p);
                return lumx_fail(LUMX_ELIMIT, "%s: EXR file larger than the memory budget", name);
            }
            uint8_t *q = lumx_realloc(m->p, (size_t)nc);
            if (!q) {
                free(m->p);
                return LUMX_ENOMEM;
            }
            m->p = q;
            m->cap = nc;
        }
        size_t got;
        int rc = lumx_stream_read(s, m->p + m->len, (size_t)(m->cap - m->len), &got);
        if (rc < 0) {
            free(m->p);
            return rc;
        }
        if (!got)
            break;
        m->len += got;
    }
    return 0;
}

static int read_part(exr_context_t ctx, int part, lumx_image **out, const char *name,
                     const lumx_opts *o)
{
    exr_result_t r;
    exr_storage_t st;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *cl;
    if ((r = exr_get_storage(ctx, part, &st)) != EXR_ERR_SUCCESS ||
        (r = exr_get_data_window(ctx, part, &dw)) != EXR_ERR_SUCCESS ||
        (r = exr_get_channels(ctx, part, &cl)) != EXR_ERR_SUCCESS)
        return xfail(r, name, "reading the part header");
    if (st != EXR_STORAGE_SCANLINE && st != EXR_STORAGE_TILED)
        return lumx_fail(LUMX_ENOTSUP, "%s: deep EXR data are not pictures lumx reads", name);
    int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
    if (w < 1 || h < 1 || w > LUMX_IMAGE_MAX_DIM || h > LUMX_IMAGE_MAX_DIM)
        return lumx_fail(LUMX_ELIMIT, "%s: data window %lld x %lld", name, (long long)w,
                         (long long)h);
    int have[4] = {0, 0, 0, 0}; /* R G B Y */
    for (int i = 0; i < cl->num_channels; i++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[i];
        const char *cn = e->name.str;
        int k = !strcmp(cn, "R") ? 0 : !strcmp(cn, "G") ? 1 : !strcmp(cn, "B") ? 2
                : !strcmp(cn, "Y") ? 3 : -1;
        if (k < 0)
            continue;
        if (e->x_sampling != 1 || e->y_sampling != 1)
            return lumx_fail(LUMX_ENOTSUP, "%s: channel %s is subsampled", name, cn);
        have[k] = 1;
    }
    uint32_t ncomp;
    if (have[0] && have[1] && have[2])
        ncomp = 3;
    else if (have[3])
        ncomp = 1;
    else
        return lumx_fail(LUMX_EFORMAT, "%s: no R, G, B or Y channels", name);
    lumx_image *im;
    LUMX_TRY(lumx_image_new(&im, (uint32_t)w, (uint32_t)h, ncomp, o));
    const char *sv;
    int32_t slen;
    if (exr_attr_get_string(ctx, part, "lumx.view", &slen, &sv) == EXR_ERR_SUCCESS && sv) {
        char *v = lumx_strndup(sv, (size_t)slen);
        int rc = v ? lumx_image_set_view(im, v) : LUMX_ENOMEM;
        free(v);
        if (rc < 0) {
            lumx_image_free(im);
            return rc;
        }
    }
    if (exr_attr_get_string(ctx, part, "lumx.units", &slen, &sv) == EXR_ERR_SUCCESS && sv) {
        char u[32];
        snprintf(u, sizeof u, "%.*s", (int)LUMX_MIN(slen, 31), sv);
        if (lumx_units_parse(u, &im->units) < 0)
            im->units = LUMX_UNITS_UNKNOWN;
    }
    if (ncomp == 3 &&
        exr_attr_get_string(ctx, part, "lumx.components", &slen, &sv) == EXR_ERR_SUCCESS && sv &&
        slen == 3 && !memcmp(sv, "xyz", 3))
        im->comps = LUMX_COMPS_XYZ;
    float par;
    if (exr_get_pixel_aspect_ratio(ctx, part, &par) == EXR_ERR_SUCCESS && par > 0 && par != 1)
        im->pixaspect = par;

    uint32_t tw = (uint32_t)w, th = 1;
    if (st == EXR_STORAGE_TILED) {
        exr_tile_level_mode_t lm;
        exr_tile_round_mode_t rm;
        if ((r = exr_get_tile_descriptor(ctx, part, &tw, &th, &lm, &rm)) != EXR_ERR_SUCCESS) {
            lumx_image_free(im);
            return xfail(r, name, "reading the tile description");
        }
        if (!tw || !th) {
            lumx_image_free(im);
            return lumx_fail(LUMX_EFORMAT, "%s: zero tile size", name);
        }
    } else {
        int32_t lpc;
        if ((r = exr_get_scanlines_per_chunk(ctx, part, &lpc)) != EXR_ERR_SUCCESS || lpc < 1) {
            lumx_image_free(im);
            return xfail(r, name, "reading the chunk size");
        }
        th = (uint32_t)lpc;
    }
    exr_decode_pipeline_t dec;
    memset(&dec, 0, sizeof dec);
    int have_dec = 0;
    uint64_t ntx = ((uint64_t)w + tw - 1) / tw, nty = ((uint64_t)h + th - 1) / th;
    int rc = 0;
    for (uint64_t ty = 0; ty < nty && rc == 0; ty++)
        for (uint64_t tx = 0; tx < ntx && rc == 0; tx++) {
            exr_chunk_info_t ci;
            if (st == EXR_STORAGE_TILED)
                r = exr_read_tile_chunk_info(ctx, part, (int)tx, (int)ty, 0, 0, &ci);
            else
                r = exr_read_scanline_chunk_info(ctx, part, (int)(dw.min.y + (int64_t)(ty * th)),
                                                 &ci);
            if (r == EXR_ERR_SUCCESS)
                r = have_dec ? exr_decoding_update(ctx, part, &ci, &dec)
                             : exr_decoding_initialize(ctx, part, &ci, &dec);
            if (r != EXR_ERR_SUCCESS) {
                rc = xfail(r, name, "reading a chunk");
                break;
            }
            have_dec = 1;
            int64_t x0 = st == EXR_STORAGE_TILED ? (int64_t)(tx * tw) : 0;
            int64_t y0 = (int64_t)ci.start_y - dw.min.y;
            if (st == EXR_STORAGE_TILED)
                y0 = (int64_t)(ty * th);
            if (x0 < 0 || y0 < 0 || x0 + ci.width > w || y0 + ci.height > h) {
                rc = lumx_fail(LUMX_ECORRUPT, "%s: chunk outside the data window", name);
                break;
            }
            for (int c = 0; c < dec.channel_count; c++) {
                exr_coding_channel_info_t *ch = &dec.channels[c];
                const char *cn = ch->channel_name;
                int k = ncomp == 3 ? (!strcmp(cn, "R") ? 0 : !strcmp(cn, "G") ? 1
                                      : !strcmp(cn, "B") ? 2 : -1)
                                   : (!strcmp(cn, "Y") ? 0 : -1);
                if (k < 0) {
                    ch->decode_to_ptr = NULL;
                    continue;
                }
                ch->user_bytes_per_element = 4;
                ch->user_data_type = EXR_PIXEL_FLOAT;
                ch->user_pixel_stride = (int32_t)(4 * ncomp);
                ch->user_line_stride = (int32_t)(4 * ncomp * (uint32_t)w);
                ch->decode_to_ptr =
                    (uint8_t *)(im->data + ((size_t)y0 * (size_t)w + (size_t)x0) * ncomp + k);
            }
            r = exr_decoding_choose_default_routines(ctx, part, &dec);
            if (r == EXR_ERR_SUCCESS)
                r = exr_decoding_run(ctx, part, &dec);
            if (r != EXR_ERR_SUCCESS)
                rc = xfail(r, name, "decoding pixels");
        }
    if (have_dec)
        exr_decoding_destroy(ctx, &dec);
    if (rc == 0) {
        size_t bad = lumx_find_nonfinite(im->data, LUMX_F32, (size_t)w * (size_t)h * ncomp);
        if (bad < (size_t)w * (size_t)h * ncomp && !(o && o->allow_nonfinite))
            rc = lumx_fail(LUMX_ERANGE, "%s: non-finite value at pixel %zu, scanline %zu", name,
                           (bad / ncomp) % (size_t)w, (bad / ncomp) / (size_t)w);
    }
    if (rc < 0) {
        lumx_image_free(im);
        return rc;
    }
    *out = im;
    return 0;
}

int lumx_exr_read_part(lumx_image **out, lumx_stream *s, int part, int *nparts,
                       const lumx_opts *o)
{
    *out = NULL;
    const char *name = lumx_stream_name(s);
    membuf m;
    LUMX_TRY(slurp_stream(s, o, &m));
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_err_cb;
    init.user_data = &m;
    init.read_fn = mem_read;
    init.size_fn = mem_size;
    init.max_image_width = (int)LUMX_IMAGE_MAX_DIM;
    init.max_image_height = (int)LUMX_IMAGE_MAX_DIM;
    init.max_tile_width = 65536;
    init.max_tile_height = 65536;
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    exr_context_t ctx = NULL;
    exr_msg[0] = 0;
    exr_result_t r = exr_start_read(&ctx, name, &init);
    int rc = r == EXR_ERR_SUCCESS ? 0 : xfail(r, name, "reading the header");
    int count = 0;
    if (rc == 0 && (r = exr_get_count(ctx, &count)) != EXR_ERR_SUCCESS)
        rc = xfail(r, name, "counting parts");
    if (rc == 0 && nparts)
        *nparts = count;
    if (rc == 0 && (part < 0 || part >= count))
        rc = lumx_fail(LUMX_EARG, "%s: part %d (the file has %d)", name, part, count);
    if (rc == 0)
        rc = read_part(ctx, part, out, name, o);
    if (ctx)
        exr_finish(&ctx);
    free(m.p);
    return rc;
}

int lumx_exr_read(lumx_image **out, lumx_stream *s, const lumx_opts *o)
{
    return lumx_exr_read_part(out, s, 0, NULL, o);
}
