/* SPDX-License-Identifier: MIT */
/*
 * Operators over sources.  Unless stated otherwise an operator borrows its
 * input sources (they must outlive the call or the operator source) and
 * leaves them consumed.
 */
#ifndef LUMX_OPS_H
#define LUMX_OPS_H

#include "lumx_source.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- comparison (the role of Radiance's radcompare) ----------------------- */

typedef struct lumx_cmp_opts {
    double rtol; /* per value: |a-b| <= atol + rtol * max(|a|,|b|) */
    double atol;
    double rms;  /* whole matrix: sqrt(sum (a-b)^2 / sum (a^2+b^2)/2) <= rms; <0 = off */
    int exact;   /* values must be bit-identical (as float64): -0 != +0, NaN == NaN only
                    with the same payload */
} lumx_cmp_opts;

typedef struct lumx_cmp_result {
    uint64_t nvalues;  /* values compared */
    uint64_t nbad;     /* values outside the per-value tolerance */
    double max_abs;    /* largest |a-b| */
    double worst_excess; /* largest |a-b| / (atol + rtol*max(|a|,|b|)) */
    uint64_t worst_row, worst_col;
    uint32_t worst_comp;
    double worst_a, worst_b;
    double rel_rms;    /* as defined for rms above */
    int dims_differ;   /* shapes differ: nothing else is meaningful */
    int pass;
} lumx_cmp_result;

/* Compare two sources value by value.  Returns 0 when the comparison ran
 * (whatever its outcome, see res->pass), <0 on a read error. */
LUMX_NODISCARD int lumx_cmp(lumx_source *a, lumx_source *b, const lumx_cmp_opts *co,
                            const lumx_opts *o, lumx_cmp_result *res);

/* ---- statistics ------------------------------------------------------------- */

typedef struct lumx_stats {
    double min, max;  /* over finite values */
    double sum;       /* over finite values, accumulated in double */
    uint64_t n;       /* all values */
    uint64_t zeros, nans, pinfs, ninfs;
} lumx_stats;

/* Per-component statistics; `out` has hdr.ncomp entries. */
LUMX_NODISCARD int lumx_stats_compute(lumx_source *s, const lumx_opts *o, lumx_stats *out);

/* ---- deterministic random matrices (tests and benchmarks) ------------------- */

typedef struct lumx_random_opts {
    uint64_t seed;
    double lo, hi;   /* uniform in [lo, hi) */
    int night;       /* zero every column c with c mod 24 outside 6..17 (an hourly sky) */
    double zero_rows; /* fraction of rows that are all zero (chosen by hash) */
} lumx_random_opts;

/* A source whose element (r, c, k) depends only on the seed and (r, c, k), so
 * any grid, any order and any thread count give the same values.  Random
 * access is supported.  h gives dimensions, type, grid and axes (copied). */
LUMX_NODISCARD int lumx_random_new(lumx_source **out, const lumx_header *h,
                                   const lumx_random_opts *ro);

#ifdef __cplusplus
}
#endif
#endif
