/* SPDX-License-Identifier: MIT */
/* Helpers for the cmocka unit tests. */
#ifndef LUMX_TESTUTIL_H
#define LUMX_TESTUTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ftw.h>
#include <unistd.h>

#include <cmocka.h>

#include "lumx/lumx.h"

/* cmocka 1.1.5's assert_float_equal casts to float: compare doubles here. */
#define assert_near(a, b, rtol, atol)                                                        \
    do {                                                                                     \
        double an_a = (a), an_b = (b);                                                       \
        double an_tol = (atol) + (rtol)*fmax(fabs(an_a), fabs(an_b));                        \
        if (!(fabs(an_a - an_b) <= an_tol))                                                  \
            fail_msg("%s = %.17g vs %s = %.17g (tol %.3g)", #a, an_a, #b, an_b, an_tol);     \
    } while (0)

#define assert_ok(expr)                                                                      \
    do {                                                                                     \
        int ao_rc = (expr);                                                                  \
        if (ao_rc < 0)                                                                       \
            fail_msg("%s failed: %d %s", #expr, ao_rc, lumx_errmsg());                       \
    } while (0)

#define assert_fails(expr, code)                                                             \
    do {                                                                                     \
        int af_rc = (expr);                                                                  \
        if (af_rc != (code))                                                                 \
            fail_msg("%s returned %d, expected %d (%s)", #expr, af_rc, (int)(code),          \
                     lumx_errmsg());                                                         \
    } while (0)

static char tmp_dir_[256];

static int tmp_rm_(const char *p, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    return remove(p);
}

/* Remove the temporary directory (call at the end of main). */
static inline void tmp_cleanup(void)
{
    if (tmp_dir_[0])
        nftw(tmp_dir_, tmp_rm_, 16, FTW_DEPTH | FTW_PHYS);
}

/* A fresh temporary directory per test run; returns a path inside it. */
static inline const char *tmp_path(const char *name)
{
    char *dir = tmp_dir_;
    static char buf[512];
    if (!dir[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(dir, sizeof tmp_dir_, "%s/lumx-test.XXXXXX", t && *t ? t : "/tmp");
        if (!mkdtemp(dir))
            fail_msg("mkdtemp failed");
    }
    snprintf(buf, sizeof buf, "%s/%s", dir, name);
    return buf;
}

static inline uint64_t test_rand(uint64_t *s)
{
    uint64_t x = (*s += UINT64_C(0x9E3779B97F4A7C15));
    x = (x ^ (x >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    x = (x ^ (x >> 27)) * UINT64_C(0x94D049BB133111EB);
    return x ^ (x >> 31);
}

/* Read a whole file into memory. */
static inline void *slurp_file(const char *path, size_t *len)
{
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    void *p = malloc((size_t)n + 1);
    if (p && fread(p, 1, (size_t)n, f) != (size_t)n) {
        free(p);
        p = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return p;
}

static inline void write_file(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(p, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* A growing text buffer for building input files in memory. */
typedef struct tbuf {
    char *s;
    size_t n, cap;
} tbuf;

static inline void tb_printf(tbuf *b, const char *fmt, ...) LUMX_PRINTF(2, 3);
static inline void tb_printf(tbuf *b, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int k = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (b->s && (size_t)k < b->cap - b->n) {
            b->n += (size_t)k;
            return;
        }
        b->cap = (b->cap + (size_t)k + 1) * 2;
        b->s = realloc(b->s, b->cap);
        assert_non_null(b->s);
    }
}

#endif
