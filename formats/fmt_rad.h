/* SPDX-License-Identifier: MIT */
/* Radiance information headers (formats/radiance.md §1): parsing and
 * writing, shared by the matrix and picture readers.  Internal. */
#ifndef FMT_RAD_H
#define FMT_RAD_H

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_formats.h"
#include "lumx/lumx_stream.h"

#define RAD_MAX_LINE (1u << 20)    /* one header line */
#define RAD_MAX_HEADER (16u << 20) /* the whole header */
/* Memory for the kept header lines: text + RAD_LINE_OVERHEAD a line (list
 * entry, allocator headers) at most this much. */
#define RAD_LINE_OVERHEAD 64u
#define RAD_MAX_HEADER_COST (32u << 20)

typedef struct rad_hdr {
    int have_nrows, have_ncols, have_ncomp, have_format, have_endian;
    uint64_t nrows, ncols;
    uint32_t ncomp;
    char format[72];
    int big_endian;
    double exposure[3];   /* product of EXPOSURE and COLORCORR lines, per channel */
    int have_res;         /* picture resolution string present */
    uint64_t res_x, res_y; /* width, height */
    double wl[4];
    int have_wl;
    lumx_meta keep;  /* lines to preserve: key "radiance" */
    lumx_meta lumx;  /* "lumx.<key>=value" lines, key without the prefix */
    uint64_t data_offset;
} rad_hdr;

void rad_hdr_free(rad_hdr *h);

/* Read the header (and a picture's resolution string) from s.  On return the
 * stream is at the first data byte. */
int rad_hdr_read(rad_hdr *h, lumx_stream *s);

/* Does this look like the start of a Radiance file?  (First byte printable,
 * and "#?" or a KEY= line before any binary.) */
int rad_sniff(const uint8_t *p, size_t n);

/* Write "#?RADIANCE", the preserved lines, history, lumx.* lines of the
 * header's structure (axes, units), then the caller's `vars` lines, then
 * "FORMAT=<fmt>" padded so that the data start at a multiple of `align`, and
 * the blank line. */
int rad_hdr_write(lumx_stream *s, const lumx_header *h, const char *vars, const char *fmt,
                  unsigned align);

/* Quote an argument the way Radiance's printargs does (§1.7). */
void rad_quote_arg(lumx_sbuf *b, const char *arg);

/* A Radiance picture read scanline by scanline (fmt_hdr_read.c).  VIEW=,
 * PIXASPECT=, PRIMARIES= are taken out of the kept lines; EXPOSURE and
 * COLORCORR are divided out of the values. */
typedef struct hdr_pic {
    lumx_stream *s; /* owned: closed by hdr_pic_close (unless set to NULL) */
    uint32_t width, height;
    int xyz;
    double inv[3];
    int scaled;
    char *view; /* formatted view options, or NULL */
    double pixaspect;
    double primaries[8];
    int has_primaries;
    lumx_units units;
    lumx_meta meta; /* other header lines ("radiance") */
    uint64_t row;   /* next scanline */
    uint8_t *line;
} hdr_pic;

/* Read the header; takes ownership of s on success (on failure the caller
 * still owns it). */
int hdr_pic_open(hdr_pic *p, lumx_stream *s);
/* Decode the next scanline into out (3 floats per pixel, `stride` floats
 * from one pixel to the next). */
int hdr_pic_read_row(hdr_pic *p, float *out, uint32_t stride);
void hdr_pic_close(hdr_pic *p);
int lumx_hdr_read_scanline(lumx_stream *s, uint8_t *line, uint64_t w, const char *name,
                           uint64_t row);

/* The Radiance format a matrix reader (fmt_rad_matrix.c) or a picture read
 * as a matrix (fmt_hdr_read.c) reads, LUMX_FMT_AUTO for any other source:
 * lumx_source_format (fmt_open.c) asks both. */
lumx_format lumx_rad_source_format(const lumx_source *s);
lumx_format lumx_pic_source_format(const lumx_source *s);
/* An RGBE or XYZE picture as a matrix, its header rh read (fmt_hdr_read.c,
 * for lumx_rad_open). */
int lumx_pic_open_rgbe(lumx_source **out, lumx_stream *s, rad_hdr *rh, const lumx_opts *o);

#endif
