/* SPDX-License-Identifier: MIT */
/* Hooks between operators (internal). */
#ifndef LUMX_OPS_INTERNAL_H
#define LUMX_OPS_INTERNAL_H

#include "lumx/lumx_ops.h"

/* Push a row/column selection into a product that has not emitted anything:
 * returns 1 when done (the product now yields only the selection), 0 when
 * `s` is not such a product (wrap it in a slice instead), <0 on error. */
int lumx__matmul_push_slice(lumx_source *s, const lumx_range *rows, size_t nrows,
                            const lumx_range *cols, size_t ncols, const lumx_opts *o);
/* The non-zero columns of a product, known without computing it (from the
 * held right factor): 1 and the ranges, 0 when `s` is not a product. */
int lumx__matmul_nonzero_cols(lumx_source *s, lumx_range **out, size_t *n);

#endif
