/* SPDX-License-Identifier: MIT */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "lumx/lumx_stream.h"
#include "lumx_internal.h"

#define BUFSZ (1u << 20)
#define PEEK_MAX (64u << 10)

enum { MODE_READ = 1, MODE_WRITE = 2 };

struct lumx_stream {
    int mode;
    int fd;
    int own_fd;   /* close fd on close */
    int seekable; /* regular file */
    int64_t size; /* of a seekable input */
    unsigned flags;
    pid_t child; /* "!command" input */
    char *name;  /* for messages */
    char *path;  /* final output path */
    char *tmp;   /* temporary output path, NULL when writing in place */
    int tmp_slot;
    int committed;
    int err;
    int eof;
    uint64_t pos; /* logical position */
    uint8_t *buf;
    size_t cap, beg, end; /* read: valid bytes [beg,end); write: [0,end) pending */
    int is_mem;
    const uint8_t *mem;   /* memory stream */
    size_t memlen;
    char *line; /* getline buffer */
    size_t linecap;
};

/* ---- registry of temporaries for signal-time cleanup ----------------------- */

#define MAX_TMP 64
static char tmp_paths[MAX_TMP][PATH_MAX];
static _Atomic int tmp_used[MAX_TMP];

int lumx_tmp_register(const char *path)
{
    if (strlen(path) >= PATH_MAX)
        return -1;
    for (int i = 0; i < MAX_TMP; i++) {
        int expect = 0;
        if (atomic_compare_exchange_strong(&tmp_used[i], &expect, 2)) {
            strcpy(tmp_paths[i], path);
            atomic_store(&tmp_used[i], 1); /* published */
            return i;
        }
    }
    return -1;
}

void lumx_tmp_unregister(int slot)
{
    if (slot >= 0)
        atomic_store(&tmp_used[slot], 0);
}

/* "!command" children, so that a signal that kills lumx takes them along
 * instead of leaving them computing into a pipe nobody reads. */
#define MAX_CHILD 64
static _Atomic pid_t children[MAX_CHILD];

static void child_register(pid_t pid)
{
    for (int i = 0; i < MAX_CHILD; i++) {
        pid_t expect = 0;
        if (atomic_compare_exchange_strong(&children[i], &expect, pid))
            return;
    }
}

static void child_unregister(pid_t pid)
{
    for (int i = 0; i < MAX_CHILD; i++) {
        pid_t expect = pid;
        if (atomic_compare_exchange_strong(&children[i], &expect, 0))
            return;
    }
}

void lumx_stream_cleanup_signal(void)
{
    for (int i = 0; i < MAX_TMP; i++)
        if (atomic_load(&tmp_used[i]) == 1)
            unlink(tmp_paths[i]);
    for (int i = 0; i < MAX_CHILD; i++) {
        pid_t pid = atomic_load(&children[i]);
        if (pid > 0)
            kill(pid, SIGTERM);
    }
}

/* ---- helpers ---------------------------------------------------------------- */

static int sfail(lumx_stream *s, int code, const char *fmt, ...) LUMX_PRINTF(3, 4);
static int sfail(lumx_stream *s, int code, const char *fmt, ...)
{
    char msg[700];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lumx_fail(code, "%s: %s", s->name, msg);
    s->err = code;
    return code;
}

static int sys_fail(lumx_stream *s, int e, const char *what)
{
    int code = lumx_errno_code(e);
    if (e == EPIPE)
        return sfail(s, code, "%s failed: broken pipe (the reader went away)", what);
    return sfail(s, code, "%s failed: %s", what, strerror(e));
}

/* A read or write that must be tried again: interrupted, or a non-blocking
 * descriptor (a pipe some parent set O_NONBLOCK on) that is not ready yet,
 * in which case wait until it is.  Returns 1 to retry, 0 for a real error. */
static int retry_io(int fd, int err, short events)
{
    if (err == EINTR)
        return 1;
    if (err != EAGAIN && err != EWOULDBLOCK)
        return 0;
    struct pollfd p = {.fd = fd, .events = events};
    while (poll(&p, 1, -1) < 0)
        if (errno != EINTR)
            return 0;
    return 1;
}

static lumx_stream *stream_new(const char *name, int mode)
{
    lumx_stream *s = lumx_calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->mode = mode;
    s->fd = -1;
    s->tmp_slot = -1;
    s->size = -1;
    s->name = lumx_strdup(name);
    if (!s->name) {
        free(s);
        return NULL;
    }
    return s;
}

static void stream_destroy(lumx_stream *s)
{
    free(s->name);
    free(s->path);
    free(s->tmp);
    free(s->buf);
    free(s->line);
    free(s);
}

static void probe_fd(lumx_stream *s)
{
    struct stat st;
    if (fstat(s->fd, &st) == 0 && S_ISREG(st.st_mode)) {
        off_t cur = lseek(s->fd, 0, SEEK_CUR);
        if (cur >= 0) {
            s->seekable = 1;
            s->size = (int64_t)st.st_size - (int64_t)cur;
            /* positions are relative to where the stream starts */
            if (cur != 0)
                s->seekable = 0;
        }
    }
}

/* ---- opening ------------------------------------------------------------------ */

static int open_cmd(lumx_stream *s, const char *cmd)
{
    int pfd[2];
    if (pipe(pfd) < 0)
        return sys_fail(s, errno, "pipe");
    pid_t pid = fork();
    if (pid < 0) {
        close(pfd[0]);
        close(pfd[1]);
        return sys_fail(s, errno, "fork");
    }
    if (pid == 0) {
        /* lumx ignores SIGPIPE to report EPIPE itself; an ignored signal
         * survives exec, so restore it: a command whose output we stop
         * reading must die of it, not loop on failing writes while we wait
         * for it in lumx_stream_close(). */
        signal(SIGPIPE, SIG_DFL);
        dup2(pfd[1], 1);
        close(pfd[0]);
        close(pfd[1]);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    close(pfd[1]);
    s->fd = pfd[0];
    s->own_fd = 1;
    s->child = pid;
    child_register(pid);
    return 0;
}

int lumx_stream_open_read(lumx_stream **out, const char *path, unsigned flags)
{
    *out = NULL;
    int is_stdin = strcmp(path, "-") == 0;
    lumx_stream *s = stream_new(is_stdin ? "stdin" : path, MODE_READ);
    if (!s)
        return LUMX_ENOMEM;
    s->flags = flags;
    s->cap = BUFSZ;
    s->buf = lumx_malloc(s->cap);
    if (!s->buf) {
        stream_destroy(s);
        return LUMX_ENOMEM;
    }
    int rc = 0;
    if (is_stdin) {
        s->fd = 0;
    } else if (path[0] == '!') {
        if (!(flags & LUMX_STREAM_ALLOW_CMD))
            rc = sfail(s, LUMX_EARG, "commands (\"!...\") are run only when given on the "
                                     "command line");
        else
            rc = open_cmd(s, path + 1);
    } else {
        s->fd = open(path, O_RDONLY | O_CLOEXEC);
        if (s->fd < 0) {
            rc = sys_fail(s, errno, "open");
        } else {
            s->own_fd = 1;
            struct stat st;
            if (fstat(s->fd, &st) == 0 && S_ISDIR(st.st_mode))
                rc = sfail(s, LUMX_EIO, "is a directory");
        }
    }
    if (rc < 0) {
        if (s->own_fd && s->fd >= 0)
            close(s->fd);
        stream_destroy(s);
        return rc;
    }
    probe_fd(s);
    *out = s;
    return 0;
}

void lumx_stream_mem_unseekable(lumx_stream *s)
{
    s->seekable = 0;
    s->size = -1;
}

int lumx_stream_open_mem(lumx_stream **out, const void *buf, size_t len, const char *name)
{
    lumx_stream *s = stream_new(name ? name : "memory", MODE_READ);
    if (!s)
        return LUMX_ENOMEM;
    static const uint8_t empty[1];
    s->is_mem = 1;
    /* an empty buffer may come as NULL: point at something, so that offsets
     * from it stay defined */
    s->mem = buf ? buf : empty;
    s->memlen = len;
    s->seekable = 1;
    s->size = (int64_t)len;
    *out = s;
    return 0;
}

static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return lumx_strdup(".");
    if (slash == path)
        return lumx_strdup("/");
    return lumx_strndup(path, (size_t)(slash - path));
}

int lumx_stream_open_write(lumx_stream **out, const char *path, unsigned flags)
{
    *out = NULL;
    int is_stdout = strcmp(path, "-") == 0;
    lumx_stream *s = stream_new(is_stdout ? "stdout" : path, MODE_WRITE);
    if (!s)
        return LUMX_ENOMEM;
    s->flags = flags;
    s->cap = BUFSZ;
    s->buf = lumx_malloc(s->cap);
    if (!s->buf) {
        stream_destroy(s);
        return LUMX_ENOMEM;
    }
    if (is_stdout) {
        s->fd = 1;
        *out = s;
        return 0;
    }
    s->path = lumx_strdup(path);
    if (!s->path) {
        stream_destroy(s);
        return LUMX_ENOMEM;
    }
    struct stat st;
    int in_place = (flags & LUMX_STREAM_NO_ATOMIC) ||
                   (stat(path, &st) == 0 && !S_ISREG(st.st_mode));
    int rc = 0;
    if (in_place) {
        s->fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (s->fd < 0)
            rc = sys_fail(s, errno, "open");
    } else {
        /* Temporary in the target directory, so that rename() is atomic. */
        char *dir = dir_of(path);
        if (!dir) {
            /* not "." instead: the temporary must be beside the output */
            stream_destroy(s);
            return LUMX_ENOMEM;
        }
        const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
        lumx_sbuf b;
        lumx_sbuf_init(&b);
        lumx_sbuf_printf(&b, "%s/.%s.XXXXXX", dir, base);
        free(dir);
        s->tmp = lumx_sbuf_take(&b, NULL);
        if (!s->tmp) {
            stream_destroy(s);
            return LUMX_ENOMEM;
        }
        s->fd = mkostemp(s->tmp, O_CLOEXEC);
        if (s->fd < 0) {
            rc = sys_fail(s, errno, "creating a temporary file");
            free(s->tmp);
            s->tmp = NULL;
        } else {
            s->tmp_slot = lumx_tmp_register(s->tmp);
            mode_t um = umask(0);
            umask(um);
            if (fchmod(s->fd, 0666 & ~um) < 0)
                rc = sys_fail(s, errno, "fchmod");
        }
    }
    if (rc < 0) {
        if (s->fd >= 0)
            close(s->fd);
        if (s->tmp) {
            unlink(s->tmp);
            lumx_tmp_unregister(s->tmp_slot);
        }
        stream_destroy(s);
        return rc;
    }
    s->own_fd = 1;
    *out = s;
    return 0;
}

/* ---- reading ------------------------------------------------------------------ */

/* Wait for a "!command" child and judge its exit.  `early`: we stopped
 * reading before its end, so it was sent SIGTERM and dying of that (or of
 * SIGPIPE) is no failure.  Sets the stream's sticky error on failure. */
static int reap_child(lumx_stream *s, int early)
{
    if (s->child <= 0)
        return 0;
    pid_t pid = s->child;
    s->child = 0;
    if (early)
        kill(pid, SIGTERM);
    int status = 0;
    pid_t w;
    while ((w = waitpid(pid, &status, 0)) < 0 && errno == EINTR)
        ;
    child_unregister(pid);
    if (w < 0)
        return sfail(s, LUMX_EIO, "waiting for the command: %s", strerror(errno));
    if (early && WIFSIGNALED(status) &&
        (WTERMSIG(status) == SIGTERM || WTERMSIG(status) == SIGPIPE))
        return 0; /* we stopped it */
    if (WIFSIGNALED(status))
        return sfail(s, LUMX_EIO, "command killed by signal %d", WTERMSIG(status));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return sfail(s, LUMX_EIO, "command failed (status %d)",
                     WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    return 0;
}

/* End of input.  For a command, its exit status decides whether the data
 * were complete: a generator that fails must not pass for a shorter matrix. */
static int at_eof(lumx_stream *s)
{
    s->eof = 1;
    return reap_child(s, 0);
}

static int fill(lumx_stream *s)
{
    /* Make room: move the valid bytes to the front. */
    if (s->beg && s->beg == s->end)
        s->beg = s->end = 0;
    if (s->end == s->cap && s->beg) {
        memmove(s->buf, s->buf + s->beg, s->end - s->beg);
        s->end -= s->beg;
        s->beg = 0;
    }
    if (s->end == s->cap || s->eof)
        return 0;
    for (;;) {
        ssize_t r = read(s->fd, s->buf + s->end, s->cap - s->end);
        if (r < 0) {
            if (retry_io(s->fd, errno, POLLIN))
                continue;
            return sys_fail(s, errno, "read");
        }
        if (r == 0)
            return at_eof(s);
        s->end += (size_t)r;
        return 0;
    }
}

int lumx_stream_read(lumx_stream *s, void *buf, size_t n, size_t *got)
{
    *got = 0;
    if (s->err)
        return s->err;
    if (n == 0)
        return 0; /* buf may be NULL (an empty tile payload) */
    uint8_t *d = buf;
    if (s->is_mem) {
        size_t k = LUMX_MIN(n, s->memlen - (size_t)s->pos);
        memcpy(d, s->mem + s->pos, k);
        s->pos += k;
        *got = k;
        return 0;
    }
    size_t done = 0;
    while (done < n) {
        size_t avail = s->end - s->beg;
        if (avail) {
            size_t k = LUMX_MIN(avail, n - done);
            memcpy(d + done, s->buf + s->beg, k);
            s->beg += k;
            done += k;
            continue;
        }
        if (s->eof)
            break;
        if (n - done >= s->cap) {
            /* large request: read straight into the caller's buffer */
            ssize_t r = read(s->fd, d + done, n - done);
            if (r < 0) {
                if (retry_io(s->fd, errno, POLLIN))
                    continue;
                s->pos += done;
                *got = done;
                return sys_fail(s, errno, "read");
            }
            if (r == 0) {
                int rc = at_eof(s);
                if (rc < 0) {
                    s->pos += done;
                    *got = done;
                    return rc;
                }
            }
            done += (size_t)r;
            continue;
        }
        int rc = fill(s);
        if (rc < 0) {
            s->pos += done;
            *got = done;
            return rc;
        }
    }
    s->pos += done;
    *got = done;
    return 0;
}

int lumx_stream_read_full(lumx_stream *s, void *buf, size_t n, const char *what)
{
    size_t got;
    uint64_t at = s->pos;
    LUMX_TRY(lumx_stream_read(s, buf, n, &got));
    if (got < n)
        return sfail(s, LUMX_ETRUNC, "truncated at byte %llu: %s needs %zu bytes, only %zu left",
                     (unsigned long long)at, what, n, got);
    return 0;
}

int lumx_stream_peek(lumx_stream *s, size_t n, const uint8_t **p, size_t *avail)
{
    if (s->err)
        return s->err;
    if (n > PEEK_MAX)
        n = PEEK_MAX;
    if (s->is_mem) {
        *p = s->mem + s->pos;
        *avail = LUMX_MIN(n, s->memlen - (size_t)s->pos);
        return 0;
    }
    while (s->end - s->beg < n && !s->eof) {
        if (s->beg && s->cap - s->beg < n) {
            memmove(s->buf, s->buf + s->beg, s->end - s->beg);
            s->end -= s->beg;
            s->beg = 0;
        }
        LUMX_TRY(fill(s));
    }
    *p = s->buf + s->beg;
    *avail = LUMX_MIN(n, s->end - s->beg);
    return 0;
}

int lumx_stream_getline(lumx_stream *s, size_t max, const char **line, size_t *len)
{
    if (s->err)
        return s->err;
    size_t n = 0;
    for (;;) {
        /* Take whatever has arrived (at least a byte, unless at the end):
         * waiting for a full peek would stall on a command that writes its
         * header and then computes for a while, as Radiance's tools do. */
        const uint8_t *p;
        size_t avail;
        LUMX_TRY(lumx_stream_peek(s, 1, &p, &avail));
        if (avail)
            avail = s->is_mem ? s->memlen - (size_t)s->pos : s->end - s->beg;
        if (!avail) {
            if (n == 0)
                return 0;
            break; /* last line without '\n' */
        }
        const uint8_t *nl = memchr(p, '\n', avail);
        size_t take = nl ? (size_t)(nl - p) : avail;
        if (n + take > max)
            return sfail(s, LUMX_ELIMIT, "line at byte %llu longer than %zu bytes",
                         (unsigned long long)s->pos, max);
        if (n + take + 1 > s->linecap) {
            size_t cap = LUMX_MAX(256, (n + take + 1) * 2);
            char *l = lumx_realloc(s->line, cap);
            if (!l)
                return s->err = LUMX_ENOMEM;
            s->line = l;
            s->linecap = cap;
        }
        memcpy(s->line + n, p, take);
        n += take;
        size_t consume = take + (nl ? 1 : 0);
        if (s->is_mem)
            s->pos += consume;
        else {
            s->beg += consume;
            s->pos += consume;
        }
        if (nl)
            break;
    }
    s->line[n] = 0;
    *line = s->line;
    *len = n;
    return 1;
}

int lumx_stream_skip(lumx_stream *s, uint64_t n)
{
    if (s->err)
        return s->err;
    if (s->seekable) {
        uint64_t target = s->pos + n;
        if (s->size >= 0 && target > (uint64_t)s->size)
            return sfail(s, LUMX_ETRUNC, "cannot skip to byte %llu: the file has %lld bytes",
                         (unsigned long long)target, (long long)s->size);
        return lumx_stream_seek(s, target);
    }
    uint8_t tmp[65536];
    while (n) {
        size_t got, k = (size_t)LUMX_MIN(n, sizeof tmp);
        LUMX_TRY(lumx_stream_read(s, tmp, k, &got));
        if (got < k)
            return sfail(s, LUMX_ETRUNC, "truncated at byte %llu while skipping",
                         (unsigned long long)s->pos);
        n -= got;
    }
    return 0;
}

int lumx_stream_seek(lumx_stream *s, uint64_t off)
{
    if (s->err)
        return s->err;
    if (!s->seekable)
        return sfail(s, LUMX_ENOTSUP, "cannot seek: not a regular file");
    if (s->is_mem) {
        if (off > s->memlen)
            return sfail(s, LUMX_ETRUNC, "seek beyond the end");
        s->pos = off;
        return 0;
    }
    /* Within the buffer? */
    uint64_t bufstart = s->pos - s->beg;
    if (off >= bufstart && off <= bufstart + s->end) {
        s->beg = (size_t)(off - bufstart);
        s->pos = off;
        if (s->beg < s->end)
            return 0;
    }
    if (lseek(s->fd, (off_t)off, SEEK_SET) < 0)
        return sys_fail(s, errno, "seek");
    s->beg = s->end = 0;
    s->eof = 0;
    s->pos = off;
    return 0;
}

int lumx_stream_pread(lumx_stream *s, void *buf, size_t n, uint64_t off, const char *what)
{
    if (s->is_mem) {
        if (off > s->memlen || n > s->memlen - off)
            return lumx_fail(LUMX_ETRUNC, "%s: truncated: %s at byte %llu needs %zu bytes",
                             s->name, what, (unsigned long long)off, n);
        if (n) /* buf may be NULL for an empty payload */
            memcpy(buf, s->mem + off, n);
        return 0;
    }
    uint8_t *d = buf;
    size_t done = 0;
    while (done < n) {
        ssize_t r = pread(s->fd, d + done, n - done, (off_t)(off + done));
        if (r < 0) {
            if (errno == EINTR)
                continue;
            return lumx_fail(lumx_errno_code(errno), "%s: read failed: %s", s->name,
                             strerror(errno));
        }
        if (r == 0)
            return lumx_fail(LUMX_ETRUNC,
                             "%s: truncated: %s at byte %llu needs %zu bytes, only %zu left",
                             s->name, what, (unsigned long long)off, n, done);
        done += (size_t)r;
    }
    return 0;
}

/* ---- writing ------------------------------------------------------------------ */

static int write_all(lumx_stream *s, const uint8_t *p, size_t n)
{
    while (n) {
        ssize_t w = write(s->fd, p, n);
        if (w < 0) {
            if (retry_io(s->fd, errno, POLLOUT))
                continue;
            return sys_fail(s, errno, "write");
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

int lumx_stream_flush(lumx_stream *s)
{
    if (s->err)
        return s->err;
    if (s->mode != MODE_WRITE || !s->end)
        return 0;
    int rc = write_all(s, s->buf, s->end);
    s->end = 0;
    return rc;
}

int lumx_stream_write(lumx_stream *s, const void *buf, size_t n)
{
    if (s->err)
        return s->err;
    const uint8_t *p = buf;
    s->pos += n;
    if (s->end + n <= s->cap) {
        memcpy(s->buf + s->end, p, n);
        s->end += n;
        return 0;
    }
    LUMX_TRY(lumx_stream_flush(s));
    if (n >= s->cap)
        return write_all(s, p, n);
    memcpy(s->buf, p, n);
    s->end = n;
    return 0;
}

int lumx_stream_printf(lumx_stream *s, const char *fmt, ...)
{
    char tmp[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0)
        return sfail(s, LUMX_EARG, "format error");
    if ((size_t)n < sizeof tmp)
        return lumx_stream_write(s, tmp, (size_t)n);
    char *big = lumx_malloc((size_t)n + 1);
    if (!big)
        return s->err = LUMX_ENOMEM;
    va_start(ap, fmt);
    vsnprintf(big, (size_t)n + 1, fmt, ap);
    va_end(ap);
    int rc = lumx_stream_write(s, big, (size_t)n);
    free(big);
    return rc;
}

/* ---- queries ------------------------------------------------------------------ */

uint64_t lumx_stream_tell(const lumx_stream *s) { return s->pos; }
int lumx_stream_seekable(const lumx_stream *s) { return s->seekable; }
int64_t lumx_stream_size(const lumx_stream *s) { return s->seekable ? s->size : -1; }
int lumx_stream_isatty(const lumx_stream *s) { return s->fd >= 0 && isatty(s->fd); }
const char *lumx_stream_name(const lumx_stream *s) { return s->name; }
int lumx_stream_fd(const lumx_stream *s) { return s->fd; }
int lumx_stream_error(const lumx_stream *s) { return s->err; }

/* ---- finishing ---------------------------------------------------------------- */

int lumx_stream_commit(lumx_stream *s)
{
    if (s->mode != MODE_WRITE)
        return 0;
    if (s->committed)
        return 0;
    int rc = lumx_stream_flush(s);
    if (rc < 0)
        return rc;
    if ((s->flags & LUMX_STREAM_FSYNC) && s->fd > 2 && fsync(s->fd) < 0 && errno != EINVAL &&
        errno != EROFS)
        return sys_fail(s, errno, "fsync");
    if (s->own_fd) {
        int fd = s->fd;
        s->fd = -1;
        if (close(fd) < 0)
            return sys_fail(s, errno, "close");
    }
    if (s->tmp) {
        if (rename(s->tmp, s->path) < 0)
            return sys_fail(s, errno, "rename into place");
        lumx_tmp_unregister(s->tmp_slot);
        s->tmp_slot = -1;
        free(s->tmp);
        s->tmp = NULL;
    }
    s->committed = 1;
    return 0;
}

int lumx_stream_close(lumx_stream *s)
{
    if (!s)
        return 0;
    int rc = 0;
    if (s->mode == MODE_WRITE && !s->committed) {
        if (s->own_fd && s->fd >= 0)
            close(s->fd);
        /* an in-place output (device, fifo) cannot be taken back */
        if (s->tmp) {
            unlink(s->tmp);
            lumx_tmp_unregister(s->tmp_slot);
        }
        /* stdout: what was produced goes out; the error was reported */
        if (s->fd == 1 && lumx_stream_flush(s) < 0) {
        }
    } else if (s->mode == MODE_READ) {
        if (s->own_fd && s->fd >= 0)
            close(s->fd);
        /* stopped before the end (an error, or only the header was wanted):
         * the rest of the command's output is not wanted either, so do not
         * wait for a long computation to finish */
        if (s->child > 0)
            rc = reap_child(s, !s->eof);
    }
    stream_destroy(s);
    return rc;
}

int lumx_tmpfile(const char *dir, int *fd)
{
    if (!dir)
        dir = getenv("TMPDIR");
    if (!dir || !*dir)
        dir = "/tmp";
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_printf(&b, "%s/lumx-spill.XXXXXX", dir);
    char *path = lumx_sbuf_take(&b, NULL);
    if (!path)
        return LUMX_ENOMEM;
    int f = mkostemp(path, O_CLOEXEC);
    if (f < 0) {
        int e = errno;
        lumx_fail(lumx_errno_code(e), "cannot create a spill file in %s: %s", dir, strerror(e));
        free(path);
        return lumx_errno_code(e);
    }
    unlink(path);
    free(path);
    *fd = f;
    return 0;
}
