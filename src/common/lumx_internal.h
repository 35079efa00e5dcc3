/* SPDX-License-Identifier: MIT */
/*
 * Internal helpers shared by the library modules: checked allocation, byte
 * order, XXH64, a growable string buffer, number parsing, a thread pool.
 * Not installed.
 */
#ifndef LUMX_INTERNAL_H
#define LUMX_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "lumx/lumx_err.h"
#include "lumx/lumx_parse.h"
#include "lumx/lumx_source.h"
#include "lumx/lumx_stream.h"
#include "lumx/lumx_types.h"

#define LUMX_HIDDEN __attribute__((visibility("hidden")))
#define LUMX_MIN(a, b) ((a) < (b) ? (a) : (b))
#define LUMX_MAX(a, b) ((a) > (b) ? (a) : (b))
/* A hot loop the compiler should vectorise at -O2 too (GCC's -O2 cost
 * model leaves loops with epilogues scalar), for AVX2 where the CPU has it
 * (a clone chosen at load time) and for the baseline otherwise.  Static
 * functions only: the clones' resolver of an extern function is exported
 * whatever its visibility (tests/cli/exports.sh). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define LUMX_VECTORIZE                                                                        \
    __attribute__((optimize("tree-vectorize", "vect-cost-model=dynamic"),                   \
                   target_clones("avx2", "default")))
#elif defined(__GNUC__) && !defined(__clang__)
#define LUMX_VECTORIZE __attribute__((optimize("tree-vectorize", "vect-cost-model=dynamic")))
#else
#define LUMX_VECTORIZE
#endif

/* ---- allocation: every failure sets the message ---------------------------- */
void *lumx_malloc(size_t n);
void *lumx_calloc(size_t n, size_t size);
void *lumx_realloc(void *p, size_t n);
void *lumx_malloc_array(size_t n, size_t size); /* overflow-checked n*size */
void *lumx_aligned_alloc(size_t n);             /* 64-byte aligned, free() */
char *lumx_strdup(const char *s);
char *lumx_strndup(const char *s, size_t n);
/* a*b without overflow; 0 and *r set, or LUMX_ELIMIT */
int lumx_mul_ok(uint64_t a, uint64_t b, uint64_t *r);

/* Refuse an allocation derived from input sizes that exceeds the memory
 * budget: LUMX_ELIMIT naming `name` and `what`. */
int lumx_budget_check(uint64_t bytes, const lumx_opts *o, const char *name, const char *what);

/* Test hook: fail the n-th allocation from now (0 = never).  Armed at
 * start-up from LUMX_FAIL_ALLOC=N in the environment (common_mem.c) for the
 * fault-injection tests. */
void lumx_alloc_fail_after(uint64_t n);
/* Since lumx_alloc_fail_after: allocations seen while it was armed, and
 * which of them was failed (0 = none: the countdown was never reached). */
void lumx_alloc_hook_stats(uint64_t *calls, uint64_t *failed);

/* The tile grid of a reader's source (a Radiance matrix, .npy, a picture):
 * what o asks for (--tile), else the default grid fitted to o->mem
 * (lumx_header_fit_tiles); a dimension o gives wins over the default one.
 * h's dimensions and element type must be set. */
void lumx_header_input_tiles(lumx_header *h, const lumx_opts *o);

/* ---- axes ------------------------------------------------------------------ */
/* The words of the LMX axis text (formats/lmx.md §4) for a sky's ground
 * patch ("first", "last", "none") and a Klems basis ("full", ...). */
const char *lumx_axis_ground_name(lumx_ground g);
const char *lumx_axis_klems_name(lumx_klems k);

/* ---- byte order ------------------------------------------------------------ */
static inline uint32_t lumx_ld32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t lumx_ld64(const uint8_t *p)
{
    return (uint64_t)lumx_ld32(p) | (uint64_t)lumx_ld32(p + 4) << 32;
}
static inline uint16_t lumx_ld16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static inline void lumx_st16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
static inline void lumx_st32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}
static inline void lumx_st64(uint8_t *p, uint64_t v)
{
    lumx_st32(p, (uint32_t)v);
    lumx_st32(p + 4, (uint32_t)(v >> 32));
}
static inline int lumx_host_big_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 0;
}
/* Swap each `size`-byte word (4 or 8) of n words in place. */
void lumx_bswap_words(void *p, size_t n, size_t size);

/* A temporary file that a signal must not leave behind (common_stream.c's
 * registry, emptied by lumx_stream_cleanup_signal): the slot, or -1 when
 * the registry is full (the file is then not cleaned on a signal). */
int lumx_tmp_register(const char *path);
void lumx_tmp_unregister(int slot);

/* Seconds on the monotonic clock, for timings and progress. */
static inline double lumx_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* ---- XXH64 (xxHash spec, seed 0 unless given) ------------------------------ */
typedef struct lumx_xxh64_state {
    uint64_t v[4];
    uint64_t total;
    uint8_t buf[32];
    size_t nbuf;
    uint64_t seed;
} lumx_xxh64_state;
uint64_t lumx_xxh64(const void *p, size_t n, uint64_t seed);
void lumx_xxh64_init(lumx_xxh64_state *st, uint64_t seed);
void lumx_xxh64_update(lumx_xxh64_state *st, const void *p, size_t n);
uint64_t lumx_xxh64_final(const lumx_xxh64_state *st);

/* ---- growable string ------------------------------------------------------- */
typedef struct lumx_sbuf {
    char *s;
    size_t len, cap;
    int err; /* sticky: set when an append failed */
} lumx_sbuf;
void lumx_sbuf_init(lumx_sbuf *b);
void lumx_sbuf_free(lumx_sbuf *b);
int lumx_sbuf_add(lumx_sbuf *b, const char *s, size_t n);
int lumx_sbuf_puts(lumx_sbuf *b, const char *s);
int lumx_sbuf_printf(lumx_sbuf *b, const char *fmt, ...) LUMX_PRINTF(2, 3);
int lumx_sbuf_putc(lumx_sbuf *b, char c);
/* take the string (NUL-terminated, caller frees); leaves b empty */
char *lumx_sbuf_take(lumx_sbuf *b, size_t *len);
/* A double in the fewest %g digits that read back exactly (0.8, 1e-05,
 * 0.1 + 0.2 as 0.30000000000000004): the form of numbers in headers.
 * Returns buf. */
#define LUMX_NUM_BUF 32
char *lumx_num_shortest(double v, char buf[LUMX_NUM_BUF]);
int lumx_sbuf_putnum(lumx_sbuf *b, double v);

/* ---- parsing (and lumx/lumx_parse.h) ---------------------------------------- */
/* Fast text-to-double for ASCII matrices: parses a number at *p (skipping
 * leading white space), advances *p.  Returns 1 on a number, 0 on end of the
 * buffer, -1 on a malformed token.  Correctly rounded for up to 19 significant
 * digits (falls back to strtod beyond). */
int lumx_scan_double(const char **p, const char *end, double *out);

/* ---- thread pool ----------------------------------------------------------- */
/* A fixed pool of workers running jobs from a FIFO.  With 0 workers jobs run
 * inline in lumx_pool_submit().  A job's error message is carried back to the
 * thread that waits for it. */
typedef struct lumx_pool lumx_pool;
typedef struct lumx_job {
    int (*fn)(void *arg);
    void *arg;
    /* private */
    int rc;
    int done;
    char msg[512];
    struct lumx_job *next;
} lumx_job;
int lumx_pool_new(lumx_pool **out, unsigned workers);
void lumx_pool_free(lumx_pool *p);
unsigned lumx_pool_workers(const lumx_pool *p);
/* Queue a job (caller owns `job`, which must stay alive until waited). */
void lumx_pool_submit(lumx_pool *p, lumx_job *job, int (*fn)(void *), void *arg);
/* Wait for a job; returns its rc (and sets this thread's message on error). */
int lumx_pool_wait(lumx_pool *p, lumx_job *job);
/* Run fn(arg, i) for i in [0, n) over the pool and the calling thread; returns
 * the first error by index order (deterministic message). */
int lumx_pool_for(lumx_pool *p, size_t n, int (*fn)(void *arg, size_t i), void *arg);

/* Number of online CPUs (at least 1). */
unsigned lumx_ncpu(void);
/* Total physical memory in bytes (0 if unknown). */
uint64_t lumx_physmem(void);

/* Test hook: make a memory stream behave like a pipe (no seek, no size). */
void lumx_stream_mem_unseekable(lumx_stream *s);

/* ---- numbers --------------------------------------------------------------- */
/* Convert n values between element types; f64->f32 fails with LUMX_ERANGE on
 * overflow (|x| > FLT_MAX) instead of producing Inf.  *bad gets the index of
 * the first offending value. */
int lumx_convert_values(void *dst, lumx_dtype dt, const void *src, lumx_dtype st, size_t n,
                        size_t *bad);
/* Index of the first NaN/Inf among n values, or n. */
size_t lumx_find_nonfinite(const void *p, lumx_dtype t, size_t n);
/* 1 if a float32 of p[0..n) is Inf or NaN (at vector speed, no position). */
int lumx_any_nonfinite_f32(const float *p, size_t n);
/* 1 if all n values are +0 (bitwise zero). */
int lumx_all_zero(const void *p, lumx_dtype t, size_t n);

#endif
