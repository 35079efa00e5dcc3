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
 *     FI_MALLOC_SPARE=S      calls made from a shared object whose path
 *                     contains S are neither counted nor failed (a library
 *                     known not to check its allocations: the sweep is about
 *                     lumx's handling, and the count file says how many)
 *     FI_LOG=FILE     append a line per injected failure
 *
 * The real allocator is glibc's, reached through its __libc_* entry points,
 * so there is no dlsym bootstrap problem.  Not usable together with
 * AddressSanitizer (which replaces the allocator): the fault tests skip the
 * malloc sweep when this shim counts nothing.
 */
#ifndef _GNU_SOURCE /* configure may define it already */
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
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
static const char *fi_log, *fi_count, *spare;
static _Atomic unsigned long ncalls, nspared;
static _Atomic int ready;
/* set while dladdr runs, in case it allocates */
static _Thread_local int in_dladdr;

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
    spare = getenv("FI_MALLOC_SPARE");
    if (spare && !*spare)
        spare = NULL;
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

/* 1 if the call comes from the shared object FI_MALLOC_SPARE names. */
static int spared(const void *caller)
{
    if (!spare || in_dladdr)
        return 0;
    Dl_info di;
    in_dladdr = 1;
    int found = dladdr(caller, &di) && di.dli_fname && strstr(di.dli_fname, spare);
    in_dladdr = 0;
    if (found)
        atomic_fetch_add(&nspared, 1);
    return found;
}

/* 1 if this allocation, called from `caller`, must fail. */
static int fail_now(const char *fn, size_t n, const void *caller)
{
    if (!atomic_load(&ready) || n < minsize || spared(caller))
        return 0;
    unsigned long c = atomic_fetch_add(&ncalls, 1) + 1;
    if (!at || !(c == at || (from && c > at)))
        return 0;
    log_fail(fn, n, c);
    return 1;
}

void *malloc(size_t n)
{
    if (fail_now("malloc", n, __builtin_return_address(0))) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_malloc(n);
}

void *calloc(size_t n, size_t m)
{
    if (fail_now("calloc", n * m, __builtin_return_address(0))) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_calloc(n, m);
}

void *realloc(void *p, size_t n)
{
    /* realloc(p, 0) frees; that is not an allocation that can fail */
    if ((n || !p) && fail_now("realloc", n, __builtin_return_address(0))) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_realloc(p, n);
}

void free(void *p) { __libc_free(p); }

void *memalign(size_t a, size_t n)
{
    if (fail_now("memalign", n, __builtin_return_address(0))) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_memalign(a, n);
}

void *aligned_alloc(size_t a, size_t n)
{
    if (fail_now("aligned_alloc", n, __builtin_return_address(0))) {
        errno = ENOMEM;
        return NULL;
    }
    return __libc_memalign(a, n);
}

int posix_memalign(void **out, size_t a, size_t n)
{
    if (a < sizeof(void *) || (a & (a - 1)))
        return EINVAL;
    if (fail_now("posix_memalign", n, __builtin_return_address(0)))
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
    char line[96];
    int k = snprintf(line, sizeof line, "malloc %lu spared %lu\n",
                     (unsigned long)atomic_load(&ncalls), (unsigned long)atomic_load(&nspared));
    if (k > 0)
        (void)!write(f, line, (size_t)k);
    close(f);
}
