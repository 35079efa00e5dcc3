/* SPDX-License-Identifier: MIT */
/* The LMX tile codec: byte shuffle + zstd, zero and raw tiles (lmx.md §5). */
#include "fmt_lmx.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "lumx's LMX codec assumes a little-endian host"
#endif

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define HAVE_X86 1
#endif

/* Scalar shuffle: plane b gets byte b of every element. */
static void shuffle_scalar(uint8_t *restrict dst, const uint8_t *restrict src, size_t n, size_t es,
                           size_t from)
{
    for (size_t b = 0; b < es; b++) {
        uint8_t *d = dst + b * n;
        for (size_t k = from; k < n; k++)
            d[k] = src[k * es + b];
    }
}

static void unshuffle_scalar(uint8_t *restrict dst, const uint8_t *restrict src, size_t n,
                             size_t es, size_t from)
{
    for (size_t b = 0; b < es; b++) {
        const uint8_t *s = src + b * n;
        for (size_t k = from; k < n; k++)
            dst[k * es + b] = s[k];
    }
}

#ifdef HAVE_X86
/* 16 floats at a time: pshufb groups each float's bytes by plane within a
 * vector, then a 4x4 transpose of 32-bit lanes gathers 16 bytes per plane.
 * The byte permutation is an involution, so unshuffle uses the same mask. */
__attribute__((target("ssse3"))) static size_t shuffle4_ssse3(uint8_t *restrict dst,
                                                               const uint8_t *restrict src,
                                                               size_t n)
{
    const __m128i m = _mm_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
    size_t k = 0;
    for (; k + 16 <= n; k += 16) {
        __m128i a = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)(src + 4 * k)), m);
        __m128i b = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)(src + 4 * k + 16)), m);
        __m128i c = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)(src + 4 * k + 32)), m);
        __m128i d = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)(src + 4 * k + 48)), m);
        __m128i ab0 = _mm_unpacklo_epi32(a, b), ab1 = _mm_unpackhi_epi32(a, b);
        __m128i cd0 = _mm_unpacklo_epi32(c, d), cd1 = _mm_unpackhi_epi32(c, d);
        _mm_storeu_si128((__m128i *)(dst + k), _mm_unpacklo_epi64(ab0, cd0));
        _mm_storeu_si128((__m128i *)(dst + n + k), _mm_unpackhi_epi64(ab0, cd0));
        _mm_storeu_si128((__m128i *)(dst + 2 * n + k), _mm_unpacklo_epi64(ab1, cd1));
        _mm_storeu_si128((__m128i *)(dst + 3 * n + k), _mm_unpackhi_epi64(ab1, cd1));
    }
    return k;
}

__attribute__((target("ssse3"))) static size_t unshuffle4_ssse3(uint8_t *restrict dst,
                                                                 const uint8_t *restrict src,
                                                                 size_t n)
{
    const __m128i m = _mm_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
    size_t k = 0;
    for (; k + 16 <= n; k += 16) {
        __m128i p0 = _mm_loadu_si128((const __m128i *)(src + k));
        __m128i p1 = _mm_loadu_si128((const __m128i *)(src + n + k));
        __m128i p2 = _mm_loadu_si128((const __m128i *)(src + 2 * n + k));
        __m128i p3 = _mm_loadu_si128((const __m128i *)(src + 3 * n + k));
        __m128i a0 = _mm_unpacklo_epi32(p0, p1), a1 = _mm_unpackhi_epi32(p0, p1);
        __m128i b0 = _mm_unpacklo_epi32(p2, p3), b1 = _mm_unpackhi_epi32(p2, p3);
        _mm_storeu_si128((__m128i *)(dst + 4 * k),
                         _mm_shuffle_epi8(_mm_unpacklo_epi64(a0, b0), m));
        _mm_storeu_si128((__m128i *)(dst + 4 * k + 16),
                         _mm_shuffle_epi8(_mm_unpackhi_epi64(a0, b0), m));
        _mm_storeu_si128((__m128i *)(dst + 4 * k + 32),
                         _mm_shuffle_epi8(_mm_unpacklo_epi64(a1, b1), m));
        _mm_storeu_si128((__m128i *)(dst + 4 * k + 48),
                         _mm_shuffle_epi8(_mm_unpackhi_epi64(a1, b1), m));
    }
    return k;
}

static int have_ssse3(void)
{
    static int v = -1;
    if (v < 0)
        v = __builtin_cpu_supports("ssse3") ? 1 : 0;
    return v;
}
#endif

void lmx_shuffle(uint8_t *restrict dst, const uint8_t *restrict src, size_t n, size_t es)
{
    size_t from = 0;
#ifdef HAVE_X86
    if (es == 4 && have_ssse3())
        from = shuffle4_ssse3(dst, src, n);
#endif
    shuffle_scalar(dst, src, n, es, from);
}

void lmx_unshuffle(uint8_t *restrict dst, const uint8_t *restrict src, size_t n, size_t es)
{
    size_t from = 0;
#ifdef HAVE_X86
    if (es == 4 && have_ssse3())
        from = unshuffle4_ssse3(dst, src, n);
#endif
    unshuffle_scalar(dst, src, n, es, from);
}

void lmx_tile_hdr_pack(uint8_t out[LMX_TILE_HDR], const lmx_tile_hdr *t)
{
    memcpy(out, "LMXT", 4);
    out[4] = t->codec;
    out[5] = out[6] = out[7] = 0;
    lumx_st32(out + 8, t->i);
    lumx_st32(out + 12, t->j);
    lumx_st32(out + 16, t->rows);
    lumx_st32(out + 20, t->cols);
    lumx_st64(out + 24, t->plen);
    lumx_st64(out + 32, t->sum);
}

int lmx_tile_hdr_parse(const uint8_t in[LMX_TILE_HDR], lmx_tile_hdr *t, const char *name,
                       uint64_t off, uint64_t ei, uint64_t ej)
{
    if (memcmp(in, "LMXT", 4) != 0)
        return lumx_fail(LUMX_ECORRUPT, "%s: tile %llu,%llu at byte %llu: expected a tile record "
                                        "(LMXT)",
                         name, (unsigned long long)ei, (unsigned long long)ej,
                         (unsigned long long)off);
    t->codec = in[4];
    t->i = lumx_ld32(in + 8);
    t->j = lumx_ld32(in + 12);
    t->rows = lumx_ld32(in + 16);
    t->cols = lumx_ld32(in + 20);
    t->plen = lumx_ld64(in + 24);
    t->sum = lumx_ld64(in + 32);
    if (in[5] || in[6] || in[7])
        return lumx_fail(LUMX_ECORRUPT, "%s: tile %llu,%llu at byte %llu: reserved bytes not zero",
                         name, (unsigned long long)ei, (unsigned long long)ej,
                         (unsigned long long)off);
    if (t->codec > LMX_CODEC_ZSTD)
        return lumx_fail(LUMX_ECORRUPT, "%s: tile %llu,%llu at byte %llu: unknown codec %u", name,
                         (unsigned long long)ei, (unsigned long long)ej, (unsigned long long)off,
                         t->codec);
    return 0;
}

uint64_t lmx_tile_sum(const uint8_t hdr[LMX_TILE_HDR], const void *payload, size_t plen)
{
    lumx_xxh64_state st;
    lumx_xxh64_init(&st, 0);
    lumx_xxh64_update(&st, hdr, 32);
    lumx_xxh64_update(&st, payload, plen);
    return lumx_xxh64_final(&st);
}

int lmx_tile_encode(lmx_tile_hdr *t, int zero, const uint8_t *shuf, size_t S, size_t es, int level,
                    ZSTD_CCtx *cctx, uint8_t *rec, size_t *reclen)
{
    uint8_t *payload = rec + LMX_TILE_HDR;
    if (zero) {
        t->codec = LMX_CODEC_ZERO;
        t->plen = 0;
    } else if (level == LUMX_LEVEL_RAW) { /* the writer did not shuffle */
        t->codec = LMX_CODEC_RAW;
        t->plen = S;
        memcpy(payload, shuf, S);
    } else {
        size_t cap = ZSTD_compressBound(S);
        size_t c = ZSTD_compressCCtx(cctx, payload, cap, shuf, S, level);
        if (ZSTD_isError(c))
            return lumx_fail(LUMX_EIO, "zstd compression failed: %s", ZSTD_getErrorName(c));
        if (c < S) {
            t->codec = LMX_CODEC_ZSTD;
            t->plen = c;
        } else {
            t->codec = LMX_CODEC_RAW;
            t->plen = S;
            lmx_unshuffle(payload, shuf, S / es, es);
        }
    }
    t->sum = 0;
    lmx_tile_hdr_pack(rec, t);
    t->sum = lmx_tile_sum(rec, payload, (size_t)t->plen);
    lumx_st64(rec + 32, t->sum);
    *reclen = LMX_TILE_HDR + (size_t)t->plen;
    return 0;
}

int lmx_tile_decode(const lmx_tile_hdr *t, const uint8_t *hdr, const uint8_t *payload, size_t S,
                    size_t es, ZSTD_DCtx *dctx, uint8_t *scratch, void *dst, const char *name,
                    uint64_t off)
{
    if (lmx_tile_sum(hdr, payload, (size_t)t->plen) != t->sum)
        return lumx_fail(LUMX_ECORRUPT,
                         "%s: tile %u,%u (%u x %u) at byte %llu: checksum mismatch", name, t->i,
                         t->j, t->rows, t->cols, (unsigned long long)off);
    switch (t->codec) {
    case LMX_CODEC_ZERO:
        if (t->plen != 0)
            break;
        memset(dst, 0, S);
        return 0;
    case LMX_CODEC_RAW:
        if (t->plen != S)
            break;
        memcpy(dst, payload, S);
        return 0;
    case LMX_CODEC_ZSTD: {
        unsigned long long cs = ZSTD_getFrameContentSize(payload, (size_t)t->plen);
        if (cs != S || ZSTD_findFrameCompressedSize(payload, (size_t)t->plen) != t->plen)
            break;
        size_t d = ZSTD_decompressDCtx(dctx, scratch, S, payload, (size_t)t->plen);
        if (ZSTD_isError(d) || d != S)
            return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu: zstd: %s", name, t->i,
                             t->j, (unsigned long long)off,
                             ZSTD_isError(d) ? ZSTD_getErrorName(d) : "short frame");
        lmx_unshuffle(dst, scratch, S / es, es);
        return 0;
    }
    }
    return lumx_fail(LUMX_ECORRUPT, "%s: tile %u,%u at byte %llu: payload of %llu bytes does not "
                                    "fit codec %u for %zu raw bytes",
                     name, t->i, t->j, (unsigned long long)off, (unsigned long long)t->plen,
                     t->codec, S);
}
