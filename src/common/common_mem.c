/* SPDX-License-Identifier: MIT */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lumx_internal.h"

/* Countdown for the fault-injection tests; 0 = disabled.  While armed, the
 * allocations are counted and the one that was failed is kept, so that a
 * test can sweep every allocation and know that each run failed one. */
static _Atomic uint64_t fail_countdown, hook_calls, hook_failed;

void lumx_alloc_fail_after(uint64_t n)
{
    atomic_store(&hook_calls, 0);
    atomic_store(&hook_failed, 0);
    atomic_store(&fail_countdown, n);
}

void lumx_alloc_hook_stats(uint64_t *calls, uint64_t *failed)
{
    *calls = atomic_load(&hook_calls);
    *failed = atomic_load(&hook_failed);
}

/* LUMX_FAIL_ALLOC_LOG=FILE: at exit, how many allocations the hook saw and
 * which one it failed, so that the sweep of tests/fault/fault_mem.sh knows
 * how far to go and that each of its runs really had an allocation fail. */
static const char *fail_alloc_log;

static void write_fail_alloc_log(void)
{
    uint64_t calls, failed;
    lumx_alloc_hook_stats(&calls, &failed);
    FILE *f = fopen(fail_alloc_log, "w");
    if (!f)
        return;
    fprintf(f, "allocations %llu failed %llu\n", (unsigned long long)calls,
            (unsigned long long)failed);
    fclose(f);
}

/* LUMX_FAIL_ALLOC=N in the environment arms the hook for the whole process
 * (tests/fault/fault_mem.sh runs the front end so): read here, once, before
 * main, so that no caller needs this internal hook to reach it. */
__attribute__((constructor)) static void fail_alloc_from_env(void)
{
    const char *fa = getenv("LUMX_FAIL_ALLOC");
    if (fa && *fa) {
        lumx_alloc_fail_after(strtoull(fa, NULL, 10));
        fail_alloc_log = getenv("LUMX_FAIL_ALLOC_LOG");
        if (fail_alloc_log && *fail_alloc_log)
            atexit(write_fail_alloc_log);
    }
}

static int injected_failure(void)
{
    uint64_t c = atomic_load(&fail_countdown);
    while (c) {
        if (atomic_compare_exchange_weak(&fail_countdown, &c, c - 1)) {
            uint64_t k = atomic_fetch_add(&hook_calls, 1) + 1;
            if (c == 1)
                atomic_store(&hook_failed, k);
            return c == 1;
        }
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
    uint64_t t = 0; /* set by lumx_mul_ok when it succeeds */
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
    uint64_t t = 0; /* set by lumx_mul_ok when it succeeds */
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
