/* SPDX-License-Identifier: MIT */
/*
 * The inside of a source, for the library's implementations (readers,
 * operators, the tracer): each embeds struct lumx_source as its first member
 * and gives a table of its operations.  Not installed: library users see an
 * opaque lumx_source and implement one through lumx_source_new().
 */
#ifndef LUMX_SOURCE_INTERNAL_H
#define LUMX_SOURCE_INTERNAL_H

#include "lumx/lumx_source.h"

typedef struct lumx_source_ops {
    const char *kind;
    int (*next)(lumx_source *s, const lumx_chunk **out);
    /* NULL when the source has no random access */
    int (*read)(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst,
                int *zero);
    void (*destroy)(lumx_source *s);
} lumx_source_ops;

/* What a source may offer beyond reading, to the operators that wrap it;
 * either may be NULL. */
typedef struct lumx_source_hooks {
    /* select: take over a selection of rows
     * and/or columns (NULL = all), so that only what is kept is computed;
     * 1 when s now yields just the selection, 0 when it cannot now (the
     * caller wraps it in a slice), <0 on an error after which s is only to
     * be freed.  Called by lumx_slice_new before anything was read. */
    int (*select)(lumx_source *s, const lumx_range *rows, size_t nrows, const lumx_range *cols,
                  size_t ncols, const lumx_opts *o);
    /* nonzero_cols: the columns that may hold a non-zero value,
     * known without reading the source (a product's held right factor): 1
     * and the ranges (*out malloc'd), 0 when unknown, <0 on an error. */
    int (*nonzero_cols)(lumx_source *s, lumx_range **out, size_t *n);
} lumx_source_hooks;

struct lumx_source {
    const lumx_source_ops *ops;
    lumx_header hdr;
    char *name;  /* file name or operator description, for messages */
    int err;     /* sticky error */
    int started; /* a chunk or a region was asked for: the header is fixed */
    const lumx_source_hooks *hooks; /* NULL = none (set after lumx_source_base_init) */
    lumx_progress_fn watch;         /* lumx_source_watch: NULL = none */
    void *watch_ud;
    uint64_t watched; /* elements yielded since watched */
};

/* Initialise the base (copies name; NULL = ops->kind), free it. */
LUMX_NODISCARD int lumx_source_base_init(lumx_source *s, const lumx_source_ops *ops,
                                         const char *name);
void lumx_source_base_free(lumx_source *s);

/* The next tile of a band of whole rows read into `block` (nrows rows from
 * row0): columns col0.. up to h->tile_cols of them, pointing into block when
 * the tile is the whole width, else copied into `tile`.  For readers whose
 * file holds whole rows (Radiance matrices, .npy).  Returns its column count. */
uint32_t lumx_chunk_cut_rows(lumx_chunk *c, const lumx_header *h, uint64_t row0,
                             uint32_t nrows, uint64_t col0, const uint8_t *block,
                             uint8_t *tile);

/* For writers: LUMX_ERANGE naming the first NaN or infinity of a row block
 * (row, column, component) unless o->allow_nonfinite or the block is known
 * finite; 0 otherwise. */
int lumx_rowblock_check_finite(const lumx_source *src, const lumx_rowblock *b,
                               const lumx_opts *o);

#endif
