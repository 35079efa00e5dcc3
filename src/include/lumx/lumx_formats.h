/* SPDX-License-Identifier: MIT */
/*
 * Matrix file formats: LMX (formats/lmx.md), Radiance matrices
 * (ascii/float/double, formats/radiance.md), NumPy .npy files and CSV
 * (written only).  Readers are sources; writers drain a source.
 *
 * Ownership: an *_open reader takes ownership of the stream it is given (even
 * on failure) and closes it when the source is freed.  Writers borrow both the
 * source and the stream; the caller commits or closes the stream.
 */
#ifndef LUMX_FORMATS_H
#define LUMX_FORMATS_H

#include "lumx_bsdf.h"
#include "lumx_source.h"
#include "lumx_stream.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum lumx_format {
    LUMX_FMT_AUTO = 0,
    LUMX_FMT_LMX,
    LUMX_FMT_RAD_ASCII,
    LUMX_FMT_RAD_FLOAT,
    LUMX_FMT_RAD_DOUBLE,
    LUMX_FMT_RAD_RGBE, /* Radiance picture read as a matrix (rows = scanlines) */
    LUMX_FMT_RAD_XYZE,
    LUMX_FMT_NPY, /* NumPy .npy: float32/float64, (rows, cols) or (rows, cols, comps) */
    LUMX_FMT_CSV  /* text with a header row of column labels (written only) */
} lumx_format;

LUMX_API
const char *lumx_format_name(lumx_format f);
/* Parse "lmx", "ascii", "float", "double" (and "a", "f", "d"), "npy", "csv". */
LUMX_API
int lumx_format_parse(const char *s, lumx_format *out);
/* Output format from a file name's extension (.lmx = LMX, .txt/.dat/.vec =
 * Radiance ascii, .npy, .csv, anything else = Radiance float, "-" =
 * LUMX_FMT_AUTO). */
LUMX_API
lumx_format lumx_format_from_name(const char *path);
/* 1 when format f writes bytes that are not text (not to a terminal). */
LUMX_API
int lumx_format_is_binary(lumx_format f);

/* ---- LMX ------------------------------------------------------------------ */

/* Statistics of an LMX file (from its index when seekable, else by a scan). */
typedef struct lumx_lmx_info {
    uint16_t version_major, version_minor;
    uint64_t ntiles;
    uint64_t tiles_zero, tiles_raw, tiles_zstd;
    uint64_t stored_bytes; /* payload bytes on disk */
    uint64_t raw_bytes;    /* uncompressed element bytes */
    uint64_t file_bytes;
    int indexed;
} lumx_lmx_info;

LUMX_API
LUMX_NODISCARD int lumx_lmx_open(lumx_source **out, lumx_stream *s, const lumx_opts *o);
/* Tile statistics of an open LMX reader (LUMX_EARG if not an LMX source).
 * For a non-seekable input this is only complete after the data was read. */
LUMX_API
LUMX_NODISCARD int lumx_lmx_info_get(lumx_source *s, lumx_lmx_info *info);

/* Drain src into s as LMX.  The output grid is src's grid (use
 * lumx_retile_new to change it).  Appends nothing to the header: callers add
 * history before. */
LUMX_API
LUMX_NODISCARD int lumx_lmx_write(lumx_source *src, lumx_stream *s, const lumx_header *h,
                                  const lumx_opts *o);

/* ---- Radiance matrices ----------------------------------------------------- */

/* Open a Radiance matrix (header + ascii/float/double data, or an RGBE/XYZE
 * picture as a matrix).  A missing NROWS is inferred from the file size, or
 * from the stream's end. */
LUMX_API
LUMX_NODISCARD int lumx_rad_open(lumx_source **out, lumx_stream *s, const lumx_opts *o);

/* Write src as a Radiance matrix in format f (ascii, float or double), with
 * the header h (history, preserved lines). */
LUMX_API
LUMX_NODISCARD int lumx_rad_write(lumx_source *src, lumx_stream *s, const lumx_header *h,
                                  lumx_format f, const lumx_opts *o);

/* ---- NumPy .npy and CSV ---------------------------------------------------- */

/* Open a .npy file (versions 1.0, 2.0, 3.0; '<f4' or '<f8', C order, shape
 * (R, C) = one component or (R, C, K)).  Anything else is refused naming the
 * file and what lumx reads. */
LUMX_API
LUMX_NODISCARD int lumx_npy_open(lumx_source **out, lumx_stream *s, const lumx_opts *o);
/* Write src as a .npy file of its element type: shape (R, C) for one
 * component, else (R, C, K).  A source whose row count is unknown is spooled
 * to o->tmpdir first (the header states the shape).  h is not written: a
 * .npy file has no place for axes, units or history. */
LUMX_API
LUMX_NODISCARD int lumx_npy_write(lumx_source *src, lumx_stream *s, const lumx_header *h,
                                  const lumx_opts *o);
/* Write src as CSV: a header row of labels from h's axes and components,
 * one line per matrix row (its label first), numbers in the shortest form
 * that reads back as the same value. */
LUMX_API
LUMX_NODISCARD int lumx_csv_write(lumx_source *src, lumx_stream *s, const lumx_header *h,
                                  const lumx_opts *o);

/* ---- any format ----------------------------------------------------------- */

/* Open an input by content: LMX magic, .npy magic, a Radiance header, or a
 * BSDF XML (its T matrix in the visible band, as lumx_open_operand with no
 * frame).  `path` may be
 * "-" (stdin), or "!cmd" when flags has LUMX_STREAM_ALLOW_CMD. */
LUMX_API
LUMX_NODISCARD int lumx_open(lumx_source **out, const char *path, unsigned flags,
                             const lumx_opts *o);
LUMX_API
LUMX_NODISCARD int lumx_open_stream(lumx_source **out, lumx_stream *s, const lumx_opts *o);

/* ---- operands of a product ------------------------------------------------ */

/* Open one operand of a matrix product, as rmtxop and dctimestep do: a
 * matrix by content (lumx_open, with flags), or a WINDOW6 BSDF XML (known
 * by its content too, from any name, "-" or "!command") as its T matrix (lumx_bsdf_matrix_new: transmission
 * into the room, in `band`) in the window frame of `frame`, the Klems axis
 * of the operand it multiplies: its normal and up vectors when the axis is
 * Klems and records them, else (or for a NULL frame) Radiance's kbinS frame,
 * as lumx_bsdf_mopts_init.  *out belongs to the caller; NULL on failure. */
LUMX_API
LUMX_NODISCARD int lumx_open_operand(lumx_source **out, const char *path, const lumx_axis *frame,
                                     lumx_bsdf_band band, unsigned flags, const lumx_opts *o);

/* Open the n operands of a chain paths[0] . paths[1] ...: the matrices
 * first, then each XML operand (in order) in the frame of its left
 * neighbour's columns, else of its right neighbour's rows (an XML operand to
 * the left is open by then, so "V T1.xml T2.xml D" gives T2 the frame T1
 * took from V), as lumx_open_operand.  On failure every operand is freed
 * and ops[0..n) are NULL. */
LUMX_API
LUMX_NODISCARD int lumx_open_operands(lumx_source **ops, const char *const *paths, size_t n,
                                      lumx_bsdf_band band, unsigned flags, const lumx_opts *o);

/* Which format is this open source read from (LUMX_FMT_AUTO for operators). */
LUMX_API
lumx_format lumx_source_format(const lumx_source *s);

/* Write src to an open stream in format f (not AUTO) with header h. */
LUMX_API
LUMX_NODISCARD int lumx_write(lumx_source *src, lumx_stream *s, const lumx_header *h,
                              lumx_format f, const lumx_opts *o);

#ifdef __cplusplus
}
#endif
#endif
