/* SPDX-License-Identifier: MIT */
/* XXH64, written from the xxHash specification (doc/xxhash_spec.md of the
 * xxHash project): 4 lanes of 64-bit multiply-rotate rounds over 32-byte
 * stripes, then a tail and an avalanche.  Checksums of LMX records. */
#include "lumx_internal.h"

#define P1 UINT64_C(0x9E3779B185EBCA87)
#define P2 UINT64_C(0xC2B2AE3D27D4EB4F)
#define P3 UINT64_C(0x165667B19E3779F9)
#define P4 UINT64_C(0x85EBCA77C2B2AE63)
#define P5 UINT64_C(0x27D4EB2F165667C5)

static inline uint64_t rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

static inline uint64_t rd64(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    if (lumx_host_big_endian())
        v = __builtin_bswap64(v);
    return v;
}

static inline uint32_t rd32(const uint8_t *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    if (lumx_host_big_endian())
        v = __builtin_bswap32(v);
    return v;
}

static inline uint64_t round1(uint64_t acc, uint64_t in)
{
    acc += in * P2;
    acc = rotl(acc, 31);
    return acc * P1;
}

static inline uint64_t merge(uint64_t acc, uint64_t v)
{
    acc ^= round1(0, v);
    return acc * P1 + P4;
}

static uint64_t tail(uint64_t h, const uint8_t *p, size_t n)
{
    while (n >= 8) {
        h ^= round1(0, rd64(p));
        h = rotl(h, 27) * P1 + P4;
        p += 8;
        n -= 8;
    }
    if (n >= 4) {
        h ^= (uint64_t)rd32(p) * P1;
        h = rotl(h, 23) * P2 + P3;
        p += 4;
        n -= 4;
    }
    while (n--) {
        h ^= (uint64_t)(*p++) * P5;
        h = rotl(h, 11) * P1;
    }
    h ^= h >> 33;
    h *= P2;
    h ^= h >> 29;
    h *= P3;
    h ^= h >> 32;
    return h;
}

static void stripes(uint64_t v[4], const uint8_t *p, size_t nstripes)
{
    uint64_t a = v[0], b = v[1], c = v[2], d = v[3];
    for (size_t i = 0; i < nstripes; i++, p += 32) {
        a = round1(a, rd64(p));
        b = round1(b, rd64(p + 8));
        c = round1(c, rd64(p + 16));
        d = round1(d, rd64(p + 24));
    }
    v[0] = a;
    v[1] = b;
    v[2] = c;
    v[3] = d;
}

static uint64_t converge(const uint64_t v[4])
{
    uint64_t h = rotl(v[0], 1) + rotl(v[1], 7) + rotl(v[2], 12) + rotl(v[3], 18);
    for (int i = 0; i < 4; i++)
        h = merge(h, v[i]);
    return h;
}

void lumx_xxh64_init(lumx_xxh64_state *st, uint64_t seed)
{
    st->v[0] = seed + P1 + P2;
    st->v[1] = seed + P2;
    st->v[2] = seed;
    st->v[3] = seed - P1;
    st->total = 0;
    st->nbuf = 0;
    st->seed = seed;
}

void lumx_xxh64_update(lumx_xxh64_state *st, const void *data, size_t n)
{
    const uint8_t *p = data;
    if (n == 0)
        return; /* data may be NULL (an empty payload): no pointer arithmetic on it */
    st->total += n;
    if (st->nbuf) {
        size_t take = LUMX_MIN(n, 32 - st->nbuf);
        memcpy(st->buf + st->nbuf, p, take);
        st->nbuf += take;
        p += take;
        n -= take;
        if (st->nbuf < 32)
            return;
        stripes(st->v, st->buf, 1);
        st->nbuf = 0;
    }
    size_t ns = n / 32;
    stripes(st->v, p, ns);
    p += ns * 32;
    n -= ns * 32;
    memcpy(st->buf, p, n);
    st->nbuf = n;
}

uint64_t lumx_xxh64_final(const lumx_xxh64_state *st)
{
    uint64_t h = st->total >= 32 ? converge(st->v) : st->seed + P5;
    h += st->total;
    return tail(h, st->buf, st->nbuf);
}

uint64_t lumx_xxh64(const void *data, size_t n, uint64_t seed)
{
    lumx_xxh64_state st;
    lumx_xxh64_init(&st, seed);
    lumx_xxh64_update(&st, data, n);
    return lumx_xxh64_final(&st);
}
