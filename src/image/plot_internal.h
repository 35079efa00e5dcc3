/* SPDX-License-Identifier: MIT */
/*
 * Drawn pictures (src/image/image_plot.c), inside the library.  A figure is
 * laid out first as a list of items (text with its ink box, filled
 * rectangles, pictures, lines) on a W x H canvas, then rendered by cairo to
 * PNG, SVG or PDF: the unit tests read the same list to check that every
 * item lies on the canvas and that no text overlaps other text or a picture.
 */
#ifndef LUMX_PLOT_INTERNAL_H
#define LUMX_PLOT_INTERNAL_H

#include <cairo.h>

#include "lumx/lumx_image.h"

typedef struct plot_box {
    double x, y, w, h;
} plot_box;

/* ---- value scales: band edges, their labels and colours ---------------------- */

#define PLOT_MAX_BANDS 64

typedef struct plot_scale {
    int log;                            /* edges placed on log10 of the value */
    int n;                              /* bands */
    double edge[PLOT_MAX_BANDS + 1];    /* ascending; edge[n] is the top */
    char text[PLOT_MAX_BANDS + 1][24];  /* the edges as printed, in one format */
} plot_scale;

/* Bands from a top value (> 0): linear from 0 (steps > 0: that many equal
 * bands, else a count that makes the edges round), or over `decades`
 * decades below the top (steps > 0: equal steps in log10, else the 1-2-5
 * sequence when the top allows it).  LUMX_EARG for a top that is not
 * positive and finite. */
int plot_scale_make(plot_scale *sc, double top, int decades, int steps);
/* The band of a value: 0..n-1, n = above the top, -1 = not a number. */
int plot_scale_band(const plot_scale *sc, double v);
/* A band's colour, 0..1 per channel (n = the over colour, -1 = no data). */
void plot_scale_colour(const plot_scale *sc, int band, double rgb[3]);
/* Print values in one format for the whole set (fixed decimals, or
 * exponents for all when they span too far). */
void plot_format_values(const double *v, size_t n, int sig2, char (*out)[24]);

/* ---- figures ------------------------------------------------------------------ */

typedef enum plot_kind {
    PLOT_TEXT,
    PLOT_RECT,  /* filled (fill) and/or outlined (stroke) */
    PLOT_IMAGE, /* a region of the figure's picture, zoomed */
    PLOT_LINE,  /* from (box.x, box.y) to (box.x + box.w, box.y + box.h) */
    PLOT_CAP    /* the over-the-top triangle of a colour bar, in its box */
} plot_kind;

typedef enum plot_role {
    PLOT_ROLE_NONE = 0,
    PLOT_ROLE_TITLE,
    PLOT_ROLE_UNITS,    /* the units over a colour bar */
    PLOT_ROLE_BARLABEL, /* a band edge's value */
    PLOT_ROLE_OVER,     /* the label of the over cap */
    PLOT_ROLE_BAND,
    PLOT_ROLE_PICTURE,
    PLOT_ROLE_PANEL,    /* the label under a picture of a sheet */
    PLOT_ROLE_AXIS,     /* tick labels of a heat map or plan */
    PLOT_ROLE_VALUE,    /* a value printed in a plan's cell */
    PLOT_ROLE_CELL      /* a plan's sensor cell */
} plot_role;

typedef struct plot_item {
    plot_kind kind;
    plot_role role;
    plot_box box;      /* what the item covers; for text its ink */
    double fill[3], stroke[3];
    int filled, stroked;
    double line;       /* stroke width */
    /* text */
    char text[80];
    double size, ox, oy; /* font size, origin of the baseline */
    /* image: canvas pixel (box.x + i * zx) shows picture pixel (sx + i) */
    double zx, zy, sx, sy;
    /* value of a band (its index) or of a plan cell */
    double value;
} plot_item;

typedef struct plot_fig {
    double W, H;
    plot_item *it;
    size_t n, cap;
    cairo_surface_t *pic; /* the picture IMAGE items show (RGB24), or NULL */
    cairo_t *measure;     /* for text extents */
    int rc;               /* first error */
    plot_item spare;      /* what fig_add hands out once out of memory */
} plot_fig;

int plot_fig_init(plot_fig *f);
void plot_fig_free(plot_fig *f);

/* Layouts.  The false-colour (or tone-mapped) picture, a sheet when
 * po->panels: the picture shown at an integer zoom (small pictures are
 * made larger so that the legend beside them is legible), the colour bar
 * to the right. *sc gets the scale used (false colour). */
int plot_picture_fig(plot_fig *f, const lumx_image *im, const lumx_png_opts *po,
                     plot_scale *sc, const lumx_opts *o);
/* The day x hour heat map: cell[k * days + d] for step k of day d (NaN: none). */
int plot_heatmap_fig(plot_fig *f, const double *cell, uint32_t days, uint32_t per_day,
                     int year, const lumx_png_opts *po, plot_scale *sc, const lumx_opts *o);
/* The plan of sensors at xy (2 per sensor), coloured by value. */
int plot_plan_fig(plot_fig *f, const double *xy, const double *value, size_t n,
                  const lumx_png_opts *po, plot_scale *sc);

/* Render: 8-bit RGB pixels (*rgb malloc'd, W x H x 3), or a file. */
int plot_fig_rgb(plot_fig *f, uint8_t **rgb, uint32_t *w, uint32_t *h, const lumx_opts *o);
int plot_fig_write(plot_fig *f, lumx_stream *s, lumx_image_format fmt, const lumx_opts *o);

#endif
