/* SPDX-License-Identifier: MIT */
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "lumx_internal.h"

/* Countdown for the fault-injection tests; 0 = disabled. */
static _Atomic uint64_t fail_countdown;

void lumx_alloc_fail_after(uint64_t n) { atomic_store(&fail_countdown, n); }

/* LUMX_FAIL_ALLOC=N in the environment arms the hook for the whole process
 * (tests/fault/fault_mem.sh runs the front end so): read here, once, before
 * main, so that no caller needs this internal hook to reach it. */
__attribute__((constructor)) static void fail_alloc_from_env(void)
{
    const char *fa = getenv("LUMX_FAIL_ALLOC");
    if (fa && *fa)
        lumx_alloc_fail_after(strtoull(fa, NULL, 10));
}

static int injected_failure(void)
{
    uint64_t c = atomic_load(&fail_countdown);
    while (c) {
        if (atomic_compare_exchange_weak(&fail_countdown, &c, c - 1))
            return c == 1;
    }
    return 0;
}

static void *oom(size_t n)
{
    lumx_fail(LUMX_ENOMEM, "out of memory allocating %zu bytes", n);
    return NULL;
}

void *lumx_malloc(size_t n)
{
    if (injected_failure())
        return oom(n);
    void *p = malloc(n ? n : 1);
    return p ? p : oom(n);
}

void *lumx_calloc(size_t n, size_t size)
{
    uint64_t t;
    if (lumx_mul_ok(n, size, &t) < 0 || t > SIZE_MAX)
        return oom(SIZE_MAX);
    if (injected_failure())
        return oom((size_t)t);
    void *p = calloc(n ? n : 1, size ? size : 1);
    return p ? p : oom((size_t)t);
}

void *lumx_realloc(void *p, size_t n)
{
    if (injected_failure())
        return oom(n);
    void *q = realloc(p, n ? n : 1);
    return q ? q : oom(n);
}

void *lumx_malloc_array(size_t n, size_t size)
{
    uint64_t t;
    if (lumx_mul_ok(n, size, &t) < 0 || t > SIZE_MAX)
        return oom(SIZE_MAX);
    return lumx_malloc((size_t)t);
}

void *lumx_aligned_alloc(size_t n)
{
    if (injected_failure())
        return oom(n);
    void *p = NULL;
    if (posix_memalign(&p, 64, n ? n : 64) != 0)
        return oom(n);
    return p;
}

char *lumx_strdup(const char *s) { return lumx_strndup(s, strlen(s)); }

char *lumx_strndup(const char *s, size_t n)
{
    char *d = lumx_malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = 0;
    }
    return d;
}

int lumx_mul_ok(uint64_t a, uint64_t b, uint64_t *r)
{
    if (a && b > UINT64_MAX / a)
        return lumx_fail(LUMX_ELIMIT, "size overflow (%llu x %llu)", (unsigned long long)a,
                         (unsigned long long)b);
    *r = a * b;
    return 0;
}
