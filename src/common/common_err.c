/* SPDX-License-Identifier: MIT */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "lumx/lumx_err.h"

/* Per-thread so that worker threads can fail independently; the caller that
 * joins a failed job copies the worker's message (see common_pool.c). */
static _Thread_local char msgbuf[1024];

int lumx_failv(int code, const char *fmt, va_list ap)
{
    vsnprintf(msgbuf, sizeof msgbuf, fmt, ap);
    return code;
}

int lumx_fail(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    lumx_failv(code, fmt, ap);
    va_end(ap);
    return code;
}

int lumx_fail_prefix(int code, const char *fmt, ...)
{
    char prefix[512], old[sizeof msgbuf];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, msgbuf, sizeof old);
    const char *rest = old[0] ? old : lumx_strerror(code);
    size_t pl = strlen(prefix), rl = strlen(rest);
    if (pl > sizeof msgbuf - 3)
        pl = sizeof msgbuf - 3;
    memcpy(msgbuf, prefix, pl);
    memcpy(msgbuf + pl, ": ", 2);
    if (rl > sizeof msgbuf - pl - 3)
        rl = sizeof msgbuf - pl - 3;
    memcpy(msgbuf + pl + 2, rest, rl);
    msgbuf[pl + 2 + rl] = 0;
    return code;
}

const char *lumx_errmsg(void) { return msgbuf; }

void lumx_errclear(void) { msgbuf[0] = 0; }

const char *lumx_strerror(int code)
{
    switch (code) {
    case LUMX_OK: return "success";
    case LUMX_ENOMEM: return "out of memory";
    case LUMX_EIO: return "input/output error";
    case LUMX_EFORMAT: return "malformed input";
    case LUMX_ECORRUPT: return "corrupt data";
    case LUMX_ETRUNC: return "truncated input";
    case LUMX_EDIM: return "dimension mismatch";
    case LUMX_EARG: return "invalid argument";
    case LUMX_ENOTSUP: return "not supported";
    case LUMX_ELIMIT: return "limit exceeded";
    case LUMX_ERANGE: return "value out of range";
    case LUMX_EPIPE: return "broken pipe";
    case LUMX_EINTR: return "interrupted";
    case LUMX_ENOSPC: return "no space left on device";
    default: return "unknown error";
    }
}

int lumx_errno_code(int err)
{
    switch (err) {
    case ENOMEM: return LUMX_ENOMEM;
    case EPIPE: return LUMX_EPIPE;
    case ENOSPC:
    case EDQUOT: return LUMX_ENOSPC;
    case EINTR: return LUMX_EINTR;
    default: return LUMX_EIO;
    }
}
