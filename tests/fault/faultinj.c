/* SPDX-License-Identifier: MIT */
/*
 * LD_PRELOAD fault injection over the system calls that outputs and inputs
 * go through: write, read, pread, fsync, fdatasync, close and rename.
 * Test-only; it is never linked into lumx.
 *
 * Each call is controlled by one environment variable, FI_WRITE, FI_READ,
 * FI_PREAD, FI_FSYNC (fsync and fdatasync), FI_CLOSE, FI_RENAME, whose value is
 *
 *     ERRNO            every eligible call fails with ERRNO (ENOSPC, EIO, ...)
 *     ERRNO@N          only the N-th eligible call fails (1-based)
 *     ERRNO@N+         the N-th and every later eligible call fails
 *     short:K          (read, pread, write) every call transfers at most K bytes
 *
 * ERRNO is a name (ENOSPC, EIO, EPIPE, EINTR, EDQUOT, EXDEV, EACCES, EROFS,
 * EFBIG, EBADF) or a number.  An eligible call is one on a descriptor other
 * than stderr (so error messages always get out) and, when FI_PATH is set, on
 * a file whose path contains FI_PATH (for rename: the source path).
 *
 * FI_LOG=FILE appends one line per injected fault ("write fd=4 errno=28
 * call=3 path=..."; a short transfer is one that was cut: "write fd=4
 * short=4093 of=1048576 call=3 path=..."), so a test can check that the
 * fault really happened.
 * FI_COUNT=FILE writes, at exit, the number of eligible calls of each kind
 * ("write 12" ...), so a test can sweep N over all of them.
 */
#ifndef _GNU_SOURCE /* configure may define it already */
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

enum { K_WRITE, K_READ, K_PREAD, K_FSYNC, K_FDATASYNC, K_CLOSE, K_RENAME, K_N };
static const char *const kname[K_N] = {"write", "read",      "pread", "fsync",
                                       "fdatasync", "close", "rename"};
static const char *const kenv[K_N] = {"FI_WRITE", "FI_READ",  "FI_PREAD", "FI_FSYNC",
                                      "FI_FSYNC", "FI_CLOSE", "FI_RENAME"};

typedef struct rule {
    int active;
    int err;        /* errno to inject, 0 for short transfers */
    size_t shortk;  /* short:K */
    unsigned long at; /* first failing call (1-based), 0 = every call */
    int from;       /* fail from `at` on */
} rule;

static rule rules[K_N];
static _Atomic unsigned long counts[K_N];
static const char *fi_path, *fi_log, *fi_count;
static int ready;

static ssize_t (*real_write)(int, const void *, size_t);
static ssize_t (*real_read)(int, void *, size_t);
static ssize_t (*real_pread)(int, void *, size_t, off_t);
static int (*real_fsync)(int);
static int (*real_fdatasync)(int);
static int (*real_close)(int);
static int (*real_rename)(const char *, const char *);

static int errno_of(const char *s)
{
    static const struct {
        const char *n;
        int e;
    } t[] = {{"ENOSPC", ENOSPC}, {"EIO", EIO},       {"EPIPE", EPIPE}, {"EINTR", EINTR},
             {"EDQUOT", EDQUOT}, {"EXDEV", EXDEV},   {"EACCES", EACCES}, {"EROFS", EROFS},
             {"EFBIG", EFBIG},   {"EBADF", EBADF},   {"ENOMEM", ENOMEM}, {"EAGAIN", EAGAIN}};
    for (size_t i = 0; i < sizeof t / sizeof *t; i++)
        if (!strcmp(s, t[i].n))
            return t[i].e;
    return atoi(s);
}

static void parse_rule(rule *r, const char *v)
{
    if (!v || !*v)
        return;
    r->active = 1;
    if (!strncmp(v, "short:", 6)) {
        r->shortk = strtoul(v + 6, NULL, 10);
        if (r->shortk == 0)
            r->shortk = 1;
        return;
    }
    char name[32];
    size_t n = strcspn(v, "@");
    if (n >= sizeof name)
        n = sizeof name - 1;
    memcpy(name, v, n);
    name[n] = 0;
    r->err = errno_of(name);
    if (v[n] == '@') {
        char *e;
        r->at = strtoul(v + n + 1, &e, 10);
        r->from = *e == '+';
    }
}

__attribute__((constructor)) static void fi_init(void)
{
    real_write = (ssize_t(*)(int, const void *, size_t))dlsym(RTLD_NEXT, "write");
    real_read = (ssize_t(*)(int, void *, size_t))dlsym(RTLD_NEXT, "read");
    real_pread = (ssize_t(*)(int, void *, size_t, off_t))dlsym(RTLD_NEXT, "pread");
    real_fsync = (int (*)(int))dlsym(RTLD_NEXT, "fsync");
    real_fdatasync = (int (*)(int))dlsym(RTLD_NEXT, "fdatasync");
    real_close = (int (*)(int))dlsym(RTLD_NEXT, "close");
    real_rename = (int (*)(const char *, const char *))dlsym(RTLD_NEXT, "rename");
    for (int k = 0; k < K_N; k++)
        parse_rule(&rules[k], getenv(kenv[k]));
    fi_path = getenv("FI_PATH");
    fi_log = getenv("FI_LOG");
    fi_count = getenv("FI_COUNT");
    ready = 1;
}

/* Async-signal-unsafe helpers are fine here: lumx calls these from its main
 * thread and its workers, never from a signal handler (which only unlinks). */
static void fd_path(int fd, char *buf, size_t n)
{
    char link[64];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t r = readlink(link, buf, n - 1);
    buf[r > 0 ? (size_t)r : 0] = 0;
}

/* One line: the errno injected, or (err 0) a transfer of `want` bytes cut
 * to `got`. */
static void log_fault(int k, int fd, const char *path, int err, size_t got, size_t want,
                      unsigned long call)
{
    if (!fi_log)
        return;
    int f = open(fi_log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (f < 0)
        return;
    char line[4200];
    int n = err ? snprintf(line, sizeof line, "%s fd=%d errno=%d call=%lu path=%s\n", kname[k],
                           fd, err, call, path)
                : snprintf(line, sizeof line, "%s fd=%d short=%zu of=%zu call=%lu path=%s\n",
                           kname[k], fd, got, want, call, path);
    if (n > 0)
        real_write(f, line, (size_t)n < sizeof line ? (size_t)n : sizeof line - 1);
    real_close(f);
}

/* A short:K call of `want` bytes that transferred `got`: logged only when it
 * was really cut, i.e. when the system transferred all of the K it was
 * allowed (a read near the end of a file that returns less than K would have
 * returned the same without the shim). */
static void log_cut(int k, int fd, size_t sk, size_t want, ssize_t got)
{
    if (!fi_log || got != (ssize_t)sk)
        return;
    char pbuf[4096];
    fd_path(fd, pbuf, sizeof pbuf);
    log_fault(k, fd, pbuf, 0, sk, want, atomic_load(&counts[k]));
}

/* Is this call (of `len` bytes, for read, pread and write) eligible, and
 * which fault (if any) does it get?  Returns the errno to inject (0 = none);
 * *shortk gets the length to transfer instead of `len` (0 = all of it). */
static int decide(int k, int fd, const char *path_in, size_t len, size_t *shortk)
{
    *shortk = 0;
    if (!ready || fd == 2)
        return 0;
    char pbuf[4096];
    const char *path = path_in;
    if (fi_path || fi_log) {
        if (!path) {
            fd_path(fd, pbuf, sizeof pbuf);
            path = pbuf;
        }
        if (fi_path && !strstr(path, fi_path))
            return 0;
    }
    /* never count or fault the shim's own log and count files */
    if (path && ((fi_log && strstr(path, fi_log)) || (fi_count && strstr(path, fi_count))))
        return 0;
    unsigned long call = atomic_fetch_add(&counts[k], 1) + 1;
    const rule *r = &rules[k];
    if (!r->active)
        return 0;
    if (r->shortk) {
        if (len > r->shortk)
            *shortk = r->shortk;
        return 0;
    }
    if (r->at && !(call == r->at || (r->from && call > r->at)))
        return 0;
    log_fault(k, fd, path ? path : "", r->err, 0, 0, call);
    return r->err;
}

ssize_t write(int fd, const void *buf, size_t n)
{
    size_t sk;
    int e = decide(K_WRITE, fd, NULL, n, &sk);
    if (e) {
        errno = e;
        return -1;
    }
    if (!sk)
        return real_write(fd, buf, n);
    ssize_t r = real_write(fd, buf, sk);
    log_cut(K_WRITE, fd, sk, n, r);
    return r;
}

ssize_t read(int fd, void *buf, size_t n)
{
    size_t sk;
    int e = decide(K_READ, fd, NULL, n, &sk);
    if (e) {
        errno = e;
        return -1;
    }
    if (!sk)
        return real_read(fd, buf, n);
    ssize_t r = real_read(fd, buf, sk);
    log_cut(K_READ, fd, sk, n, r);
    return r;
}

ssize_t pread(int fd, void *buf, size_t n, off_t off)
{
    size_t sk;
    int e = decide(K_PREAD, fd, NULL, n, &sk);
    if (e) {
        errno = e;
        return -1;
    }
    if (!sk)
        return real_pread(fd, buf, n, off);
    ssize_t r = real_pread(fd, buf, sk, off);
    log_cut(K_PREAD, fd, sk, n, r);
    return r;
}

int fsync(int fd)
{
    size_t sk;
    int e = decide(K_FSYNC, fd, NULL, 0, &sk);
    if (e) {
        errno = e;
        return -1;
    }
    return real_fsync(fd);
}

int fdatasync(int fd)
{
    size_t sk;
    int e = decide(K_FDATASYNC, fd, NULL, 0, &sk);
    if (e) {
        errno = e;
        return -1;
    }
    return real_fdatasync(fd);
}

int close(int fd)
{
    size_t sk;
    int e = decide(K_CLOSE, fd, NULL, 0, &sk);
    /* like NFS reporting a deferred write error: the descriptor is gone all
     * the same, only the result says the data did not make it */
    int r = real_close(fd);
    if (e) {
        errno = e;
        return -1;
    }
    return r;
}

int rename(const char *from, const char *to)
{
    size_t sk;
    int e = decide(K_RENAME, -1, from, 0, &sk);
    if (e) {
        errno = e;
        return -1;
    }
    return real_rename(from, to);
}

__attribute__((destructor)) static void fi_fini(void)
{
    if (!fi_count)
        return;
    int f = open(fi_count, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (f < 0)
        return;
    char line[256];
    size_t len = 0;
    for (int k = 0; k < K_N; k++) {
        int n = snprintf(line + len, sizeof line - len, "%s %lu\n", kname[k],
                         (unsigned long)atomic_load(&counts[k]));
        if (n > 0 && (size_t)n < sizeof line - len)
            len += (size_t)n;
    }
    real_write(f, line, len);
    real_close(f);
}
