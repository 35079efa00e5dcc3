/* SPDX-License-Identifier: MIT */
/*
 * LD_PRELOAD out-of-memory injection: malloc, calloc, realloc,
 * posix_memalign, aligned_alloc and memalign fail (NULL, errno ENOMEM) as
 * told by the environment.  It covers every allocation of the process —
 * lumx's own, zstd's, libc's — unlike the library's LUMX_FAIL_ALLOC hook,
 * which covers lumx_malloc and friends only.  Test-only.
 *
 *     FI_MALLOC=N     the N-th allocation call (1-based) fails
 *     FI_MALLOC=N+    the N-th and every later one fails
 *     FI_MALLOC_MIN=B only allocations of at least B bytes are counted
 *     FI_MALLOC_COUNT=FILE   write the number of counted calls at exit
 *     FI_LOG=FILE     append a line per injected failure
 *
 * The real allocator is glibc's, reached through its __libc_* entry points,
 * so there is no dlsym bootstrap problem.  Not usable together with
 * AddressSanitizer (which replaces the allocator): the fault tests skip the
 * malloc sweep when this shim counts nothing.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <malloc.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);
extern void __libc_free(void *);

static unsigned long at;
static int from;
static size_t minsize;
static const char *fi_log, *fi_count;
static _Atomic unsigned long ncalls;
static _Atomic int ready;

__attribute__((constructor)) static void fm_init(void)
{
    const char *v = getenv("FI_MALLOC");
    if (v && *v) {
        char *e;
        at = strtoul(v, &e, 10);
        from = *e == '+';
    }
    v = getenv("FI_MALLOC_MIN");
    if (v && *v)
        minsize = strtoul(v, NULL, 10);
    fi_log = getenv("FI_LOG");
    fi_count = getenv("FI_MALLOC_COUNT");
    atomic_store(&ready, 1);
}

static void log_fail(const char *fn, size_t n, unsigned long call)
{
    if (!fi_log)
        return;
    int f = open(fi_log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (f < 0)
        return;
    char line[128];
    /* snprintf with these conversions does not allocate */
    int k = snprintf(line, sizeof line, "%s size=%zu call=%lu\n", fn, n, call);
    if (k > 0)
        (void)!write(f, line, (size_t)k);
    close(f);
}

/* 1 if this allocation must fail. */
static int fail_now(const char *fn, size_t n)
{
    if (!atomic_load(&ready) || n < minsize)
        return 0;
    unsigned long c = atomic_fetch_add(&ncalls, 1) + 1;
    if (!at || !(c == at || (from && c > at)))
        return 0;
    log_fail(fn, n, c);
    return 1;
}

void *malloc(size_t n)
{
    if (fail_now("malloc", n)) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_malloc(n);
}

void *calloc(size_t n, size_t m)
{
    if (fail_now("calloc", n * m)) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_calloc(n, m);
}

void *realloc(void *p, size_t n)
{
    /* realloc(p, 0) frees; that is not an allocation that can fail */
    if ((n || !p) && fail_now("realloc", n)) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_realloc(p, n);
}

void free(void *p) { __libc_free(p); }

void *memalign(size_t a, size_t n)
{
    if (fail_now("memalign", n)) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_memalign(a, n);
}

void *aligned_alloc(size_t a, size_t n) { return memalign(a, n); }

int posix_memalign(void **out, size_t a, size_t n)
{
    if (a < sizeof(void *) || (a & (a - 1)))
        return EINVAL;
    if (fail_now("posix_memalign", n))
        return ENOMEM;
    void *p = __libc_memalign(a, n);
    if (!p)
        return ENOMEM;
    *out = p;
    return 0;
}

__attribute__((destructor)) static void fm_fini(void)
{
    if (!fi_count)
        return;
    int f = open(fi_count, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (f < 0)
        return;
    char line[64];
    int k = snprintf(line, sizeof line, "malloc %lu\n", (unsigned long)atomic_load(&ncalls));
    if (k > 0)
        (void)!write(f, line, (size_t)k);
    close(f);
}
