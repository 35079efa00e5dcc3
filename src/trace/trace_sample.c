/* SPDX-License-Identifier: MIT */
/*
 * Randomised quasi-Monte Carlo samples: the first two Sobol' dimensions form
 * a (0,2)-sequence; each pair of path dimensions gets its own nested uniform
 * (Owen) scramble and its own shuffle of the sample index, so pairs are
 * decorrelated while each stays stratified within the batch.  The scramble
 * is the hash-based form of Laine-Karras / Burley ("Practical hash-based Owen
 * scrambling", JCGT 2020): flip each bit depending only on the bits above it
 * (in reversed order, the bits below).  Independent seeds per batch make
 * batches i.i.d. replicates, which is what the error estimate needs.
 */
#include "trace_internal.h"

static inline uint32_t rev32(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

/* Multiplying by an even constant only moves bits upward, so after this each
 * bit depends on itself and the bits below it. */
static inline uint32_t lk_perm(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

static inline uint32_t owen(uint32_t x, uint32_t seed) { return rev32(lk_perm(rev32(x), seed)); }

/* Sobol' dimension 1 (primitive polynomial x + 1): v_k = v_{k-1} ^ (v_{k-1} >> 1). */
static uint32_t sobol1_v[32];
static int sobol1_ready;

static void sobol1_init(void)
{
    uint32_t v = 1u << 31;
    for (int k = 0; k < 32; k++, v ^= v >> 1)
        sobol1_v[k] = v;
}

static inline uint32_t sobol1(uint32_t i)
{
    /* the table is the same whichever thread fills it */
    if (!__atomic_load_n(&sobol1_ready, __ATOMIC_ACQUIRE)) {
        sobol1_init();
        __atomic_store_n(&sobol1_ready, 1, __ATOMIC_RELEASE);
    }
    uint32_t r = 0;
    while (i) {
        int k = __builtin_ctz(i);
        r ^= sobol1_v[k];
        i &= i - 1;
    }
    return r;
}

static inline double u32f(uint32_t x) { return (double)x * 0x1p-32 + 0x1p-33; }

static void sobol2(uint32_t i, uint64_t h, double u[2])
{
    uint32_t x = owen(rev32(i), (uint32_t)h);
    uint32_t y = owen(sobol1(i), (uint32_t)(h >> 32));
    u[0] = u32f(x);
    u[1] = u32f(y);
}

void tr_net_2d(uint64_t seed, uint32_t j, double u[2])
{
    sobol2(j, tr_mix(seed), u);
}

void tr_smp_seeds(uint64_t seed, uint64_t dimh[TR_QMC_DIMS])
{
    for (uint32_t d = 0; d < TR_QMC_DIMS; d++)
        dimh[d] = tr_hash3(seed, d, 0x5eed);
}

void tr_smp_2d(tr_smp *s, double u[2])
{
    uint32_t d = s->dim++;
    if (s->sub == 0 && d < TR_QMC_DIMS) {
        uint64_t h = s->dimh ? s->dimh[d] : tr_hash3(s->seed, d, 0x5eed);
        uint32_t j = owen(s->idx, (uint32_t)(h >> 17));
        sobol2(j, tr_mix(h), u);
        return;
    }
    uint64_t h = tr_hash3(s->seed ^ tr_mix(s->sub), s->idx, d);
    u[0] = (double)(h >> 11) * 0x1p-53;
    u[1] = (double)(tr_mix(h) >> 11) * 0x1p-53;
}

double tr_smp_1d(tr_smp *s)
{
    double u[2];
    tr_smp_2d(s, u);
    return u[0];
}
