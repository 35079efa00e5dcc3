/* SPDX-License-Identifier: MIT */
/*
 * Sources: everything that yields matrix data.  A file reader, an operator
 * and the tracer are all sources.
 *
 * A source's header (dimensions, axes, units, components, tile grid) is
 * complete when it is created, so a consumer can check compatibility before
 * any work; only nrows may be LUMX_UNKNOWN for a stream, and is then set when
 * lumx_source_next() returns 0.
 *
 * Sequential access: lumx_source_next() yields the tiles of the header's grid
 * (tile_rows x tile_cols, the last row/column of tiles possibly smaller) in
 * canonical order: row-block by row-block, left to right within a row-block.
 * It returns 1 with a chunk, 0 at the end, <0 on error.  The chunk is
 * borrowed: valid until the next call on the same source.
 *
 * Random access (optional, lumx_source_can_read()): lumx_source_read() copies
 * any rectangle into a caller buffer.  Sources that support it: seekable LMX
 * and Radiance binary files, in-memory matrices, most operators over
 * random-access inputs.
 *
 * Errors stick to the source.  lumx_source_free() is NULL-safe.  The
 * source object is opaque: its header is read through lumx_source_header()
 * and changed only through the setters below; lumx_source_new() makes a
 * source of the caller's own callbacks.
 */
#ifndef LUMX_SOURCE_H
#define LUMX_SOURCE_H

#include <stddef.h>
#include <stdint.h>

#include "lumx_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct lumx_chunk {
    uint64_t row0, col0;
    uint32_t nrows, ncols;
    uint32_t ncomp;
    lumx_dtype dtype;
    int zero;   /* 1 when every element is known to be 0 (data still valid) */
    int finite; /* 1 when every element is known to be finite (no NaN/Inf) */
    void *data; /* nrows*ncols*ncomp elements, row-major, components interleaved */
} lumx_chunk;

typedef void (*lumx_progress_fn)(void *ud, uint64_t done, uint64_t total);

/* Options shared by readers, writers and operators.  Zero-initialise and set
 * what you need (lumx_opts_init gives the defaults). */
/* opts.level: LMX tiles stored raw (checksummed, zero tiles still elided):
 * no shuffle, no compression, the fastest to write and to read. */
#define LUMX_LEVEL_RAW (-1000)

typedef struct lumx_opts {
    unsigned threads;        /* worker threads, 0 = all cores */
    size_t mem;              /* memory budget in bytes, 0 = default */
    const char *tmpdir;      /* spill directory, NULL = $TMPDIR or /tmp */
    int level;               /* zstd level for LMX output; LUMX_LEVEL_RAW: tiles raw */
    uint32_t tile_rows;      /* requested tile grid, 0 = the default */
    uint32_t tile_cols;
    unsigned stream_flags;   /* LUMX_STREAM_* for outputs */
    int allow_nonfinite;     /* pass NaN/Inf through instead of failing */
    lumx_dtype dtype;        /* requested element type, 0 = keep */
    lumx_progress_fn progress;
    void *progress_ud;
} lumx_opts;

LUMX_API
void lumx_opts_init(lumx_opts *o);
/* Threads to use (resolving 0 to the number of online CPUs). */
LUMX_API
unsigned lumx_opts_threads(const lumx_opts *o);
/* Memory budget in bytes (resolving 0 to the default: 1/8 of RAM, at least
 * 256 MiB, at most 4 GiB). */
LUMX_API
size_t lumx_opts_mem(const lumx_opts *o);

typedef struct lumx_source lumx_source;

LUMX_API
LUMX_NODISCARD int lumx_source_next(lumx_source *s, const lumx_chunk **out);
LUMX_API
LUMX_NODISCARD int lumx_source_read(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr,
                                    uint64_t nc, void *dst, int *zero);
LUMX_API
int lumx_source_can_read(const lumx_source *s);
/* The header (borrowed, valid while the source lives; nrows is updated when
 * a stream of unknown length ends). */
LUMX_API
const lumx_header *lumx_source_header(const lumx_source *s);
/* The file name or operator description used in its messages (borrowed). */
LUMX_API
const char *lumx_source_name(const lumx_source *s);
/* Watch a source being read, for a progress report: after each chunk
 * lumx_source_next() returns, fn(ud, done, total) with the elements (rows x
 * columns) yielded so far and rows x columns of the header (0 while the row
 * count is unknown), in the thread that called lumx_source_next().  Only
 * this source's chunks count, not those its operators read from their
 * inputs.  fn NULL: no more calls. */
LUMX_API
void lumx_source_watch(lumx_source *s, lumx_progress_fn fn, void *ud);
LUMX_API
void lumx_source_free(lumx_source *s);

/* What a caller may change in a source's header, before its first chunk:
 * what its values are (a product of coefficient matrices and a sky is
 * irradiance at sensors, radiance at pixels), and the axis descriptors
 * (each must describe the source's dimension: lumx_axis_check).  LUMX_EARG
 * once the source has yielded data. */
LUMX_API
LUMX_NODISCARD int lumx_source_set_units(lumx_source *s, lumx_units units);
LUMX_API
LUMX_NODISCARD int lumx_source_set_axes(lumx_source *s, const lumx_axis *rows,
                                        const lumx_axis *cols);

/* A source implemented by the caller.  `next` yields the chunks of h's tile
 * grid in canonical order as lumx_source_next() describes (1 with a chunk
 * borrowed until the next call, 0 at the end, <0 on error with a message
 * from lumx_fail); `read`, if not NULL, copies a rectangle as
 * lumx_source_read() (the region is checked before it is called); `destroy`
 * (may be NULL) frees `ud` when the source is freed, also when
 * lumx_source_new fails.  h is copied; with h->nrows = LUMX_UNKNOWN the row
 * count becomes the rows yielded when next returns 0. */
typedef struct lumx_source_callbacks {
    int (*next)(void *ud, const lumx_chunk **out);
    int (*read)(void *ud, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst,
                int *zero);
    void (*destroy)(void *ud);
} lumx_source_callbacks;

LUMX_API
LUMX_NODISCARD int lumx_source_new(lumx_source **out, const lumx_header *h, const char *name,
                                   const lumx_source_callbacks *cb, void *ud);

/* An in-memory matrix as a source.  `data` holds nrows*ncols*ncomp elements
 * of h->dtype; with `own` the source frees it.  The header is copied. */
LUMX_API
LUMX_NODISCARD int lumx_mem_source_new(lumx_source **out, const lumx_header *h, void *data,
                                       int own, const char *name);

/* Re-tile a source into another grid (buffers one input row-block and one
 * output row-block).  Takes ownership of `in`. */
LUMX_API
LUMX_NODISCARD int lumx_retile_new(lumx_source **out, lumx_source *in, uint32_t tile_rows,
                                   uint32_t tile_cols, const lumx_opts *o);

/* Convert a source's elements to another type (float64 -> float32 fails on
 * overflow, with the position).  Takes ownership of `in`. */
LUMX_API
LUMX_NODISCARD int lumx_cast_new(lumx_source **out, lumx_source *in, lumx_dtype t);

/* Row-blocks: whole rows gathered from the tiles of one row of the grid. */
typedef struct lumx_rowblocks lumx_rowblocks;
typedef struct lumx_rowblock {
    uint64_t row0;
    uint32_t nrows;
    uint64_t ncols;
    uint32_t ncomp;
    lumx_dtype dtype;
    int zero;   /* every tile in the block was zero */
    int finite; /* every tile in the block is known finite */
    void *data; /* nrows*ncols*ncomp elements */
} lumx_rowblock;

/* Borrows `src` (it must outlive the iterator). */
LUMX_API
LUMX_NODISCARD int lumx_rowblocks_new(lumx_rowblocks **out, lumx_source *src, const lumx_opts *o);
/* 1 with a block (borrowed until the next call), 0 at end, <0 error. */
LUMX_API
LUMX_NODISCARD int lumx_rowblocks_next(lumx_rowblocks *it, const lumx_rowblock **out);
LUMX_API
void lumx_rowblocks_free(lumx_rowblocks *it);

/* Row reader: the next n rows of a source, whatever its tile grid, converted
 * to a type (float64 -> float32 overflow is an error with the position).
 * Borrows `src`.  lumx_rowreader_read returns 0 with *got < n only at the end. */
typedef struct lumx_rowreader lumx_rowreader;
LUMX_API
LUMX_NODISCARD int lumx_rowreader_new(lumx_rowreader **out, lumx_source *src, const lumx_opts *o);
LUMX_API
LUMX_NODISCARD int lumx_rowreader_read(lumx_rowreader *rr, uint64_t n, lumx_dtype t, void *dst,
                                       uint64_t *got);
LUMX_API
void lumx_rowreader_free(lumx_rowreader *rr);

/* Spill a source to a temporary LMX file (in o->tmpdir) and reopen it with
 * random access; takes ownership of `in`.  For operators that must revisit
 * a non-seekable input.  Sources that already have random access are
 * returned unchanged. */
LUMX_API
LUMX_NODISCARD int lumx_spill(lumx_source **out, lumx_source *in, const lumx_opts *o);
/* The same, re-tiled on the way into tile_rows x tile_cols tiles (0: keep
 * the input's) for a consumer that reads narrow column strips. */
LUMX_API
LUMX_NODISCARD int lumx_spill_tiled(lumx_source **out, lumx_source *in, uint32_t tile_rows,
                                    uint32_t tile_cols, const lumx_opts *o);

/* Read a whole source into memory as `dtype` (checking the budget).  *data is
 * malloc'd, owned by the caller.  nrows becomes known. */
LUMX_API
LUMX_NODISCARD int lumx_source_slurp(lumx_source *s, lumx_dtype dtype, const lumx_opts *o,
                                     void **data);

#ifdef __cplusplus
}
#endif
#endif
