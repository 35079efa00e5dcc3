/* SPDX-License-Identifier: MIT */
/* The text form of a header's axes, units, components and free metadata:
 * the LMX metadata block (formats/lmx.md §4), which the Radiance writer
 * also carries in its header lines.  The values themselves are
 * src/common/common_header.c's. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../src/common/lumx_internal.h"

static int put_escaped(lumx_sbuf *b, const char *v)
{
    for (; *v; v++) {
        if (*v == '\\')
            lumx_sbuf_add(b, "\\\\", 2);
        else if (*v == '\n')
            lumx_sbuf_add(b, "\\n", 2);
        else
            lumx_sbuf_putc(b, *v);
    }
    return b->err;
}

static void put_kv(lumx_sbuf *b, const char *key, const char *val)
{
    lumx_sbuf_puts(b, key);
    lumx_sbuf_putc(b, '=');
    put_escaped(b, val);
    lumx_sbuf_putc(b, '\n');
}

static void put_ranges(lumx_sbuf *b, const lumx_range *r, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (i)
            lumx_sbuf_putc(b, ',');
        if (r[i].count == 1)
            lumx_sbuf_printf(b, "%llu", (unsigned long long)r[i].first);
        else
            lumx_sbuf_printf(b, "%llu-%llu", (unsigned long long)r[i].first,
                             (unsigned long long)(r[i].first + r[i].count - 1));
    }
}

/* KEY=v v v... in the shortest form that reads back exactly */
static void put_nums(lumx_sbuf *b, const char *key, const double *v, uint64_t n)
{
    lumx_sbuf_printf(b, "%s=", key);
    for (uint64_t i = 0; i < n; i++) {
        if (i)
            lumx_sbuf_putc(b, ' ');
        lumx_sbuf_putnum(b, v[i]);
    }
    lumx_sbuf_putc(b, '\n');
}

static void format_axis(lumx_sbuf *b, const char *name, const lumx_axis *a)
{
    lumx_sbuf tmp;
    lumx_sbuf_init(&tmp);
    char t0[40];
    switch (a->kind) {
    case LUMX_AXIS_INDEX: lumx_sbuf_puts(&tmp, "index"); break;
    case LUMX_AXIS_KLEMS:
        if (a->klems)
            lumx_sbuf_printf(&tmp, "klems basis=%s", lumx_axis_klems_name(a->klems));
        else
            lumx_sbuf_printf(&tmp, "klems basis=%llu", (unsigned long long)a->nbins);
        if (a->has_frame)
            for (int k = 0; k < 6; k++) {
                lumx_sbuf_puts(&tmp, k == 0 ? " normal=" : k == 3 ? " up=" : ",");
                lumx_sbuf_putnum(&tmp, k < 3 ? a->normal[k] : a->up[k - 3]);
            }
        break;
    case LUMX_AXIS_SKY:
        lumx_sbuf_printf(&tmp, "sky mf=%d ground=%s", a->mf, lumx_axis_ground_name(a->ground));
        break;
    case LUMX_AXIS_SENSOR:
        lumx_sbuf_puts(&tmp, "sensor");
        if (a->points)
            lumx_sbuf_printf(&tmp, " n=%llu", (unsigned long long)a->npoints);
        break;
    case LUMX_AXIS_PIXEL:
        lumx_sbuf_printf(&tmp, "pixel width=%u height=%u", a->width, a->height);
        break;
    case LUMX_AXIS_SUN:
        lumx_sbuf_printf(&tmp, "sun n=%llu", (unsigned long long)a->nbins);
        if (a->mf)
            lumx_sbuf_printf(&tmp, " mf=%d", a->mf);
        break;
    case LUMX_AXIS_TIME:
        lumx_sbuf_printf(&tmp, "time n=%llu", (unsigned long long)a->nfull);
        /* without a positive step there is no regular series to write (a
         * header that lumx_header_check refuses; formatting stays parseable) */
        if (!a->times && a->step > 0) {
            lumx_time_format(a->start, a->year, t0, sizeof t0);
            lumx_sbuf_printf(&tmp, " start=%s step=", t0);
            lumx_sbuf_putnum(&tmp, a->step);
        }
        if (a->year)
            lumx_sbuf_printf(&tmp, " year=%d", a->year);
        if (a->has_site) {
            const char *k[] = {" tz=", " lat=", " lon=", " elev="};
            const double v[] = {a->tz, a->lat, a->lon, a->elev};
            for (int i = 0; i < 4; i++) {
                lumx_sbuf_puts(&tmp, k[i]);
                lumx_sbuf_putnum(&tmp, v[i]);
            }
        }
        break;
    }
    char *v = lumx_sbuf_take(&tmp, NULL);
    if (!v) {
        b->err = LUMX_ENOMEM;
        return;
    }
    put_kv(b, name, v);
    free(v);
    char key[64];
    if (a->kind == LUMX_AXIS_SENSOR && a->points) {
        snprintf(key, sizeof key, "%s.points", name);
        put_nums(b, key, a->points, a->npoints * 6);
    }
    if (a->kind == LUMX_AXIS_SUN && a->points) {
        snprintf(key, sizeof key, "%s.suns", name);
        put_nums(b, key, a->points, a->npoints * 3);
    }
    if (a->kind == LUMX_AXIS_PIXEL && a->view) {
        snprintf(key, sizeof key, "%s.view", name);
        put_kv(b, key, a->view);
    }
    if (a->kind == LUMX_AXIS_TIME && a->times) {
        snprintf(key, sizeof key, "%s.times", name);
        put_nums(b, key, a->times, a->nfull);
    }
    if (a->kind == LUMX_AXIS_TIME && a->sel) {
        lumx_sbuf_printf(b, "%s.select=", name);
        put_ranges(b, a->sel, a->nsel);
        lumx_sbuf_putc(b, '\n');
    }
}

int lumx_header_meta_format(const lumx_header *h, char **text, size_t *len)
{
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    format_axis(&b, "rows", &h->rows);
    format_axis(&b, "cols", &h->cols);
    put_kv(&b, "units", lumx_units_name(h->units));
    put_kv(&b, "components", lumx_comps_name(h->comps));
    if (h->comps == LUMX_COMPS_SPECTRAL) {
        lumx_sbuf_puts(&b, "wavelengths=");
        for (int k = 0; k < 4; k++) {
            lumx_sbuf_putnum(&b, h->wavelengths[k]);
            lumx_sbuf_putc(&b, k < 3 ? ' ' : '\n');
        }
    }
    for (size_t i = 0; i < h->meta.n; i++) {
        /* what a reader accepts (lumx_header_meta_parse): refuse to write
         * a file that could not be read back */
        const char *k = h->meta.v[i].key;
        int ok = *k != 0;
        for (const char *q = k; *q && ok; q++)
            ok = isalnum((unsigned char)*q) || *q == '.' || *q == '_' || *q == '-';
        if (!ok) {
            free(lumx_sbuf_take(&b, NULL));
            return lumx_fail(LUMX_EARG, "metadata key \"%s\": letters, digits, '.', '_' and "
                                        "'-' only",
                             k);
        }
        put_kv(&b, k, h->meta.v[i].val);
    }
    *text = lumx_sbuf_take(&b, len);
    return *text ? 0 : LUMX_ENOMEM;
}

/* Split "a=b" tokens of an axis descriptor.  Returns the value of `key` in
 * the descriptor (copied into val), 1 if found, 0 if not. */
static int desc_get(const char *desc, const char *key, char *val, size_t size)
{
    size_t kl = strlen(key);
    const char *p = desc;
    while (*p) {
        while (*p == ' ')
            p++;
        const char *tok = p;
        while (*p && *p != ' ')
            p++;
        if ((size_t)(p - tok) > kl && !strncmp(tok, key, kl) && tok[kl] == '=') {
            size_t n = (size_t)(p - tok) - kl - 1;
            if (n >= size)
                n = size - 1;
            memcpy(val, tok + kl + 1, n);
            val[n] = 0;
            return 1;
        }
    }
    return 0;
}

static int parse_vec3(const char *s, double v[3])
{
    char *e;
    for (int i = 0; i < 3; i++) {
        v[i] = strtod(s, &e);
        if (e == s)
            return -1;
        s = e;
        if (i < 2) {
            if (*s != ',')
                return -1;
            s++;
        }
    }
    return *s ? -1 : 0;
}

static int parse_doubles(const char *s, double **out, uint64_t *n, uint64_t limit)
{
    uint64_t cap = 0, k = 0;
    double *v = NULL;
    const char *end = s + strlen(s);
    for (;;) {
        double x;
        int r = lumx_scan_double(&s, end, &x);
        if (r == 0)
            break;
        if (r < 0 || !isfinite(x)) {
            free(v);
            return -1;
        }
        if (k == limit) {
            free(v);
            return -1;
        }
        if (k == cap) {
            cap = cap ? cap * 2 : 64;
            double *nv = lumx_realloc(v, cap * sizeof *v);
            if (!nv) {
                free(v);
                return LUMX_ENOMEM;
            }
            v = nv;
        }
        v[k++] = x;
    }
    *out = v;
    *n = k;
    return 0;
}

/* rows.points / cols.points (6 numbers a sensor) and rows.suns / cols.suns
 * (3 a sun, as many as the axis's n=) into the axis. */
static int parse_point_list(lumx_axis *ax, const char *key, const char *val, int line)
{
    int sun = !strcmp(key + 4, ".suns");
    unsigned per = sun ? 3 : 6;
    double *d;
    uint64_t nd;
    int rc = parse_doubles(val, &d, &nd, LUMX_MAX_DIM);
    if (rc == LUMX_ENOMEM)
        return rc;
    if (rc < 0)
        return lumx_fail(LUMX_EFORMAT, "metadata line %d: bad number in %s", line, key);
    if (ax->kind != (sun ? LUMX_AXIS_SUN : LUMX_AXIS_SENSOR) || nd % per ||
        (sun && nd != 3 * ax->nbins)) {
        free(d);
        return lumx_fail(LUMX_EFORMAT, "metadata line %d: %s needs a %s axis and %u numbers a %s",
                         line, key, sun ? "sun" : "sensor", per, sun ? "sun" : "point");
    }
    free(ax->points);
    ax->points = d;
    ax->npoints = nd / per;
    return 0;
}

static int axis_fail(const char *name, const char *desc, const char *why)
{
    return lumx_fail(LUMX_EFORMAT, "metadata: %s=\"%s\": %s", name, desc, why);
}

static int parse_axis(lumx_axis *a, const char *name, const char *desc)
{
    char v[128];
    lumx_axis_free(a);
    size_t kl = strcspn(desc, " ");
    if (kl == 5 && !strncmp(desc, "index", 5)) {
        a->kind = LUMX_AXIS_INDEX;
    } else if (kl == 5 && !strncmp(desc, "klems", 5)) {
        a->kind = LUMX_AXIS_KLEMS;
        if (!desc_get(desc, "basis", v, sizeof v))
            return axis_fail(name, desc, "klems without basis=");
        if (!strcmp(v, "full"))
            a->klems = LUMX_KLEMS_FULL;
        else if (!strcmp(v, "half"))
            a->klems = LUMX_KLEMS_HALF;
        else if (!strcmp(v, "quarter"))
            a->klems = LUMX_KLEMS_QUARTER;
        else if (lumx_parse_u64(v, &a->nbins) < 0 || a->nbins == 0)
            return axis_fail(name, desc, "basis is not full, half, quarter or a count");
        char n[128], u[128];
        int hn = desc_get(desc, "normal", n, sizeof n), hu = desc_get(desc, "up", u, sizeof u);
        if (hn != hu)
            return axis_fail(name, desc, "normal= and up= go together");
        if (hn) {
            if (parse_vec3(n, a->normal) < 0 || parse_vec3(u, a->up) < 0)
                return axis_fail(name, desc, "normal/up are not x,y,z");
            a->has_frame = 1;
        }
    } else if (kl == 3 && !strncmp(desc, "sky", 3)) {
        a->kind = LUMX_AXIS_SKY;
        if (!desc_get(desc, "mf", v, sizeof v) || lumx_parse_int(v, &a->mf) < 0 || a->mf < 1 ||
            a->mf > 100)
            return axis_fail(name, desc, "sky needs mf=1..100");
        if (!desc_get(desc, "ground", v, sizeof v) || !strcmp(v, "first"))
            a->ground = LUMX_GROUND_FIRST;
        else if (!strcmp(v, "none"))
            a->ground = LUMX_GROUND_NONE;
        else if (!strcmp(v, "last"))
            a->ground = LUMX_GROUND_LAST;
        else
            return axis_fail(name, desc, "ground= is first, last or none");
    } else if (kl == 6 && !strncmp(desc, "sensor", 6)) {
        a->kind = LUMX_AXIS_SENSOR;
    } else if (kl == 3 && !strncmp(desc, "sun", 3)) {
        a->kind = LUMX_AXIS_SUN;
        if (!desc_get(desc, "n", v, sizeof v) || lumx_parse_u64(v, &a->nbins) < 0 ||
            a->nbins > LUMX_MAX_DIM)
            return axis_fail(name, desc, "sun needs n=");
        if (desc_get(desc, "mf", v, sizeof v) &&
            (lumx_parse_int(v, &a->mf) < 0 || a->mf < 1 || a->mf > 100))
            return axis_fail(name, desc, "sun mf= is 1..100");
    } else if (kl == 5 && !strncmp(desc, "pixel", 5)) {
        a->kind = LUMX_AXIS_PIXEL;
        char w[32], hh[32];
        uint64_t wv, hv;
        if (!desc_get(desc, "width", w, sizeof w) || !desc_get(desc, "height", hh, sizeof hh) ||
            lumx_parse_u64(w, &wv) < 0 || lumx_parse_u64(hh, &hv) < 0 || !wv || !hv ||
            wv > 1u << 20 || hv > 1u << 20)
            return axis_fail(name, desc, "pixel needs width= and height= (1..2^20)");
        a->width = (uint32_t)wv;
        a->height = (uint32_t)hv;
    } else if (kl == 4 && !strncmp(desc, "time", 4)) {
        a->kind = LUMX_AXIS_TIME;
        if (!desc_get(desc, "n", v, sizeof v) || lumx_parse_u64(v, &a->nfull) < 0 ||
            a->nfull > LUMX_MAX_DIM)
            return axis_fail(name, desc, "time needs n=");
        if (desc_get(desc, "year", v, sizeof v) &&
            (lumx_parse_int(v, &a->year) < 0 || a->year < 0 || a->year > 9999))
            return axis_fail(name, desc, "bad year=");
        if (desc_get(desc, "start", v, sizeof v)) {
            if (lumx_time_parse(v, a->year, &a->start) < 0)
                return axis_fail(name, desc, "bad start=");
            char st[64];
            if (!desc_get(desc, "step", st, sizeof st) || lumx_parse_double(st, &a->step) < 0 ||
                !(a->step > 0))
                return axis_fail(name, desc, "start= needs a positive step= (minutes)");
        }
        if (desc_get(desc, "tz", v, sizeof v)) {
            char la[64], lo[64], el[64];
            if (lumx_parse_double(v, &a->tz) < 0 || !desc_get(desc, "lat", la, sizeof la) ||
                !desc_get(desc, "lon", lo, sizeof lo) || lumx_parse_double(la, &a->lat) < 0 ||
                lumx_parse_double(lo, &a->lon) < 0)
                return axis_fail(name, desc, "tz= needs lat= and lon=");
            if (desc_get(desc, "elev", el, sizeof el) && lumx_parse_double(el, &a->elev) < 0)
                return axis_fail(name, desc, "bad elev=");
            a->has_site = 1;
        }
    } else {
        return axis_fail(name, desc, "unknown axis kind");
    }
    return 0;
}

/* Unescape in place. */
static int unescape(char *s)
{
    char *d = s;
    for (; *s; s++) {
        if (*s != '\\') {
            *d++ = *s;
            continue;
        }
        s++;
        if (*s == '\\')
            *d++ = '\\';
        else if (*s == 'n')
            *d++ = '\n';
        else
            return -1;
    }
    *d = 0;
    return 0;
}

int lumx_header_meta_parse(lumx_header *h, const char *text, size_t len)
{
    const char *p = text, *end = text + len;
    int line = 0, rc = 0;
    char *buf = NULL;
    /* Memory the entries take: text plus a list entry and two allocations
     * each (64 bytes).  16 MiB of "a=" lines (formats/lmx.md §2) would
     * otherwise take some 30 times their size: at most 32 MiB. */
    uint64_t cost = 0;
    while (p < end) {
        line++;
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        if (!nl) {
            rc = lumx_fail(LUMX_EFORMAT, "metadata line %d does not end in a newline", line);
            break;
        }
        size_t n = (size_t)(nl - p);
        cost += n + 64;
        if (cost > (UINT64_C(32) << 20)) {
            rc = lumx_fail(LUMX_ELIMIT, "metadata: %d lines take too much memory to keep "
                                        "(at most 32 MiB)",
                           line);
            break;
        }
        if (memchr(p, 0, n)) {
            rc = lumx_fail(LUMX_EFORMAT, "metadata line %d contains a NUL byte", line);
            break;
        }
        free(buf);
        buf = lumx_strndup(p, n);
        p = nl + 1;
        if (!buf) {
            rc = LUMX_ENOMEM;
            break;
        }
        char *eq = strchr(buf, '=');
        if (!eq || eq == buf) {
            rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: expected key=value", line);
            break;
        }
        *eq = 0;
        char *key = buf, *val = eq + 1;
        for (char *k = key; *k; k++)
            if (!(isalnum((unsigned char)*k) || *k == '.' || *k == '_' || *k == '-')) {
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: bad character in key", line);
                goto out;
            }
        if (unescape(val) < 0) {
            rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: bad escape", line);
            break;
        }
        lumx_axis *ax = !strncmp(key, "rows", 4) && (key[4] == 0 || key[4] == '.') ? &h->rows
                        : !strncmp(key, "cols", 4) && (key[4] == 0 || key[4] == '.') ? &h->cols
                                                                                     : NULL;
        if (ax && key[4] == 0) {
            rc = parse_axis(ax, key, val);
        } else if (ax && (!strcmp(key + 4, ".points") || !strcmp(key + 4, ".suns"))) {
            rc = parse_point_list(ax, key, val, line);
        } else if (ax && !strcmp(key + 4, ".view")) {
            if (ax->kind != LUMX_AXIS_PIXEL)
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: %s needs a pixel axis", line, key);
            else {
                free(ax->view);
                ax->view = lumx_strdup(val);
                rc = ax->view ? 0 : LUMX_ENOMEM;
            }
        } else if (ax && !strcmp(key + 4, ".times")) {
            double *t;
            uint64_t nt;
            rc = parse_doubles(val, &t, &nt, LUMX_MAX_DIM);
            if (rc == 0 && (ax->kind != LUMX_AXIS_TIME || nt != ax->nfull)) {
                free(t);
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: %s needs a time axis of n=%llu",
                               line, key, (unsigned long long)ax->nfull);
            } else if (rc == 0) {
                free(ax->times);
                ax->times = t;
            } else if (rc != LUMX_ENOMEM) {
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: bad number in %s", line, key);
            }
        } else if (ax && !strcmp(key + 4, ".select")) {
            lumx_range *r = NULL;
            size_t nr = 0;
            /* an empty list: no selection, the whole series */
            rc = *val ? lumx_ranges_parse(val, &r, &nr) : 0;
            if (rc == 0 && ax->kind != LUMX_AXIS_TIME) {
                free(r);
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: %s needs a time axis", line, key);
            } else if (rc == 0) {
                free(ax->sel);
                ax->sel = r;
                ax->nsel = nr;
            } else if (rc != LUMX_ENOMEM) {
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: bad range list in %s", line, key);
            }
        } else if (!strcmp(key, "units")) {
            rc = lumx_units_parse(val, &h->units);
        } else if (!strcmp(key, "components")) {
            rc = lumx_comps_parse(val, &h->comps);
        } else if (!strcmp(key, "wavelengths")) {
            if (sscanf(val, "%lf %lf %lf %lf", &h->wavelengths[0], &h->wavelengths[1],
                       &h->wavelengths[2], &h->wavelengths[3]) != 4)
                rc = lumx_fail(LUMX_EFORMAT, "metadata line %d: wavelengths needs 4 numbers", line);
        } else {
            rc = lumx_meta_add(&h->meta, key, val);
        }
        if (rc < 0)
            break;
    }
out:
    free(buf);
    if (rc < 0 && rc != LUMX_ENOMEM && !strstr(lumx_errmsg(), "metadata"))
        lumx_fail_prefix(rc, "metadata line %d", line);
    return rc;
}
