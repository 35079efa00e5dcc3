/* SPDX-License-Identifier: MIT */
/* Element values: type conversion, byte swapping and scans (non-finite,
 * all zero), for the readers and writers of formats/ as for the operators:
 * below both, in common/. */
#include <float.h>
#include <math.h>

#include "lumx_internal.h"

void lumx_bswap_words(void *p, size_t n, size_t size)
{
    if (size == 4) {
        uint32_t *w = p;
        for (size_t i = 0; i < n; i++)
            w[i] = __builtin_bswap32(w[i]);
    } else {
        uint64_t *w = p;
        for (size_t i = 0; i < n; i++)
            w[i] = __builtin_bswap64(w[i]);
    }
}

int lumx_convert_values(void *dst, lumx_dtype dt, const void *src, lumx_dtype st, size_t n,
                        size_t *bad)
{
    if (dt == st) {
        if (dst != src)
            memmove(dst, src, n * lumx_dtype_size(dt));
        return 0;
    }
    if (dt == LUMX_F64) {
        /* widening: exact; go backwards so that dst may alias src */
        const float *s = src;
        double *d = dst;
        for (size_t i = n; i-- > 0;)
            d[i] = s[i];
        return 0;
    }
    const double *s = src;
    float *d = dst;
    for (size_t i = 0; i < n; i++) {
        double v = s[i];
        /* Round to nearest; a finite double that rounds beyond FLT_MAX would
         * become Inf: that is an overflow error, not a value. */
        if (fabs(v) > FLT_MAX && isfinite(v)) {
            float f = (float)v;
            if (isinf(f)) {
                if (bad)
                    *bad = i;
                return LUMX_ERANGE;
            }
        }
        d[i] = (float)v;
    }
    return 0;
}

/* 1 if one of w[0..n) has an all-ones exponent: one added to the field
 * carries into the sign bit only then.  No early exit, so it vectorises. */
LUMX_VECTORIZE static int f32_any_nonfinite_bits(const uint32_t *w, size_t n)
{
    uint32_t acc = 0;
    for (size_t i = 0; i < n; i++)
        acc |= (w[i] & 0x7f800000u) + 0x00800000u;
    return (acc & 0x80000000u) != 0;
}

int lumx_any_nonfinite_f32(const float *p, size_t n)
{
    return f32_any_nonfinite_bits((const uint32_t *)(const void *)p, n);
}

size_t lumx_find_nonfinite(const void *p, lumx_dtype t, size_t n)
{
    if (t == LUMX_F32) {
        const uint32_t *w = p;
        /* blocks of 4096 scanned at vector speed, the first one that has
         * a non-finite value element by element */
        for (size_t b = 0; b < n; b += 4096) {
            size_t e = n - b < 4096 ? n : b + 4096;
            if (!f32_any_nonfinite_bits(w + b, e - b))
                continue;
            for (size_t i = b; i < e; i++)
                if ((w[i] & 0x7f800000u) == 0x7f800000u)
                    return i;
        }
    } else {
        const uint64_t *w = p;
        for (size_t i = 0; i < n; i++)
            if ((w[i] & UINT64_C(0x7ff0000000000000)) == UINT64_C(0x7ff0000000000000))
                return i;
    }
    return n;
}

/* The OR of w[0..n) (vectorised; a clone may not be exported, so these are
 * static). */
LUMX_VECTORIZE static uint32_t or32(const uint32_t *w, size_t n)
{
    uint32_t acc = 0;
    for (size_t i = 0; i < n; i++)
        acc |= w[i];
    return acc;
}

LUMX_VECTORIZE static uint64_t or64(const uint64_t *w, size_t n)
{
    uint64_t acc = 0;
    for (size_t i = 0; i < n; i++)
        acc |= w[i];
    return acc;
}

int lumx_all_zero(const void *p, lumx_dtype t, size_t n)
{
    /* Bitwise: -0 is not zero here, so that a zero tile (stored without
     * data) reads back bit-exact. */
    if (t == LUMX_F32)
        return or32(p, n) == 0;
    return or64(p, n) == 0;
}
