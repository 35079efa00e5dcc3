/* SPDX-License-Identifier: MIT */
/*
 * Parsing the text forms of numbers, sizes and index range lists, as the
 * metadata of a header and the options of a front end write them.
 *
 * Every call reads a whole NUL-terminated string: a value followed by
 * anything else is refused, so "12x" is never read as 12.  On failure a
 * number's *out is left untouched and the thread's message says what was
 * wrong, quoting the string.  Inputs are borrowed; a list returned through
 * `**out` belongs to the caller (free()).  Thread safety: every call may be
 * made from any thread.
 */
#ifndef LUMX_PARSE_H
#define LUMX_PARSE_H

#include <stddef.h>
#include <stdint.h>

#include "lumx_err.h"
#include "lumx_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A non-negative decimal integer, white space allowed around it, no sign.
 * 0, or LUMX_EARG when it is not one or exceeds UINT64_MAX. */
LUMX_API
LUMX_NODISCARD int lumx_parse_u64(const char *s, uint64_t *out);

/* A decimal integer with an optional sign, white space allowed around it.
 * 0, or LUMX_EARG when it is not one or lies outside -2^31+1 .. 2^31-1. */
LUMX_API
LUMX_NODISCARD int lumx_parse_int(const char *s, int *out);

/* A number as strtod() reads it (so also "inf", "nan" and hexadecimal: a
 * caller that wants a finite value checks), white space allowed around it.
 * 0, or LUMX_EARG when it is not one or overflows or underflows a double. */
LUMX_API
LUMX_NODISCARD int lumx_parse_double(const char *s, double *out);

/* A byte count: a non-negative number with an optional binary multiple K, M,
 * G or T (1024-based, either case) and an optional "B" or "iB" after it
 * ("512M", "1.5GiB", "64k", "100"); a fraction of a byte is dropped.  0, or
 * LUMX_EARG when it is not one or exceeds SIZE_MAX / 2. */
LUMX_API
LUMX_NODISCARD int lumx_parse_size(const char *s, size_t *out);

/* A list of 0-based index ranges, "a-b,c,d-e": each item N (one index) or
 * N-M (N to M inclusive, N <= M), N and M decimal digits without sign or
 * white space, items separated by single commas.  The ranges must ascend
 * without overlapping (each N above the M before it; adjacent is allowed)
 * and there must be at least one.  "0-18446744073709551615" is refused: its
 * count does not fit.  Bounds against a dimension are the caller's to check.
 * 0 with *out = the ranges (first, count) in order and *n their number; or
 * LUMX_EARG (message: what is wrong, quoting s) or LUMX_ENOMEM, and *out =
 * NULL, *n = 0. */
LUMX_API
LUMX_NODISCARD int lumx_ranges_parse(const char *s, lumx_range **out, size_t *n);

#ifdef __cplusplus
}
#endif
#endif
