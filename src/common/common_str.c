/* SPDX-License-Identifier: MIT */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lumx_internal.h"

void lumx_sbuf_init(lumx_sbuf *b) { memset(b, 0, sizeof *b); }

void lumx_sbuf_free(lumx_sbuf *b)
{
    free(b->s);
    lumx_sbuf_init(b);
}

static int reserve(lumx_sbuf *b, size_t extra)
{
    if (b->err)
        return b->err;
    if (b->len + extra + 1 <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 64;
    while (cap < b->len + extra + 1) {
        if (cap > SIZE_MAX / 2)
            return b->err = lumx_fail(LUMX_ENOMEM, "string too long");
        cap *= 2;
    }
    char *s = lumx_realloc(b->s, cap);
    if (!s)
        return b->err = LUMX_ENOMEM;
    b->s = s;
    b->cap = cap;
    return 0;
}

int lumx_sbuf_add(lumx_sbuf *b, const char *s, size_t n)
{
    LUMX_TRY(reserve(b, n));
    memcpy(b->s + b->len, s, n);
    b->len += n;
    b->s[b->len] = 0;
    return 0;
}

int lumx_sbuf_puts(lumx_sbuf *b, const char *s) { return lumx_sbuf_add(b, s, strlen(s)); }

int lumx_sbuf_putc(lumx_sbuf *b, char c) { return lumx_sbuf_add(b, &c, 1); }

int lumx_sbuf_printf(lumx_sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        return b->err = lumx_fail(LUMX_EARG, "bad format");
    LUMX_TRY(reserve(b, (size_t)n));
    va_start(ap, fmt);
    vsnprintf(b->s + b->len, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->len += (size_t)n;
    return 0;
}

char *lumx_num_shortest(double v, char buf[LUMX_NUM_BUF])
{
    /* The fewest significant digits that read back as the same double, as
     * a person would write the value (0.8, not %.17g's 0.80000000000000004):
     * at most 17 tries, each exact by strtod's correct rounding.  At least
     * the digits of the integer part while %g would print one (below
     * 1e17), so that 60 is not "6e+01". */
    int e = isfinite(v) && v != 0 ? (int)floor(log10(fabs(v))) : 0;
    for (int p = e >= 0 && e < 17 ? e + 1 : 1; p <= 17; p++) {
        snprintf(buf, LUMX_NUM_BUF, "%.*g", p, v);
        if (!isfinite(v) || strtod(buf, NULL) == v)
            break;
    }
    return buf;
}

int lumx_sbuf_putnum(lumx_sbuf *b, double v)
{
    char t[LUMX_NUM_BUF];
    return lumx_sbuf_puts(b, lumx_num_shortest(v, t));
}

char *lumx_sbuf_take(lumx_sbuf *b, size_t *len)
{
    if (b->err) {
        lumx_sbuf_free(b);
        return NULL;
    }
    if (!b->s && reserve(b, 0) < 0)
        return NULL;
    char *s = b->s;
    if (len)
        *len = b->len;
    lumx_sbuf_init(b);
    return s;
}

static const char *skipws(const char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    return s;
}

int lumx_parse_u64(const char *s, uint64_t *out)
{
    const char *t = skipws(s);
    errno = 0;
    char *end;
    unsigned long long v = isdigit((unsigned char)*t) ? strtoull(t, &end, 10) : 0;
    if (!isdigit((unsigned char)*t) || errno || *skipws(end))
        return lumx_fail(LUMX_EARG, "expected a non-negative integer, got \"%s\"", s);
    *out = v;
    return 0;
}

int lumx_parse_int(const char *s, int *out)
{
    const char *t = skipws(s);
    errno = 0;
    char *end;
    long v = strtol(t, &end, 10);
    if (errno || end == t || *skipws(end) || v < -2147483647L || v > 2147483647L)
        return lumx_fail(LUMX_EARG, "expected an integer, got \"%s\"", s);
    *out = (int)v;
    return 0;
}

int lumx_parse_double(const char *s, double *out)
{
    const char *t = skipws(s);
    errno = 0;
    char *end;
    double v = strtod(t, &end);
    if (end == t || *skipws(end) || errno == ERANGE)
        return lumx_fail(LUMX_EARG, "expected a number, got \"%s\"", s);
    *out = v;
    return 0;
}

static int bad_size(const char *s)
{
    return lumx_fail(LUMX_EARG, "expected a size (e.g. 512M, 2G), got \"%s\"", s);
}

int lumx_parse_size(const char *str, size_t *out)
{
    const char *s = skipws(str);
    errno = 0;
    char *end;
    double v = strtod(s, &end);
    if (end == s || errno || !(v >= 0))
        return bad_size(str);
    double mul = 1;
    switch (toupper((unsigned char)*end)) {
    case 'K': mul = 1024.0; end++; break;
    case 'M': mul = 1024.0 * 1024; end++; break;
    case 'G': mul = 1024.0 * 1024 * 1024; end++; break;
    case 'T': mul = 1024.0 * 1024 * 1024 * 1024; end++; break;
    default: break;
    }
    if (toupper((unsigned char)*end) == 'B' || toupper((unsigned char)*end) == 'I')
        end++;
    if (toupper((unsigned char)*end) == 'B')
        end++;
    if (*skipws(end))
        return bad_size(str);
    v *= mul;
    if (v > (double)SIZE_MAX / 2)
        return bad_size(str);
    *out = (size_t)v;
    return 0;
}

/* A decimal index at *p, digits only; advances *p.  -1 when there is none or
 * it exceeds UINT64_MAX. */
static int scan_index(const char **p, uint64_t *v)
{
    const char *s = *p;
    if (!isdigit((unsigned char)*s))
        return -1;
    uint64_t x = 0;
    for (; isdigit((unsigned char)*s); s++) {
        unsigned d = (unsigned)(*s - '0');
        if (x > (UINT64_MAX - d) / 10)
            return -1;
        x = x * 10 + d;
    }
    *p = s;
    *v = x;
    return 0;
}

int lumx_ranges_parse(const char *s, lumx_range **out, size_t *n)
{
    *out = NULL;
    *n = 0;
    lumx_range *r = NULL;
    size_t k = 0, cap = 0;
    uint64_t last = 0; /* the last index of the range before */
    const char *p = s, *why = NULL;
    for (;;) {
        uint64_t a, b;
        if (scan_index(&p, &a) < 0) {
            why = "expected an index";
            break;
        }
        b = a;
        if (*p == '-') {
            p++;
            if (scan_index(&p, &b) < 0) {
                why = "expected an index";
                break;
            }
            if (b < a) {
                why = "a range ends before it starts";
                break;
            }
            if (a == 0 && b == UINT64_MAX) {
                why = "too many indices";
                break;
            }
        }
        if (k && a <= last) {
            why = "ranges must ascend without overlap";
            break;
        }
        if (k == cap) {
            size_t nc = cap ? 2 * cap : 8;
            lumx_range *nr = lumx_realloc(r, nc * sizeof *r);
            if (!nr) {
                free(r);
                return LUMX_ENOMEM;
            }
            r = nr;
            cap = nc;
        }
        r[k++] = (lumx_range){a, b - a + 1};
        last = b;
        if (!*p) {
            *out = r;
            *n = k;
            return 0;
        }
        if (*p++ != ',') {
            why = "expected a comma between ranges";
            p--;
            break;
        }
    }
    free(r);
    return lumx_fail(LUMX_EARG, "range list \"%s\": %s at \"%.20s\"", s, why, p);
}

/* Powers of ten exactly representable in a double (Clinger's fast path). */
static const double pow10_exact[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                     1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                     1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

int lumx_scan_double(const char **pp, const char *end, double *out)
{
    const char *p = *pp;
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == '\f' ||
                       *p == '\v'))
        p++;
    if (p == end) {
        *pp = p;
        return 0;
    }
    const char *tok = p;
    int neg = 0;
    if (*p == '-' || *p == '+') {
        neg = *p == '-';
        p++;
    }
    uint64_t mant = 0;
    int ndig = 0, exp10 = 0, any = 0;
    while (p < end && *p >= '0' && *p <= '9') {
        any = 1;
        if (ndig < 19) {
            mant = mant * 10 + (uint64_t)(*p - '0');
            if (mant)
                ndig++;
        } else {
            exp10++;
            ndig++;
        }
        p++;
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && *p >= '0' && *p <= '9') {
            any = 1;
            if (ndig < 19) {
                mant = mant * 10 + (uint64_t)(*p - '0');
                if (mant)
                    ndig++;
                exp10--;
            } else {
                ndig++;
            }
            p++;
        }
    }
    if (!any)
        goto slow;
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = 0, e = 0, edig = 0;
        if (q < end && (*q == '-' || *q == '+')) {
            eneg = *q == '-';
            q++;
        }
        while (q < end && *q >= '0' && *q <= '9') {
            if (e < 100000)
                e = e * 10 + (*q - '0');
            edig++;
            q++;
        }
        if (!edig)
            return -1;
        exp10 += eneg ? -e : e;
        p = q;
    }
    if (p < end && !isspace((unsigned char)*p) && *p != ',')
        goto slow;
    if (ndig <= 19 && mant <= (UINT64_C(1) << 53) && exp10 >= -22 && exp10 <= 22) {
        double v = (double)mant;
        v = exp10 < 0 ? v / pow10_exact[-exp10] : v * pow10_exact[exp10];
        *out = neg ? -v : v;
        *pp = p;
        return 1;
    }
slow:;
    /* Rare forms (long mantissas, huge exponents, inf/nan): strtod on a copy,
     * since the buffer is not NUL-terminated. */
    char tmp[128];
    size_t n = 0;
    p = tok;
    while (p < end && !isspace((unsigned char)*p) && *p != ',' && n < sizeof tmp - 1)
        tmp[n++] = *p++;
    if (p < end && !isspace((unsigned char)*p) && *p != ',')
        return -1;
    tmp[n] = 0;
    char *e;
    errno = 0;
    double v = strtod(tmp, &e);
    if (e != tmp + n || n == 0)
        return -1;
    *out = v;
    *pp = p;
    return 1;
}
