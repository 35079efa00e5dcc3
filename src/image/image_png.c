/* SPDX-License-Identifier: MIT */
/*
 * 8-bit PNG previews of pictures: tone-mapped (a global photographic curve
 * with automatic exposure, sRGB encoded) or false colour (a value scale in
 * lux or cd/m2, linear or over N decades, and a legend drawn with a small
 * built-in bitmap font) — what Radiance's pcond and falsecolor are used for
 * when one would rather look than read.
 *
 * PNG (ISO/IEC 15948): signature, IHDR (8-bit RGB), one IDAT of zlib data
 * with filter type 0 on every row, IEND.  Class: global (the whole picture
 * is in memory).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <zlib.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_image.h"

/* Radiance's RGB -> Y weights and luminous efficacy (formats/radiance.md §10) */
#define CIE_R 0.265105820
#define CIE_G 0.670105820
#define CIE_B 0.064788360
#define WHITE_EFFICACY 179.0

static double pixel_y(const lumx_image *im, size_t i)
{
    const float *p = im->data + i * im->ncomp;
    if (im->ncomp == 1)
        return p[0];
    if (im->comps == LUMX_COMPS_XYZ)
        return p[1];
    return CIE_R * p[0] + CIE_G * p[1] + CIE_B * p[2];
}

/* ---- a 5x7 font: the characters legends need ---------------------------------- */

typedef struct glyph {
    char c;
    uint8_t row[7]; /* 5 bits each, bit 4 = leftmost */
} glyph;

static const glyph font[] = {
    {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}}, {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}},
    {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}}, {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}},
    {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}}, {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}},
    {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}}, {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}}, {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}}, {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00}}, {'e', {0x00, 0x00, 0x0e, 0x11, 0x1f, 0x10, 0x0e}},
    {'l', {0x0c, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e}}, {'u', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0d}},
    {'x', {0x00, 0x00, 0x11, 0x0a, 0x04, 0x0a, 0x11}}, {'c', {0x00, 0x00, 0x0e, 0x10, 0x10, 0x11, 0x0e}},
    {'d', {0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f}}, {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {'m', {0x00, 0x00, 0x1a, 0x15, 0x15, 0x11, 0x11}}, {'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a}}, {'s', {0x00, 0x00, 0x0f, 0x10, 0x0e, 0x01, 0x1e}},
    {'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}}, {'i', {0x04, 0x00, 0x0c, 0x04, 0x04, 0x04, 0x0e}},
    {'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}}, {'a', {0x00, 0x00, 0x0e, 0x01, 0x0f, 0x11, 0x0f}},
    {'o', {0x00, 0x00, 0x0e, 0x11, 0x11, 0x11, 0x0e}}, {'t', {0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06}},
    {'f', {0x06, 0x09, 0x08, 0x1c, 0x08, 0x08, 0x08}}, {'y', {0x00, 0x00, 0x11, 0x11, 0x0f, 0x01, 0x0e}},
    {'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0a, 0x04}}, {'p', {0x00, 0x00, 0x1e, 0x11, 0x1e, 0x10, 0x10}},
    {'h', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}}, {'g', {0x00, 0x0f, 0x11, 0x11, 0x0f, 0x01, 0x0e}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},
};

static const glyph *find_glyph(char c)
{
    for (size_t i = 0; i < sizeof font / sizeof *font; i++)
        if (font[i].c == c)
            return &font[i];
    return NULL; /* drawn as a box */
}

typedef struct canvas {
    uint8_t *p;
    uint32_t w, h;
} canvas;

static void put_px(canvas *cv, int64_t x, int64_t y, const uint8_t c[3])
{
    if (x < 0 || y < 0 || x >= cv->w || y >= cv->h)
        return;
    memcpy(cv->p + 3 * ((size_t)y * cv->w + (size_t)x), c, 3);
}

static void draw_text(canvas *cv, int64_t x, int64_t y, const char *s, int scale,
                      const uint8_t c[3])
{
    for (; *s; s++, x += 6 * scale) {
        const glyph *g = find_glyph(*s);
        for (int r = 0; r < 7; r++)
            for (int b = 0; b < 5; b++) {
                int on = g ? (g->row[r] >> (4 - b)) & 1 : (r == 0 || r == 6 || b == 0 || b == 4);
                if (!on)
                    continue;
                for (int dy = 0; dy < scale; dy++)
                    for (int dx = 0; dx < scale; dx++)
                        put_px(cv, x + b * scale + dx, y + r * scale + dy, c);
            }
    }
}

/* ---- colour maps -------------------------------------------------------------------- */

/* False colour: dark blue, blue, cyan, green, yellow, orange, red, magenta,
 * evenly spaced in t (a palette of our own in the spirit of falsecolor's). */
static void palette(double t, uint8_t out[3])
{
    static const double stops[8][3] = {{0.05, 0.02, 0.35}, {0.10, 0.25, 0.95}, {0.05, 0.75, 0.95},
                                       {0.15, 0.80, 0.25}, {0.95, 0.95, 0.15}, {1.00, 0.60, 0.05},
                                       {0.90, 0.10, 0.05}, {0.95, 0.25, 0.95}};
    if (!(t > 0))
        t = 0;
    if (t > 1)
        t = 1;
    double f = t * 7;
    int i = (int)f;
    if (i >= 7)
        i = 6;
    f -= i;
    for (int k = 0; k < 3; k++) {
        double v = stops[i][k] + f * (stops[i + 1][k] - stops[i][k]);
        out[k] = (uint8_t)lrint(v * 255);
    }
}

static uint8_t srgb8(double v)
{
    if (!(v > 0))
        return 0;
    if (v >= 1)
        return 255;
    v = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055;
    return (uint8_t)lrint(v * 255);
}

/* A "nice" number >= x: 1, 2 or 5 times a power of ten. */
static double nice_ceil(double x)
{
    if (!(x > 0))
        return 1;
    double p = pow(10, floor(log10(x)));
    for (int k = 0; k < 4; k++) {
        double m = k == 0 ? 1 : k == 1 ? 2 : k == 2 ? 5 : 10;
        if (m * p >= x * (1 - 1e-9))
            return m * p;
    }
    return 10 * p;
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return x < y ? -1 : x > y;
}

static void fmt_value(char *buf, size_t n, double v)
{
    if (v == 0)
        snprintf(buf, n, "0");
    else if (fabs(v) >= 1e5 || fabs(v) < 1e-2)
        snprintf(buf, n, "%.1e", v);
    else
        snprintf(buf, n, "%.4g", v);
}

int lumx_png_render(const lumx_image *im, const lumx_png_opts *po, uint8_t **rgb, uint32_t *ow,
                    uint32_t *oh, const lumx_opts *o)
{
    *rgb = NULL;
    lumx_png_opts d;
    memset(&d, 0, sizeof d);
    if (!po)
        po = &d;
    size_t np = (size_t)im->width * im->height;
    double mult = po->multiplier > 0 ? po->multiplier
                  : (im->units == LUMX_UNITS_RADIANCE || im->units == LUMX_UNITS_IRRADIANCE)
                      ? WHITE_EFFICACY
                      : 1;
    int legend = po->legend > 0 || (po->legend == 0 && po->falsecolor);
    int tscale = im->height >= 400 ? 2 : 1;
    uint32_t lw = legend ? (uint32_t)(14 * 6 * tscale + 20) : 0;
    uint32_t W = im->width + lw, H = im->height;
    if (legend && H < 60) /* room for the labels */
        H = 60;
    LUMX_TRY(lumx_budget_check((uint64_t)W * H * 3 + (uint64_t)np * 4, o, "preview",
                               "the preview image"));
    canvas cv = {lumx_calloc((size_t)W * H, 3), W, H};
    if (!cv.p)
        return LUMX_ENOMEM;
    if (po->falsecolor) {
        double scale = po->scale;
        int ndiv = po->ndiv > 0 ? po->ndiv : 8;
        if (!(scale > 0)) {
            /* automatic: a nice value above the 99th percentile */
            float *tmp = lumx_malloc_array(np, sizeof *tmp);
            if (!tmp) {
                free(cv.p);
                return LUMX_ENOMEM;
            }
            for (size_t i = 0; i < np; i++)
                tmp[i] = (float)(pixel_y(im, i) * mult);
            qsort(tmp, np, sizeof *tmp, cmp_float);
            scale = nice_ceil(tmp[(size_t)((double)(np - 1) * 0.99)]);
            free(tmp);
        }
        double lo = po->decades > 0 ? scale * pow(10, -po->decades) : 0;
        for (uint32_t y = 0; y < im->height; y++)
            for (uint32_t x = 0; x < im->width; x++) {
                double v = pixel_y(im, (size_t)y * im->width + x) * mult, t;
                if (po->decades > 0)
                    t = v > 0 ? (log10(v) - log10(lo)) / po->decades : 0;
                else
                    t = v / scale;
                /* quantise to the legend's bands, as falsecolor does */
                double band = floor(t * ndiv);
                if (band >= ndiv)
                    band = ndiv - 1;
                if (band < 0)
                    band = 0;
                uint8_t c[3];
                palette((band + 0.5) / ndiv, c);
                put_px(&cv, x, y, c);
            }
        if (legend) {
            static const uint8_t white[3] = {255, 255, 255};
            const char *label = po->label ? po->label
                                : im->units == LUMX_UNITS_ILLUMINANCE || im->units == LUMX_UNITS_IRRADIANCE
                                    ? "lux"
                                : im->units == LUMX_UNITS_LUMINANCE || im->units == LUMX_UNITS_RADIANCE
                                    ? "cd/m2"
                                    : "";
            int64_t x0 = im->width + 6, top = 10 * tscale + 4, bot = (int64_t)H - 4;
            draw_text(&cv, x0, 2, label, tscale, white);
            int64_t bh = (bot - top) / ndiv;
            if (bh < 1)
                bh = 1;
            for (int b = 0; b < ndiv; b++) {
                uint8_t c[3];
                palette((ndiv - 1 - b + 0.5) / ndiv, c);
                for (int64_t yy = top + b * bh; yy < top + (b + 1) * bh; yy++)
                    for (int64_t xx = x0; xx < x0 + 12 * tscale; xx++)
                        put_px(&cv, xx, yy, c);
                /* the value at the top of the band */
                double t = (double)(ndiv - b) / ndiv;
                double v = po->decades > 0 ? lo * pow(10, t * po->decades) : t * scale;
                char txt[32];
                fmt_value(txt, sizeof txt, v);
                draw_text(&cv, x0 + 14 * tscale, top + b * bh, txt, tscale, white);
            }
            char txt[32];
            fmt_value(txt, sizeof txt, lo);
            draw_text(&cv, x0 + 14 * tscale, top + ndiv * bh - 7 * tscale, txt, tscale, white);
        }
    } else {
        double expo = po->exposure;
        if (!(expo > 0)) {
            /* key 0.18 at the log-average luminance (Reinhard's photographic
             * operator, global form) */
            double sum = 0;
            size_t n = 0;
            for (size_t i = 0; i < np; i++) {
                double y = pixel_y(im, i);
                if (y > 0) {
                    sum += log(y + 1e-9);
                    n++;
                }
            }
            expo = n ? 0.18 / exp(sum / (double)n) : 1;
        }
        for (uint32_t y = 0; y < im->height; y++)
            for (uint32_t x = 0; x < im->width; x++) {
                size_t i = (size_t)y * im->width + x;
                double L = pixel_y(im, i) * expo;
                double s = L > 0 ? (1 / (1 + L)) * expo : 0;
                uint8_t c[3];
                const float *p = im->data + i * im->ncomp;
                for (int k = 0; k < 3; k++) {
                    double v = im->ncomp == 1 || im->comps == LUMX_COMPS_XYZ ? L / (1 + L)
                                                                             : p[k] * s;
                    c[k] = srgb8(v);
                }
                put_px(&cv, x, y, c);
            }
    }
    *rgb = cv.p;
    *ow = W;
    *oh = H;
    return 0;
}

static int png_chunk(lumx_stream *s, const char *type, const uint8_t *data, size_t n)
{
    uint8_t hd[8];
    hd[0] = (uint8_t)(n >> 24);
    hd[1] = (uint8_t)(n >> 16);
    hd[2] = (uint8_t)(n >> 8);
    hd[3] = (uint8_t)n;
    memcpy(hd + 4, type, 4);
    uLong crc = crc32(0L, (const Bytef *)type, 4);
    if (n)
        crc = crc32(crc, data, (uInt)n);
    uint8_t ct[4] = {(uint8_t)(crc >> 24), (uint8_t)(crc >> 16), (uint8_t)(crc >> 8), (uint8_t)crc};
    LUMX_TRY(lumx_stream_write(s, hd, 8));
    if (n)
        LUMX_TRY(lumx_stream_write(s, data, n));
    return lumx_stream_write(s, ct, 4);
}

int lumx_png_write(lumx_stream *s, const lumx_image *im, const lumx_png_opts *po,
                   const lumx_opts *o)
{
    uint8_t *rgb;
    uint32_t w, h;
    LUMX_TRY(lumx_png_render(im, po, &rgb, &w, &h, o));
    size_t rowb = (size_t)w * 3 + 1, raw = rowb * h;
    uint8_t *filt = lumx_malloc(raw);
    uLongf zn = compressBound((uLong)raw);
    uint8_t *z = filt ? lumx_malloc(zn) : NULL;
    int rc = z ? 0 : LUMX_ENOMEM;
    if (rc == 0) {
        for (uint32_t y = 0; y < h; y++) {
            filt[y * rowb] = 0;
            memcpy(filt + y * rowb + 1, rgb + (size_t)y * w * 3, (size_t)w * 3);
        }
        if (compress2(z, &zn, filt, (uLong)raw, 6) != Z_OK)
            rc = lumx_fail(LUMX_ENOMEM, "%s: zlib compression failed", lumx_stream_name(s));
    }
    if (rc == 0) {
        static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        uint8_t ihdr[13] = {(uint8_t)(w >> 24), (uint8_t)(w >> 16), (uint8_t)(w >> 8), (uint8_t)w,
                            (uint8_t)(h >> 24), (uint8_t)(h >> 16), (uint8_t)(h >> 8), (uint8_t)h,
                            8, 2, 0, 0, 0};
        rc = lumx_stream_write(s, sig, 8);
        if (rc == 0)
            rc = png_chunk(s, "IHDR", ihdr, 13);
        if (rc == 0)
            rc = png_chunk(s, "IDAT", z, zn);
        if (rc == 0)
            rc = png_chunk(s, "IEND", NULL, 0);
    }
    free(z);
    free(filt);
    free(rgb);
    return rc;
}
