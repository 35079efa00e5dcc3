/* SPDX-License-Identifier: MIT */
/*
 * CSV output (RFC 4180 with '\n' line ends): a header row naming the
 * columns, then one line per matrix row.  The first column holds the row
 * labels; each matrix column gives ncomp CSV columns, its components in
 * order.  Labels come from the axes (lumx-convert(1), "CSV"):
 *
 *   index    0, 1, ...              time     01-01T00:30 (lumx_time_format)
 *   sensor   sensor 0, ...          sky      ground, patch 1, ...
 *   klems    bin 0, ...             pixel    x0 y0 (column, scanline from the top)
 *
 * with " R", " G", " B" (rgb), " X" ... (xyz), " Y" (y) or " c0", " c1" ...
 * appended for more than one component.  No label holds a comma or a quote,
 * so nothing is quoted.  Numbers have the fewest significant digits that
 * read back as the same float32 or float64 value (csv_format_number).
 *
 * Writer class: chunk-local; memory: one row of tiles and one line.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../src/common/source_internal.h"
#include "fmt_npy.h"
#include "lumx/lumx_formats.h"

size_t csv_format_number(char *buf, double v, lumx_dtype t)
{
    if (isnan(v))
        return (size_t)snprintf(buf, 32, "nan");
    if (isinf(v))
        return (size_t)snprintf(buf, 32, v < 0 ? "-inf" : "inf");
    /* The fewest significant digits that read back: float32 needs at most 9,
     * float64 17.  Round trip is not monotone in the digit count at powers
     * of two (the gap below differs from the gap above), so every count is
     * tried from 1 up rather than bisected. */
    int maxp = t == LUMX_F32 ? 9 : 17;
    char e[40];
    int p;
    for (p = 1; p < maxp; p++) {
        snprintf(e, sizeof e, "%.*e", p - 1, v);
        if (t == LUMX_F32 ? strtof(e, NULL) == (float)v : strtod(e, NULL) == v)
            break;
    }
    int n = snprintf(e, sizeof e, "%.*e", p - 1, v);
    /* The same digits positionally ("100", "0.25") when that is not longer
     * than the exponent form ("1e+02", "2.5e-01"). */
    const char *q = e;
    char digits[24], pos[48];
    int nd = 0, neg = *q == '-';
    q += neg;
    for (; *q && *q != 'e'; q++)
        if (*q >= '0' && *q <= '9')
            digits[nd++] = *q;
    int x = atoi(q + 1), k = 0;
    if (neg)
        pos[k++] = '-';
    if (x < 0) {
        pos[k++] = '0';
        pos[k++] = '.';
        for (int z = 0; z < -x - 1 && k < 40; z++)
            pos[k++] = '0';
        for (int d = 0; d < nd && k < 47; d++)
            pos[k++] = digits[d];
    } else {
        for (int d = 0; d < nd || d <= x; d++) {
            if (d == x + 1)
                pos[k++] = '.';
            pos[k++] = d < nd ? digits[d] : '0';
            if (k > 40)
                break;
        }
    }
    pos[k] = 0;
    if (k <= 40 && k <= n) {
        memcpy(buf, pos, (size_t)k + 1);
        return (size_t)k;
    }
    memcpy(buf, e, (size_t)n + 1);
    return (size_t)n;
}

static void put_label(lumx_sbuf *b, const lumx_axis *a, uint64_t i)
{
    char t[48];
    switch (a->kind) {
    case LUMX_AXIS_TIME:
        lumx_time_format(lumx_axis_time(a, i), a->year, t, sizeof t);
        lumx_sbuf_puts(b, t);
        break;
    case LUMX_AXIS_SENSOR: lumx_sbuf_printf(b, "sensor %llu", (unsigned long long)i); break;
    case LUMX_AXIS_SKY:
        if ((a->ground == LUMX_GROUND_FIRST && i == 0) ||
            (a->ground == LUMX_GROUND_LAST && i + 1 == lumx_axis_count(a)))
            lumx_sbuf_puts(b, "ground");
        else
            lumx_sbuf_printf(b, "patch %llu", (unsigned long long)i);
        break;
    case LUMX_AXIS_KLEMS: lumx_sbuf_printf(b, "bin %llu", (unsigned long long)i); break;
    case LUMX_AXIS_SUN: lumx_sbuf_printf(b, "sun %llu", (unsigned long long)i); break;
    case LUMX_AXIS_PIXEL:
        lumx_sbuf_printf(b, "x%llu y%llu", (unsigned long long)(i % a->width),
                         (unsigned long long)(i / a->width));
        break;
    default: lumx_sbuf_printf(b, "%llu", (unsigned long long)i); break;
    }
}

static const char *row_title(const lumx_axis *a)
{
    switch (a->kind) {
    case LUMX_AXIS_TIME: return "time";
    case LUMX_AXIS_SENSOR: return "sensor";
    case LUMX_AXIS_SKY: return "patch";
    case LUMX_AXIS_KLEMS: return "bin";
    case LUMX_AXIS_PIXEL: return "pixel";
    case LUMX_AXIS_SUN: return "sun";
    default: return "row";
    }
}

static void put_comp(lumx_sbuf *b, const lumx_header *h, uint32_t k)
{
    if (h->ncomp == 1)
        return;
    if (h->comps == LUMX_COMPS_RGB && h->ncomp == 3)
        lumx_sbuf_printf(b, " %c", "RGB"[k]);
    else if (h->comps == LUMX_COMPS_XYZ && h->ncomp == 3)
        lumx_sbuf_printf(b, " %c", "XYZ"[k]);
    else
        lumx_sbuf_printf(b, " c%u", k);
}

/* Write the line in b when it is long, or at the end (last). */
static int flush_line(lumx_stream *s, lumx_sbuf *b, int last)
{
    if (b->err)
        return b->err;
    if ((!last && b->len < (1u << 16)) || b->len == 0)
        return 0;
    int rc = lumx_stream_write(s, b->s, b->len);
    b->len = 0;
    return rc;
}

int lumx_csv_write(lumx_source *src, lumx_stream *s, const lumx_header *h, const lumx_opts *o)
{
    const lumx_header *sh = &src->hdr;
    if (h->ncols != sh->ncols || h->ncomp != sh->ncomp)
        return lumx_fail(LUMX_EARG, "CSV writer: header does not match the source's layout");
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_puts(&b, row_title(&h->rows));
    int rc = 0;
    for (uint64_t c = 0; c < h->ncols && rc == 0; c++)
        for (uint32_t k = 0; k < h->ncomp && rc == 0; k++) {
            lumx_sbuf_putc(&b, ',');
            put_label(&b, &h->cols, c);
            put_comp(&b, h, k);
            rc = flush_line(s, &b, 0);
        }
    lumx_sbuf_putc(&b, '\n');
    if (rc == 0)
        rc = flush_line(s, &b, 1);
    lumx_rowblocks *it = NULL;
    if (rc == 0)
        rc = lumx_rowblocks_new(&it, src, o);
    const lumx_rowblock *rb;
    uint64_t rows = 0;
    char num[48];
    while (rc == 0 && (rc = lumx_rowblocks_next(it, &rb)) > 0) {
        rc = 0;
        if ((rc = lumx_rowblock_check_finite(src, rb, o)) < 0)
            break;
        size_t per_row = (size_t)rb->ncols * rb->ncomp;
        for (uint32_t r = 0; r < rb->nrows && rc == 0; r++) {
            put_label(&b, &h->rows, rb->row0 + r);
            for (size_t k = 0; k < per_row && rc == 0; k++) {
                size_t idx = r * per_row + k;
                double v = rb->dtype == LUMX_F32 ? ((const float *)rb->data)[idx]
                                                 : ((const double *)rb->data)[idx];
                lumx_sbuf_putc(&b, ',');
                lumx_sbuf_add(&b, num, csv_format_number(num, v, rb->dtype));
                rc = flush_line(s, &b, 0);
            }
            lumx_sbuf_putc(&b, '\n');
            if (rc == 0)
                rc = flush_line(s, &b, 0);
        }
        rows += rb->nrows;
    }
    if (rc == 0)
        rc = flush_line(s, &b, 1);
    lumx_rowblocks_free(it);
    lumx_sbuf_free(&b);
    if (rc == 0 && sh->nrows != LUMX_UNKNOWN && rows != sh->nrows)
        rc = lumx_fail(LUMX_ETRUNC, "%s: %llu of %llu rows", src->name, (unsigned long long)rows,
                       (unsigned long long)sh->nrows);
    return rc < 0 ? rc : 0;
}
