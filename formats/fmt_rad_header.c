/* SPDX-License-Identifier: MIT */
/* Radiance information headers (formats/radiance.md §1). */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmt_rad.h"

void rad_hdr_free(rad_hdr *h)
{
    lumx_meta_free(&h->keep);
    lumx_meta_free(&h->lumx);
    memset(h, 0, sizeof *h);
}

int rad_sniff(const uint8_t *p, size_t n)
{
    if (n < 2 || !isprint(p[0]))
        return 0;
    if (p[0] == '#' && p[1] == '?')
        return 1;
    /* Headers without the id line: text up to a blank line, with a FORMAT=,
     * NROWS= or NCOLS= line somewhere in the first bytes. */
    size_t lim = LUMX_MIN(n, 4096);
    for (size_t i = 0; i < lim; i++)
        if (p[i] == 0 || (p[i] < 32 && p[i] != '\n' && p[i] != '\r' && p[i] != '\t'))
            return 0;
    for (size_t i = 0; i + 6 < lim; i++)
        if ((i == 0 || p[i - 1] == '\n') &&
            (!memcmp(p + i, "FORMAT=", 7) || !memcmp(p + i, "NROWS=", 6) ||
             !memcmp(p + i, "NCOLS=", 6)))
            return 1;
    return 0;
}

static int hfail(lumx_stream *s, int line, const char *fmt, ...) LUMX_PRINTF(3, 4);
static int hfail(lumx_stream *s, int line, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return lumx_fail(LUMX_EFORMAT, "%s: header line %d: %s", lumx_stream_name(s), line, msg);
}

/* Parse an integer variable value strictly (Radiance uses atoi; lumx
 * refuses what atoi would silently misread). */
static int int_var(lumx_stream *s, int line, const char *name, const char *v, uint64_t max,
                   uint64_t *out)
{
    if (lumx_parse_u64(v, out) < 0 || *out > max)
        return hfail(s, line, "%s=\"%s\" is not a count in 0..%llu", name, v,
                     (unsigned long long)max);
    return 0;
}

/* The resolution string of a picture: "-Y n +X m" (standard orientation). */
static int read_resolution(rad_hdr *h, lumx_stream *s)
{
    const char *l;
    size_t len;
    int rc = lumx_stream_getline(s, 256, &l, &len);
    if (rc < 0)
        return rc;
    if (rc == 0)
        return lumx_fail(LUMX_ETRUNC, "%s: missing resolution string after the header",
                         lumx_stream_name(s));
    char ya[3], xa[3];
    unsigned long long y, x;
    int n = 0;
    if (sscanf(l, "%2s %llu %2s %llu %n", ya, &y, xa, &x, &n) != 4 || (size_t)n != len)
        return lumx_fail(LUMX_EFORMAT, "%s: bad resolution string \"%.40s\"", lumx_stream_name(s),
                         l);
    if (strcmp(ya, "-Y") || strcmp(xa, "+X"))
        return lumx_fail(LUMX_ENOTSUP, "%s: picture orientation \"%s %s\" (only -Y ... +X ... is "
                                       "supported, as in Radiance's matrix tools)",
                         lumx_stream_name(s), ya, xa);
    if (x == 0 || y == 0 || x > (1u << 20) || y > (1u << 20))
        return lumx_fail(LUMX_ELIMIT, "%s: picture size %llu x %llu", lumx_stream_name(s), x, y);
    h->have_res = 1;
    h->res_x = x;
    h->res_y = y;
    return 0;
}

int rad_hdr_read(rad_hdr *h, lumx_stream *s)
{
    memset(h, 0, sizeof *h);
    h->exposure[0] = h->exposure[1] = h->exposure[2] = 1;
    const uint8_t *p;
    size_t avail;
    LUMX_TRY(lumx_stream_peek(s, 1, &p, &avail));
    if (!avail)
        return lumx_fail(LUMX_ETRUNC, "%s: empty input", lumx_stream_name(s));
    if (!isprint(p[0]))
        return lumx_fail(LUMX_EFORMAT, "%s: not a Radiance file (first byte 0x%02x is not "
                                       "printable)",
                         lumx_stream_name(s), p[0]);
    int line = 0, rc;
    /* What the kept lines cost in memory: their text plus a list entry and
     * two allocations each.  16 MiB of one-character lines would otherwise
     * take some 40 times their size. */
    uint64_t cost = 0;
    for (;;) {
        const char *l;
        size_t len;
        rc = lumx_stream_getline(s, RAD_MAX_LINE, &l, &len);
        if (rc < 0)
            return rc;
        if (rc == 0)
            return lumx_fail(LUMX_ETRUNC, "%s: header ends without the blank line that must "
                                          "close it (after %d lines)",
                             lumx_stream_name(s), line);
        line++;
        if (lumx_stream_tell(s) > RAD_MAX_HEADER)
            return lumx_fail(LUMX_ELIMIT, "%s: header longer than 16 MiB", lumx_stream_name(s));
        if (len == 0 || (len == 1 && l[0] == '\r'))
            break;
        cost += len + RAD_LINE_OVERHEAD;
        if (cost > RAD_MAX_HEADER_COST)
            return lumx_fail(LUMX_ELIMIT, "%s: header of %d lines takes too much memory to keep "
                                          "(at most %u MiB)",
                             lumx_stream_name(s), line, RAD_MAX_HEADER_COST >> 20);
        if (memchr(l, 0, len))
            return hfail(s, line, "NUL byte in the header (binary data before the blank line?)");
        char *v;
        if (!strncmp(l, "#?", 2))
            continue; /* id line; writers emit their own */
        if (!strncmp(l, "NROWS=", 6)) {
            LUMX_TRY(int_var(s, line, "NROWS", l + 6, LUMX_MAX_DIM, &h->nrows));
            h->have_nrows = 1;
        } else if (!strncmp(l, "NCOLS=", 6)) {
            LUMX_TRY(int_var(s, line, "NCOLS", l + 6, LUMX_MAX_DIM, &h->ncols));
            h->have_ncols = 1;
        } else if (!strncmp(l, "NCOMP=", 6)) {
            uint64_t c;
            LUMX_TRY(int_var(s, line, "NCOMP", l + 6, LUMX_MAX_NCOMP, &c));
            if (c == 0)
                return hfail(s, line, "NCOMP=0");
            h->ncomp = (uint32_t)c;
            h->have_ncomp = 1;
        } else if (!strncmp(l, "FORMAT=", 7)) {
            const char *f = l + 7;
            while (*f == ' ' || *f == '\t')
                f++;
            size_t n = strlen(f);
            while (n && isspace((unsigned char)f[n - 1]))
                n--;
            if (n == 0 || n >= sizeof h->format)
                return hfail(s, line, "bad FORMAT value");
            memcpy(h->format, f, n);
            h->format[n] = 0;
            h->have_format = 1;
        } else if (!strncmp(l, "BigEndian", 9) && (v = strchr(l, '=')) &&
                   strspn(l + 9, " \t") == (size_t)(v - l - 9)) {
            v++;
            while (*v == ' ' || *v == '\t')
                v++;
            h->big_endian = *v == '1';
            h->have_endian = 1;
        } else if (!strncmp(l, "EXPOSURE=", 9)) {
            double e;
            if (lumx_parse_double(l + 9, &e) < 0 || !(e > 0) || !isfinite(e))
                return hfail(s, line, "bad EXPOSURE value");
            for (int k = 0; k < 3; k++)
                h->exposure[k] *= e;
        } else if (!strncmp(l, "COLORCORR=", 10)) {
            double c[3];
            if (sscanf(l + 10, "%lf %lf %lf", &c[0], &c[1], &c[2]) != 3 || !(c[0] > 0) ||
                !(c[1] > 0) || !(c[2] > 0) || !isfinite(c[0] * c[1] * c[2]))
                return hfail(s, line, "bad COLORCORR value");
            for (int k = 0; k < 3; k++)
                h->exposure[k] *= c[k];
        } else if (!strncmp(l, "WAVELENGTH_SPLITS=", 18)) {
            double *w = h->wl;
            if (sscanf(l + 18, "%lf %lf %lf %lf", &w[0], &w[1], &w[2], &w[3]) != 4 ||
                !isfinite(w[0] + w[1] + w[2] + w[3]))
                return hfail(s, line, "bad WAVELENGTH_SPLITS value");
            h->have_wl = 1;
            LUMX_TRY(lumx_meta_add(&h->keep, LUMX_KEY_RADIANCE, l));
        } else if (!strncmp(l, "lumx.", 5) && (v = strchr(l, '='))) {
            char *key = lumx_strndup(l + 5, (size_t)(v - l - 5));
            if (!key)
                return LUMX_ENOMEM;
            rc = lumx_meta_add(&h->lumx, key, v + 1);
            free(key);
            LUMX_TRY(rc);
        } else {
            /* history and every other variable: kept verbatim, in order */
            size_t n = len;
            if (n && l[n - 1] == '\r')
                n--;
            char *copy = lumx_strndup(l, n);
            if (!copy)
                return LUMX_ENOMEM;
            rc = lumx_meta_add(&h->keep, LUMX_KEY_RADIANCE, copy);
            free(copy);
            LUMX_TRY(rc);
        }
    }
    if (h->have_format && (!strcmp(h->format, "32-bit_rle_rgbe") ||
                           !strcmp(h->format, "32-bit_rle_xyze") ||
                           !strcmp(h->format, "Radiance_spectra")))
        LUMX_TRY(read_resolution(h, s));
    else if (!h->have_ncols) {
        /* Radiance's loaders take a resolution string when NCOLS is absent. */
        const uint8_t *q;
        LUMX_TRY(lumx_stream_peek(s, 3, &q, &avail));
        if (avail == 3 && (q[0] == '-' || q[0] == '+') && (q[1] == 'Y' || q[1] == 'X'))
            LUMX_TRY(read_resolution(h, s));
    }
    h->data_offset = lumx_stream_tell(s);
    return 0;
}

void rad_quote_arg(lumx_sbuf *b, const char *a)
{
    int need = !*a;
    for (const char *p = a; *p; p++)
        if (isspace((unsigned char)*p) || ((*p == '"' || *p == '\'') && p != a))
            need = 1;
    if (!need) {
        lumx_sbuf_puts(b, a);
        return;
    }
    char q = strchr(a, '"') ? '\'' : '"';
    lumx_sbuf_putc(b, q);
    lumx_sbuf_puts(b, a);
    lumx_sbuf_putc(b, q);
}

int rad_hdr_write(lumx_stream *s, const lumx_header *h, const char *vars, const char *fmt,
                  unsigned align)
{
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_puts(&b, "#?RADIANCE\n");
    for (size_t i = 0; i < h->meta.n; i++) {
        const lumx_kv *kv = &h->meta.v[i];
        if (!*kv->val) /* an empty line would end the header here */
            continue;
        if (!strcmp(kv->key, LUMX_KEY_RADIANCE) || !strcmp(kv->key, LUMX_KEY_HISTORY)) {
            /* a header line cannot hold a newline: split where one was escaped */
            for (const char *p = kv->val; *p; p++)
                lumx_sbuf_putc(&b, *p == '\n' ? ' ' : *p);
            lumx_sbuf_putc(&b, '\n');
        }
    }
    /* The structure lumx knows, so that a round trip through Radiance keeps it.
     * Long lists (sensor points, explicit times) are left out: Radiance splits
     * header lines longer than 2048 bytes. */
    char *meta;
    size_t mlen;
    if (lumx_header_meta_format(h, &meta, &mlen) < 0) {
        lumx_sbuf_free(&b);
        return LUMX_ENOMEM;
    }
    const char *p = meta, *end = meta + mlen;
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        size_t n = nl ? (size_t)(nl - p) : (size_t)(end - p);
        int structural = !strncmp(p, "rows", 4) || !strncmp(p, "cols", 4) ||
                         !strncmp(p, "units=", 6) || !strncmp(p, "components=", 11) ||
                         !strncmp(p, "wavelengths=", 12) || !strncmp(p, "meta.", 5);
        int trivial = (n == 10 && !strncmp(p, "rows=index", 10)) ||
                      (n == 10 && !strncmp(p, "cols=index", 10)) ||
                      (n == 13 && !strncmp(p, "units=unknown", 13)) ||
                      (n == 18 && !strncmp(p, "components=unknown", 18));
        /* a sun axis is nothing without its directions: when they do not
         * fit a header line the axis goes too (it reads back as an index) */
        int lost = 0;
        if (n > 8 && (!strncmp(p, "rows=sun ", 9) || !strncmp(p, "cols=sun ", 9))) {
            char key[16];
            snprintf(key, sizeof key, "\n%.4s.suns=", p);
            const char *d = strstr(meta, key);
            const char *dn = d ? strchr(d + 1, '\n') : NULL;
            lost = !d || (size_t)((dn ? dn : end) - (d + 1)) >= 2000;
        }
        if (structural && !trivial && !lost && n < 2000) {
            lumx_sbuf_puts(&b, "lumx.");
            lumx_sbuf_add(&b, p, n);
            lumx_sbuf_putc(&b, '\n');
        }
        p += n + 1;
    }
    free(meta);
    if (vars)
        lumx_sbuf_puts(&b, vars);
    lumx_sbuf_printf(&b, "FORMAT=%s", fmt);
    if (align > 1) {
        size_t total = b.len + 2;
        size_t pad = (align - total % align) % align;
        for (size_t i = 0; i < pad; i++)
            lumx_sbuf_putc(&b, ' ');
    }
    lumx_sbuf_puts(&b, "\n\n");
    size_t len;
    char *text = lumx_sbuf_take(&b, &len);
    if (!text)
        return LUMX_ENOMEM;
    int rc = lumx_stream_write(s, text, len);
    free(text);
    return rc;
}
