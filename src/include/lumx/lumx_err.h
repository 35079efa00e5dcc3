/* SPDX-License-Identifier: MIT */
/*
 * Error codes and the per-thread error message.
 *
 * Every fallible lumx call returns an int: 0 (LUMX_OK) on success, a negative
 * LUMX_E* code on failure.  Sources additionally return 1 for "a chunk was
 * produced".  Detail goes into a per-thread message set by lumx_fail(); it is
 * borrowed, valid until the next failure on the same thread.  The library
 * never prints and never exits.
 */
#ifndef LUMX_ERR_H
#define LUMX_ERR_H

#include <stdarg.h>

#ifdef __cplusplus
extern "C" {
#endif

/* LUMX_API marks what liblumx exports: the library is built with
 * -fvisibility=hidden, so that exactly the declarations of these headers
 * are its ABI (tests/cli/exports.sh compares them with the library). */
#if defined(__GNUC__)
#define LUMX_API __attribute__((visibility("default")))
#define LUMX_NODISCARD __attribute__((warn_unused_result))
#define LUMX_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define LUMX_API
#define LUMX_NODISCARD
#define LUMX_PRINTF(a, b)
#endif

/* Stable values: they appear in scripts and in the man pages. */
enum lumx_status {
    LUMX_OK = 0,
    LUMX_ENOMEM = -1,   /* allocation failed */
    LUMX_EIO = -2,      /* read/write/seek failed (errno detail in message) */
    LUMX_EFORMAT = -3,  /* input is not of the expected format / malformed */
    LUMX_ECORRUPT = -4, /* checksum mismatch or inconsistent structure */
    LUMX_ETRUNC = -5,   /* input ended early */
    LUMX_EDIM = -6,     /* dimension, basis or component mismatch */
    LUMX_EARG = -7,     /* invalid argument or option value */
    LUMX_ENOTSUP = -8,  /* valid but unsupported */
    LUMX_ELIMIT = -9,   /* exceeds a sane bound or the memory budget */
    LUMX_ERANGE = -10,  /* non-finite value, or overflow converting values */
    LUMX_EPIPE = -11,   /* reader of our output went away */
    LUMX_EINTR = -12,   /* interrupted by a signal */
    LUMX_ENOSPC = -13   /* no space left on the output device */
};

/* Set the thread's message from a format, return `code` (so callers can write
 * `return lumx_fail(LUMX_EFORMAT, "...")`). */
LUMX_API
int lumx_fail(int code, const char *fmt, ...) LUMX_PRINTF(2, 3);
LUMX_API
int lumx_failv(int code, const char *fmt, va_list ap) LUMX_PRINTF(2, 0);

/* Prefix the current message with "<prefix>: " and return `code`.  Used to add
 * a file name or operand name on the way up. */
LUMX_API
int lumx_fail_prefix(int code, const char *fmt, ...) LUMX_PRINTF(2, 3);

/* The thread's last message ("" when none).  Borrowed. */
LUMX_API
const char *lumx_errmsg(void);

/* Clear the thread's message. */
LUMX_API
void lumx_errclear(void);

/* A static description of a code. */
LUMX_API
const char *lumx_strerror(int code);

/* Map an errno value from a failed system call to a lumx code. */
LUMX_API
int lumx_errno_code(int err);

#define LUMX_TRY(expr)                                                         \
    do {                                                                       \
        int lumx_try_rc_ = (expr);                                             \
        if (lumx_try_rc_ < 0)                                                  \
            return lumx_try_rc_;                                               \
    } while (0)

#ifdef __cplusplus
}
#endif
#endif
