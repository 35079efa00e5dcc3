/* SPDX-License-Identifier: MIT */
/*
 * Radiance scene files: the primitives and materials the matrix method needs,
 * with `!genbox` and `!xform` interpreted natively (their semantics follow
 * Radiance's genbox.c, xform.c and xf.c: vertex order, names, transform order,
 * mirroring and inversion, 12-digit output).  Nothing is ever executed.
 *
 * Objects flow from a reader (a file, or a generator) through a chain of
 * sinks (one per `xform` stage) to the scene, which validates them.  Errors
 * name the file and line of the object, or of the `!` line that generated it.
 */
#include <ctype.h>
#include <errno.h>
#include <fnmatch.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../src/common/lumx_internal.h"
#include "fmt_scene.h"
#include "lumx/lumx_bsdf.h"

#define MAXWORD 1024           /* longest word (Radiance truncates at 128) */
#define MAXSARGS 1024          /* string arguments per object */
#define MAXFARGS (3u << 20)    /* real arguments per object (a million vertices) */
#define MAXDEPTH 16            /* nesting of !xform files */
#define MAXSTAGES 16           /* stages of a | xform pipe */
#define MAXCMDARGS 512

static const char *const type_names[SC_NSURF] = {"polygon", "sphere", "bubble",   "cylinder",
                                                 "tube",    "cone",   "cup",      "ring",
                                                 "source"};
static const char *const mat_names[SM_NMAT] = {"plastic", "metal", "trans", "glass",
                                               "glow",    "light", "BSDF"};
#define SUPPORTED                                                                          \
    "supported: polygon ring sphere bubble cylinder tube cone cup source; plastic metal "  \
    "trans glass glow light BSDF alias; !genbox and !xform"

const char *lumx_sc_type_name(sc_type t) { return t < SC_NSURF ? type_names[t] : "?"; }

/* ---- objects in flight --------------------------------------------------------- */

typedef struct raw_obj {
    char *mod, *type, *name;
    char *ref; /* alias target */
    char **sargs;
    uint32_t nsargs;
    double *f;
    uint32_t nf;
    uint32_t file;
    uint64_t line;
    int32_t directive;
} raw_obj;

typedef struct sink sink;
struct sink {
    int (*put)(sink *k, const raw_obj *o);
};

typedef struct loader {
    sink base; /* the final sink: add to the scene */
    lumx_scene *sc;
    int depth;
    int32_t directive; /* in force in the file being read */
} loader;

static const char *fname(const lumx_scene *sc, uint32_t f)
{
    return f < sc->nfiles ? sc->files[f] : "?";
}

/* 12 significant digits, as genbox and xform print ("%18.12g"). */
static double r12(double x)
{
    char b[40];
    snprintf(b, sizeof b, "%.12g", x);
    return strtod(b, NULL);
}

/* Radiance's isflt(): [+-] digits [. digits] [e [+-] digits], or .digits */
static int parse_real(const char *s, double *out)
{
    const char *p = s;
    if (*p == '+' || *p == '-')
        p++;
    int nd = 0;
    while (isdigit((unsigned char)*p))
        p++, nd++;
    if (*p == '.') {
        p++;
        while (isdigit((unsigned char)*p))
            p++, nd++;
    }
    if (!nd)
        return -1;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!isdigit((unsigned char)*p))
            return -1;
        while (isdigit((unsigned char)*p))
            p++;
    }
    if (*p)
        return -1;
    errno = 0;
    double v = strtod(s, NULL);
    if (!isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static int parse_count(const char *s, uint64_t *out)
{
    const char *p = s;
    if (*p == '+')
        p++;
    if (!isdigit((unsigned char)*p))
        return -1;
    uint64_t v = 0;
    for (; isdigit((unsigned char)*p); p++) {
        if (v > UINT64_C(1) << 40)
            return -1;
        v = v * 10 + (uint64_t)(*p - '0');
    }
    if (*p)
        return -1;
    *out = v;
    return 0;
}

/* ---- the scene: validation and storage ------------------------------------------ */

static int grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return 0;
    size_t nc = *cap ? *cap * 2 : 16;
    while (nc < need)
        nc *= 2;
    void *q = lumx_realloc(*p, nc * elem);
    if (!q)
        return LUMX_ENOMEM;
    *p = q;
    *cap = nc;
    return 0;
}

/* Most recent definition wins, as in Radiance (modifier() searches backwards).
 * Defining a material drops older aliases of its name, so an alias that still
 * exists is always newer than any material of the same name. */
static int32_t find_mod(const lumx_scene *sc, const char *name, int *is_alias)
{
    for (size_t i = sc->nalias; i-- > 0;)
        if (!strcmp(sc->alias_name[i], name)) {
            *is_alias = 1;
            return sc->alias_mat[i];
        }
    for (size_t j = sc->nmat; j-- > 0;)
        if (!strcmp(sc->mat[j].name, name)) {
            *is_alias = 0;
            return (int32_t)j;
        }
    return -1;
}

static int add_alias(lumx_scene *sc, const char *name, int32_t target)
{
    LUMX_TRY(grow((void **)&sc->alias_name, &sc->capalias, sc->nalias + 1, sizeof(char *)));
    size_t cap = sc->capalias;
    int32_t *m = lumx_realloc(sc->alias_mat, cap * sizeof *m);
    if (!m)
        return LUMX_ENOMEM;
    sc->alias_mat = m;
    char *n = lumx_strdup(name);
    if (!n)
        return LUMX_ENOMEM;
    sc->alias_name[sc->nalias] = n;
    sc->alias_mat[sc->nalias] = target;
    sc->nalias++;
    return 0;
}

static void drop_alias(lumx_scene *sc, const char *name)
{
    size_t k = 0;
    for (size_t i = 0; i < sc->nalias; i++) {
        if (!strcmp(sc->alias_name[i], name)) {
            free(sc->alias_name[i]);
            continue;
        }
        sc->alias_name[k] = sc->alias_name[i];
        sc->alias_mat[k] = sc->alias_mat[i];
        k++;
    }
    sc->nalias = k;
}

static int obj_fail(const lumx_scene *sc, const raw_obj *o, const char *fmt, ...)
    LUMX_PRINTF(3, 4);
static int obj_fail(const lumx_scene *sc, const raw_obj *o, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s \"%s\": %s", fname(sc, o->file),
                     (unsigned long long)o->line, o->type, o->name, msg);
}

static int nargs_fail(const lumx_scene *sc, const raw_obj *o, const char *want)
{
    return lumx_fail(LUMX_EFORMAT,
                     "%s: line %llu: %s \"%s\": expected %s, got %u string and %u real "
                     "arguments",
                     fname(sc, o->file), (unsigned long long)o->line, o->type, o->name, want,
                     o->nsargs, o->nf);
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static int check_polygon(const lumx_scene *sc, const raw_obj *o, uint32_t *nf)
{
    if (o->nsargs || o->nf < 9 || o->nf % 3)
        return nargs_fail(sc, o, "0 string and 3n >= 9 real arguments");
    uint32_t nv = o->nf / 3;
    const double *v = o->f;
    /* a repeated last vertex is dropped, as Radiance's getface() does */
    double d0 = 0;
    for (int k = 0; k < 3; k++)
        d0 += (v[k] - v[3 * (nv - 1) + k]) * (v[k] - v[3 * (nv - 1) + k]);
    if (nv > 3 && d0 <= 1e-12)
        nv--;
    double n[3] = {0, 0, 0}, e1[3], e2[3], c[3];
    double ext = 0;
    for (uint32_t i = 1; i < nv; i++)
        for (int k = 0; k < 3; k++)
            ext = fmax(ext, fabs(v[3 * i + k] - v[k]));
    for (int k = 0; k < 3; k++)
        e1[k] = v[3 + k] - v[k];
    for (uint32_t i = 2; i < nv; i++) {
        for (int k = 0; k < 3; k++)
            e2[k] = v[3 * i + k] - v[k];
        c[0] = e1[1] * e2[2] - e1[2] * e2[1];
        c[1] = e1[2] * e2[0] - e1[0] * e2[2];
        c[2] = e1[0] * e2[1] - e1[1] * e2[0];
        for (int k = 0; k < 3; k++)
            n[k] += c[k];
        memcpy(e1, e2, sizeof e1);
    }
    double len = sqrt(dot3(n, n));
    /* relative: the area against the square of the polygon's extent */
    if (!(len > 1e-12 * ext * ext) || !(ext > 0))
        return obj_fail(sc, o, "degenerate polygon (zero area)");
    for (int k = 0; k < 3; k++)
        n[k] /= len;
    double off = dot3(n, v);
    for (uint32_t i = 1; i < nv; i++) {
        /* Radiance warns beyond a relative 1e-5 (face.c VERTEPS); lumx refuses */
        double d = dot3(n, v + 3 * i) - off;
        if (fabs(d) > 1e-5 * ext)
            return obj_fail(sc, o,
                            "non-planar polygon: vertex %u is %.3g off the plane (extent %.3g)",
                            i + 1, fabs(d), ext);
    }
    *nf = nv * 3;
    return 0;
}

static int check_surface(const lumx_scene *sc, const raw_obj *o, sc_type t, uint32_t *nf)
{
    const double *f = o->f;
    *nf = o->nf;
    switch (t) {
    case SC_POLYGON: return check_polygon(sc, o, nf);
    case SC_SPHERE:
    case SC_BUBBLE:
        if (o->nsargs || o->nf != 4)
            return nargs_fail(sc, o, "4 real arguments (centre, radius)");
        if (!(f[3] > 0))
            return obj_fail(sc, o, "radius %g is not positive", f[3]);
        return 0;
    case SC_CYLINDER:
    case SC_TUBE:
    case SC_CONE:
    case SC_CUP: {
        int cone = t == SC_CONE || t == SC_CUP;
        if (o->nsargs || o->nf != (cone ? 8u : 7u))
            return nargs_fail(sc, o, cone ? "8 real arguments (p0, p1, r0, r1)"
                                          : "7 real arguments (p0, p1, radius)");
        double d[3] = {f[3] - f[0], f[4] - f[1], f[5] - f[2]};
        if (!(dot3(d, d) > 0))
            return obj_fail(sc, o, "zero length axis");
        if (!cone && !(f[6] > 0))
            return obj_fail(sc, o, "radius %g is not positive", f[6]);
        if (cone && (f[6] < 0 || f[7] < 0 || !(f[6] > 0 || f[7] > 0)))
            return obj_fail(sc, o, "radii %g %g: need both >= 0, not both 0", f[6], f[7]);
        return 0;
    }
    case SC_RING: {
        if (o->nsargs || o->nf != 8)
            return nargs_fail(sc, o, "8 real arguments (centre, normal, r0, r1)");
        if (!(dot3(f + 3, f + 3) > 0))
            return obj_fail(sc, o, "zero normal");
        if (f[6] < 0 || !(f[7] > f[6]))
            return obj_fail(sc, o, "radii %g %g: need 0 <= r0 < r1", f[6], f[7]);
        return 0;
    }
    case SC_SOURCE:
        if (o->nsargs || o->nf != 4)
            return nargs_fail(sc, o, "4 real arguments (direction, angle)");
        if (!(dot3(f, f) > 0))
            return obj_fail(sc, o, "zero direction");
        if (!(f[3] > 0) || f[3] > 360)
            return obj_fail(sc, o, "angle %g: need 0 < angle <= 360", f[3]);
        return 0;
    default: return obj_fail(sc, o, "internal: bad type");
    }
}

/* A number that is the whole word. */
static int whole_number(const char *w, double *v)
{
    char *e;
    errno = 0;
    *v = strtod(w, &e);
    return e != w && !*e && errno != ERANGE && isfinite(*v);
}

/* Radiance's BSDF material, "mod BSDF id 6 thick file ux uy uz funcfile 0 0":
 * the arguments checked (a thin surface: thickness 0; the up vector as
 * numbers; no function file) and the XML read.  A relative file name is
 * looked up in the current directory (Radiance's RAYPATH "."), then beside
 * the scene file that names it. */
static int check_bsdf(const lumx_scene *sc, const raw_obj *o)
{
    if (o->nsargs < 6 || (o->nf != 0 && o->nf != 3 && o->nf != 6 && o->nf != 9))
        return nargs_fail(sc, o, "6 string (thick file ux uy uz funcfile) and 0, 3, 6 or 9 real arguments");
    if (o->nsargs > 6)
        return obj_fail(sc, o, "transform arguments after the function file are not supported "
                               "(lumx applies an !xform to the up vector itself)");
    double th;
    if (!whole_number(o->sargs[0], &th))
        return obj_fail(sc, o, "thickness \"%s\": expected a number", o->sargs[0]);
    if (th != 0)
        return obj_fail(sc, o, "thickness %s: only 0 (a thin surface) is supported; lumx has no "
                               "proxy geometry", o->sargs[0]);
    double up[3];
    for (int k = 0; k < 3; k++)
        if (!whole_number(o->sargs[2 + k], &up[k]))
            return obj_fail(sc, o, "up vector \"%s\": expected a number (variables of a function "
                                   "file are not supported)", o->sargs[2 + k]);
    if (!(dot3(up, up) > 0))
        return obj_fail(sc, o, "zero up vector");
    if (strcmp(o->sargs[5], "."))
        return obj_fail(sc, o, "function file \"%s\": not supported (give '.')", o->sargs[5]);
    for (uint32_t i = 0; i < o->nf; i++)
        if (o->f[i] != 0)
            return obj_fail(sc, o, "added diffuse reflection or transmission (real argument %u = "
                                   "%g) is not supported: give 0 real arguments", i + 1, o->f[i]);
    return 0;
}

static int load_bsdf(const lumx_scene *sc, const raw_obj *o, sc_material *m)
{
    for (int k = 0; k < 3; k++)
        m->up[k] = strtod(o->sargs[2 + k], NULL);
    const char *file = o->sargs[1];
    char *alt = NULL;
    const char *path = file;
    if (file[0] != '/' && access(file, F_OK) != 0) {
        const char *sf = fname(sc, o->file), *sl = strrchr(sf, '/');
        if (sl) {
            size_t nd = (size_t)(sl - sf) + 1;
            alt = lumx_malloc(nd + strlen(file) + 1);
            if (!alt)
                return LUMX_ENOMEM;
            memcpy(alt, sf, nd);
            strcpy(alt + nd, file);
            if (access(alt, F_OK) == 0)
                path = alt;
        }
    }
    struct stat sb;
    int rc = 0;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        rc = lumx_fail(LUMX_EFORMAT, "%s: not a regular file", path);
    else
        rc = lumx_bsdf_read(&m->bsdf, path, 0, NULL);
    if (rc < 0) {
        rc = lumx_fail_prefix(rc, "%s: line %llu: BSDF \"%s\"%s%s%s", fname(sc, o->file),
                              (unsigned long long)o->line, o->name, alt && path == file ? " (also looked for " : "",
                              alt && path == file ? alt : "", alt && path == file ? ")" : "");
        free(alt);
        return rc;
    }
    free(alt);
    const lumx_bsdf_data *d = m->bsdf->d[LUMX_BSDF_VISIBLE];
    if (!d[0].present && !d[1].present && !d[2].present && !d[3].present)
        return obj_fail(sc, o, "%s has no Visible data (the tracer uses the Visible blocks)", file);
    return 0;
}

static int add_material(lumx_scene *sc, const raw_obj *o, sc_mtype t)
{
    static const int want[SM_NMAT] = {5, 5, 7, -1, 4, 3, -1};
    if (t == SM_BSDF)
        LUMX_TRY(check_bsdf(sc, o));
    else if (o->nsargs || (want[t] >= 0 && o->nf != (uint32_t)want[t]) ||
        (t == SM_GLASS && o->nf != 3 && o->nf != 4)) {
        char w[64];
        if (t == SM_GLASS)
            snprintf(w, sizeof w, "3 or 4 real arguments");
        else
            snprintf(w, sizeof w, "0 string and %d real arguments", want[t]);
        return nargs_fail(sc, o, w);
    }
    if (strcmp(o->mod, "void")) {
        int al;
        if (find_mod(sc, o->mod, &al) < 0)
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: undefined modifier \"%s\"",
                             fname(sc, o->file), (unsigned long long)o->line, o->mod);
        return obj_fail(sc, o,
                        "its modifier \"%s\" is a material (Radiance: conflicting material); "
                        "patterns and textures are not supported",
                        o->mod);
    }
    if (!strcmp(o->name, "void"))
        return obj_fail(sc, o, "illegal modifier name");
    LUMX_TRY(grow((void **)&sc->mat, &sc->capmat, sc->nmat + 1, sizeof *sc->mat));
    sc_material *m = &sc->mat[sc->nmat];
    memset(m, 0, sizeof *m);
    m->type = t;
    m->name = lumx_strdup(o->name);
    if (!m->name)
        return LUMX_ENOMEM;
    if (t == SM_BSDF) {
        int rc = load_bsdf(sc, o, m);
        if (rc < 0) {
            free(m->name);
            lumx_bsdf_free(m->bsdf);
            return rc;
        }
    }
    m->na = t == SM_BSDF ? 0 : (int)o->nf; /* a BSDF's real arguments are all 0 */
    for (int i = 0; i < m->na; i++)
        m->a[i] = o->f[i];
    if (t == SM_GLASS && o->nf == 3)
        m->a[3] = 1.52; /* Radiance's default index (glass.c RINDEX) */
    m->file = o->file;
    m->line = o->line;
    sc->nmat++;
    drop_alias(sc, o->name);
    return 0;
}

static int scene_put(sink *k, const raw_obj *o)
{
    loader *ld = (loader *)k;
    lumx_scene *sc = ld->sc;
    if (!strcmp(o->type, "alias")) {
        int al;
        int32_t m = find_mod(sc, o->ref, &al);
        if (m < 0)
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: alias \"%s\": undefined reference \"%s\"",
                             fname(sc, o->file), (unsigned long long)o->line, o->name, o->ref);
        if (strcmp(o->mod, "void") && find_mod(sc, o->mod, &al) < 0)
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: undefined modifier \"%s\"",
                             fname(sc, o->file), (unsigned long long)o->line, o->mod);
        return add_alias(sc, o->name, m);
    }
    for (int t = 0; t < SM_NMAT; t++)
        if (!strcmp(o->type, mat_names[t]))
            return add_material(sc, o, (sc_mtype)t);
    int t = -1;
    for (int i = 0; i < SC_NSURF; i++)
        if (!strcmp(o->type, type_names[i]))
            t = i;
    if (t < 0)
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: unknown or unsupported type \"%s\" (%s)",
                         fname(sc, o->file), (unsigned long long)o->line, o->type, SUPPORTED);
    int32_t mat = -1;
    if (strcmp(o->mod, "void")) {
        int al;
        mat = find_mod(sc, o->mod, &al);
        if (mat < 0)
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s \"%s\": undefined modifier \"%s\"",
                             fname(sc, o->file), (unsigned long long)o->line, o->type, o->name,
                             o->mod);
    }
    uint32_t nf;
    LUMX_TRY(check_surface(sc, o, (sc_type)t, &nf));
    if (sc->total_args + nf > sc->budget / 8)
        return lumx_fail(LUMX_ELIMIT, "%s: line %llu: the scene exceeds the memory budget (%zu bytes)",
                         fname(sc, o->file), (unsigned long long)o->line, sc->budget);
    LUMX_TRY(grow((void **)&sc->obj, &sc->capobj, sc->nobj + 1, sizeof *sc->obj));
    sc_object *so = &sc->obj[sc->nobj];
    memset(so, 0, sizeof *so);
    so->type = (sc_type)t;
    so->mat = mat;
    so->directive = o->directive;
    so->modname = lumx_strdup(o->mod);
    so->name = lumx_strdup(o->name);
    so->args = lumx_malloc_array(nf ? nf : 1, sizeof(double));
    if (!so->modname || !so->name || !so->args) {
        free(so->modname);
        free(so->name);
        free(so->args);
        return LUMX_ENOMEM;
    }
    memcpy(so->args, o->f, nf * sizeof(double));
    so->nargs = nf;
    so->file = o->file;
    so->line = o->line;
    sc->total_args += nf;
    sc->nobj++;
    return 0;
}

/* ---- the reader ---------------------------------------------------------------- */

typedef struct reader {
    const char *p, *end;
    uint64_t line;
    uint32_t file;
    lumx_scene *sc;
} reader;

static int rd_getc(reader *r)
{
    if (r->p >= r->end)
        return EOF;
    int c = (unsigned char)*r->p++;
    if (c == '\n')
        r->line++;
    return c;
}

static int rd_fail(reader *r, const char *fmt, ...) LUMX_PRINTF(2, 3);
static int rd_fail(reader *r, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s", fname(r->sc, r->file),
                     (unsigned long long)r->line, msg);
}

/* fgetword(): a word, possibly quoted (quotes may start mid-word).  Returns
 * 1 with a word, 0 at the end of input. */
static int rd_word(reader *r, char *buf, size_t max, const char *what)
{
    int c;
    do
        c = rd_getc(r);
    while (c != EOF && isspace(c));
    if (c == EOF)
        return 0;
    int quote = 0;
    size_t n = 0;
    if (c == '"' || c == '\'') {
        quote = c;
        c = rd_getc(r);
    }
    while (c != EOF) {
        if (quote && c == quote)
            quote = 0;
        else if (!quote && (c == '"' || c == '\''))
            quote = c;
        else {
            if (!quote && isspace(c))
                break;
            if (c == 0)
                return rd_fail(r, "NUL byte in %s", what);
            if (n + 1 >= max)
                return rd_fail(r, "%s longer than %zu characters", what, max - 1);
            buf[n++] = (char)c;
        }
        c = rd_getc(r);
    }
    if (c == '\n')
        r->line--, r->p--; /* leave the newline for the line count of the next word */
    buf[n] = 0;
    return 1;
}

static int rd_count(reader *r, char *w, const char *what, uint64_t max, uint64_t *out)
{
    int rc = rd_word(r, w, MAXWORD, what);
    if (rc < 0)
        return rc;
    if (rc == 0)
        return rd_fail(r, "file ends where %s was expected", what);
    if (parse_count(w, out) < 0)
        return rd_fail(r, "%s: expected a count, got \"%.40s\"", what, w);
    if (*out > max)
        return lumx_fail(LUMX_ELIMIT, "%s: line %llu: %s %llu exceeds %llu", fname(r->sc, r->file),
                         (unsigned long long)r->line, what, (unsigned long long)*out,
                         (unsigned long long)max);
    return 0;
}

static void raw_free(raw_obj *o)
{
    free(o->mod);
    free(o->type);
    free(o->name);
    free(o->ref);
    for (uint32_t i = 0; i < o->nsargs; i++)
        free(o->sargs[i]);
    free(o->sargs);
    free(o->f);
    memset(o, 0, sizeof *o);
}

static int read_object(reader *r, raw_obj *o)
{
    char *w = lumx_malloc(MAXWORD);
    if (!w)
        return LUMX_ENOMEM;
    int rc;
    memset(o, 0, sizeof *o);
    o->file = r->file;
    const char *what[3] = {"modifier", "type", "identifier"};
    char **dst[3] = {&o->mod, &o->type, &o->name};
    for (int i = 0; i < 3; i++) {
        if ((rc = rd_word(r, w, MAXWORD, what[i])) <= 0) {
            if (rc == 0)
                rc = rd_fail(r, "file ends inside an object (expected its %s)", what[i]);
            goto out;
        }
        if (i == 0)
            o->line = r->line;
        if (!(*dst[i] = lumx_strdup(w))) {
            rc = LUMX_ENOMEM;
            goto out;
        }
    }
    if (!strcmp(o->type, "alias")) {
        if ((rc = rd_word(r, w, MAXWORD, "alias reference")) <= 0) {
            if (rc == 0)
                rc = rd_fail(r, "file ends inside alias \"%s\"", o->name);
            goto out;
        }
        rc = (o->ref = lumx_strdup(w)) ? 0 : LUMX_ENOMEM;
        goto out;
    }
    uint64_t n;
    if ((rc = rd_count(r, w, "number of string arguments", MAXSARGS, &n)) < 0)
        goto out;
    if (n) {
        o->sargs = lumx_calloc(n, sizeof(char *));
        if (!o->sargs) {
            rc = LUMX_ENOMEM;
            goto out;
        }
    }
    for (uint64_t i = 0; i < n; i++) {
        if ((rc = rd_word(r, w, MAXWORD, "string argument")) <= 0) {
            if (rc == 0)
                rc = rd_fail(r, "file ends inside the string arguments of \"%s\"", o->name);
            goto out;
        }
        if (!(o->sargs[i] = lumx_strdup(w))) {
            rc = LUMX_ENOMEM;
            goto out;
        }
        o->nsargs++;
    }
    if ((rc = rd_count(r, w, "number of integer arguments", 0, &n)) < 0)
        goto out;
    if ((rc = rd_count(r, w, "number of real arguments", MAXFARGS, &n)) < 0)
        goto out;
    if (n * 8 > r->sc->budget) {
        rc = lumx_fail(LUMX_ELIMIT, "%s: line %llu: %llu real arguments exceed the memory budget",
                       fname(r->sc, r->file), (unsigned long long)r->line, (unsigned long long)n);
        goto out;
    }
    o->f = lumx_malloc_array(n ? n : 1, sizeof(double));
    if (!o->f) {
        rc = LUMX_ENOMEM;
        goto out;
    }
    for (uint64_t i = 0; i < n; i++) {
        if ((rc = rd_word(r, w, MAXWORD, "real argument")) <= 0) {
            if (rc == 0)
                rc = rd_fail(r, "file ends inside the real arguments of %s \"%s\" (%llu of %llu)",
                             o->type, o->name, (unsigned long long)i, (unsigned long long)n);
            goto out;
        }
        if (parse_real(w, &o->f[i]) < 0) {
            rc = rd_fail(r, "%s \"%s\": real argument %llu: expected a number, got \"%.40s\"",
                         o->type, o->name, (unsigned long long)i + 1, w);
            goto out;
        }
    }
    o->nf = (uint32_t)n;
    rc = 0;
out:
    free(w);
    return rc;
}

static int parse_text(loader *ld, const char *text, size_t len, uint32_t file, sink *out);

/* ---- #@rfluxmtx directives ------------------------------------------------------- */

static int parse_directive(loader *ld, reader *r, const char *line)
{
    sc_directive d = {0};
    int any = 0;
    const char *p = line;
    while (*p) {
        while (*p == ' ' || *p == '\t')
            p++;
        const char *q = p;
        while (*q && *q != ' ' && *q != '\t')
            q++;
        char w[128];
        snprintf(w, sizeof w, "%.*s", (int)LUMX_MIN((size_t)(q - p), sizeof w - 1), p);
        p = q;
        if (!w[0])
            continue;
        if (!strncmp(w, "h=", 2)) {
            const char *h = w + 2;
            if (!strcmp(h, "kf"))
                d.basis = LUMX_KLEMS_FULL;
            else if (!strcmp(h, "kh"))
                d.basis = LUMX_KLEMS_HALF;
            else if (!strcmp(h, "kq"))
                d.basis = LUMX_KLEMS_QUARTER;
            else if (h[0] == '-')
                return rd_fail(r, "#@rfluxmtx h=%s: left-handed bases are not supported", h);
            /* sky hemispheres (h=u, r4, ...) describe receivers lumx does not
             * need: the sky is binned by direction */
            any = 1;
        } else if (!strncmp(w, "u=", 2)) {
            const char *u = w + 2;
            double v[3] = {0, 0, 0};
            int s = 1;
            if (*u == '-' || *u == '+')
                s = *u++ == '-' ? -1 : 1;
            if (!u[1] && (*u == 'X' || *u == 'Y' || *u == 'Z' || *u == 'x' || *u == 'y' ||
                          *u == 'z')) {
                v[toupper((unsigned char)*u) - 'X'] = s;
            } else {
                char *e;
                v[0] = strtod(w + 2, &e);
                if (*e++ != ',')
                    return rd_fail(r, "#@rfluxmtx u=%s: expected X, Y, Z or x,y,z", w + 2);
                v[1] = strtod(e, &e);
                if (*e++ != ',')
                    return rd_fail(r, "#@rfluxmtx u=%s: expected X, Y, Z or x,y,z", w + 2);
                v[2] = strtod(e, &e);
                if (*e)
                    return rd_fail(r, "#@rfluxmtx u=%s: expected X, Y, Z or x,y,z", w + 2);
            }
            if (!(dot3(v, v) > 0) || !isfinite(dot3(v, v)))
                return rd_fail(r, "#@rfluxmtx u=%s: zero or bad up vector", w + 2);
            memcpy(d.up, v, sizeof v);
            d.has_up = 1;
            any = 1;
        }
        /* o= and other keys: output names, irrelevant here */
    }
    if (!any)
        return 0;
    lumx_scene *sc = ld->sc;
    LUMX_TRY(grow((void **)&sc->dir, &sc->capdir, sc->ndir + 1, sizeof *sc->dir));
    sc->dir[sc->ndir] = d;
    ld->directive = (int32_t)sc->ndir++;
    return 0;
}

/* ---- commands: argument splitting --------------------------------------------------- */

typedef struct argv_t {
    char *buf;
    char *v[MAXCMDARGS];
    int n;
} argv_t;

/* Split a command stage into words (blanks, '...' and "..." quotes). */
static int split_words(const char *s, size_t len, argv_t *a, reader *r)
{
    a->buf = lumx_malloc(len + 1);
    if (!a->buf)
        return LUMX_ENOMEM;
    a->n = 0;
    size_t i = 0, o = 0;
    while (i < len) {
        while (i < len && isspace((unsigned char)s[i]))
            i++;
        if (i >= len)
            break;
        if (a->n == MAXCMDARGS)
            return rd_fail(r, "command with more than %d words", MAXCMDARGS);
        a->v[a->n++] = a->buf + o;
        int q = 0;
        while (i < len && (q || !isspace((unsigned char)s[i]))) {
            if (q && s[i] == q)
                q = 0;
            else if (!q && (s[i] == '"' || s[i] == '\''))
                q = s[i];
            else
                a->buf[o++] = s[i];
            i++;
        }
        if (q)
            return rd_fail(r, "unbalanced quote in command");
        a->buf[o++] = 0;
    }
    return 0;
}

/* ---- genbox (Radiance genbox.c) ------------------------------------------------------- */

static const char box_let[] = "0123456789._ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";

typedef struct genbox {
    const char *mat, *name;
    double size[3], bevel;
    int rev, rounde;
    uint32_t file;
    uint64_t line;
    int32_t directive;
    sink *out;
} genbox;

/* Vertex v: bits 0-2 pick the corner per axis, bits 3-5 pull that axis in
 * by the bevel. */
static void box_vertex(const genbox *g, int v, double *p)
{
    for (int i = 0; i < 3; i++) {
        if (v & 010)
            p[i] = r12((v & 01) ^ g->rev ? g->size[i] - g->bevel : g->bevel);
        else
            p[i] = r12((v & 01) ^ g->rev ? g->size[i] : 0.0);
        v >>= 1;
    }
}

static int box_emit(const genbox *g, const char *type, const int *vs, int nv, double extra,
                    int has_extra)
{
    char name[MAXWORD];
    int n = snprintf(name, sizeof name, "%s.", g->name);
    for (int i = 0; i < nv && n < (int)sizeof name - 1; i++)
        name[n++] = box_let[vs[i]];
    name[LUMX_MIN(n, (int)sizeof name - 1)] = 0;
    double f[13];
    for (int i = 0; i < nv; i++)
        box_vertex(g, vs[i], f + 3 * i);
    uint32_t nf = (uint32_t)(3 * nv);
    if (has_extra)
        f[nf++] = r12(extra);
    raw_obj o = {.mod = (char *)g->mat,
                 .type = (char *)type,
                 .name = name,
                 .f = f,
                 .nf = nf,
                 .file = g->file,
                 .line = g->line,
                 .directive = g->directive};
    return g->out->put(g->out, &o);
}

#define SIDE(a, b, c, d)                                                                   \
    do {                                                                                   \
        const int vs_[4] = {a, b, c, d};                                                   \
        LUMX_TRY(box_emit(g, "polygon", vs_, 4, 0, 0));                                    \
    } while (0)
#define CORNER(a, b, c)                                                                    \
    do {                                                                                   \
        const int vs_[3] = {a, b, c};                                                      \
        LUMX_TRY(box_emit(g, "polygon", vs_, 3, 0, 0));                                    \
    } while (0)
#define CYL(a, b)                                                                          \
    do {                                                                                   \
        const int vs_[2] = {a, b};                                                         \
        LUMX_TRY(box_emit(g, "cylinder", vs_, 2, g->bevel, 1));                            \
    } while (0)
#define SPH(a)                                                                             \
    do {                                                                                   \
        const int vs_[1] = {a};                                                            \
        LUMX_TRY(box_emit(g, "sphere", vs_, 1, g->bevel, 1));                              \
    } while (0)

static int genbox_faces(const genbox *g)
{
    if (g->bevel > 0) {
        SIDE(051, 055, 054, 050);
        SIDE(064, 066, 062, 060);
        SIDE(032, 033, 031, 030);
        SIDE(053, 052, 056, 057);
        SIDE(065, 061, 063, 067);
        SIDE(036, 034, 035, 037);
    }
    if (g->bevel > 0 && !g->rounde) {
        SIDE(031, 051, 050, 030);
        SIDE(060, 062, 032, 030);
        SIDE(050, 054, 064, 060);
        SIDE(034, 036, 066, 064);
        SIDE(037, 057, 056, 036);
        SIDE(052, 062, 066, 056);
        SIDE(052, 053, 033, 032);
        SIDE(057, 067, 063, 053);
        SIDE(061, 031, 033, 063);
        SIDE(065, 067, 037, 035);
        SIDE(055, 051, 061, 065);
        SIDE(034, 054, 055, 035);
        CORNER(030, 050, 060);
        CORNER(051, 031, 061);
        CORNER(032, 062, 052);
        CORNER(064, 054, 034);
        CORNER(036, 056, 066);
        CORNER(065, 035, 055);
        CORNER(053, 063, 033);
        CORNER(037, 067, 057);
    }
    if (g->bevel > 0 && g->rounde) {
        CYL(070, 071);
        CYL(070, 074);
        CYL(070, 072);
        CYL(073, 071);
        CYL(073, 072);
        CYL(073, 077);
        CYL(075, 071);
        CYL(075, 074);
        CYL(075, 077);
        CYL(076, 072);
        CYL(076, 074);
        CYL(076, 077);
        SPH(070);
        SPH(071);
        SPH(072);
        SPH(073);
        SPH(074);
        SPH(075);
        SPH(076);
        SPH(077);
    }
    if (g->bevel == 0) {
        SIDE(1, 5, 4, 0);
        SIDE(4, 6, 2, 0);
        SIDE(2, 3, 1, 0);
        SIDE(3, 2, 6, 7);
        SIDE(5, 1, 3, 7);
        SIDE(6, 4, 5, 7);
    }
    return 0;
}

static int run_genbox(reader *r, argv_t *a, int32_t directive, sink *out)
{
    static const char *use = "genbox mat name xsize ysize zsize [-i] [-b bevel | -r round [-n nsegs]]";
    genbox g = {.file = r->file, .line = r->line, .directive = directive, .out = out};
    if (a->n < 6)
        return rd_fail(r, "genbox: expected \"%s\"", use);
    g.mat = a->v[1];
    g.name = a->v[2];
    for (int i = 0; i < 3; i++)
        if (parse_real(a->v[3 + i], &g.size[i]) < 0 || !(g.size[i] > 0))
            return rd_fail(r, "genbox: size \"%s\" is not a positive number (%s)", a->v[3 + i],
                           use);
    int nsegs = 1, objout = 0;
    for (int i = 6; i < a->n; i++) {
        const char *o = a->v[i];
        if (o[0] != '-' || !o[1] || o[2])
            return rd_fail(r, "genbox: bad option \"%s\" (%s)", o, use);
        switch (o[1]) {
        case 'i': g.rev = 1; break;
        case 's': break; /* smoothing: only for the tessellated (.OBJ) path */
        case 'o': objout = 1; break;
        case 'r':
            g.rounde = 1;
            /* fall through */
        case 'b':
            if (i + 1 >= a->n || parse_real(a->v[i + 1], &g.bevel) < 0 || !(g.bevel > 0))
                return rd_fail(r, "genbox: %s wants a positive number (%s)", o, use);
            i++;
            break;
        case 'n': {
            uint64_t n;
            if (i + 1 >= a->n || parse_count(a->v[i + 1], &n) < 0 || !n || n > 1u << 20)
                return rd_fail(r, "genbox: -n wants a positive count (%s)", use);
            nsegs = (int)n;
            i++;
            break;
        }
        default: return rd_fail(r, "genbox: bad option \"%s\" (%s)", o, use);
        }
    }
    /* genbox.c: -i (or -o) defaults to 32 segments, and more than one
     * segment per rounded edge goes through a tessellated mesh */
    if ((objout | g.rev) && nsegs == 1)
        nsegs = 32;
    if (g.rounde) {
        --nsegs;
        while ((nsegs >>= 1))
            ++g.rounde;
    }
    if (g.rounde > 1 || objout)
        return rd_fail(r, "genbox: tessellated rounded edges (-r with -i or -n > 2) and -o "
                          "are not supported natively");
    return genbox_faces(&g);
}

/* ---- xform (Radiance xform.c, xf.c) --------------------------------------------------- */

typedef double mat4[4][4];

static void ident4(mat4 m)
{
    memset(m, 0, sizeof(mat4));
    for (int i = 0; i < 4; i++)
        m[i][i] = 1;
}

static void mult4(mat4 r, mat4 a, mat4 b)
{
    mat4 t;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j];
    memcpy(r, t, sizeof t);
}

/* Row vectors, as Radiance: p' = p M. */
static void multp3(double *o, const double *p, mat4 m)
{
    double t[3];
    for (int j = 0; j < 3; j++)
        t[j] = p[0] * m[0][j] + p[1] * m[1][j] + p[2] * m[2][j] + m[3][j];
    memcpy(o, t, sizeof t);
}

static void multv3(double *o, const double *v, mat4 m)
{
    double t[3];
    for (int j = 0; j < 3; j++)
        t[j] = v[0] * m[0][j] + v[1] * m[1][j] + v[2] * m[2][j];
    memcpy(o, t, sizeof t);
}

typedef struct xfm {
    mat4 m;
    double sca;
    int reverse; /* polygons: reverse vertex order (mirror xor -I) */
    char prefix[MAXWORD];
    int has_prefix;
} xfm;

typedef struct xform {
    sink base;
    sink *next;
    xfm *xf; /* one per array element */
    int nxf;
    int invert;
    const char *newmod;
    lumx_scene *sc;
} xform;

/* ret = ret * m^n and *sca *= s^n, by squaring: "-i 1000000" inside "-a
 * 100000" is 20 products per copy, not a million (Radiance multiplies n
 * times; the results agree to rounding, exactly for n <= 3). */
static void repeat4(mat4 ret, double *sca, mat4 m, double s, uint64_t n)
{
    mat4 p;
    memcpy(p, m, sizeof p);
    while (n) {
        if (n & 1) {
            mult4(ret, ret, p);
            *sca *= s;
        }
        n >>= 1;
        if (n) {
            mult4(p, p, p);
            s *= s;
        }
    }
}

/* xf(): transforms in argument order; "-i N" repeats what follows.  Returns
 * the number of words used. */
static int parse_xf(char **av, int ac, mat4 ret, double *retsca)
{
    mat4 xfmat, m4;
    double xfsca = 1, d;
    int icnt = 1, i;
    ident4(ret);
    *retsca = 1;
    ident4(xfmat);
    for (i = 0; i < ac && av[i][0] == '-'; i++) {
        ident4(m4);
        const char *o = av[i] + 1;
        double v[3];
        if (!strcmp(o, "t")) {
            if (i + 3 >= ac || parse_real(av[i + 1], &v[0]) || parse_real(av[i + 2], &v[1]) ||
                parse_real(av[i + 3], &v[2]))
                break;
            m4[3][0] = v[0];
            m4[3][1] = v[1];
            m4[3][2] = v[2];
            i += 3;
        } else if (o[0] == 'r' && o[1] >= 'x' && o[1] <= 'z' && !o[2]) {
            if (i + 1 >= ac || parse_real(av[i + 1], &d))
                break;
            d *= M_PI / 180;
            i++;
            if (o[1] == 'x') {
                m4[1][1] = m4[2][2] = cos(d);
                m4[2][1] = -(m4[1][2] = sin(d));
            } else if (o[1] == 'y') {
                m4[0][0] = m4[2][2] = cos(d);
                m4[0][2] = -(m4[2][0] = sin(d));
            } else {
                m4[0][0] = m4[1][1] = cos(d);
                m4[1][0] = -(m4[0][1] = sin(d));
            }
        } else if (!strcmp(o, "s")) {
            if (i + 1 >= ac || parse_real(av[i + 1], &d) || d == 0)
                break;
            i++;
            xfsca *= d;
            m4[0][0] = m4[1][1] = m4[2][2] = d;
        } else if (o[0] == 'm' && o[1] >= 'x' && o[1] <= 'z' && !o[2]) {
            xfsca *= -1;
            m4[o[1] - 'x'][o[1] - 'x'] = -1;
        } else if (!strcmp(o, "i")) {
            uint64_t n;
            if (i + 1 >= ac || parse_count(av[i + 1], &n) || n > 1000000)
                break;
            repeat4(ret, retsca, xfmat, xfsca, (uint64_t)icnt);
            icnt = (int)n;
            i++;
            ident4(xfmat);
            xfsca = 1;
            continue;
        } else {
            break;
        }
        mult4(xfmat, xfmat, m4);
    }
    repeat4(ret, retsca, xfmat, xfsca, (uint64_t)icnt);
    return i;
}

static int xform_put(sink *k, const raw_obj *in)
{
    xform *x = (xform *)k;
    int is_mod = !strcmp(in->type, "alias");
    for (int t = 0; t < SM_NMAT; t++)
        is_mod |= !strcmp(in->type, mat_names[t]);
    int surf = -1;
    for (int t = 0; t < SC_NSURF; t++)
        if (!strcmp(in->type, type_names[t]))
            surf = t;
    if (!is_mod && surf < 0) /* refused by the scene with its position */
        return x->next->put(x->next, in);
    double *f = lumx_malloc_array(in->nf ? in->nf : 1, sizeof(double));
    char *name = lumx_malloc(2 * MAXWORD + 2);
    if (!f || !name) {
        free(f);
        free(name);
        return LUMX_ENOMEM;
    }
    int rc = 0;
    char upw[3][40], *sa[6];
    for (int a = 0; a < x->nxf && rc == 0; a++) {
        xfm *xf = &x->xf[a];
        raw_obj o = *in;
        o.f = f;
        memcpy(f, in->f, in->nf * sizeof(double));
        const char *type = in->type;
        if (!is_mod) {
            if (x->newmod)
                o.mod = (char *)x->newmod;
            if (xf->has_prefix) {
                snprintf(name, 2 * MAXWORD + 2, "%s.%s", xf->prefix, in->name);
                o.name = name;
            }
            static const char *inv[SC_NSURF] = {"polygon", "bubble", "sphere", "tube", "cylinder",
                                                "cup", "cone", "ring", "source"};
            if (x->invert)
                type = inv[surf];
            switch ((sc_type)surf) {
            case SC_POLYGON:
                if (in->nf % 3 == 0)
                    for (uint32_t i = 0; i < in->nf; i += 3)
                        multp3(f + i, in->f + (xf->reverse ? in->nf - i - 3 : i), xf->m);
                break;
            case SC_SPHERE:
            case SC_BUBBLE:
                if (in->nf == 4) {
                    multp3(f, in->f, xf->m);
                    f[3] = in->f[3] * xf->sca;
                }
                break;
            case SC_CYLINDER:
            case SC_TUBE:
            case SC_CONE:
            case SC_CUP:
                if (in->nf == 7 || in->nf == 8) {
                    multp3(f, in->f, xf->m);
                    multp3(f + 3, in->f + 3, xf->m);
                    for (uint32_t i = 6; i < in->nf; i++)
                        f[i] = in->f[i] * xf->sca;
                }
                break;
            case SC_RING:
                if (in->nf == 8) {
                    multp3(f, in->f, xf->m);
                    multv3(f + 3, in->f + 3, xf->m);
                    if (x->invert)
                        for (int i = 3; i < 6; i++)
                            f[i] = -f[i];
                    f[6] = in->f[6] * xf->sca;
                    f[7] = in->f[7] * xf->sca;
                }
                break;
            case SC_SOURCE:
                if (in->nf == 4)
                    multv3(f, in->f, xf->m);
                break;
            default: break;
            }
        } else if (!strcmp(in->type, "glow") && in->nf == 4) {
            f[3] = in->f[3] * xf->sca;
        } else if (!strcmp(in->type, "BSDF") && in->nsargs == 6) {
            /* the up vector turns with the surfaces (Radiance's xform adds it
             * as transform arguments; here it is applied) */
            double u[3], v[3];
            int num = 1;
            for (int q = 0; q < 3; q++)
                num &= whole_number(in->sargs[2 + q], &u[q]);
            if (num) { /* else the scene refuses it with its position */
                multv3(v, u, xf->m);
                for (int q = 0; q < 3; q++)
                    snprintf(upw[q], sizeof upw[q], "%.12g", v[q]);
                memcpy(sa, in->sargs, sizeof sa);
                for (int q = 0; q < 3; q++)
                    sa[2 + q] = upw[q];
                o.sargs = sa;
            }
        }
        for (uint32_t i = 0; i < in->nf; i++)
            f[i] = r12(f[i]);
        o.type = (char *)type;
        rc = x->next->put(x->next, &o);
    }
    free(f);
    free(name);
    return rc;
}

/* Parse an xform command (words av[0] = "xform" ...) into x; *files gets the
 * index of the first file argument. */
static int parse_xform(reader *r, argv_t *a, xform *x, int *files)
{
    int ac = a->n;
    char **av = a->v;
    const char *prefix = NULL;
    char pbuf[MAXWORD] = "";
    int ai, nrep = 1, arr_at = -1, has_n = 0;
    x->invert = 0;
    x->newmod = NULL;
    for (ai = 1; ai < ac; ai++) {
        const char *o = av[ai];
        if (o[0] != '-')
            break;
        if (!strcmp(o, "-m") && ai + 1 < ac) {
            if (!x->newmod)
                x->newmod = av[ai + 1];
            ai++;
        } else if (!strcmp(o, "-n") && ai + 1 < ac) {
            if (!has_n)
                snprintf(pbuf, sizeof pbuf, "%s", av[ai + 1]);
            else {
                char t[MAXWORD];
                snprintf(t, sizeof t, "%s.%s", pbuf, av[ai + 1]);
                memcpy(pbuf, t, sizeof t);
            }
            has_n = 1;
            prefix = pbuf;
            ai++;
        } else if (!strcmp(o, "-c") || !strcmp(o, "-e")) {
            /* expand or not: nested commands are interpreted either way */
        } else if (!strcmp(o, "-I")) {
            x->invert = !x->invert;
        } else if (!strcmp(o, "-f")) {
            return rd_fail(r, "xform -f (argument files) is not supported natively");
        } else
            break;
    }
    /* -a N: an array, the transforms after it applied 0..N-1 times */
    int xstart = ai;
    for (int i = ai; i < ac; i++)
        if (!strcmp(av[i], "-a")) {
            uint64_t n;
            if (i + 1 >= ac || parse_count(av[i + 1], &n) || !n || n > 100000)
                return rd_fail(r, "xform: -a wants a positive count");
            nrep = (int)n;
            arr_at = i;
            break;
        }
    x->xf = lumx_calloc((size_t)nrep, sizeof(xfm));
    if (!x->xf)
        return LUMX_ENOMEM;
    x->nxf = nrep;
    int used = 0;
    for (int k = 0; k < nrep; k++) {
        char *args[MAXCMDARGS];
        char cnt[24];
        int na = 0;
        for (int i = xstart; i < ac; i++) {
            if (i == arr_at) {
                args[na++] = "-i";
                snprintf(cnt, sizeof cnt, "%d", k);
                args[na++] = cnt;
                i++;
                continue;
            }
            args[na++] = av[i];
        }
        xfm *xf = &x->xf[k];
        used = parse_xf(args, na, xf->m, &xf->sca);
        xf->reverse = xf->sca < 0;
        if (xf->sca < 0)
            xf->sca = -xf->sca;
        if (x->invert)
            xf->reverse = !xf->reverse;
        if (arr_at >= 0) {
            if (prefix)
                snprintf(xf->prefix, sizeof xf->prefix, "%s.%d", prefix, k);
            else
                snprintf(xf->prefix, sizeof xf->prefix, "a%d", k);
            xf->has_prefix = 1;
        } else if (prefix) {
            snprintf(xf->prefix, sizeof xf->prefix, "%s", prefix);
            xf->has_prefix = 1;
        }
        if (used < na && args[used][0] == '-')
            return rd_fail(r, "xform: command line error at '%s' (supported: -m -n -c -e -I, "
                              "-t -rx -ry -rz -s -mx -my -mz -i -a)",
                           args[used]);
    }
    /* map the words used back to indices of av (the array option counts 2 both ways) */
    *files = xstart + used;
    return 0;
}

static int read_file_any(lumx_scene *sc, const char *path, char **text, size_t *len);
static int add_file(lumx_scene *sc, const char *name, uint32_t *idx);

static int xform_files(loader *ld, reader *r, argv_t *a, int first, sink *chain)
{
    if (first >= a->n)
        return rd_fail(r, "xform without file arguments would read standard input: give the "
                          "files, or use it after | in a pipe");
    if (ld->depth >= MAXDEPTH)
        return rd_fail(r, "!xform nested deeper than %d files", MAXDEPTH);
    for (int i = first; i < a->n; i++) {
        const char *p = a->v[i];
        char path[4096];
        snprintf(path, sizeof path, "%s", p);
        if (p[0] != '/' && access(path, R_OK) != 0) {
            /* not in the current directory: try the including file's */
            const char *inc = fname(ld->sc, r->file);
            const char *sl = strrchr(inc, '/');
            if (sl)
                snprintf(path, sizeof path, "%.*s/%s", (int)(sl - inc), inc, p);
        }
        char *text;
        size_t len;
        int rc = read_file_any(ld->sc, path, &text, &len);
        if (rc < 0)
            return lumx_fail_prefix(rc, "%s: line %llu: !xform", fname(ld->sc, r->file),
                                    (unsigned long long)r->line);
        uint32_t fi;
        if ((rc = add_file(ld->sc, path, &fi)) == 0) {
            ld->depth++;
            rc = parse_text(ld, text, len, fi, chain);
            ld->depth--;
        }
        free(text);
        if (rc < 0)
            return rc;
    }
    return 0;
}

static void xform_free(xform *x)
{
    free(x->xf);
    x->xf = NULL;
}

/* A `!` line: split into `|` stages; only genbox/xform first, xform after. */
static int run_command(loader *ld, reader *r, const char *cmd, size_t len, sink *out)
{
    const char *stage[MAXSTAGES];
    size_t slen[MAXSTAGES];
    int ns = 0, q = 0;
    size_t start = 0;
    for (size_t i = 0; i <= len; i++) {
        if (i < len && q) {
            if (cmd[i] == q)
                q = 0;
            continue;
        }
        if (i < len && (cmd[i] == '"' || cmd[i] == '\'')) {
            q = cmd[i];
            continue;
        }
        if (i == len || cmd[i] == '|') {
            if (ns == MAXSTAGES)
                return rd_fail(r, "more than %d stages in a pipe", MAXSTAGES);
            stage[ns] = cmd + start;
            slen[ns++] = i - start;
            start = i + 1;
        }
    }
    argv_t av[MAXSTAGES];
    xform xs[MAXSTAGES];
    memset(av, 0, sizeof av);
    memset(xs, 0, sizeof xs);
    int rc = 0;
    for (int s = 0; s < ns && rc == 0; s++) {
        rc = split_words(stage[s], slen[s], &av[s], r);
        if (rc == 0 && av[s].n == 0)
            rc = rd_fail(r, "empty command");
    }
    const char *prog = rc == 0 ? av[0].v[0] : "";
    const char *base = strrchr(prog, '/') ? strrchr(prog, '/') + 1 : prog;
    if (rc == 0 && strcmp(base, "genbox") && strcmp(base, "xform"))
        rc = rd_fail(r, "command \"%.60s\" is not run: lumx never executes scene commands "
                        "(natively understood: !genbox, !xform, each optionally followed "
                        "by | xform)",
                     prog);
    /* the chain from the last stage to the scene */
    sink *next = out;
    for (int s = ns - 1; s >= 1 && rc == 0; s--) {
        const char *b = strrchr(av[s].v[0], '/') ? strrchr(av[s].v[0], '/') + 1 : av[s].v[0];
        if (strcmp(b, "xform")) {
            rc = rd_fail(r, "only \"| xform\" may follow in a pipe, not \"%s\"", av[s].v[0]);
            break;
        }
        int files;
        xs[s].base.put = xform_put;
        xs[s].next = next;
        xs[s].sc = ld->sc;
        rc = parse_xform(r, &av[s], &xs[s], &files);
        if (rc == 0 && files < av[s].n)
            rc = rd_fail(r, "xform after | reads its input from the pipe: unexpected file \"%s\"",
                         av[s].v[files]);
        next = &xs[s].base;
    }
    if (rc == 0) {
        if (!strcmp(base, "genbox")) {
            rc = run_genbox(r, &av[0], ld->directive, next);
        } else {
            int files;
            xs[0].base.put = xform_put;
            xs[0].next = next;
            xs[0].sc = ld->sc;
            rc = parse_xform(r, &av[0], &xs[0], &files);
            if (rc == 0) {
                /* xform.c runs the whole input once per array element */
                int nxf = xs[0].nxf;
                xfm *all = xs[0].xf;
                for (int k = 0; k < nxf && rc == 0; k++) {
                    xs[0].xf = all + k;
                    xs[0].nxf = 1;
                    rc = xform_files(ld, r, &av[0], files, &xs[0].base);
                }
                xs[0].xf = all;
            }
        }
    }
    for (int s = 0; s < MAXSTAGES; s++) {
        free(av[s].buf);
        xform_free(&xs[s]);
    }
    return rc;
}

/* ---- the top level ---------------------------------------------------------------------- */

static int parse_text(loader *ld, const char *text, size_t len, uint32_t file, sink *out)
{
    reader r = {.p = text, .end = text + len, .line = 1, .file = file, .sc = ld->sc};
    int32_t saved_dir = ld->directive;
    int rc = 0;
    for (;;) {
        int c;
        do
            c = rd_getc(&r);
        while (c != EOF && isspace(c));
        if (c == EOF)
            break;
        if (c == '#') {
            const char *s = r.p;
            while (r.p < r.end && *r.p != '\n')
                r.p++;
            size_t n = (size_t)(r.p - s);
            if (n >= 10 && !strncmp(s, "@rfluxmtx", 9) && (s[9] == ' ' || s[9] == '\t')) {
                char *line = lumx_strndup(s + 9, n - 9);
                if (!line) {
                    rc = LUMX_ENOMEM;
                    break;
                }
                rc = parse_directive(ld, &r, line);
                free(line);
                if (rc < 0)
                    break;
            }
            continue;
        }
        if (c == '!') {
            /* fgetline(): a backslash before the newline continues the line */
            lumx_sbuf b;
            lumx_sbuf_init(&b);
            uint64_t line0 = r.line;
            while (r.p < r.end) {
                char ch = *r.p;
                if (ch == '\n') {
                    if (b.len && b.s[b.len - 1] == '\\') {
                        b.s[--b.len] = ' ';
                        b.len++;
                        r.p++;
                        r.line++;
                        continue;
                    }
                    break;
                }
                if (ch == 0) {
                    lumx_sbuf_free(&b);
                    return rd_fail(&r, "NUL byte in a command line");
                }
                lumx_sbuf_putc(&b, ch);
                r.p++;
            }
            if (b.err) {
                lumx_sbuf_free(&b);
                return LUMX_ENOMEM;
            }
            uint64_t line1 = r.line;
            r.line = line0;
            rc = run_command(ld, &r, b.s ? b.s : "", b.len, out);
            r.line = line1;
            lumx_sbuf_free(&b);
            if (rc < 0)
                break;
            continue;
        }
        r.p--;
        raw_obj o;
        rc = read_object(&r, &o);
        if (rc == 0) {
            o.directive = ld->directive;
            rc = out->put(out, &o);
        }
        raw_free(&o);
        if (rc < 0)
            break;
    }
    ld->directive = saved_dir;
    return rc;
}

static int add_file(lumx_scene *sc, const char *name, uint32_t *idx)
{
    if (sc->nfiles >= UINT32_MAX - 1)
        return lumx_fail(LUMX_ELIMIT, "too many scene files");
    LUMX_TRY(grow((void **)&sc->files, &sc->capfiles, sc->nfiles + 1, sizeof(char *)));
    if (!(sc->files[sc->nfiles] = lumx_strdup(name)))
        return LUMX_ENOMEM;
    *idx = (uint32_t)sc->nfiles++;
    return 0;
}

static int read_file_any(lumx_scene *sc, const char *path, char **text, size_t *len)
{
    lumx_stream *s;
    *text = NULL;
    LUMX_TRY(lumx_stream_open_read(&s, path, 0));
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    char buf[65536];
    int rc = 0;
    for (;;) {
        size_t got;
        if ((rc = lumx_stream_read(s, buf, sizeof buf, &got)) < 0)
            break;
        if (got && lumx_sbuf_add(&b, buf, got) < 0) {
            rc = LUMX_ENOMEM;
            break;
        }
        if (b.len > sc->budget) {
            rc = lumx_fail(LUMX_ELIMIT, "%s: scene file larger than the memory budget (%zu bytes)",
                           path, sc->budget);
            break;
        }
        if (got < sizeof buf)
            break;
    }
    lumx_stream_close(s);
    if (rc < 0) {
        lumx_sbuf_free(&b);
        return rc;
    }
    *text = lumx_sbuf_take(&b, len);
    if (!*text) {
        *text = lumx_strdup("");
        *len = 0;
        if (!*text)
            return LUMX_ENOMEM;
    }
    return 0;
}

int lumx_scene_new(lumx_scene **out)
{
    *out = lumx_calloc(1, sizeof **out);
    if (!*out)
        return LUMX_ENOMEM;
    lumx_opts o;
    lumx_opts_init(&o);
    (*out)->budget = lumx_opts_mem(&o);
    return 0;
}

void lumx_scene_free(lumx_scene *s)
{
    if (!s)
        return;
    for (size_t i = 0; i < s->nobj; i++) {
        free(s->obj[i].modname);
        free(s->obj[i].name);
        free(s->obj[i].args);
    }
    free(s->obj);
    for (size_t i = 0; i < s->nmat; i++) {
        free(s->mat[i].name);
        lumx_bsdf_free(s->mat[i].bsdf);
    }
    free(s->mat);
    for (size_t i = 0; i < s->nalias; i++)
        free(s->alias_name[i]);
    free(s->alias_name);
    free(s->alias_mat);
    free(s->dir);
    for (size_t i = 0; i < s->nfiles; i++)
        free(s->files[i]);
    free(s->files);
    free(s);
}

int lumx_scene_load_mem(lumx_scene *s, const char *text, size_t len, const char *name,
                        const lumx_opts *o)
{
    if (o)
        s->budget = lumx_opts_mem(o);
    uint32_t fi;
    LUMX_TRY(add_file(s, name ? name : "scene", &fi));
    loader ld = {.base = {.put = scene_put}, .sc = s, .depth = 0, .directive = -1};
    return parse_text(&ld, text, len, fi, &ld.base);
}

int lumx_scene_load(lumx_scene *s, const char *path, const lumx_opts *o)
{
    if (o)
        s->budget = lumx_opts_mem(o);
    char *text;
    size_t len;
    LUMX_TRY(read_file_any(s, path, &text, &len));
    int rc = lumx_scene_load_mem(s, text, len, !strcmp(path, "-") ? "stdin" : path, o);
    free(text);
    return rc;
}

void lumx_scene_get_info(const lumx_scene *s, lumx_scene_info *info)
{
    memset(info, 0, sizeof *info);
    info->nmaterials = s->nmat + s->nalias;
    int first = 1;
    for (size_t i = 0; i < s->nobj; i++) {
        const sc_object *o = &s->obj[i];
        if (o->type == SC_SOURCE) {
            info->nsources++;
            continue;
        }
        info->nsurfaces++;
        /* a point set bounding each primitive (spheres and friends padded) */
        double pad = 0;
        uint32_t npts = o->nargs / 3;
        if (o->type == SC_SPHERE || o->type == SC_BUBBLE) {
            pad = o->args[3];
            npts = 1;
        } else if (o->type == SC_CYLINDER || o->type == SC_TUBE) {
            pad = o->args[6];
            npts = 2;
        } else if (o->type == SC_CONE || o->type == SC_CUP) {
            pad = fmax(o->args[6], o->args[7]);
            npts = 2;
        } else if (o->type == SC_RING) {
            pad = o->args[7];
            npts = 1;
        }
        for (uint32_t k = 0; k < npts; k++)
            for (int a = 0; a < 3; a++) {
                double lo = o->args[3 * k + a] - pad, hi = o->args[3 * k + a] + pad;
                if (first || lo < info->bbox[a])
                    info->bbox[a] = lo;
                if (first || hi > info->bbox[3 + a])
                    info->bbox[3 + a] = hi;
                if (a == 2 && k + 1 == npts)
                    first = 0;
            }
    }
}

int lumx_scene_object_get(const lumx_scene *s, size_t i, lumx_scene_object *obj)
{
    if (i >= s->nobj)
        return lumx_fail(LUMX_EARG, "scene object %zu of %zu", i, s->nobj);
    const sc_object *o = &s->obj[i];
    obj->type = type_names[o->type];
    obj->modifier = o->modname;
    obj->name = o->name;
    obj->args = o->args;
    obj->nargs = o->nargs;
    obj->file = fname(s, o->file);
    obj->line = o->line;
    return 0;
}

/* ---- sensor files ------------------------------------------------------------------------- */

int lumx_points_parse(const char *text, size_t len, const char *name, double **pts, uint64_t *n,
                      const lumx_opts *o)
{
    *pts = NULL;
    *n = 0;
    size_t cap = 0;
    double *v = NULL;
    uint64_t line = 0;
    size_t i = 0;
    size_t budget = o ? lumx_opts_mem(o) : SIZE_MAX;
    while (i < len) {
        line++;
        size_t e = i;
        while (e < len && text[e] != '\n')
            e++;
        const char *p = text + i, *end = text + e;
        i = e + 1;
        while (p < end && isspace((unsigned char)*p))
            p++;
        if (p == end || *p == '#')
            continue;
        double x[6];
        int k = 0;
        while (k < 6) {
            while (p < end && isspace((unsigned char)*p))
                p++;
            if (p == end)
                break;
            char w[64];
            size_t wl = 0;
            while (p < end && !isspace((unsigned char)*p) && wl < sizeof w - 1)
                w[wl++] = *p++;
            w[wl] = 0;
            if (parse_real(w, &x[k]) < 0) {
                free(v);
                return lumx_fail(LUMX_EFORMAT, "%s: line %llu: expected a number, got \"%.30s\"",
                                 name, (unsigned long long)line, w);
            }
            k++;
        }
        if (k < 6) {
            free(v);
            return lumx_fail(LUMX_EFORMAT,
                             "%s: line %llu: expected 6 numbers (x y z dx dy dz), got %d", name,
                             (unsigned long long)line, k);
        }
        double l = sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]);
        if (!(l > 0)) {
            free(v);
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: zero direction", name,
                             (unsigned long long)line);
        }
        for (int a = 3; a < 6; a++)
            x[a] /= l;
        if ((*n + 1) * 48 > budget) {
            free(v);
            return lumx_fail(LUMX_ELIMIT, "%s: line %llu: more sensors than the memory budget allows",
                             name, (unsigned long long)line);
        }
        if (*n + 1 > cap) {
            size_t nc = cap ? cap * 2 : 64;
            double *q = lumx_realloc(v, nc * 6 * sizeof(double));
            if (!q) {
                free(v);
                return LUMX_ENOMEM;
            }
            v = q;
            cap = nc;
        }
        memcpy(v + 6 * *n, x, sizeof x);
        (*n)++;
    }
    if (!*n) {
        free(v);
        return lumx_fail(LUMX_EFORMAT, "%s: no sensors", name);
    }
    *pts = v;
    return 0;
}

int lumx_points_read(const char *path, double **pts, uint64_t *n, const lumx_opts *o)
{
    lumx_scene tmp;
    memset(&tmp, 0, sizeof tmp);
    tmp.budget = o ? lumx_opts_mem(o) : (size_t)1 << 30;
    char *text;
    size_t len;
    LUMX_TRY(read_file_any(&tmp, path, &text, &len));
    int rc = lumx_points_parse(text, len, !strcmp(path, "-") ? "stdin" : path, pts, n, o);
    free(text);
    return rc;
}

/* fnmatch is used by the tracer to select window groups */
int lumx_sc_match(const char *patterns, const char *a, const char *b);
int lumx_sc_match(const char *patterns, const char *a, const char *b)
{
    char pat[MAXWORD];
    const char *p = patterns;
    while (*p) {
        const char *q = strchr(p, ',');
        size_t n = q ? (size_t)(q - p) : strlen(p);
        snprintf(pat, sizeof pat, "%.*s", (int)LUMX_MIN(n, sizeof pat - 1), p);
        if (pat[0] && ((a && fnmatch(pat, a, 0) == 0) || (b && fnmatch(pat, b, 0) == 0)))
            return 1;
        p += n;
        if (*p == ',')
            p++;
    }
    return 0;
}
