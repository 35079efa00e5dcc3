/* SPDX-License-Identifier: MIT */
/* Header, axis descriptors and metadata.  Their text form, the LMX metadata
 * block of formats/lmx.md §4, is formats/fmt_lmx_meta.c. */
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

const char *lumx_axis_ground_name(lumx_ground g)
{
    return g == LUMX_GROUND_FIRST ? "first" : g == LUMX_GROUND_LAST ? "last" : "none";
}

const char *lumx_axis_klems_name(lumx_klems k)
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
                     lumx_axis_klems_name(a->klems), (unsigned long long)lumx_axis_count(a), a->normal[0],
                     a->normal[1], a->normal[2], a->up[0], a->up[1], a->up[2]);
        else
            snprintf(buf, size, "klems %s (%llu bins)", lumx_axis_klems_name(a->klems),
                     (unsigned long long)lumx_axis_count(a));
        break;
    case LUMX_AXIS_SKY:
        snprintf(buf, size, "sky %s mf=%d (%llu patches, ground %s)",
                 a->mf == 1 ? "tregenza" : "reinhart", a->mf,
                 (unsigned long long)lumx_axis_count(a), lumx_axis_ground_name(a->ground));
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

void lumx_header_fit_tiles(lumx_header *h, size_t mem)
{
    uint64_t row = h->ncols * h->ncomp * (uint64_t)lumx_dtype_size(h->dtype);
    if (!mem || !row || !h->tile_rows)
        return;
    uint64_t cap = mem / 4 / row;
    if (cap < 1)
        cap = 1;
    if (cap > 16)
        cap &= ~(uint64_t)15;
    if (h->tile_rows > cap)
        h->tile_rows = (uint32_t)cap;
}

void lumx_header_input_tiles(lumx_header *h, const lumx_opts *o)
{
    h->tile_rows = o ? o->tile_rows : 0;
    h->tile_cols = o ? o->tile_cols : 0;
    if (h->tile_rows && h->tile_cols)
        return;
    uint32_t tr = h->tile_rows, tc = h->tile_cols;
    lumx_header_default_tiles(h, 0);
    lumx_header_fit_tiles(h, o ? o->mem : 0);
    if (tr)
        h->tile_rows = tr;
    if (tc)
        h->tile_cols = tc > h->ncols ? (uint32_t)h->ncols : tc;
}
