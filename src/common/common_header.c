/* SPDX-License-Identifier: MIT */
/* Header, axis descriptors and metadata; their text form is the LMX metadata
 * block (formats/lmx.md §4). */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lumx_internal.h"

const char *lumx_dtype_name(lumx_dtype t) { return t == LUMX_F64 ? "float64" : "float32"; }

static const char *const unit_names[] = {"unknown",     "radiance",  "irradiance",
                                         "illuminance", "luminance", "coefficient"};
static const char *const comp_names[] = {"unknown", "rgb", "y", "xyz", "spectral"};

const char *lumx_units_name(lumx_units u)
{
    return (unsigned)u < sizeof unit_names / sizeof *unit_names ? unit_names[u] : "unknown";
}

const char *lumx_comps_name(lumx_comps c)
{
    return (unsigned)c < sizeof comp_names / sizeof *comp_names ? comp_names[c] : "unknown";
}

int lumx_units_parse(const char *s, lumx_units *out)
{
    for (unsigned i = 0; i < sizeof unit_names / sizeof *unit_names; i++)
        if (!strcmp(s, unit_names[i])) {
            *out = (lumx_units)i;
            return 0;
        }
    if (!strcmp(s, "lux")) {
        *out = LUMX_UNITS_ILLUMINANCE;
        return 0;
    }
    if (!strcmp(s, "cd/m2") || !strcmp(s, "nits")) {
        *out = LUMX_UNITS_LUMINANCE;
        return 0;
    }
    return lumx_fail(LUMX_EARG, "unknown units \"%s\" (radiance, irradiance, illuminance, "
                                "luminance, coefficient)", s);
}

int lumx_comps_parse(const char *s, lumx_comps *out)
{
    for (unsigned i = 0; i < sizeof comp_names / sizeof *comp_names; i++)
        if (!strcmp(s, comp_names[i])) {
            *out = (lumx_comps)i;
            return 0;
        }
    return lumx_fail(LUMX_EARG, "unknown components \"%s\" (rgb, y, xyz, spectral)", s);
}

/* ---- metadata list ------------------------------------------------------------ */

void lumx_meta_free(lumx_meta *m)
{
    for (size_t i = 0; i < m->n; i++) {
        free(m->v[i].key);
        free(m->v[i].val);
    }
    free(m->v);
    memset(m, 0, sizeof *m);
}

void lumx_meta_keep_history(lumx_meta *m)
{
    size_t k = 0;
    for (size_t i = 0; i < m->n; i++) {
        if (!strcmp(m->v[i].key, LUMX_KEY_HISTORY)) {
            m->v[k++] = m->v[i];
        } else {
            free(m->v[i].key);
            free(m->v[i].val);
        }
    }
    m->n = k;
}

int lumx_meta_add(lumx_meta *m, const char *key, const char *val)
{
    if (m->n == m->cap) {
        size_t cap = m->cap ? m->cap * 2 : 16;
        lumx_kv *v = lumx_realloc(m->v, cap * sizeof *v);
        if (!v)
            return LUMX_ENOMEM;
        m->v = v;
        m->cap = cap;
    }
    char *k = lumx_strdup(key), *x = lumx_strdup(val);
    if (!k || !x) {
        free(k);
        free(x);
        return LUMX_ENOMEM;
    }
    m->v[m->n].key = k;
    m->v[m->n].val = x;
    m->n++;
    return 0;
}

int lumx_meta_set(lumx_meta *m, const char *key, const char *val)
{
    for (size_t i = 0; i < m->n; i++)
        if (!strcmp(m->v[i].key, key)) {
            char *x = lumx_strdup(val);
            if (!x)
                return LUMX_ENOMEM;
            free(m->v[i].val);
            m->v[i].val = x;
            return 0;
        }
    return lumx_meta_add(m, key, val);
}

const char *lumx_meta_get(const lumx_meta *m, const char *key)
{
    for (size_t i = 0; i < m->n; i++)
        if (!strcmp(m->v[i].key, key))
            return m->v[i].val;
    return NULL;
}

void lumx_meta_del(lumx_meta *m, const char *key)
{
    size_t j = 0;
    for (size_t i = 0; i < m->n; i++) {
        if (!strcmp(m->v[i].key, key)) {
            free(m->v[i].key);
            free(m->v[i].val);
        } else {
            m->v[j++] = m->v[i];
        }
    }
    m->n = j;
}

int lumx_meta_copy(lumx_meta *dst, const lumx_meta *src)
{
    memset(dst, 0, sizeof *dst);
    for (size_t i = 0; i < src->n; i++)
        if (lumx_meta_add(dst, src->v[i].key, src->v[i].val) < 0) {
            lumx_meta_free(dst);
            return LUMX_ENOMEM;
        }
    return 0;
}

/* ---- axes --------------------------------------------------------------------- */

void lumx_axis_init(lumx_axis *a)
{
    memset(a, 0, sizeof *a);
    a->kind = LUMX_AXIS_INDEX;
}

void lumx_axis_free(lumx_axis *a)
{
    free(a->points);
    free(a->view);
    free(a->times);
    free(a->sel);
    lumx_axis_init(a);
}

int lumx_axis_copy(lumx_axis *dst, const lumx_axis *src)
{
    *dst = *src;
    dst->points = NULL;
    dst->view = NULL;
    dst->times = NULL;
    dst->sel = NULL;
    if (src->points) {
        size_t per = src->kind == LUMX_AXIS_SUN ? 3 : 6;
        dst->points = lumx_malloc_array(src->npoints * per, sizeof(double));
        if (!dst->points)
            goto oom;
        memcpy(dst->points, src->points, src->npoints * per * sizeof(double));
    }
    if (src->view && !(dst->view = lumx_strdup(src->view)))
        goto oom;
    if (src->times) {
        dst->times = lumx_malloc_array(src->nfull, sizeof(double));
        if (!dst->times)
            goto oom;
        memcpy(dst->times, src->times, src->nfull * sizeof(double));
    }
    if (src->sel) {
        dst->sel = lumx_malloc_array(src->nsel, sizeof(lumx_range));
        if (!dst->sel)
            goto oom;
        memcpy(dst->sel, src->sel, src->nsel * sizeof(lumx_range));
    }
    return 0;
oom:
    lumx_axis_free(dst);
    return LUMX_ENOMEM;
}

static uint64_t sky_count(int mf, lumx_ground g)
{
    return 144u * (uint64_t)mf * (uint64_t)mf + 1 + (g != LUMX_GROUND_NONE);
}

uint64_t lumx_axis_count(const lumx_axis *a)
{
    switch (a->kind) {
    case LUMX_AXIS_KLEMS: return a->klems ? (uint64_t)a->klems : a->nbins;
    case LUMX_AXIS_SKY: return a->mf > 0 ? sky_count(a->mf, a->ground) : LUMX_UNKNOWN;
    case LUMX_AXIS_SENSOR: return a->points ? a->npoints : LUMX_UNKNOWN;
    case LUMX_AXIS_PIXEL: return (uint64_t)a->width * a->height;
    case LUMX_AXIS_SUN: return a->nbins;
    case LUMX_AXIS_TIME:
        if (a->sel) {
            uint64_t n = 0;
            for (size_t i = 0; i < a->nsel; i++)
                n += a->sel[i].count;
            return n;
        }
        return a->nfull;
    default: return LUMX_UNKNOWN;
    }
}

int lumx_axis_check(const lumx_axis *a, uint64_t n, const char *what)
{
    if (a->kind == LUMX_AXIS_SKY && (a->mf < 1 || a->mf > 100))
        return lumx_fail(LUMX_EFORMAT, "%s: sky axis with mf=%d (expected 1..100)", what, a->mf);
    if (a->kind == LUMX_AXIS_TIME && a->sel) {
        uint64_t last = 0;
        for (size_t i = 0; i < a->nsel; i++) {
            /* first + count can wrap (a range "0-18446744073709551615" has
             * count 0): compare without adding */
            if (a->sel[i].count == 0 || (i && a->sel[i].first < last) ||
                a->sel[i].first > a->nfull || a->sel[i].count > a->nfull - a->sel[i].first)
                return lumx_fail(LUMX_EFORMAT,
                                 "%s: time selection is not increasing within %llu steps",
                                 what, (unsigned long long)a->nfull);
            last = a->sel[i].first + a->sel[i].count;
        }
    }
    if (a->kind == LUMX_AXIS_TIME && !a->times && !(a->step > 0))
        return lumx_fail(LUMX_EFORMAT, "%s: time axis without a positive step", what);
    if (a->kind == LUMX_AXIS_SUN && (!a->points || a->npoints != a->nbins))
        return lumx_fail(LUMX_EFORMAT, "%s: sun axis of n=%llu without as many directions", what,
                         (unsigned long long)a->nbins);
    uint64_t c = lumx_axis_count(a);
    if (c != LUMX_UNKNOWN && n != LUMX_UNKNOWN && c != n) {
        char d[256];
        return lumx_fail(LUMX_EDIM, "%s: axis \"%s\" describes %llu entries, the dimension is %llu",
                         what, lumx_axis_describe(a, d, sizeof d), (unsigned long long)c,
                         (unsigned long long)n);
    }
    return 0;
}

static int vec_close(const double a[3], const double b[3])
{
    double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if (la == 0 || lb == 0)
        return la == lb;
    double dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
    return dot > 1 - 1e-9;
}

static const char *ground_name(lumx_ground g)
{
    return g == LUMX_GROUND_FIRST ? "first" : g == LUMX_GROUND_LAST ? "last" : "none";
}

static const char *klems_name(lumx_klems k)
{
    return k == LUMX_KLEMS_FULL      ? "full"
           : k == LUMX_KLEMS_HALF    ? "half"
           : k == LUMX_KLEMS_QUARTER ? "quarter"
                                     : "custom";
}

char *lumx_axis_describe(const lumx_axis *a, char *buf, size_t size)
{
    char t0[40];
    switch (a->kind) {
    case LUMX_AXIS_KLEMS:
        if (a->has_frame)
            snprintf(buf, size, "klems %s (%llu bins) normal=%g,%g,%g up=%g,%g,%g",
                     klems_name(a->klems), (unsigned long long)lumx_axis_count(a), a->normal[0],
                     a->normal[1], a->normal[2], a->up[0], a->up[1], a->up[2]);
        else
            snprintf(buf, size, "klems %s (%llu bins)", klems_name(a->klems),
                     (unsigned long long)lumx_axis_count(a));
        break;
    case LUMX_AXIS_SKY:
        snprintf(buf, size, "sky %s mf=%d (%llu patches, ground %s)",
                 a->mf == 1 ? "tregenza" : "reinhart", a->mf,
                 (unsigned long long)lumx_axis_count(a), ground_name(a->ground));
        break;
    case LUMX_AXIS_SENSOR:
        if (a->points)
            snprintf(buf, size, "sensor (%llu points)", (unsigned long long)a->npoints);
        else
            snprintf(buf, size, "sensor");
        break;
    case LUMX_AXIS_SUN:
        if (a->mf)
            snprintf(buf, size, "sun (%llu of the mf=%d patch centres)",
                     (unsigned long long)a->nbins, a->mf);
        else
            snprintf(buf, size, "sun (%llu positions)", (unsigned long long)a->nbins);
        break;
    case LUMX_AXIS_PIXEL:
        snprintf(buf, size, "pixel %ux%u%s%s", a->width, a->height, a->view ? " view " : "",
                 a->view ? a->view : "");
        break;
    case LUMX_AXIS_TIME:
        {
            /* the first step present (after a selection) */
            double first = lumx_axis_count(a) ? lumx_axis_time(a, 0) : a->start;
            lumx_time_format(isnan(first) ? 0 : first, a->year, t0, sizeof t0);
        }
        if (a->times)
            snprintf(buf, size, "time %llu of %llu listed steps from %s",
                     (unsigned long long)lumx_axis_count(a), (unsigned long long)a->nfull, t0);
        else
            snprintf(buf, size, "time %llu of %llu steps from %s every %g min",
                     (unsigned long long)lumx_axis_count(a), (unsigned long long)a->nfull, t0,
                     a->step);
        if (a->has_site) {
            size_t l = strlen(buf);
            snprintf(buf + l, size - l, " (tz %+g h, lat %g, lon %g)", a->tz, a->lat, a->lon);
        }
        break;
    default: snprintf(buf, size, "index"); break;
    }
    return buf;
}

int lumx_axis_chain(const lumx_axis *a, uint64_t na, const lumx_axis *b, uint64_t nb)
{
    char da[300], db[300];
    if (na != nb)
        return lumx_fail(LUMX_EDIM, "%llu columns do not chain with %llu rows",
                         (unsigned long long)na, (unsigned long long)nb);
    if (a->kind == LUMX_AXIS_INDEX || b->kind == LUMX_AXIS_INDEX)
        return 0;
    int ok = a->kind == b->kind;
    if (ok && a->kind == LUMX_AXIS_KLEMS) {
        ok = lumx_axis_count(a) == lumx_axis_count(b) && a->klems == b->klems;
        if (ok && a->has_frame && b->has_frame)
            ok = vec_close(a->normal, b->normal) && vec_close(a->up, b->up);
    } else if (ok && a->kind == LUMX_AXIS_SKY) {
        ok = a->mf == b->mf && a->ground == b->ground;
    } else if (ok && a->kind == LUMX_AXIS_PIXEL) {
        ok = a->width == b->width && a->height == b->height;
    } else if (ok && a->kind == LUMX_AXIS_SUN) {
        /* coefficients of one set of suns apply only to those suns */
        ok = a->mf == b->mf && a->points && b->points && a->npoints == b->npoints;
        for (uint64_t i = 0; ok && i < a->npoints; i++)
            ok = vec_close(a->points + 3 * i, b->points + 3 * i);
    }
    if (ok)
        return 0;
    return lumx_fail(LUMX_EDIM, "bases do not chain: columns are %s, rows are %s",
                     lumx_axis_describe(a, da, sizeof da), lumx_axis_describe(b, db, sizeof db));
}

uint64_t lumx_axis_full_index(const lumx_axis *a, uint64_t i)
{
    if (a->kind != LUMX_AXIS_TIME || !a->sel)
        return i;
    for (size_t k = 0; k < a->nsel; k++) {
        if (i < a->sel[k].count)
            return a->sel[k].first + i;
        i -= a->sel[k].count;
    }
    return LUMX_UNKNOWN;
}

double lumx_axis_time(const lumx_axis *a, uint64_t i)
{
    if (a->kind != LUMX_AXIS_TIME)
        return NAN;
    uint64_t k = lumx_axis_full_index(a, i);
    if (k == LUMX_UNKNOWN || k >= a->nfull)
        return NAN;
    return a->times ? a->times[k] : a->start + (double)k * a->step;
}

/* ---- header ------------------------------------------------------------------- */

void lumx_header_init(lumx_header *h)
{
    memset(h, 0, sizeof *h);
    h->dtype = LUMX_F32;
    h->ncomp = 3;
    lumx_axis_init(&h->rows);
    lumx_axis_init(&h->cols);
    h->wavelengths[0] = 780;
    h->wavelengths[1] = 588;
    h->wavelengths[2] = 480;
    h->wavelengths[3] = 380;
}

void lumx_header_free(lumx_header *h)
{
    if (!h)
        return;
    lumx_axis_free(&h->rows);
    lumx_axis_free(&h->cols);
    lumx_meta_free(&h->meta);
    lumx_header_init(h);
}

int lumx_header_copy(lumx_header *dst, const lumx_header *src)
{
    *dst = *src;
    lumx_axis_init(&dst->rows);
    lumx_axis_init(&dst->cols);
    memset(&dst->meta, 0, sizeof dst->meta);
    if (lumx_axis_copy(&dst->rows, &src->rows) < 0 || lumx_axis_copy(&dst->cols, &src->cols) < 0 ||
        lumx_meta_copy(&dst->meta, &src->meta) < 0) {
        lumx_header_free(dst);
        return LUMX_ENOMEM;
    }
    return 0;
}

int lumx_header_check(const lumx_header *h)
{
    if (h->dtype != LUMX_F32 && h->dtype != LUMX_F64)
        return lumx_fail(LUMX_EFORMAT, "unknown element type %d", (int)h->dtype);
    if (h->ncomp < 1 || h->ncomp > LUMX_MAX_NCOMP)
        return lumx_fail(LUMX_ELIMIT, "%u components (expected 1..%u)", h->ncomp,
                         LUMX_MAX_NCOMP);
    if ((h->nrows != LUMX_UNKNOWN && h->nrows > LUMX_MAX_DIM) || h->ncols > LUMX_MAX_DIM ||
        h->ncols == 0)
        return lumx_fail(LUMX_ELIMIT, "dimensions %llu x %llu outside 1..2^40",
                         (unsigned long long)h->nrows, (unsigned long long)h->ncols);
    uint64_t t;
    if (h->nrows != LUMX_UNKNOWN && (lumx_mul_ok(h->nrows, h->ncols, &t) < 0 ||
                                     lumx_mul_ok(t, h->ncomp * 8u, &t) < 0))
        return LUMX_ELIMIT;
    if (h->tile_rows == 0 || h->tile_cols == 0)
        return lumx_fail(LUMX_EFORMAT, "tile grid %u x %u", h->tile_rows, h->tile_cols);
    if ((uint64_t)h->tile_rows * h->tile_cols * h->ncomp * lumx_dtype_size(h->dtype) >
        (UINT64_C(256) << 20))
        return lumx_fail(LUMX_ELIMIT, "tiles of %u x %u x %u exceed 256 MiB", h->tile_rows,
                         h->tile_cols, h->ncomp);
    LUMX_TRY(lumx_axis_check(&h->rows, h->nrows, "rows"));
    LUMX_TRY(lumx_axis_check(&h->cols, h->ncols, "columns"));
    return 0;
}

int lumx_header_add_history(lumx_header *h, const char *cmdline)
{
    return lumx_meta_add(&h->meta, LUMX_KEY_HISTORY, cmdline);
}

uint64_t lumx_header_tile_nrow(const lumx_header *h)
{
    return (h->nrows + h->tile_rows - 1) / h->tile_rows;
}

uint64_t lumx_header_tile_ncol(const lumx_header *h)
{
    return (h->ncols + h->tile_cols - 1) / h->tile_cols;
}

void lumx_header_default_tiles(lumx_header *h, size_t target_bytes)
{
    if (!target_bytes)
        target_bytes = 1u << 20;
    uint64_t elem = (uint64_t)h->ncomp * lumx_dtype_size(h->dtype);
    uint64_t tc = LUMX_MIN(h->ncols, 1024);
    if (tc == 0)
        tc = 1;
    uint64_t tr = target_bytes / (tc * elem);
    if (tr < 1)
        tr = 1;
    if (tr > 16)
        tr &= ~(uint64_t)15;
    /* keep a whole row of tiles (what row-major writers buffer) under 16 MiB */
    uint64_t rowcap = (UINT64_C(16) << 20) / (h->ncols * elem > 0 ? h->ncols * elem : 1);
    if (tr > rowcap)
        tr = rowcap ? rowcap : 1;
    if (h->nrows != LUMX_UNKNOWN && tr > h->nrows)
        tr = h->nrows ? h->nrows : 1;
    if (tr > 65536)
        tr = 65536;
    h->tile_rows = (uint32_t)tr;
    h->tile_cols = (uint32_t)tc;
}

/* ---- text form (formats/lmx.md §4) -------------------------------------------- */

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

static void format_axis(lumx_sbuf *b, const char *name, const lumx_axis *a)
{
    lumx_sbuf tmp;
    lumx_sbuf_init(&tmp);
    char t0[40];
    switch (a->kind) {
    case LUMX_AXIS_INDEX: lumx_sbuf_puts(&tmp, "index"); break;
    case LUMX_AXIS_KLEMS:
        if (a->klems)
            lumx_sbuf_printf(&tmp, "klems basis=%s", klems_name(a->klems));
        else
            lumx_sbuf_printf(&tmp, "klems basis=%llu", (unsigned long long)a->nbins);
        if (a->has_frame)
            lumx_sbuf_printf(&tmp, " normal=%.17g,%.17g,%.17g up=%.17g,%.17g,%.17g",
                             a->normal[0], a->normal[1], a->normal[2], a->up[0], a->up[1],
                             a->up[2]);
        break;
    case LUMX_AXIS_SKY:
        lumx_sbuf_printf(&tmp, "sky mf=%d ground=%s", a->mf, ground_name(a->ground));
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
            lumx_sbuf_printf(&tmp, " start=%s step=%.17g", t0, a->step);
        }
        if (a->year)
            lumx_sbuf_printf(&tmp, " year=%d", a->year);
        if (a->has_site)
            lumx_sbuf_printf(&tmp, " tz=%.17g lat=%.17g lon=%.17g elev=%.17g", a->tz, a->lat,
                             a->lon, a->elev);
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
        lumx_sbuf_printf(b, "%s=", key);
        for (uint64_t i = 0; i < a->npoints * 6; i++)
            lumx_sbuf_printf(b, i ? " %.17g" : "%.17g", a->points[i]);
        lumx_sbuf_putc(b, '\n');
    }
    if (a->kind == LUMX_AXIS_SUN && a->points) {
        lumx_sbuf_printf(b, "%s.suns=", name);
        for (uint64_t i = 0; i < a->npoints * 3; i++)
            lumx_sbuf_printf(b, i ? " %.17g" : "%.17g", a->points[i]);
        lumx_sbuf_putc(b, '\n');
    }
    if (a->kind == LUMX_AXIS_PIXEL && a->view) {
        snprintf(key, sizeof key, "%s.view", name);
        put_kv(b, key, a->view);
    }
    if (a->kind == LUMX_AXIS_TIME && a->times) {
        lumx_sbuf_printf(b, "%s.times=", name);
        for (uint64_t i = 0; i < a->nfull; i++)
            lumx_sbuf_printf(b, i ? " %.17g" : "%.17g", a->times[i]);
        lumx_sbuf_putc(b, '\n');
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
    if (h->comps == LUMX_COMPS_SPECTRAL)
        lumx_sbuf_printf(&b, "wavelengths=%.17g %.17g %.17g %.17g\n", h->wavelengths[0],
                         h->wavelengths[1], h->wavelengths[2], h->wavelengths[3]);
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
