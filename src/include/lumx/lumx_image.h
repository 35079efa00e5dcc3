/* SPDX-License-Identifier: MIT */
/*
 * Images: Radiance HDR (RGBE/XYZE) and OpenEXR pictures in and out, image
 * sets as matrices (pixels x pictures), matrices as image sets (one picture
 * per column), contact sheets, and 8-bit PNG previews (tone-mapped or false
 * colour with a legend), drawn heat maps and sensor plans.
 *
 * A lumx_image holds one picture in memory as float32, scanlines top to
 * bottom, pixels left to right, components interleaved (3 = RGB or XYZ,
 * 1 = Y) — the layout of a PIXEL axis (formats/lmx.md §4.1), so pixel
 * (col, row) is matrix row row*width+col.
 *
 * Ownership: lumx_image_* constructors return images owned by the caller
 * (lumx_image_free, NULL-safe); functions taking `const lumx_image *` borrow
 * it.  Writers borrow their stream; the caller commits or closes it.
 * Thread safety: distinct images and streams may be used from distinct
 * threads.
 */
#ifndef LUMX_IMAGE_H
#define LUMX_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "lumx_source.h"
#include "lumx_stream.h"
#include "lumx_types.h"
#include "lumx_view.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest width or height lumx reads or writes. */
#define LUMX_IMAGE_MAX_DIM (1u << 20)

typedef struct lumx_image {
    uint32_t width, height;
    uint32_t ncomp;   /* 3 (RGB or XYZ) or 1 (Y) */
    lumx_comps comps; /* LUMX_COMPS_RGB, _XYZ or _Y */
    lumx_units units; /* what the values are (unknown for plain pictures) */
    float *data;      /* height * width * ncomp values */
    char *view;       /* Radiance view options ("-vtv -vp ..."), or NULL */
    double pixaspect; /* pixel height/width, 0 = not recorded (square) */
    double primaries[8]; /* RGB+white chromaticities when has_primaries */
    int has_primaries;
    lumx_meta meta; /* kept header lines ("radiance") and history */
} lumx_image;

/* A zeroed image of w x h x ncomp (ncomp 1 or 3; comps set to Y or RGB). */
LUMX_API
LUMX_NODISCARD int lumx_image_new(lumx_image **out, uint32_t w, uint32_t h, uint32_t ncomp,
                                  const lumx_opts *o);
LUMX_API
void lumx_image_free(lumx_image *im);
/* Copy everything but the pixels (view, units, aspect, meta) from src. */
LUMX_API
LUMX_NODISCARD int lumx_image_copy_info(lumx_image *dst, const lumx_image *src);
/* Replace the view text (NULL clears it). */
LUMX_API
LUMX_NODISCARD int lumx_image_set_view(lumx_image *im, const char *view);

typedef enum lumx_image_format {
    LUMX_IMG_AUTO = 0,
    LUMX_IMG_HDR, /* Radiance picture */
    LUMX_IMG_EXR, /* OpenEXR */
    LUMX_IMG_PNG, /* 8-bit preview (write only) */
    LUMX_IMG_SVG, /* the preview drawn as SVG (write only) */
    LUMX_IMG_PDF  /* the preview drawn as PDF (write only) */
} lumx_image_format;

/* From a file name's extension: .hdr/.pic/.rgbe/.xyze = HDR, .exr = EXR,
 * .png = PNG, .svg = SVG, .pdf = PDF, otherwise AUTO. */
LUMX_API
lumx_image_format lumx_image_format_from_name(const char *path);
LUMX_API
const char *lumx_image_format_name(lumx_image_format f);

/* OpenEXR compression (the names exrheader prints, lower case). */
typedef enum lumx_exr_compression {
    LUMX_EXR_NONE = 0,
    LUMX_EXR_RLE,
    LUMX_EXR_ZIPS,
    LUMX_EXR_ZIP,
    LUMX_EXR_PIZ,
    LUMX_EXR_PXR24,
    LUMX_EXR_B44,
    LUMX_EXR_B44A,
    LUMX_EXR_DWAA,
    LUMX_EXR_DWAB
} lumx_exr_compression;
/* "none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab". */
LUMX_API
LUMX_NODISCARD int lumx_exr_compression_parse(const char *s, lumx_exr_compression *out);

typedef struct lumx_image_wopts {
    /* HDR */
    int flat;        /* 1 = flat scanlines, 0 = run-length (Radiance's default) */
    double exposure; /* > 0: multiply values and write EXPOSURE= (readers divide it
                        out again); 0 = none */
    /* EXR */
    int exr_float;   /* 1 = 32-bit float channels, 0 = half (default) */
    lumx_exr_compression compression; /* default (0 = none); CLI default zip */
    uint32_t tile;   /* > 0: tiled with tile x tile tiles; 0 = scanlines */
    int luminance;   /* write one Y channel (from RGB with Radiance's weights) */
    float dwa_level; /* DWA quality, 0 = library default (45) */
} lumx_image_wopts;

/* ---- Radiance HDR (formats/fmt_hdr_*.c, formats/radiance.md §2) --------------
 * Reading decodes as Radiance: (byte + 0.5) * 2^(E-136), 0 when E = 0, flat
 * or run-length decided per scanline; EXPOSURE and COLORCORR divided out;
 * VIEW= lines (applied in order), PIXASPECT= and PRIMARIES= kept in the
 * image, other lines in meta.  Writing: #?RADIANCE, kept lines, history,
 * PRIMARIES=, VIEW=, PIXASPECT=, EXPOSURE=, FORMAT=32-bit_rle_rgbe (or
 * _xyze for XYZ images), the "-Y H +X W" line, then RGBE pixels encoded as
 * Radiance's setcolr (truncating) and run-length scanlines byte-identical
 * to Radiance's fwritecolrs (flat for widths < 17 or > 32767).  Y images
 * are written as grey RGB. */
LUMX_API
LUMX_NODISCARD int lumx_hdr_read(lumx_image **out, lumx_stream *s, const lumx_opts *o);
LUMX_API
LUMX_NODISCARD int lumx_hdr_write(lumx_stream *s, const lumx_image *im,
                                  const lumx_image_wopts *wo);

/* Encode one pixel as Radiance's setcolr (negative values become 0).
 * LUMX_ERANGE for non-finite values or values >= 2^127. */
LUMX_API
LUMX_NODISCARD int lumx_rgbe_encode(const float rgb[3], uint8_t out[4]);
/* Decode one pixel exactly as Radiance does. */
LUMX_API
void lumx_rgbe_decode(const uint8_t in[4], float rgb[3]);
/* Run-length encode one scanline of w RGBE pixels into out (at most
 * 4 + 4*w + 4*ceil(w/128) bytes); returns the length.  Flat (4*w bytes)
 * for w < 17 or w > 32767, as Radiance. */
LUMX_API
size_t lumx_hdr_encode_scanline(const uint8_t *rgbe, uint32_t w, uint8_t *out);
/* Bound of the encoded length of one scanline. */
LUMX_API
size_t lumx_hdr_scanline_bound(uint32_t w);

/* ---- OpenEXR (formats/fmt_exr.c, through OpenEXRCore) ----------------------
 * Writing: channels R,G,B (or Y) as half or float, scanline or tiled, the
 * chosen compression, and string attributes "lumx.view" (Radiance view
 * options), "lumx.units" and "lumx.components"; also the standard
 * "whiteLuminance" (179 for Radiance radiance/irradiance units) and
 * "pixelAspectRatio".  The file is built in memory (checked against the
 * budget) and written to s in one go.  Reading: the first part; channels
 * R,G,B or Y (any pixel type, converted to float); other channels ignored;
 * the attributes above restored. */
LUMX_API
LUMX_NODISCARD int lumx_exr_write(lumx_stream *s, const lumx_image *im,
                                  const lumx_image_wopts *wo, const lumx_opts *o);
/* Several images of one size as the parts of one multi-part EXR (part
 * names from `names`, or "frame<i>" when NULL). */
LUMX_API
LUMX_NODISCARD int lumx_exr_write_parts(lumx_stream *s, const lumx_image *const *ims, size_t n,
                                        const char *const *names, const lumx_image_wopts *wo,
                                        const lumx_opts *o);
LUMX_API
LUMX_NODISCARD int lumx_exr_read(lumx_image **out, lumx_stream *s, const lumx_opts *o);
/* Read part `part` of a multi-part EXR (0-based); *nparts (may be NULL)
 * gets the number of parts. */
LUMX_API
LUMX_NODISCARD int lumx_exr_read_part(lumx_image **out, lumx_stream *s, int part, int *nparts,
                                      const lumx_opts *o);

/* ---- any picture -------------------------------------------------------------- */

/* Read a picture by content (HDR or EXR).  path may be "-". */
LUMX_API
LUMX_NODISCARD int lumx_image_read(lumx_image **out, const char *path, const lumx_opts *o);
/* ---- drawn previews: PNG, SVG, PDF (src/image/image_plot.c, through cairo) ---------
 * A preview is a figure on a white canvas: the picture tone-mapped, or in
 * false colour with a colour bar beside it (units on top, the over cap for
 * values above the scale, band edges labelled in one number format, never
 * overlapping); small pictures are shown at an integer zoom (nearest
 * neighbour) so that the legend is legible.  Text is antialiased in the
 * system's sans-serif font (DejaVu Sans where present).  A picture written
 * without legend, title or panel labels is the picture alone, pixel for
 * pixel.  SVG and PDF canvases have one point per PNG pixel. */

/* Pictures side by side in one image (what lumx_sheet_make assembles): n
 * of w x h, `across` per row, `gap` pixels apart, a label under each. */
typedef struct lumx_png_panels {
    size_t n;
    uint32_t across, w, h, gap;
    const char *const *labels; /* n labels, or NULL */
} lumx_png_panels;

typedef struct lumx_png_opts {
    int falsecolor;    /* 1 = false colour with a legend, 0 = tone-mapped */
    double multiplier; /* value -> displayed quantity (179: Radiance watts -> lux or
                          cd/m2); 0 = 179 for radiance/irradiance units, else 1 */
    double scale;      /* false colour: top of the legend; 0 = automatic (a round value
                          above the 99th percentile) */
    int decades;       /* false colour: log scale over this many decades; 0 = linear */
    int ndiv;          /* false colour: bands; 0 = a count giving round edges */
    const char *label; /* legend units ("lux", "cd/m2"); NULL = from the units */
    int legend;        /* 1 = draw the legend (false colour default), -1 = none */
    double exposure;   /* tone-mapped: multiplier before the curve; 0 = automatic */
    const char *title; /* a line above the figure, or NULL */
    lumx_image_format format;       /* PNG (also for AUTO), SVG or PDF */
    const lumx_png_panels *panels;  /* a sheet, or NULL */
} lumx_png_opts;

/* Write by format: HDR or EXR (wo: their options, NULL = defaults), or a
 * drawn preview, PNG, SVG or PDF (po: the preview's options, NULL =
 * defaults; its format is f). */
LUMX_API
LUMX_NODISCARD int lumx_image_write(lumx_stream *s, const lumx_image *im, lumx_image_format f,
                                    const lumx_image_wopts *wo, const lumx_png_opts *po,
                                    const lumx_opts *o);

/* Write the preview of im in po->format. */
LUMX_API
LUMX_NODISCARD int lumx_png_write(lumx_stream *s, const lumx_image *im, const lumx_png_opts *po,
                                  const lumx_opts *o);
/* The preview as 8-bit RGB pixels (*rgb malloc'd, *w x *h x 3), legend
 * included. */
LUMX_API
LUMX_NODISCARD int lumx_png_render(const lumx_image *im, const lumx_png_opts *po, uint8_t **rgb,
                                   uint32_t *w, uint32_t *h, const lumx_opts *o);

/* A day x hour heat map: days across (months marked), per_day steps up
 * (midnight at the bottom), cell[k * days + d] the value of step k of day d
 * (NaN: no value, drawn grey), in false colour with a colour bar (po: scale,
 * decades, ndiv, label = units, title, format).  year: for the months'
 * lengths (0 = a typical year). */
LUMX_API
LUMX_NODISCARD int lumx_heatmap_write(lumx_stream *s, const double *cell, uint32_t days,
                                      uint32_t per_day, int year, const lumx_png_opts *po,
                                      const lumx_opts *o);

/* A plan of n sensors seen from above (x to the right, y up), xy[2i],
 * xy[2i+1] the position of sensor i, each drawn as a cell of the grid's
 * spacing coloured by value[i] (and the value printed in it when it fits),
 * with a colour bar (po: scale, ndiv, label = units, title, format). */
LUMX_API
LUMX_NODISCARD int lumx_plan_write(lumx_stream *s, const double *xy, const double *value,
                                   size_t n, const lumx_png_opts *po, const lumx_opts *o);

/* Free what drawing keeps for the whole process (cairo's font and surface
 * caches, fontconfig's configuration), so that a leak checker sees none:
 * call once at the end, when no thread draws and none will. */
LUMX_API
void lumx_plot_shutdown(void);

/* ---- image sets as matrices (src/image/image_set.c) ---------------------------- */

/* A source reading n pictures of one size (HDR or EXR, by content) as one
 * matrix: rows = pixels (PIXEL axis width x height, the first picture's
 * view), columns = pictures in the given order, 3 components (RGB), float32.
 * HDR inputs stay open and are read a few scanlines at a time (memory
 * O(n x width x tile rows)); EXR inputs are decoded whole (checked against
 * the budget).  A picture of another size or type is an error naming it.
 * `paths` is copied. */
LUMX_API
LUMX_NODISCARD int lumx_images_source_new(lumx_source **out, const char *const *paths, size_t n,
                                          const lumx_opts *o);

/* Expand a printf pattern with one integer conversion ("window_%03d.hdr"):
 * with count > 0 the names for 0 .. count-1 (each must exist); with 0, the
 * names from 0 up to the first that does not exist.  A pattern that matches
 * no file is LUMX_EIO naming the pattern.  *paths (n strings) is owned by
 * the caller: free with lumx_paths_free. */
LUMX_API
LUMX_NODISCARD int lumx_pattern_expand(const char *pattern, uint64_t count, char ***paths,
                                       size_t *n);
LUMX_API
void lumx_paths_free(char **paths, size_t n);
/* Whether an output name asks for one file per index: 1 when it holds a '%'
 * that is not part of "%%" (lumx_pattern_check then says whether it is a
 * valid pattern), 0 for a plain name (whose "%%" stay as they are). */
LUMX_API
int lumx_pattern_is(const char *name);
/* Validate a pattern: exactly one %d, %i or %u conversion, with flags out
 * of "-+ 0#" and a width (8 characters at most from the '%'), and no other
 * conversion but %%.  0, or LUMX_EARG quoting the pattern. */
LUMX_API
LUMX_NODISCARD int lumx_pattern_check(const char *pattern);
/* Format a pattern with an index (any uint64_t: the conversion is made
 * unsigned long long), "%%" becoming "%", into buf of size bytes: LUMX_EARG
 * for an invalid pattern, LUMX_ELIMIT for a name that does not fit. */
LUMX_API
LUMX_NODISCARD int lumx_pattern_format(const char *pattern, uint64_t index, char *buf,
                                       size_t size);

/* ---- matrices as image sets ------------------------------------------------------ */

typedef struct lumx_frames_opts {
    const char *pattern;      /* output names: a %d pattern, or one .exr with multipart */
    lumx_image_format format; /* AUTO = from the pattern's extension */
    int multipart;            /* one multi-part EXR, a part per column */
    const lumx_range *sel;    /* columns to write (ranges, ascending), NULL = all */
    size_t nsel;
    uint32_t width, height;   /* picture size when the rows are not a PIXEL axis */
    int number_full;          /* number files by the full-series index of a selected
                                 time axis instead of the column index */
    const char *history;      /* a command line added to each picture's history after
                                 the source's, or NULL */
    lumx_image_wopts w;
    lumx_png_opts png;
} lumx_frames_opts;

/* Write one picture per selected column of src (rows = pixels).  src must
 * have random access (wrap a stream in lumx_spill_tiled() first); columns are
 * read in blocks within a quarter of the budget.  Each file is written under
 * a temporary name and renamed when complete.  *nwritten (may be NULL) gets
 * the number of files written; o->progress, when set, is called after each
 * with the files written and the files to write. */
LUMX_API
LUMX_NODISCARD int lumx_frames_write(lumx_source *src, const lumx_frames_opts *fo,
                                     const lumx_opts *o, uint64_t *nwritten);

/* One column of a pixels x N source as an image (reads the column through
 * random access: the source must support it). */
LUMX_API
LUMX_NODISCARD int lumx_image_from_column(lumx_image **out, lumx_source *src, uint64_t col,
                                          uint32_t width, uint32_t height, const lumx_opts *o);

/* A contact sheet: the columns `cols` (n of them) of a pixels x N source
 * side by side, `across` per row (0 = about square), each reduced by an
 * integer factor `shrink` (box average; 0 or 1 = none), separated by `gap`
 * black pixels.  The source needs random access (wrap a stream in
 * lumx_spill_tiled first).  layout (may be NULL) gets the arrangement made,
 * for a preview that labels each picture (its labels set to NULL). */
LUMX_API
LUMX_NODISCARD int lumx_sheet_make(lumx_image **out, lumx_png_panels *layout, lumx_source *src,
                                   const uint64_t *cols, size_t n, uint32_t width,
                                   uint32_t height, uint32_t across, uint32_t shrink,
                                   uint32_t gap, const lumx_opts *o);

/* ---- view rays as a matrix (src/image/image_rays.c) ------------------------------
 * rows = the W x H pixels in Radiance's order (PIXEL axis with the view),
 * 2 columns (origin, direction), 3 components (x, y, z), of dtype: the
 * bytes of the data are those of `vwrays -ff` (or -fd) for the same view
 * and size.  Random access; rays computed on demand (memory: one tile).
 * The view must be set up; it is copied. */
LUMX_API
LUMX_NODISCARD int lumx_rays_source_new(lumx_source **out, const lumx_view *v, uint32_t width,
                                        uint32_t height, lumx_dtype dtype);

#ifdef __cplusplus
}
#endif
#endif
