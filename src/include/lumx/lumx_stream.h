/* SPDX-License-Identifier: MIT */
/*
 * Byte streams: buffered reading and writing over a file descriptor, with the
 * file's name attached to every error, and output that appears under its final
 * name only when complete.
 *
 * Output to a regular file goes to a temporary ".NAME.XXXXXX" in the same
 * directory; lumx_stream_commit() flushes, checks, (optionally fsyncs) and
 * renames it into place.  lumx_stream_close() of an uncommitted output removes
 * the temporary and leaves any previous file under the final name untouched.
 * Temporaries are also registered for lumx_stream_cleanup_signal(), which a
 * signal handler may call (async-signal-safe: it only unlinks).
 *
 * Errors stick: after a failure every further call returns the same code.
 * Ownership: a stream owns its buffer and descriptor (except for stdin/stdout,
 * which are never closed).  Not thread safe, except lumx_stream_pread() which
 * may be called concurrently on a seekable input.
 */
#ifndef LUMX_STREAM_H
#define LUMX_STREAM_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "lumx_err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct lumx_stream lumx_stream;

enum {
    LUMX_STREAM_ALLOW_CMD = 1u << 0, /* "!command" runs command via /bin/sh */
    LUMX_STREAM_FSYNC = 1u << 1,     /* fsync output before the rename */
    LUMX_STREAM_NO_ATOMIC = 1u << 2  /* write in place (devices, fifos) */
};

/* Open for reading: a path, "-" for stdin, or "!cmd" (only with
 * LUMX_STREAM_ALLOW_CMD: the caller vouches that the user typed it). */
LUMX_API
LUMX_NODISCARD int lumx_stream_open_read(lumx_stream **out, const char *path, unsigned flags);

/* Open for writing: a path or "-" for stdout. */
LUMX_API
LUMX_NODISCARD int lumx_stream_open_write(lumx_stream **out, const char *path, unsigned flags);

/* A read-only stream over a memory buffer (borrowed; must outlive the stream). */
LUMX_API
LUMX_NODISCARD int lumx_stream_open_mem(lumx_stream **out, const void *buf, size_t len,
                                        const char *name);

/* Read up to n bytes; *got < n only at end of input.  0 or error code. */
LUMX_API
LUMX_NODISCARD int lumx_stream_read(lumx_stream *s, void *buf, size_t n, size_t *got);
/* Read exactly n bytes or fail with LUMX_ETRUNC ("... ended after X bytes,
 * expected Y: what"). */
LUMX_API
LUMX_NODISCARD int lumx_stream_read_full(lumx_stream *s, void *buf, size_t n, const char *what);
/* Look at the next n bytes without consuming them (n <= 64 KiB).  *avail < n
 * only at end of input.  The pointer is valid until the next call. */
LUMX_API
LUMX_NODISCARD int lumx_stream_peek(lumx_stream *s, size_t n, const uint8_t **p, size_t *avail);
/* Read one line of at most max bytes (without the '\n'; a trailing '\r' is
 * kept).  Returns 1 and the line (NUL-terminated, valid until the next call),
 * 0 at end of input, <0 on error; *len gets its length.  A longer line is
 * LUMX_ELIMIT. */
LUMX_API
LUMX_NODISCARD int lumx_stream_getline(lumx_stream *s, size_t max, const char **line, size_t *len);
/* Skip n bytes. */
LUMX_API
LUMX_NODISCARD int lumx_stream_skip(lumx_stream *s, uint64_t n);

LUMX_API
LUMX_NODISCARD int lumx_stream_write(lumx_stream *s, const void *buf, size_t n);
LUMX_API
LUMX_NODISCARD int lumx_stream_printf(lumx_stream *s, const char *fmt, ...) LUMX_PRINTF(2, 3);
LUMX_API
LUMX_NODISCARD int lumx_stream_flush(lumx_stream *s);

/* Logical position: bytes consumed (input) or produced (output). */
LUMX_API
uint64_t lumx_stream_tell(const lumx_stream *s);
/* 1 if the input is a regular file (seek and pread work). */
LUMX_API
int lumx_stream_seekable(const lumx_stream *s);
/* Size of a seekable input, else -1. */
LUMX_API
int64_t lumx_stream_size(const lumx_stream *s);
LUMX_API
LUMX_NODISCARD int lumx_stream_seek(lumx_stream *s, uint64_t off);
/* Positional read on a seekable input; does not move the stream.  Thread safe. */
LUMX_API
LUMX_NODISCARD int lumx_stream_pread(lumx_stream *s, void *buf, size_t n, uint64_t off,
                                     const char *what);

/* 1 if the stream is a terminal. */
LUMX_API
int lumx_stream_isatty(const lumx_stream *s);
/* Name used in messages ("-" shows as "stdin"/"stdout"). */
LUMX_API
const char *lumx_stream_name(const lumx_stream *s);
/* The descriptor (for fstat and friends); -1 for memory streams. */
LUMX_API
int lumx_stream_fd(const lumx_stream *s);
/* Sticky error code (0 if none). */
LUMX_API
int lumx_stream_error(const lumx_stream *s);

/* Finish an output: flush, fsync if asked, close, rename into place. */
LUMX_API
LUMX_NODISCARD int lumx_stream_commit(lumx_stream *s);
/* Close and free.  An uncommitted output is removed.  For inputs, returns
 * the exit status problem of a "!command" (non-zero exit is LUMX_EIO). */
LUMX_API
int lumx_stream_close(lumx_stream *s);

/* Unlink every registered temporary (async-signal-safe). */
LUMX_API
void lumx_stream_cleanup_signal(void);

/* Create a temporary file in dir (NULL = $TMPDIR or /tmp), unlinked at once;
 * returns a read-write fd for spilling. */
LUMX_API
LUMX_NODISCARD int lumx_tmpfile(const char *dir, int *fd);

#ifdef __cplusplus
}
#endif
#endif
