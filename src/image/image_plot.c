/* SPDX-License-Identifier: MIT */
/*
 * Drawn previews through cairo: a picture tone-mapped (a global
 * photographic curve with automatic exposure, sRGB encoded) or in false
 * colour with a colour bar, as Radiance's pcond and falsecolor are used;
 * sheets of pictures with a label under each and one shared legend; the
 * day x hour heat map of a year; the plan of a sensor grid.  PNG, SVG or
 * PDF.
 *
 * Each figure is laid out first as a list of items (plot_internal.h) whose
 * boxes come from the font's own text extents, so that the layout can
 * refuse to place a label where it would touch another one (labels that do
 * not fit are left out, never drawn over each other), and the tests can
 * check the same boxes.  Class: global (the whole picture is in memory).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <fontconfig/fontconfig.h>

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_image.h"
#include "lumx/lumx_ops.h"
#include "plot_internal.h"

/* a picture shown smaller than this is zoomed: the legend beside it needs
 * about 12 lines of text */
#define MIN_PICTURE_H 240.0
#define MIN_TILE_H 160.0
#define MAX_ZOOMED_W 1600.0
#define FONT "DejaVu Sans"

static const double ink[3] = {0.1, 0.1, 0.1};

/* ---- values and colours --------------------------------------------------------- */

static double pixel_y(const lumx_image *im, size_t i)
{
    const float *p = im->data + i * im->ncomp;
    if (im->ncomp == 1)
        return p[0];
    if (im->comps == LUMX_COMPS_XYZ)
        return p[1];
    /* Radiance's RGB -> Y weights (formats/radiance.md §10) */
    return LUMX_CIE_RF * p[0] + LUMX_CIE_GF * p[1] + LUMX_CIE_BF * p[2];
}

/* False colour: dark blue, blue, cyan, green, yellow, orange, red, magenta,
 * evenly spaced in t (a palette of our own in the spirit of falsecolor's). */
static void palette(double t, double out[3])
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
    for (int k = 0; k < 3; k++)
        out[k] = stops[i][k] + f * (stops[i + 1][k] - stops[i][k]);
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

static double mantissa(double v)
{
    return v / pow(10, floor(log10(v)));
}

static int near(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fabs(b);
}

/* A round number >= x: 1, 2 or 5 times a power of ten. */
static double nice_ceil(double x)
{
    if (!(x > 0) || !isfinite(x))
        return 1;
    double p = pow(10, floor(log10(x)));
    static const double m[] = {1, 2, 5, 10};
    for (int k = 0; k < 4; k++)
        if (m[k] * p >= x * (1 - 1e-9))
            return m[k] * p;
    return 10 * p;
}

/* v rounded to 12 significant digits: edges computed as top * i / n print
 * as the round numbers they are */
static double tidy(double v)
{
    if (v == 0 || !isfinite(v))
        return v;
    double p = pow(10, 11 - floor(log10(fabs(v))));
    return round(v * p) / p;
}

void plot_format_values(const double *v, size_t n, int sig2, char (*out)[24])
{
    double amax = 0, amin = HUGE_VAL;
    for (size_t i = 0; i < n; i++) {
        double a = fabs(v[i]);
        if (a > amax)
            amax = a;
        if (a > 0 && a < amin)
            amin = a;
    }
    if (amax >= 1e6 || amin < 1e-3) {
        /* one exponent form for all, with the digits the values need */
        int d = sig2 ? 1 : 0;
        for (; !sig2 && d < 3; d++) {
            int ok = 1;
            for (size_t i = 0; i < n && ok; i++) {
                char b[32];
                snprintf(b, sizeof b, "%.*e", d, v[i]);
                ok = fabs(strtod(b, NULL) - v[i]) <= 1e-9 * fabs(v[i]);
            }
            if (ok)
                break;
        }
        for (size_t i = 0; i < n; i++) {
            if (v[i] == 0) {
                snprintf(out[i], 24, "0");
                continue;
            }
            char b[32];
            snprintf(b, sizeof b, "%.*e", d, v[i]);
            /* 1.5e+06 -> 1.5e6 */
            char *e = strchr(b, 'e');
            int x = atoi(e + 1);
            snprintf(e, sizeof b - (size_t)(e - b), "e%d", x);
            snprintf(out[i], 24, "%.23s", b);
        }
        return;
    }
    int d;
    if (sig2) {
        d = amin == HUGE_VAL ? 0 : 1 - (int)floor(log10(amin));
        if (d < 0)
            d = 0;
    } else {
        for (d = 0; d < 4; d++) {
            int ok = 1;
            double p = pow(10, d);
            for (size_t i = 0; i < n && ok; i++)
                ok = fabs(round(v[i] * p) - v[i] * p) <= 1e-6 * p * (fabs(v[i]) > 1 ? fabs(v[i]) : 1);
            if (ok)
                break;
        }
    }
    for (size_t i = 0; i < n; i++)
        snprintf(out[i], 24, "%.*f", d, v[i]);
}

int plot_scale_make(plot_scale *sc, double top, int decades, int steps)
{
    memset(sc, 0, sizeof *sc);
    if (!(top > 0) || !isfinite(top))
        return lumx_fail(LUMX_EARG, "scale %g: the top of a scale is a positive number", top);
    if (steps > PLOT_MAX_BANDS)
        steps = PLOT_MAX_BANDS;
    int round125 = 0;
    if (decades <= 0) {
        int n = steps;
        if (n <= 0) {
            /* a band width of 1, 2, 2.5 or 5 times a power of ten */
            static const int tryn[] = {10, 8, 5, 4, 6, 12};
            n = 8;
            for (size_t k = 0; k < sizeof tryn / sizeof *tryn; k++) {
                double m = mantissa(top / tryn[k]);
                if (near(m, 1) || near(m, 2) || near(m, 2.5) || near(m, 5) || near(m, 10)) {
                    n = tryn[k];
                    break;
                }
            }
        }
        sc->n = n;
        for (int i = 0; i <= n; i++)
            sc->edge[i] = tidy(top * i / n);
    } else {
        sc->log = 1;
        double m = mantissa(top), bottom = top * pow(10, -decades);
        int pos = near(m, 1) ? 0 : near(m, 2) ? 1 : near(m, 5) ? 2 : -1;
        if (steps <= 0 && pos >= 0 && 3 * decades <= PLOT_MAX_BANDS) {
            /* 1, 2, 5, 10, ...: round edges, bands of unequal width */
            round125 = 1;
            sc->n = 3 * decades;
            double v = tidy(bottom);
            for (int i = 0; i <= sc->n; i++) {
                sc->edge[i] = v;
                v = tidy(v * (pos == 1 ? 2.5 : 2));
                pos = (pos + 1) % 3;
            }
        } else {
            sc->n = steps > 0 ? steps : (4 * decades <= PLOT_MAX_BANDS ? 4 * decades : PLOT_MAX_BANDS);
            for (int i = 0; i <= sc->n; i++)
                sc->edge[i] = tidy(bottom * pow(10, (double)decades * i / sc->n));
        }
        sc->edge[sc->n] = top;
    }
    plot_format_values(sc->edge, (size_t)sc->n + 1, sc->log && !round125, sc->text);
    return 0;
}

int plot_scale_band(const plot_scale *sc, double v)
{
    if (isnan(v))
        return -1;
    if (v > sc->edge[sc->n])
        return sc->n;
    /* the last edge not above v; below the bottom is the first band */
    int lo = 0, hi = sc->n - 1;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (sc->edge[mid] <= v)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

void plot_scale_colour(const plot_scale *sc, int band, double rgb[3])
{
    if (band < 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.78;
    } else if (band >= sc->n) {
        rgb[0] = rgb[1] = rgb[2] = 1; /* over: white, as a saturated picture */
    } else {
        palette((band + 0.5) / sc->n, rgb);
    }
}

/* Where an edge lies on the bar: 0 at the bottom, 1 at the top. */
static double scale_frac(const plot_scale *sc, double v)
{
    double a = sc->edge[0], b = sc->edge[sc->n];
    if (sc->log)
        return (log10(v) - log10(a)) / (log10(b) - log10(a));
    return (v - a) / (b - a);
}

static uint32_t rgb24(const double c[3])
{
    uint32_t r = (uint32_t)lrint(c[0] * 255), g = (uint32_t)lrint(c[1] * 255),
             b = (uint32_t)lrint(c[2] * 255);
    return r << 16 | g << 8 | b;
}

/* ---- figures -------------------------------------------------------------------- */

static void set_font(cairo_t *cr, double size)
{
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
    /* the same advance widths on every surface: the layout measured them */
    cairo_font_options_t *fo = cairo_font_options_create();
    cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
    cairo_set_font_options(cr, fo);
    cairo_font_options_destroy(fo);
}

int plot_fig_init(plot_fig *f)
{
    memset(f, 0, sizeof *f);
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
    f->measure = cairo_create(s);
    cairo_surface_destroy(s);
    if (cairo_status(f->measure) != CAIRO_STATUS_SUCCESS) {
        cairo_destroy(f->measure);
        f->measure = NULL;
        return LUMX_ENOMEM;
    }
    return 0;
}

void plot_fig_free(plot_fig *f)
{
    if (f->measure)
        cairo_destroy(f->measure);
    if (f->pic)
        cairo_surface_destroy(f->pic);
    free(f->it);
    memset(f, 0, sizeof *f);
}

static plot_item *fig_add(plot_fig *f, plot_kind kind, plot_role role)
{
    if (f->n == f->cap) {
        size_t cap = f->cap ? 2 * f->cap : 64;
        plot_item *it = lumx_realloc(f->it, cap * sizeof *it);
        if (!it) {
            if (!f->rc)
                f->rc = LUMX_ENOMEM;
            memset(&f->spare, 0, sizeof f->spare);
            return &f->spare;
        }
        f->it = it;
        f->cap = cap;
    }
    plot_item *p = &f->it[f->n++];
    memset(p, 0, sizeof *p);
    p->kind = kind;
    p->role = role;
    return p;
}

static int boxes_touch(const plot_box *a, const plot_box *b, double margin)
{
    return a->x < b->x + b->w + margin && b->x < a->x + a->w + margin &&
           a->y < b->y + b->h + margin && b->y < a->y + a->h + margin;
}

/* Copy UTF-8 text into dst (size n), whole characters only: a byte that
 * is not part of a valid sequence becomes '?' (cairo refuses invalid UTF-8
 * and would leave the whole figure in error). */
static void utf8_copy(char *dst, size_t n, const char *src)
{
    size_t o = 0;
    const unsigned char *p = (const unsigned char *)src;
    while (*p) {
        size_t len = *p < 0x80 ? 1 : (*p & 0xe0) == 0xc0 ? 2 : (*p & 0xf0) == 0xe0 ? 3
                                 : (*p & 0xf8) == 0xf0 ? 4 : 0;
        for (size_t k = 1; k < len; k++)
            if ((p[k] & 0xc0) != 0x80)
                len = 0;
        if ((len == 2 && *p < 0xc2) || (len == 3 && *p == 0xe0 && p[1] < 0xa0) ||
            (len == 3 && *p == 0xed && p[1] >= 0xa0) || (len == 4 && *p == 0xf0 && p[1] < 0x90) ||
            (len == 4 && *p > 0xf4) || (len == 4 && *p == 0xf4 && p[1] >= 0x90))
            len = 0; /* overlong, surrogate or beyond U+10FFFF */
        size_t w = len ? len : 1;
        if (o + w >= n)
            break;
        if (len)
            memcpy(dst + o, p, len);
        else
            dst[o] = '?';
        o += w;
        p += len ? len : 1;
    }
    dst[o] = 0;
}

/* Text measured, not yet placed: x by hx (0 left end of the ink, 0.5 its
 * centre, 1 its right end), yc the middle of a digit's height so that labels
 * on a line share a baseline. */
static plot_item text_at(plot_fig *f, plot_role role, const char *s, double size, double x,
                         double hx, double yc)
{
    plot_item t;
    memset(&t, 0, sizeof t);
    t.kind = PLOT_TEXT;
    t.role = role;
    utf8_copy(t.text, sizeof t.text, s);
    t.size = size;
    memcpy(t.fill, ink, sizeof ink);
    cairo_text_extents_t e, z;
    set_font(f->measure, size);
    cairo_text_extents(f->measure, t.text, &e);
    cairo_text_extents(f->measure, "0", &z);
    t.ox = x - e.x_bearing - hx * e.width;
    t.oy = yc - (z.y_bearing + z.height / 2);
    t.box = (plot_box){t.ox + e.x_bearing, t.oy + e.y_bearing, e.width, e.height};
    return t;
}

static double text_width(plot_fig *f, const char *s, double size)
{
    cairo_text_extents_t e;
    char b[sizeof ((plot_item *)0)->text];
    utf8_copy(b, sizeof b, s);
    set_font(f->measure, size);
    cairo_text_extents(f->measure, b, &e);
    return e.width;
}

/* Whether t stays clear of every text and picture already placed. */
static int text_fits(const plot_fig *f, const plot_item *t, double margin)
{
    for (size_t i = 0; i < f->n; i++) {
        const plot_item *p = &f->it[i];
        if ((p->kind == PLOT_TEXT || p->kind == PLOT_IMAGE || p->kind == PLOT_CAP ||
             p->role == PLOT_ROLE_BAND) &&
            boxes_touch(&t->box, &p->box, p->kind == PLOT_TEXT ? margin : 0))
            return 0;
    }
    return 1;
}

static void fig_push(plot_fig *f, const plot_item *t)
{
    plot_item *p = fig_add(f, t->kind, t->role);
    *p = *t;
}

static void fig_text(plot_fig *f, plot_role role, const char *s, double size, double x, double hx,
                     double yc)
{
    plot_item t = text_at(f, role, s, size, x, hx, yc);
    fig_push(f, &t);
}

static void fig_line(plot_fig *f, double x0, double y0, double x1, double y1, double w)
{
    plot_item *p = fig_add(f, PLOT_LINE, PLOT_ROLE_NONE);
    p->box = (plot_box){x0, y0, x1 - x0, y1 - y0};
    p->stroked = 1;
    memcpy(p->stroke, ink, sizeof ink);
    p->line = w;
}

static plot_item *fig_rect(plot_fig *f, plot_role role, plot_box b, const double *fill,
                           const double *stroke, double w)
{
    plot_item *p = fig_add(f, PLOT_RECT, role);
    p->box = b;
    if (fill) {
        p->filled = 1;
        memcpy(p->fill, fill, sizeof p->fill);
    }
    if (stroke) {
        p->stroked = 1;
        memcpy(p->stroke, stroke, sizeof p->stroke);
        p->line = w;
    }
    return p;
}

/* A colour bar: the units at ytop, the over cap, the bands down to ybot,
 * band edges labelled from the top down as long as each label keeps clear of
 * the last.  Returns the width it takes from x. */
static double fig_bar(plot_fig *f, const plot_scale *sc, const char *units, int over, double x,
                      double ytop, double ybot, double fs)
{
    double bw = 1.2 * fs, tick = 0.3 * fs, wmax = 0;
    if (units && *units) {
        plot_item u = text_at(f, PLOT_ROLE_UNITS, units, fs, x, 0, ytop + 0.6 * fs);
        fig_push(f, &u);
        wmax = u.box.w;
    }
    double capy = ytop + 1.6 * fs, caph = over ? 2 * fs : 0, by = capy + caph, bh = ybot - by;
    if (over) {
        plot_item *cap = fig_add(f, PLOT_CAP, PLOT_ROLE_NONE);
        cap->box = (plot_box){x, capy, bw, caph};
        plot_scale_colour(sc, sc->n, cap->fill);
        cap->filled = cap->stroked = 1;
        memcpy(cap->stroke, ink, sizeof ink);
        cap->line = 1;
    }
    for (int i = 0; i < sc->n; i++) {
        double y1 = by + bh * (1 - scale_frac(sc, sc->edge[i + 1]));
        double y0 = by + bh * (1 - scale_frac(sc, sc->edge[i]));
        double c[3];
        plot_scale_colour(sc, i, c);
        plot_item *b = fig_rect(f, PLOT_ROLE_BAND, (plot_box){x, y1, bw, y0 - y1}, c, NULL, 0);
        b->value = i;
    }
    fig_rect(f, PLOT_ROLE_NONE, (plot_box){x, by, bw, bh}, NULL, ink, 1);
    double lx = x + bw + tick + 0.25 * fs;
    for (int i = sc->n; i >= 0; i--) {
        double y = by + bh * (1 - scale_frac(sc, sc->edge[i]));
        plot_item t = text_at(f, PLOT_ROLE_BARLABEL, sc->text[i], fs, lx, 0, y);
        t.value = sc->edge[i];
        if (!text_fits(f, &t, 0.3 * fs))
            continue;
        fig_push(f, &t);
        fig_line(f, x + bw, y, x + bw + tick, y, 1);
        if (t.box.x + t.box.w - x > wmax)
            wmax = t.box.x + t.box.w - x;
    }
    plot_item o = text_at(f, PLOT_ROLE_OVER, "over", 0.85 * fs, lx, 0, capy + 0.4 * caph);
    if (over && text_fits(f, &o, 0.3 * fs)) {
        fig_push(f, &o);
        if (o.box.x + o.box.w - x > wmax)
            wmax = o.box.x + o.box.w - x;
    }
    return wmax;
}

/* W, widened if need be so that the title keeps the margin m at its right. */
static double fit_title(const plot_fig *f, double W, double m)
{
    for (size_t k = 0; k < f->n; k++)
        if (f->it[k].role == PLOT_ROLE_TITLE && f->it[k].box.x + f->it[k].box.w + m > W)
            W = f->it[k].box.x + f->it[k].box.w + m;
    return W;
}

/* ---- pictures ------------------------------------------------------------------- */

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return x < y ? -1 : x > y;
}

typedef struct panel_geom {
    size_t n;
    uint32_t across, w, h, gap;
} panel_geom;

static int in_panel(const panel_geom *g, uint32_t x, uint32_t y)
{
    uint32_t c = x / (g->w + g->gap), r = y / (g->h + g->gap);
    return x % (g->w + g->gap) < g->w && y % (g->h + g->gap) < g->h &&
           (size_t)r * g->across + c < g->n;
}

static double display_mult(const lumx_image *im, const lumx_png_opts *po)
{
    return po->multiplier > 0 ? po->multiplier
           : (im->units == LUMX_UNITS_RADIANCE || im->units == LUMX_UNITS_IRRADIANCE)
               ? LUMX_WHTEFFICACY
               : 1;
}

/* The picture's pixels as cairo draws them: false colour or tone-mapped. */
static int picture_surface(plot_fig *f, const lumx_image *im, const lumx_png_opts *po,
                           const panel_geom *g, plot_scale *sc, const lumx_opts *o)
{
    size_t np = (size_t)im->width * im->height;
    double mult = display_mult(im, po);
    LUMX_TRY(lumx_budget_check((uint64_t)np * 8, o, "preview", "the preview's picture"));
    if (po->falsecolor) {
        double top = po->scale;
        if (!(top > 0)) {
            /* automatic: a round value above the 99th percentile of the pictures */
            float *tmp = lumx_malloc_array(np ? np : 1, sizeof *tmp);
            if (!tmp)
                return LUMX_ENOMEM;
            size_t k = 0;
            for (uint32_t y = 0; y < im->height; y++)
                for (uint32_t x = 0; x < im->width; x++)
                    if (in_panel(g, x, y)) {
                        double v = pixel_y(im, (size_t)y * im->width + x) * mult;
                        if (isfinite(v))
                            tmp[k++] = (float)v;
                    }
            qsort(tmp, k, sizeof *tmp, cmp_float);
            top = nice_ceil(k ? tmp[(size_t)((double)(k - 1) * 0.99)] : 1);
            free(tmp);
        }
        LUMX_TRY(plot_scale_make(sc, top, po->decades, po->ndiv));
    }
    f->pic = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)im->width, (int)im->height);
    if (cairo_surface_status(f->pic) != CAIRO_STATUS_SUCCESS)
        return LUMX_ENOMEM;
    cairo_surface_flush(f->pic);
    uint8_t *data = cairo_image_surface_get_data(f->pic);
    int stride = cairo_image_surface_get_stride(f->pic);
    double expo = po->exposure;
    if (!po->falsecolor && !(expo > 0)) {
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
    for (uint32_t y = 0; y < im->height; y++) {
        uint32_t *row = (uint32_t *)(void *)(data + (size_t)y * (size_t)stride);
        for (uint32_t x = 0; x < im->width; x++) {
            size_t i = (size_t)y * im->width + x;
            if (po->falsecolor) {
                double c[3];
                plot_scale_colour(sc, plot_scale_band(sc, pixel_y(im, i) * mult), c);
                row[x] = rgb24(c);
                continue;
            }
            double L = pixel_y(im, i) * expo;
            double s = L > 0 ? (1 / (1 + L)) * expo : 0;
            const float *p = im->data + i * im->ncomp;
            uint8_t c[3];
            for (int k = 0; k < 3; k++)
                c[k] = srgb8(im->ncomp == 1 || im->comps == LUMX_COMPS_XYZ ? L / (1 + L)
                                                                           : p[k] * s);
            row[x] = (uint32_t)c[0] << 16 | (uint32_t)c[1] << 8 | c[2];
        }
    }
    cairo_surface_mark_dirty(f->pic);
    return 0;
}

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* A label under a picture, made smaller (down to 8 px) and then cut short
 * until it is no wider than w. */
static plot_item panel_label(plot_fig *f, const char *s, double fs, double xc, double yc,
                             double w)
{
    double size = fs;
    while (size > 8 && text_width(f, s, size) > w)
        size -= 0.5;
    char buf[sizeof ((plot_item *)0)->text];
    utf8_copy(buf, sizeof buf - 3, s); /* room for the ellipsis */
    size_t len = strlen(buf);
    if (len < strlen(s))
        memcpy(buf + len, "\xe2\x80\xa6", 4); /* cut to fit the buffer */
    while (len > 1 && text_width(f, buf, size) > w) {
        /* cut at a character boundary, with an ellipsis */
        len--;
        while (len > 1 && ((unsigned char)buf[len] & 0xc0) == 0x80)
            len--;
        memcpy(buf + len, "\xe2\x80\xa6", 4);
    }
    return text_at(f, PLOT_ROLE_PANEL, buf, size, xc, 0.5, yc);
}

static const char *units_label(const lumx_image *im, const lumx_png_opts *po)
{
    if (po->label)
        return !strcmp(po->label, "cd/m2") ? "cd/m\xc2\xb2" : po->label;
    switch (im->units) {
    case LUMX_UNITS_ILLUMINANCE:
    case LUMX_UNITS_IRRADIANCE: return "lux";
    case LUMX_UNITS_LUMINANCE:
    case LUMX_UNITS_RADIANCE: return "cd/m\xc2\xb2";
    default: return "";
    }
}

int plot_picture_fig(plot_fig *f, const lumx_image *im, const lumx_png_opts *po, plot_scale *sc,
                     const lumx_opts *o)
{
    memset(sc, 0, sizeof *sc);
    panel_geom g = {1, 1, im->width, im->height, 0};
    const char *const *labels = NULL;
    if (po->panels) {
        const lumx_png_panels *p = po->panels;
        uint64_t down = p->across ? (p->n + p->across - 1) / p->across : 0;
        if (!p->n || !p->across || !p->w || !p->h || p->across > p->n ||
            (uint64_t)p->across * (p->w + p->gap) - p->gap > im->width ||
            down * (p->h + p->gap) - p->gap > im->height)
            return lumx_fail(LUMX_EARG, "preview: %zu panels of %u x %u, %u across, do not fit "
                                        "a %u x %u picture",
                             p->n, p->w, p->h, p->across, im->width, im->height);
        g = (panel_geom){p->n, p->across, p->w, p->h, p->gap};
        labels = p->labels;
    }
    LUMX_TRY(picture_surface(f, im, po, &g, sc, o));
    int legend = po->falsecolor && po->legend >= 0;
    if (!legend && !labels && !(po->title && *po->title)) {
        /* the picture alone, pixel for pixel */
        f->W = im->width;
        f->H = im->height;
        plot_item *p = fig_add(f, PLOT_IMAGE, PLOT_ROLE_PICTURE);
        p->box = (plot_box){0, 0, im->width, im->height};
        p->zx = p->zy = 1;
        return f->rc;
    }
    uint32_t down = (uint32_t)((g.n + g.across - 1) / g.across);
    double want = po->panels ? MIN_TILE_H : MIN_PICTURE_H;
    double z = g.h < want ? ceil(want / g.h) : 1;
    if (z * g.w * g.across > MAX_ZOOMED_W)
        z = floor(MAX_ZOOMED_W / ((double)g.w * g.across));
    if (z < 1)
        z = 1;
    double pw = g.w * z, ph = g.h * z;
    double fs = round(clampd(ph * down / 20, 12, 20));
    double m = fs, pad = labels ? 0.8 * fs : 0.5 * fs, lh = labels ? 1.6 * fs : 0;
    double top = m;
    if (po->title && *po->title) {
        fig_text(f, PLOT_ROLE_TITLE, po->title, fs, m, 0, m + 0.6 * fs);
        top = round(m + 2 * fs);
    }
    double right = m;
    for (size_t i = 0; i < g.n; i++) {
        uint32_t c = (uint32_t)(i % g.across), r = (uint32_t)(i / g.across);
        double x = round(m + c * (pw + pad)), y = round(top + r * (ph + lh + pad));
        plot_item *p = fig_add(f, PLOT_IMAGE, PLOT_ROLE_PICTURE);
        p->box = (plot_box){x, y, pw, ph};
        p->zx = p->zy = z;
        p->sx = (double)c * (g.w + g.gap);
        p->sy = (double)r * (g.h + g.gap);
        p->value = (double)i;
        if (x + pw > right)
            right = x + pw;
    }
    if (labels)
        for (size_t i = 0; i < g.n; i++) {
            const plot_item *p = NULL;
            for (size_t k = 0; k < f->n && !p; k++)
                if (f->it[k].kind == PLOT_IMAGE && f->it[k].value == (double)i)
                    p = &f->it[k];
            if (!p || !labels[i])
                continue;
            plot_item t = panel_label(f, labels[i], 0.9 * fs, p->box.x + pw / 2,
                                      p->box.y + ph + 0.8 * fs, pw + 0.6 * pad);
            if (text_fits(f, &t, 0.2 * fs))
                fig_push(f, &t);
        }
    double bottom = top + down * (ph + lh) + (down - 1) * pad;
    double W = right + m, H = bottom + m;
    if (legend) {
        double ytop = top, ybot = bottom - lh; /* beside the whole sheet */
        if (ybot - ytop < 13 * fs)
            ybot = ytop + 13 * fs;
        double bx = right + 1.2 * fs;
        double bw = fig_bar(f, sc, units_label(im, po), 1, bx, ytop, ybot, fs);
        W = bx + bw + m;
        if (ybot + m > H)
            H = ybot + m;
    }
    f->W = ceil(fit_title(f, W, m));
    f->H = ceil(H);
    return f->rc;
}

/* ---- the heat map --------------------------------------------------------------- */

static const char *const month_name[12] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                           "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* A round value above the 99th percentile of the finite values; 0 when
 * out of memory. */
static double auto_top(const double *v, size_t n)
{
    double *tmp = lumx_malloc_array(n ? n : 1, sizeof *tmp);
    if (!tmp)
        return 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i]))
            tmp[k++] = v[i];
    qsort(tmp, k, sizeof *tmp, cmp_double);
    double top = k ? tmp[(size_t)((double)(k - 1) * 0.99)] : 0;
    free(tmp);
    return nice_ceil(top);
}

static int cells_surface(plot_fig *f, const double *cell, uint32_t days, uint32_t per_day,
                         const plot_scale *sc)
{
    f->pic = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)days, (int)per_day);
    if (cairo_surface_status(f->pic) != CAIRO_STATUS_SUCCESS)
        return LUMX_ENOMEM;
    cairo_surface_flush(f->pic);
    uint8_t *data = cairo_image_surface_get_data(f->pic);
    int stride = cairo_image_surface_get_stride(f->pic);
    for (uint32_t k = 0; k < per_day; k++) {
        /* midnight at the bottom: the hours go up as a plot's y does */
        uint32_t *row = (uint32_t *)(void *)(data + (size_t)(per_day - 1 - k) * (size_t)stride);
        for (uint32_t d = 0; d < days; d++) {
            double c[3];
            plot_scale_colour(sc, plot_scale_band(sc, cell[(size_t)k * days + d]), c);
            row[d] = rgb24(c);
        }
    }
    cairo_surface_mark_dirty(f->pic);
    return 0;
}

int plot_heatmap_fig(plot_fig *f, const double *cell, uint32_t days, uint32_t per_day, int year,
                     const lumx_png_opts *po, plot_scale *sc, const lumx_opts *o)
{
    if (!days || !per_day || days > 366 || per_day > 1440)
        return lumx_fail(LUMX_EARG, "heat map of %u days x %u steps", days, per_day);
    LUMX_TRY(lumx_budget_check((uint64_t)days * per_day * 12, o, "heat map", "the heat map"));
    double top = po->scale > 0 ? po->scale : auto_top(cell, (size_t)days * per_day);
    if (!(top > 0))
        return LUMX_ENOMEM;
    LUMX_TRY(plot_scale_make(sc, top, po->decades, po->ndiv));
    LUMX_TRY(cells_surface(f, cell, days, per_day, sc));
    double fs = 13, m = fs;
    double zx = 2, zy = ceil(MIN_PICTURE_H / per_day);
    double pw = days * zx, ph = per_day * zy;
    fig_text(f, PLOT_ROLE_TITLE, po->title && *po->title ? po->title : "by day and hour", fs, m,
             0, m + 0.6 * fs);
    double lw = text_width(f, "24:00", fs);
    double x0 = round(m + lw + 0.6 * fs), y0 = round(m + 2.2 * fs);
    plot_item *p = fig_add(f, PLOT_IMAGE, PLOT_ROLE_PICTURE);
    p->box = (plot_box){x0, y0, pw, ph};
    p->zx = zx;
    p->zy = zy;
    /* the frame on the pixels around the cells, not on the cells */
    fig_rect(f, PLOT_ROLE_NONE, (plot_box){x0 - 0.5, y0 - 0.5, pw + 1, ph + 1}, NULL, ink, 1);
    for (int h = 0; h <= 24; h += 6) {
        double y = y0 + ph * (1 - h / 24.0);
        char b[16];
        snprintf(b, sizeof b, "%d:00", h);
        fig_line(f, x0 - 0.3 * fs, y, x0, y, 1);
        plot_item t = text_at(f, PLOT_ROLE_AXIS, b, fs, x0 - 0.45 * fs, 1, y);
        if (text_fits(f, &t, 0.2 * fs))
            fig_push(f, &t);
    }
    for (int mo = 1; mo <= 12; mo++) {
        double d0 = lumx_time_of(year, mo, 1, 0) / 1440,
               d1 = mo < 12 ? lumx_time_of(year, mo + 1, 1, 0) / 1440 : (lumx_is_leap(year) ? 366 : 365);
        if (d0 >= days)
            break;
        if (d1 > days)
            d1 = days;
        double xa = x0 + d0 * zx, xb = x0 + d1 * zx;
        fig_line(f, xa, y0 + ph, xa, y0 + ph + 0.35 * fs, 1);
        plot_item t = text_at(f, PLOT_ROLE_AXIS, month_name[mo - 1], fs, (xa + xb) / 2, 0.5,
                              y0 + ph + 1.2 * fs);
        if (text_fits(f, &t, 0.2 * fs))
            fig_push(f, &t);
    }
    double bx = x0 + pw + 1.5 * fs;
    double bw = fig_bar(f, sc, po->label ? po->label : "lux", 1, bx, y0 - 0.3 * fs, y0 + ph, fs);
    f->W = ceil(fit_title(f, bx + bw + m, m));
    f->H = ceil(y0 + ph + 1.2 * fs + fs + m);
    return f->rc;
}

/* ---- the plan of sensors -------------------------------------------------------- */

/* A round tick step giving about `want` ticks over span. */
static double tick_step(double span, double want)
{
    double raw = span / want, p = pow(10, floor(log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

int plot_plan_fig(plot_fig *f, const double *xy, const double *value, size_t n,
                  const lumx_png_opts *po, plot_scale *sc)
{
    if (!n)
        return lumx_fail(LUMX_EARG, "plan: no sensors");
    /* a few values: the scale holds them all */
    double vmax = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(value[i]) && value[i] > vmax)
            vmax = value[i];
    double top = po->scale > 0 ? po->scale : nice_ceil(vmax);
    LUMX_TRY(plot_scale_make(sc, top, po->decades, po->ndiv));
    /* the grid's spacing: the median distance to the nearest other sensor
     * (of the first 2000, enough to know a grid's spacing) */
    size_t ns = n < 2000 ? n : 2000;
    double *nn = lumx_malloc_array(ns, sizeof *nn);
    if (!nn)
        return LUMX_ENOMEM;
    size_t k = 0;
    for (size_t i = 0; i < ns; i++) {
        double best = HUGE_VAL;
        for (size_t j = 0; j < n; j++) {
            double dx = xy[2 * j] - xy[2 * i], dy = xy[2 * j + 1] - xy[2 * i + 1];
            double d = sqrt(dx * dx + dy * dy);
            if (j != i && d > 0 && d < best)
                best = d;
        }
        if (isfinite(best))
            nn[k++] = best;
    }
    qsort(nn, k, sizeof *nn, cmp_double);
    double cs = k ? nn[k / 2] : 1;
    free(nn);
    double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(xy[2 * i]) || !isfinite(xy[2 * i + 1]))
            return lumx_fail(LUMX_ERANGE, "plan: sensor %zu has no finite position", i);
        x0 = fmin(x0, xy[2 * i] - cs / 2);
        x1 = fmax(x1, xy[2 * i] + cs / 2);
        y0 = fmin(y0, xy[2 * i + 1] - cs / 2);
        y1 = fmax(y1, xy[2 * i + 1] + cs / 2);
    }
    double span = fmax(x1 - x0, y1 - y0);
    /* about 480 pixels for the longer side, cells of 30 pixels at least,
     * 1600 at most */
    double k_px = fmax(480 / span, 30 / cs);
    if (k_px * span > MAX_ZOOMED_W)
        k_px = MAX_ZOOMED_W / span;
    double fs = 13, m = fs;
    fig_text(f, PLOT_ROLE_TITLE, po->title && *po->title ? po->title : "sensors", fs, m, 0,
             m + 0.6 * fs);
    char yl[2][24];
    double ylv[2] = {y0, y1};
    plot_format_values(ylv, 2, 1, yl);
    double lw = fmax(text_width(f, yl[0], fs), text_width(f, yl[1], fs)) + text_width(f, "-0", fs);
    double px0 = round(m + lw + 0.8 * fs), py0 = round(m + 2.2 * fs);
    double pw = (x1 - x0) * k_px, ph = (y1 - y0) * k_px;
    fig_rect(f, PLOT_ROLE_NONE, (plot_box){px0, py0, pw, ph}, (const double[3]){0.93, 0.93, 0.93},
             ink, 1);
    double c_px = cs * k_px * 0.92;
    /* cells first, their values after: a value goes where it fits */
    for (size_t i = 0; i < n; i++) {
        double cx = px0 + (xy[2 * i] - x0) * k_px, cy = py0 + (y1 - xy[2 * i + 1]) * k_px;
        double c[3];
        plot_scale_colour(sc, plot_scale_band(sc, value[i]), c);
        plot_item *r = fig_rect(f, PLOT_ROLE_CELL, (plot_box){cx - c_px / 2, cy - c_px / 2, c_px, c_px},
                                c, NULL, 0);
        r->value = value[i];
    }
    double vs = fmin(fs, c_px * 0.4);
    size_t ncells = f->n;
    char (*vt)[24] = lumx_malloc_array(n, sizeof *vt);
    if (!vt)
        return LUMX_ENOMEM;
    int sig2 = 0;
    for (size_t i = 0; i < n && !sig2; i++)
        sig2 = fabs(value[i] - round(value[i])) > 1e-9;
    if (sig2) {
        /* print values to the scale's resolution, not to 16 digits */
        double *rv = lumx_malloc_array(n, sizeof *rv);
        if (!rv) {
            free(vt);
            return LUMX_ENOMEM;
        }
        double q = tick_step(top, 1000);
        for (size_t i = 0; i < n; i++)
            rv[i] = round(value[i] / q) * q;
        plot_format_values(rv, n, 0, vt);
        free(rv);
    } else {
        plot_format_values(value, n, 0, vt);
    }
    for (size_t i = 0; i < n && vs >= 7; i++) {
        const plot_item *cell = &f->it[ncells - n + i];
        plot_item t = text_at(f, PLOT_ROLE_VALUE, vt[i], vs, cell->box.x + cell->box.w / 2, 0.5,
                              cell->box.y + cell->box.h / 2);
        double c[3];
        plot_scale_colour(sc, plot_scale_band(sc, value[i]), c);
        /* dark text on light cells, white on dark ones */
        double lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        if (lum < 0.45)
            t.fill[0] = t.fill[1] = t.fill[2] = 1;
        if (t.box.w <= cell->box.w * 0.92 && t.box.h <= cell->box.h * 0.8 && text_fits(f, &t, 1))
            fig_push(f, &t);
    }
    free(vt);
    /* axes in the positions' units: ticks some 4 labels' widths apart,
     * printed in one format per axis */
    for (int axis = 0; axis < 2; axis++) {
        double lo = axis ? y0 : x0, hi = axis ? y1 : x1, len = axis ? ph : pw;
        double st = tick_step(hi - lo, fmax(1, len / (4 * fs)));
        double tv[64];
        char tt[64][24];
        size_t nt = 0;
        for (double v = ceil(lo / st) * st; v <= hi + 1e-9 * st && nt < 64; v += st)
            tv[nt++] = tidy(round(v / st) * st);
        plot_format_values(tv, nt, 0, tt);
        for (size_t q = 0; q < nt; q++) {
            plot_item t;
            if (axis) {
                double y = py0 + (y1 - tv[q]) * k_px;
                fig_line(f, px0 - 0.35 * fs, y, px0, y, 1);
                t = text_at(f, PLOT_ROLE_AXIS, tt[q], fs, px0 - 0.5 * fs, 1, y);
            } else {
                double x = px0 + (tv[q] - x0) * k_px;
                fig_line(f, x, py0 + ph, x, py0 + ph + 0.35 * fs, 1);
                t = text_at(f, PLOT_ROLE_AXIS, tt[q], fs, x, 0.5, py0 + ph + 1.2 * fs);
            }
            if (text_fits(f, &t, 0.3 * fs))
                fig_push(f, &t);
        }
    }
    double bx = px0 + pw + 1.5 * fs, ybot = py0 + ph;
    if (ybot - py0 < 13 * fs)
        ybot = py0 + 13 * fs;
    /* the over cap only where a value is over (a percentage never is) */
    int over = 0;
    for (size_t i = 0; i < n; i++)
        over |= value[i] > sc->edge[sc->n];
    double bw = fig_bar(f, sc, po->label ? po->label : "", over, bx, py0 - 0.3 * fs, ybot, fs);
    f->W = ceil(fit_title(f, bx + bw + m, m));
    f->H = ceil(fmax(py0 + ph + 1.2 * fs + fs, ybot) + m);
    return f->rc;
}

/* ---- rendering ------------------------------------------------------------------ */

static void fig_draw(const plot_fig *f, cairo_t *cr)
{
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    for (size_t i = 0; i < f->n; i++) {
        const plot_item *p = &f->it[i];
        const plot_box *b = &p->box;
        switch (p->kind) {
        case PLOT_IMAGE:
            cairo_save(cr);
            cairo_rectangle(cr, b->x, b->y, b->w, b->h);
            cairo_clip(cr);
            cairo_translate(cr, b->x, b->y);
            cairo_scale(cr, p->zx, p->zy);
            cairo_set_source_surface(cr, f->pic, -p->sx, -p->sy);
            /* pixels stay pixels: a zoomed picture is not blurred */
            cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
            cairo_paint(cr);
            cairo_restore(cr);
            break;
        case PLOT_RECT:
            cairo_rectangle(cr, b->x, b->y, b->w, b->h);
            if (p->filled) {
                cairo_set_source_rgb(cr, p->fill[0], p->fill[1], p->fill[2]);
                cairo_fill_preserve(cr);
            }
            if (p->stroked) {
                cairo_set_source_rgb(cr, p->stroke[0], p->stroke[1], p->stroke[2]);
                cairo_set_line_width(cr, p->line);
                cairo_stroke_preserve(cr);
            }
            cairo_new_path(cr);
            break;
        case PLOT_CAP:
            cairo_move_to(cr, b->x, b->y + b->h);
            cairo_line_to(cr, b->x + b->w, b->y + b->h);
            cairo_line_to(cr, b->x + b->w / 2, b->y);
            cairo_close_path(cr);
            cairo_set_source_rgb(cr, p->fill[0], p->fill[1], p->fill[2]);
            cairo_fill_preserve(cr);
            cairo_set_source_rgb(cr, p->stroke[0], p->stroke[1], p->stroke[2]);
            cairo_set_line_width(cr, p->line);
            cairo_stroke(cr);
            break;
        case PLOT_LINE:
            cairo_move_to(cr, b->x, b->y);
            cairo_line_to(cr, b->x + b->w, b->y + b->h);
            cairo_set_source_rgb(cr, p->stroke[0], p->stroke[1], p->stroke[2]);
            cairo_set_line_width(cr, p->line);
            cairo_stroke(cr);
            break;
        case PLOT_TEXT:
            set_font(cr, p->size);
            cairo_set_source_rgb(cr, p->fill[0], p->fill[1], p->fill[2]);
            cairo_move_to(cr, p->ox, p->oy);
            cairo_show_text(cr, p->text);
            cairo_new_path(cr);
            break;
        }
    }
}

static int raster(plot_fig *f, const lumx_opts *o, cairo_surface_t **out)
{
    *out = NULL;
    if (f->W < 1 || f->H < 1 || f->W > LUMX_IMAGE_MAX_DIM || f->H > 32767 || f->W > 32767)
        return lumx_fail(LUMX_ELIMIT, "preview of %.0f x %.0f pixels", f->W, f->H);
    LUMX_TRY(lumx_budget_check((uint64_t)f->W * (uint64_t)f->H * 4, o, "preview",
                               "the preview image"));
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)f->W, (int)f->H);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(s);
        return LUMX_ENOMEM;
    }
    cairo_t *cr = cairo_create(s);
    fig_draw(f, cr);
    int st = cairo_status(cr);
    cairo_destroy(cr);
    if (st != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(s);
        return lumx_fail(LUMX_ENOMEM, "preview: %s", cairo_status_to_string((cairo_status_t)st));
    }
    cairo_surface_flush(s);
    *out = s;
    return 0;
}

int plot_fig_rgb(plot_fig *f, uint8_t **rgb, uint32_t *w, uint32_t *h, const lumx_opts *o)
{
    *rgb = NULL;
    cairo_surface_t *s;
    LUMX_TRY(raster(f, o, &s));
    uint32_t W = (uint32_t)f->W, H = (uint32_t)f->H;
    uint8_t *p = lumx_malloc_array((size_t)W * H, 3);
    if (!p) {
        cairo_surface_destroy(s);
        return LUMX_ENOMEM;
    }
    const uint8_t *data = cairo_image_surface_get_data(s);
    int stride = cairo_image_surface_get_stride(s);
    for (uint32_t y = 0; y < H; y++) {
        const uint32_t *row = (const uint32_t *)(const void *)(data + (size_t)y * (size_t)stride);
        for (uint32_t x = 0; x < W; x++) {
            uint8_t *q = p + 3 * ((size_t)y * W + x);
            q[0] = (uint8_t)(row[x] >> 16);
            q[1] = (uint8_t)(row[x] >> 8);
            q[2] = (uint8_t)row[x];
        }
    }
    cairo_surface_destroy(s);
    *rgb = p;
    *w = W;
    *h = H;
    return 0;
}

typedef struct sink {
    lumx_stream *s;
    int rc;
} sink;

static cairo_status_t sink_write(void *closure, const unsigned char *data, unsigned int len)
{
    sink *k = closure;
    if (k->rc == 0)
        k->rc = lumx_stream_write(k->s, data, len);
    return k->rc ? CAIRO_STATUS_WRITE_ERROR : CAIRO_STATUS_SUCCESS;
}

int plot_fig_write(plot_fig *f, lumx_stream *s, lumx_image_format fmt, const lumx_opts *o)
{
    sink k = {s, 0};
    cairo_status_t st;
    if (fmt == LUMX_IMG_SVG || fmt == LUMX_IMG_PDF) {
        if (f->W < 1 || f->H < 1 || f->W > 32767 || f->H > 32767)
            return lumx_fail(LUMX_ELIMIT, "preview of %.0f x %.0f points", f->W, f->H);
        cairo_surface_t *v = fmt == LUMX_IMG_SVG
                                 ? cairo_svg_surface_create_for_stream(sink_write, &k, f->W, f->H)
                                 : cairo_pdf_surface_create_for_stream(sink_write, &k, f->W, f->H);
        cairo_t *cr = cairo_create(v);
        fig_draw(f, cr);
        st = cairo_status(cr);
        cairo_destroy(cr);
        cairo_surface_finish(v);
        if (st == CAIRO_STATUS_SUCCESS)
            st = cairo_surface_status(v);
        cairo_surface_destroy(v);
    } else {
        cairo_surface_t *r;
        LUMX_TRY(raster(f, o, &r));
        st = cairo_surface_write_to_png_stream(r, sink_write, &k);
        cairo_surface_destroy(r);
    }
    if (k.rc)
        return k.rc;
    if (st != CAIRO_STATUS_SUCCESS)
        return lumx_fail(LUMX_EIO, "%s: %s", lumx_stream_name(s), cairo_status_to_string(st));
    return 0;
}

/* ---- the public calls ----------------------------------------------------------- */

void lumx_plot_shutdown(void)
{
    cairo_debug_reset_static_data();
    FcFini();
}

static const lumx_png_opts no_opts;

int lumx_png_render(const lumx_image *im, const lumx_png_opts *po, uint8_t **rgb, uint32_t *ow,
                    uint32_t *oh, const lumx_opts *o)
{
    *rgb = NULL;
    plot_fig f;
    plot_scale sc;
    LUMX_TRY(plot_fig_init(&f));
    int rc = plot_picture_fig(&f, im, po ? po : &no_opts, &sc, o);
    if (rc == 0)
        rc = plot_fig_rgb(&f, rgb, ow, oh, o);
    plot_fig_free(&f);
    return rc;
}

/* The end of every drawing call: the figure laid out (rc) written, freed. */
static int write_fig(plot_fig *f, int rc, lumx_stream *s, lumx_image_format fmt,
                     const lumx_opts *o)
{
    if (rc == 0)
        rc = plot_fig_write(f, s, fmt, o);
    plot_fig_free(f);
    return rc;
}

int lumx_png_write(lumx_stream *s, const lumx_image *im, const lumx_png_opts *po,
                   const lumx_opts *o)
{
    if (!po)
        po = &no_opts;
    plot_fig f;
    plot_scale sc;
    LUMX_TRY(plot_fig_init(&f));
    return write_fig(&f, plot_picture_fig(&f, im, po, &sc, o), s, po->format, o);
}

int lumx_heatmap_write(lumx_stream *s, const double *cell, uint32_t days, uint32_t per_day,
                       int year, const lumx_png_opts *po, const lumx_opts *o)
{
    if (!po)
        po = &no_opts;
    plot_fig f;
    plot_scale sc;
    LUMX_TRY(plot_fig_init(&f));
    return write_fig(&f, plot_heatmap_fig(&f, cell, days, per_day, year, po, &sc, o), s,
                     po->format, o);
}

int lumx_plan_write(lumx_stream *s, const double *xy, const double *value, size_t n,
                    const lumx_png_opts *po, const lumx_opts *o)
{
    if (!po)
        po = &no_opts;
    plot_fig f;
    plot_scale sc;
    LUMX_TRY(plot_fig_init(&f));
    return write_fig(&f, plot_plan_fig(&f, xy, value, n, po, &sc), s, po->format, o);
}
