/* SPDX-License-Identifier: MIT */
/*
 * Radiance pictures out (formats/radiance.md §2.5): the header, the resolution
 * line, RGBE/XYZE encoding as Radiance's setcolr (truncating, §2.2) and
 * run-length scanlines byte-identical to Radiance's fwritecolrs (§2.3).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmt_rad.h"
#include "lumx/lumx_image.h"

#define HDR_MINELEN 17     /* shorter scanlines are written flat */
#define HDR_MAXELEN 0x7fff /* longer ones too (the length must fit 15 bits) */
#define HDR_MINRUN 4

int lumx_rgbe_encode(const float rgb[3], uint8_t out[4])
{
    double r = rgb[0], g = rgb[1], b = rgb[2];
    if (!isfinite(r) || !isfinite(g) || !isfinite(b))
        return lumx_fail(LUMX_ERANGE, "non-finite value %g %g %g cannot be encoded as RGBE", r, g,
                         b);
    double d = r > g ? r : g;
    if (b > d)
        d = b;
    if (d <= 1e-32) {
        out[0] = out[1] = out[2] = out[3] = 0;
        return 0;
    }
    int e;
    double m = frexp(d, &e);
    if (e > 127)
        return lumx_fail(LUMX_ERANGE, "value %g is too large for RGBE (at most 2^127)", d);
    if (e < -127) { /* below the smallest exponent byte: Radiance would wrap */
        out[0] = out[1] = out[2] = out[3] = 0;
        return 0;
    }
    d = m * 256.0 / d;
    out[0] = r > 0 ? (uint8_t)(int)(r * d) : 0;
    out[1] = g > 0 ? (uint8_t)(int)(g * d) : 0;
    out[2] = b > 0 ? (uint8_t)(int)(b * d) : 0;
    out[3] = (uint8_t)(e + 128);
    return 0;
}

void lumx_rgbe_decode(const uint8_t in[4], float rgb[3])
{
    if (in[3] == 0) {
        rgb[0] = rgb[1] = rgb[2] = 0;
        return;
    }
    double f = ldexp(1.0, (int)in[3] - 136);
    for (int k = 0; k < 3; k++)
        rgb[k] = (float)((in[k] + 0.5) * f);
}

size_t lumx_hdr_scanline_bound(uint32_t w)
{
    /* marker, then per plane at worst one count byte per 128 literals */
    return 4 + 4 * (size_t)w + 4 * (((size_t)w + 127) / 128) + 16;
}

size_t lumx_hdr_encode_scanline(const uint8_t *px, uint32_t len, uint8_t *out)
{
    if (len < HDR_MINELEN || len > HDR_MAXELEN) {
        memcpy(out, px, 4 * (size_t)len);
        return 4 * (size_t)len;
    }
    size_t n = 0;
    out[n++] = 2;
    out[n++] = 2;
    out[n++] = (uint8_t)(len >> 8);
    out[n++] = (uint8_t)(len & 0xff);
    /* §2.3: find the next run of >= 4 equal bytes, jumping over short runs;
     * a gap of 2 or 3 equal bytes becomes a short run packet; the rest goes
     * out as literal packets of at most 128 bytes. */
    for (int c = 0; c < 4; c++) {
#define P(i) px[4 * (size_t)(i) + (size_t)c]
        uint32_t j = 0, beg, cnt = 1;
        while (j < len) {
            for (beg = j; beg < len; beg += cnt) {
                for (cnt = 1; cnt < 127 && beg + cnt < len && P(beg + cnt) == P(beg); cnt++)
                    ;
                if (cnt >= HDR_MINRUN)
                    break;
            }
            if (beg - j > 1 && beg - j < HDR_MINRUN) {
                uint32_t k = j + 1;
                while (k < beg && P(k) == P(j))
                    k++;
                if (k == beg) {
                    out[n++] = (uint8_t)(128 + beg - j);
                    out[n++] = P(j);
                    j = beg;
                }
            }
            while (j < beg) {
                uint32_t lit = LUMX_MIN(beg - j, 128u);
                out[n++] = (uint8_t)lit;
                while (lit--)
                    out[n++] = P(j++);
            }
            if (cnt >= HDR_MINRUN) {
                out[n++] = (uint8_t)(128 + cnt);
                out[n++] = P(beg);
                j = beg + cnt;
            } else {
                break; /* beg reached the end without a run */
            }
        }
#undef P
    }
    return n;
}

static int hdr_header(lumx_stream *s, const lumx_image *im, const lumx_image_wopts *wo)
{
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_puts(&b, "#?RADIANCE\n");
    for (size_t i = 0; i < im->meta.n; i++) {
        const lumx_kv *kv = &im->meta.v[i];
        if (strcmp(kv->key, LUMX_KEY_RADIANCE) && strcmp(kv->key, LUMX_KEY_HISTORY))
            continue;
        /* lines we write ourselves are not repeated */
        if (!strncmp(kv->val, "FORMAT=", 7) || !strncmp(kv->val, "VIEW=", 5) ||
            !strncmp(kv->val, "PIXASPECT=", 10) || !strncmp(kv->val, "PRIMARIES=", 10) ||
            !strncmp(kv->val, "EXPOSURE=", 9) || !strncmp(kv->val, "lumx.", 5))
            continue;
        for (const char *p = kv->val; *p; p++)
            lumx_sbuf_putc(&b, *p == '\n' ? ' ' : *p);
        lumx_sbuf_putc(&b, '\n');
    }
    if (im->has_primaries) {
        lumx_sbuf_puts(&b, "PRIMARIES=");
        for (int k = 0; k < 8; k++)
            lumx_sbuf_printf(&b, " %.4f", im->primaries[k]);
        lumx_sbuf_putc(&b, '\n');
    }
    if (im->view && *im->view)
        lumx_sbuf_printf(&b, "VIEW= %s\n", im->view);
    if (im->pixaspect > 0 && im->pixaspect != 1)
        lumx_sbuf_printf(&b, "PIXASPECT=%f\n", im->pixaspect);
    if (wo && wo->exposure > 0 && wo->exposure != 1)
        lumx_sbuf_printf(&b, "EXPOSURE=%e\n", wo->exposure);
    if (im->units != LUMX_UNITS_UNKNOWN)
        lumx_sbuf_printf(&b, "lumx.units=%s\n", lumx_units_name(im->units));
    lumx_sbuf_printf(&b, "FORMAT=%s\n\n", im->comps == LUMX_COMPS_XYZ ? "32-bit_rle_xyze"
                                                                      : "32-bit_rle_rgbe");
    lumx_sbuf_printf(&b, "-Y %8u +X %8u\n", im->height, im->width);
    size_t len;
    char *text = lumx_sbuf_take(&b, &len);
    if (!text)
        return LUMX_ENOMEM;
    int rc = lumx_stream_write(s, text, len);
    free(text);
    return rc;
}

int lumx_hdr_write(lumx_stream *s, const lumx_image *im, const lumx_image_wopts *wo)
{
    if (im->ncomp != 3 && im->ncomp != 1)
        return lumx_fail(LUMX_EDIM, "%s: a picture needs 1 or 3 components, not %u",
                         lumx_stream_name(s), im->ncomp);
    LUMX_TRY(hdr_header(s, im, wo));
    double mul = wo && wo->exposure > 0 ? wo->exposure : 1;
    int flat = wo && wo->flat;
    uint32_t w = im->width;
    uint8_t *px = lumx_malloc_array(w, 4);
    uint8_t *enc = px ? lumx_malloc(lumx_hdr_scanline_bound(w)) : NULL;
    int rc = enc ? 0 : LUMX_ENOMEM;
    for (uint32_t y = 0; y < im->height && rc == 0; y++) {
        const float *row = im->data + (size_t)y * w * im->ncomp;
        for (uint32_t x = 0; x < w && rc == 0; x++) {
            float c[3];
            for (int k = 0; k < 3; k++)
                c[k] = (float)(row[(size_t)x * im->ncomp + (im->ncomp == 3 ? (size_t)k : 0)] * mul);
            rc = lumx_rgbe_encode(c, px + 4 * (size_t)x);
            if (rc < 0)
                rc = lumx_fail_prefix(rc, "%s: pixel %u, scanline %u", lumx_stream_name(s), x, y);
        }
        if (rc == 0) {
            size_t n = flat ? 4 * (size_t)w : lumx_hdr_encode_scanline(px, w, enc);
            rc = lumx_stream_write(s, flat ? px : enc, n);
        }
    }
    free(px);
    free(enc);
    return rc;
}
