/* SPDX-License-Identifier: MIT */
/* NumPy .npy headers (fmt_npy.c) and the shortest round-trip number text of
 * CSV output (fmt_csv.c).  Internal: for the readers, the unit tests and the
 * fuzz target. */
#ifndef FMT_NPY_H
#define FMT_NPY_H

#include "../src/common/lumx_internal.h"

#define NPY_MAGIC "\x93NUMPY"
#define NPY_MAGIC_LEN 6u
/* The longest header lumx reads (the dictionary and its padding).  numpy
 * writes some 120 bytes for the arrays lumx reads; its own reader stops at
 * 10000 by default. */
#define NPY_MAX_HEADER 65000u

typedef struct npy_hdr {
    unsigned major, minor;
    size_t data_off; /* bytes before the data: magic, lengths, dictionary */
    lumx_dtype dtype;
    unsigned ndim;
    uint64_t shape[3]; /* rows, cols, components (components 1 when ndim == 2) */
} npy_hdr;

/* The fixed part of a header: magic, version and header length, from the
 * first n bytes of p.  Sets *total to the bytes of the whole header (what
 * npy_header_parse needs).  LUMX_ETRUNC when n is too short to tell,
 * LUMX_EFORMAT / LUMX_ENOTSUP naming `name` otherwise. */
int npy_preamble(const uint8_t *p, size_t n, const char *name, size_t *total);

/* Parse a whole header (n >= the *total of npy_preamble) and check that it
 * describes an array lumx reads: '<f4' or '<f8', C order, shape (R, C) or
 * (R, C, K) within formats/lmx.md §2.  Errors name `name`, the byte of the
 * header where parsing stopped, and what was expected. */
int npy_header_parse(const uint8_t *p, size_t n, const char *name, npy_hdr *h);

/* Write v with the fewest significant digits that read back (strtof for
 * float32, strtod for float64) as the same value, positionally ("0.1", "3",
 * "100") unless the exponent form is shorter ("1e-07", "1.5e+10"); "nan",
 * "inf", "-inf" for non-finite values.  buf holds at least 48 bytes.
 * Returns the length. */
size_t csv_format_number(char *buf, double v, lumx_dtype t);

/* 1 when s is a .npy reader (for lumx_source_format). */
int lumx_npy_source(const lumx_source *s);

#endif
