/* SPDX-License-Identifier: MIT */
/* Hooks between operators (internal). */
#ifndef LUMX_OPS_INTERNAL_H
#define LUMX_OPS_INTERNAL_H

#include "lumx/lumx_ops.h"

/* ---- distributed products (src/mpi/mpi_product.c) ----------------------------------
 * A product that streams its first operand can compute any of its output row
 * blocks on its own, by the same GEMM calls as when it streams (so the bytes
 * are those of one process).  The layout: */
typedef struct lumx__mm_layout {
    uint64_t nrows, ncols;  /* of the product */
    uint64_t nblocks;       /* output row blocks of block_rows rows (the last may be shorter) */
    uint32_t block_rows;
    uint64_t K;             /* columns of the first operand */
    uint64_t in_row_bytes;  /* bytes of one of its rows */
    uint64_t nnz;           /* output columns that are not known zero (night steps are) */
    const uint64_t *nzcol;  /* their indices, ascending (borrowed from the product) */
} lumx__mm_layout;
/* Plan the product and hold its right factor (reads every operand but the
 * first).  1 and the layout when its row blocks can be computed one by one
 * (the first operand is streamed and has random access), 0 when not (held
 * whole, a pipe, not a product), <0 on error. */
int lumx__matmul_dist_start(lumx_source *s, lumx__mm_layout *lay);
/* Rows of row block b of the first operand that are not all zero (the work of
 * that block is proportional to it).  Reads that block. */
int lumx__matmul_dist_nonzero_rows(lumx_source *s, uint64_t b, uint32_t *nzr);
/* One unit of work: output row block `block`, columns [col_lo, col_hi). */
typedef struct lumx__mm_unit {
    uint64_t block, col_lo, col_hi;
} lumx__mm_unit;
/* Called in unit order with the finished block: a full-width chunk (nrows x
 * ncols) whose columns outside the unit's range are unspecified. */
typedef int (*lumx__mm_emit)(void *ud, size_t i, const lumx_chunk *blk);
/* Compute n units over the product's threads, reading the first operand's
 * blocks by random access; emit gets them in order. */
int lumx__matmul_dist_run(lumx_source *s, const lumx__mm_unit *u, size_t n, lumx__mm_emit emit,
                          void *ud);

#endif
