/* SPDX-License-Identifier: MIT */
/*
 * Radiance views: option parsing, view files, validation and view rays.
 *
 * The geometry follows Radiance's src/common/image.c (setview, viewray,
 * viewloc, normaspect) and vwrays.c (pixel order and the aft-plane scaling
 * of directions), so that `lumx view rays` gives the rays vwrays gives.
 * FTINY is Radiance's 1e-6 and normalize() uses its first-order shortcut for
 * vectors already within 1e-6 of unit length: results agree with Radiance's
 * to the last bit of a double, not only to float precision.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_view.h"

#define FTINY 1e-6
#define VIEW_MAX_LINE (1u << 16)
#define VIEW_MAX_HEADER (16u << 20)

void lumx_view_init(lumx_view *v)
{
    memset(v, 0, sizeof *v);
    v->type = LUMX_VIEW_PERSPECTIVE;
    v->vdir[1] = 1;
    v->vup[2] = 1;
    v->vdist = 1;
    v->horiz = 45;
    v->vert = 45;
}

/* ---- vectors (Radiance's fvect semantics) ---------------------------------- */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(double r[3], const double a[3], const double b[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(r, t, sizeof t);
}

/* Normalise in place, return the old length (0 leaves v alone).  Within
 * FTINY of unit length Radiance uses len = (1 + d)/2 and 1/len = 2 - len. */
static double normalize3(double v[3])
{
    double d = dot3(v, v), len;
    if (d == 0.0)
        return 0.0;
    if (d <= 1.0 + FTINY && d >= 1.0 - FTINY) {
        len = 0.5 + 0.5 * d;
        d = 2.0 - len;
    } else {
        len = sqrt(d);
        d = 1.0 / len;
    }
    v[0] *= d;
    v[1] *= d;
    v[2] *= d;
    return len;
}

/* ---- parsing ------------------------------------------------------------------ */

static int parse_num(const char *s, double *out)
{
    if (!s || !*s)
        return -1;
    char *e;
    errno = 0;
    double d = strtod(s, &e);
    if (e == s || *e || errno == ERANGE || !isfinite(d))
        return -1;
    /* strtod also takes hex floats and "infinity"; Radiance's isflt does not */
    for (const char *p = s; *p; p++)
        if (!strchr("0123456789+-.eE", *p))
            return -1;
    *out = d;
    return 0;
}

static int known_type(int c)
{
    return c == LUMX_VIEW_PERSPECTIVE || c == LUMX_VIEW_PARALLEL || c == LUMX_VIEW_ANGULAR ||
           c == LUMX_VIEW_HEMISPHERE || c == LUMX_VIEW_PLANISPHERE || c == LUMX_VIEW_CYLINDRICAL;
}

static int load_file(lumx_view *v, const char *path, int *found, uint32_t *w, uint32_t *h,
                     int depth);

/* Apply the option at av[0].  Returns entries used (>= 1), 0 when av[0] is
 * not a view option lumx applies here, <0 on a bad value.  `vf` > 0 allows
 * -vf (its value is the nesting depth left). */
static int apply_opt(lumx_view *v, int ac, char *const *av, int vf, const char *name)
{
    const char *o = av[0];
    if (o[0] != '-' || o[1] != 'v' || !o[2])
        return 0;
    int nv;
    switch (o[2]) {
    case 't':
        if (!o[3] || o[4])
            return 0;
        if (!known_type((unsigned char)o[3]))
            return lumx_fail(LUMX_EARG, "%s: %s: unknown view type '%c' (v, l, a, h, s or c)",
                             name, o, o[3]);
        v->type = (lumx_view_type)o[3];
        return 1;
    case 'p':
    case 'd':
    case 'u': nv = 3; break;
    case 'h':
    case 'v':
    case 'o':
    case 'a':
    case 's':
    case 'l': nv = 1; break;
    case 'f':
        if (o[3] || vf <= 0)
            return 0;
        if (ac < 2)
            return lumx_fail(LUMX_EARG, "%s: -vf: expected a file name", name);
        LUMX_TRY(load_file(v, av[1], NULL, NULL, NULL, vf - 1));
        return 2;
    default: return 0;
    }
    if (o[3])
        return 0;
    double x[3];
    for (int i = 0; i < nv; i++)
        if (i + 1 >= ac || parse_num(av[i + 1], &x[i]) < 0)
            return lumx_fail(LUMX_EARG, "%s: %s: expected %d number%s%s%s%s", name, o, nv,
                             nv > 1 ? "s" : "", i + 1 < ac ? ", got \"" : "",
                             i + 1 < ac ? av[i + 1] : "", i + 1 < ac ? "\"" : "");
    switch (o[2]) {
    case 'p': memcpy(v->vp, x, sizeof x); break;
    case 'd':
        memcpy(v->vdir, x, sizeof x);
        v->vdist = 1;
        break;
    case 'u': memcpy(v->vup, x, sizeof x); break;
    case 'h': v->horiz = x[0]; break;
    case 'v': v->vert = x[0]; break;
    case 'o': v->vfore = x[0]; break;
    case 'a': v->vaft = x[0]; break;
    case 's': v->hoff = x[0]; break;
    case 'l': v->voff = x[0]; break;
    }
    v->ready = 0;
    return nv + 1;
}

/* Program names whose header lines carry views (Radiance's isview()). */
static int view_line_start(const char *tok, size_t n)
{
    static const char *names[] = {"VIEW=", "rpict", "rvu", "rpiece", "rxpiece", "pinterp", "rview",
                                  "vwrays"};
    const char *base = tok;
    for (size_t i = 0; i < n; i++)
        if (tok[i] == '/')
            base = tok + i + 1;
    size_t bn = n - (size_t)(base - tok);
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        size_t k = strlen(names[i]);
        if (bn >= k && !memcmp(base, names[i], k))
            return 1;
    }
    return 0;
}

static int parse_depth(lumx_view *v, const char *text, int strict, const char *name, int depth)
{
    if (!name)
        name = "view";
    size_t len = strlen(text);
    char *buf = lumx_malloc(len + 1);
    char **tok = buf ? lumx_malloc_array(len / 2 + 2, sizeof *tok) : NULL;
    if (!tok) {
        free(buf);
        return LUMX_ENOMEM;
    }
    memcpy(buf, text, len + 1);
    int nt = 0;
    for (char *p = buf; *p;) {
        while (*p && isspace((unsigned char)*p))
            p++;
        if (!*p)
            break;
        tok[nt++] = p;
        while (*p && !isspace((unsigned char)*p))
            p++;
        if (*p)
            *p++ = 0;
    }
    int i = 0, nopt = 0, rc = 0;
    /* "VIEW=" glued to the first option ("VIEW=-vtv ...") */
    if (nt > 0 && !strncmp(tok[0], "VIEW=", 5)) {
        if (tok[0][5])
            tok[0] += 5;
        else
            i = 1;
    } else if (nt > 0 && tok[0][0] != '-' && view_line_start(tok[0], strlen(tok[0]))) {
        i = 1;
    }
    while (i < nt) {
        int n = apply_opt(v, nt - i, tok + i, strict ? depth : 0, name);
        if (n < 0) {
            rc = n;
            break;
        }
        if (n == 0) {
            if (strict) {
                rc = lumx_fail(LUMX_EARG, "%s: \"%s\" is not a view option (-vt? -vp -vd -vu -vh "
                                          "-vv -vs -vl -vo -va -vf)",
                               name, tok[i]);
                break;
            }
            i++;
            continue;
        }
        nopt++;
        i += n;
    }
    free(tok);
    free(buf);
    return rc < 0 ? rc : nopt;
}

int lumx_view_parse(lumx_view *v, const char *text, int strict, const char *name)
{
    return parse_depth(v, text, strict, name, 8);
}

int lumx_view_parse_argv(lumx_view *v, int argc, char *const *argv)
{
    if (argc < 1 || !argv[0])
        return 0;
    return apply_opt(v, argc, argv, 8, argv[0]);
}

static int parse_resolution(const char *l, uint32_t *w, uint32_t *h)
{
    char ya[3], xa[3];
    unsigned long long y, x;
    int n = 0;
    if (sscanf(l, "%2s %llu %2s %llu %n", ya, &y, xa, &x, &n) != 4 || l[n])
        return -1;
    if (strcmp(ya, "-Y") || strcmp(xa, "+X") || !x || !y || x > (1u << 20) || y > (1u << 20))
        return -1;
    *w = (uint32_t)x;
    *h = (uint32_t)y;
    return 0;
}

static int load_file(lumx_view *v, const char *path, int *found, uint32_t *w, uint32_t *h,
                     int depth)
{
    if (found)
        *found = 0;
    if (w)
        *w = 0;
    if (h)
        *h = 0;
    if (depth <= 0)
        return lumx_fail(LUMX_ELIMIT, "%s: view files nested too deeply", path);
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_read(&s, path, 0));
    int rc = 0, nview = 0, blank = 0;
    uint64_t line = 0;
    for (;;) {
        const char *l;
        size_t len;
        rc = lumx_stream_getline(s, VIEW_MAX_LINE, &l, &len);
        if (rc <= 0)
            break;
        line++;
        if (lumx_stream_tell(s) > VIEW_MAX_HEADER) {
            rc = lumx_fail(LUMX_ELIMIT, "%s: header longer than 16 MiB", path);
            break;
        }
        if (len == 0 || (len == 1 && l[0] == '\r')) {
            blank = 1;
            rc = 0;
            break;
        }
        if (memchr(l, 0, len)) {
            rc = lumx_fail(LUMX_EFORMAT, "%s: line %llu: binary data where a view or header line "
                                         "was expected",
                           path, (unsigned long long)line);
            break;
        }
        const char *p = l;
        while (*p == ' ' || *p == '\t')
            p++;
        size_t tl = strcspn(p, " \t\r");
        if (!tl || !view_line_start(p, tl))
            continue;
        char where[600];
        snprintf(where, sizeof where, "%s: line %llu", path, (unsigned long long)line);
        int n = parse_depth(v, l, 0, where, depth);
        if (n < 0) {
            rc = n;
            break;
        }
        if (n > 0)
            nview++;
    }
    if (rc == 0 && blank && (w || h)) {
        /* a picture: the resolution string follows the header */
        const char *l;
        size_t len;
        uint32_t pw = 0, ph = 0;
        int r2 = lumx_stream_getline(s, 256, &l, &len);
        if (r2 == 1 && parse_resolution(l, &pw, &ph) == 0) {
            if (w)
                *w = pw;
            if (h)
                *h = ph;
        }
        lumx_errclear();
    }
    lumx_stream_close(s);
    if (rc < 0)
        return rc;
    if (found)
        *found = nview;
    if (!nview)
        return lumx_fail(LUMX_EFORMAT, "%s: no view in file (expected a line starting with rvu, "
                                       "rpict or VIEW=)",
                         path);
    return 0;
}

int lumx_view_load(lumx_view *v, const char *path, int *found, uint32_t *width, uint32_t *height)
{
    return load_file(v, path, found, width, height, 8);
}

/* ---- setup ----------------------------------------------------------------------- */

static int vfinite(const double a[3])
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

int lumx_view_setup(lumx_view *v)
{
    v->ready = 0;
    if (!vfinite(v->vp) || !vfinite(v->vdir) || !vfinite(v->vup) || !isfinite(v->horiz) ||
        !isfinite(v->vert) || !isfinite(v->hoff) || !isfinite(v->voff) || !isfinite(v->vfore) ||
        !isfinite(v->vaft) || !isfinite(v->vdist))
        return lumx_fail(LUMX_EARG, "view: a non-finite value");
    if (!known_type(v->type))
        return lumx_fail(LUMX_EARG, "view: unknown view type '%c'", (int)v->type);
    if (v->vfore < -FTINY || v->vaft < -FTINY || (v->vaft > FTINY && v->vaft <= v->vfore))
        return lumx_fail(LUMX_EARG, "view: illegal fore/aft clipping plane (-vo %g -va %g: need "
                                    "0 <= -vo, and -va = 0 or -va > -vo)",
                         v->vfore, v->vaft);
    if (v->vdist <= FTINY)
        return lumx_fail(LUMX_EARG, "view: illegal view distance");
    double vd[3] = {v->vdir[0], v->vdir[1], v->vdir[2]};
    double vu[3] = {v->vup[0], v->vup[1], v->vup[2]};
    double len = normalize3(vd);
    if (len == 0.0)
        return lumx_fail(LUMX_EARG, "view: zero view direction (-vd 0 0 0)");
    if (normalize3(vu) == 0.0)
        return lumx_fail(LUMX_EARG, "view: zero view up vector (-vu 0 0 0)");
    double hv[3], vv[3];
    cross3(hv, vd, vu);
    if (normalize3(hv) == 0.0)
        return lumx_fail(LUMX_EARG, "view: view up (-vu %g %g %g) parallel to view direction "
                                    "(-vd %g %g %g)",
                         v->vup[0], v->vup[1], v->vup[2], v->vdir[0], v->vdir[1], v->vdir[2]);
    cross3(vv, hv, vd);
    const double H = v->horiz, V = v->vert;
    char t = (char)v->type;
#define BAD_H(cond, range)                                                                     \
    if (cond)                                                                                  \
    return lumx_fail(LUMX_EARG, "view: illegal horizontal view size -vh %g for -vt%c (%s)", H, \
                     t, range)
#define BAD_V(cond, range)                                                                     \
    if (cond)                                                                                  \
    return lumx_fail(LUMX_EARG, "view: illegal vertical view size -vv %g for -vt%c (%s)", V,   \
                     t, range)
    BAD_H(H <= FTINY, "must be > 0");
    BAD_V(V <= FTINY, "must be > 0");
    double hn, vn;
    switch (v->type) {
    case LUMX_VIEW_PARALLEL:
        hn = H;
        vn = V;
        break;
    case LUMX_VIEW_PERSPECTIVE:
        BAD_H(H >= 180.0 - FTINY, "must be < 180 degrees");
        BAD_V(V >= 180.0 - FTINY, "must be < 180 degrees");
        hn = 2.0 * tan(H * (M_PI / 360.));
        vn = 2.0 * tan(V * (M_PI / 360.));
        break;
    case LUMX_VIEW_CYLINDRICAL:
        BAD_H(H > 360.0 + FTINY, "must be <= 360 degrees");
        BAD_V(V >= 180.0 - FTINY, "must be < 180 degrees");
        hn = H * (M_PI / 180.0);
        vn = 2.0 * tan(V * (M_PI / 360.));
        break;
    case LUMX_VIEW_ANGULAR:
        BAD_H(H > 360.0 + FTINY, "must be <= 360 degrees");
        BAD_V(V > 360.0 + FTINY, "must be <= 360 degrees");
        hn = H * (M_PI / 180.0);
        vn = V * (M_PI / 180.0);
        break;
    case LUMX_VIEW_HEMISPHERE:
        BAD_H(H > 180.0 + FTINY, "must be <= 180 degrees");
        BAD_V(V > 180.0 + FTINY, "must be <= 180 degrees");
        hn = 2.0 * sin(H * (M_PI / 360.));
        vn = 2.0 * sin(V * (M_PI / 360.));
        break;
    default: /* LUMX_VIEW_PLANISPHERE */
        BAD_H(H >= 360.0 - FTINY, "must be < 360 degrees");
        BAD_V(V >= 360.0 - FTINY, "must be < 360 degrees");
        hn = 2. * sin(H * (M_PI / 360.)) / (1.0 + cos(H * (M_PI / 360.)));
        vn = 2. * sin(V * (M_PI / 360.)) / (1.0 + cos(V * (M_PI / 360.)));
        break;
    }
#undef BAD_H
#undef BAD_V
    /* angular and planispheric views keep unit image vectors; the cylinder
     * scales only the vertical one */
    if (v->type != LUMX_VIEW_ANGULAR && v->type != LUMX_VIEW_PLANISPHERE) {
        if (v->type != LUMX_VIEW_CYLINDRICAL)
            for (int k = 0; k < 3; k++)
                hv[k] *= hn;
        for (int k = 0; k < 3; k++)
            vv[k] *= vn;
    }
    memcpy(v->vdir, vd, sizeof vd);
    memcpy(v->vup, vu, sizeof vu);
    memcpy(v->hvec, hv, sizeof hv);
    memcpy(v->vvec, vv, sizeof vv);
    v->vdist *= len;
    v->hn2 = hn * hn;
    v->vn2 = vn * vn;
    v->ready = 1;
    return 0;
}

double lumx_view_aspect(const lumx_view *v) { return sqrt(v->vn2 / v->hn2); }

int lumx_view_resolution(const lumx_view *v, double *pa, uint32_t *width, uint32_t *height)
{
    if (!v->ready)
        return lumx_fail(LUMX_EARG, "view: not set up");
    if (!*width || !*height || *width > (1u << 20) || *height > (1u << 20))
        return lumx_fail(LUMX_EARG, "view: resolution %u x %u (each must be 1..1048576)", *width,
                         *height);
    double va = lumx_view_aspect(v);
    double x = *width, y = *height;
    if (!isfinite(*pa))
        return lumx_fail(LUMX_EARG, "view: non-finite pixel aspect");
    if (*pa <= FTINY) {
        *pa = va * x / y;
        return 0;
    }
    /* Radiance assigns to int: truncation of a value that is >= 0.5 */
    if (va * x > *pa * y)
        x = floor(y / va * *pa + .5);
    else
        y = floor(x * va / *pa + .5);
    if (!(x >= 1) || !(y >= 1) || x > (1u << 20) || y > (1u << 20))
        return lumx_fail(LUMX_EARG, "view: pixel aspect %g leaves a %g x %g picture", *pa, x, y);
    *width = (uint32_t)x;
    *height = (uint32_t)y;
    return 0;
}

/* ---- rays -------------------------------------------------------------------------- */

static void along(double out[3], const double a[3], double za, double x, const double h[3],
                  double y, const double vv[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = za * a[k] + x * h[k] + y * vv[k];
}

/* Radiance's viewray: returns the aft distance (>= 0, 0 = none) or -1. */
static double view_ray(const lumx_view *v, double x, double y, double org[3], double dir[3])
{
    double d, z;
    x += v->hoff - 0.5;
    y += v->voff - 0.5;
    const double aft = v->vaft > FTINY ? v->vaft - v->vfore : 0.0;
    switch (v->type) {
    case LUMX_VIEW_PARALLEL:
        for (int k = 0; k < 3; k++)
            org[k] = v->vp[k] + v->vfore * v->vdir[k] + x * v->hvec[k] + y * v->vvec[k];
        memcpy(dir, v->vdir, 3 * sizeof *dir);
        return aft;
    case LUMX_VIEW_PERSPECTIVE:
        along(dir, v->vdir, 1.0, x, v->hvec, y, v->vvec);
        for (int k = 0; k < 3; k++)
            org[k] = v->vp[k] + v->vfore * dir[k];
        d = normalize3(dir);
        return aft * d;
    case LUMX_VIEW_HEMISPHERE:
        z = 1.0 - x * x * v->hn2 - y * y * v->vn2;
        if (z < 0.0)
            return -1.0;
        z = sqrt(z);
        along(dir, v->vdir, z, x, v->hvec, y, v->vvec);
        break;
    case LUMX_VIEW_CYLINDRICAL:
        d = x * v->horiz * (M_PI / 180.0);
        z = cos(d);
        x = sin(d);
        along(dir, v->vdir, z, x, v->hvec, y, v->vvec);
        for (int k = 0; k < 3; k++)
            org[k] = v->vp[k] + v->vfore * dir[k];
        d = normalize3(dir);
        return aft * d;
    case LUMX_VIEW_ANGULAR:
        x *= (1.0 / 180.0) * v->horiz;
        y *= (1.0 / 180.0) * v->vert;
        d = x * x + y * y;
        if (d > 1.0)
            return -1.0;
        d = sqrt(d);
        z = cos(M_PI * d);
        d = d <= FTINY ? M_PI : sqrt(1.0 - z * z) / d;
        x *= d;
        y *= d;
        along(dir, v->vdir, z, x, v->hvec, y, v->vvec);
        break;
    case LUMX_VIEW_PLANISPHERE:
        x *= sqrt(v->hn2);
        y *= sqrt(v->vn2);
        d = x * x + y * y;
        z = (1. - d) / (1. + d);
        x *= (1. + z);
        y *= (1. + z);
        along(dir, v->vdir, z, x, v->hvec, y, v->vvec);
        break;
    default: return -1.0;
    }
    for (int k = 0; k < 3; k++)
        org[k] = v->vp[k] + v->vfore * dir[k];
    return aft;
}

int lumx_view_ray(const lumx_view *v, double x, double y, double org[3], double dir[3],
                  double *maxlen)
{
    double d = v->ready ? view_ray(v, x, y, org, dir) : -1.0;
    if (d < -FTINY) {
        memset(org, 0, 3 * sizeof *org);
        memset(dir, 0, 3 * sizeof *dir);
        if (maxlen)
            *maxlen = 0;
        return 0;
    }
    if (maxlen)
        *maxlen = d > 0 ? d : 0;
    return 1;
}

void lumx_view_pixel_pos(uint32_t width, uint32_t height, uint64_t index, double *x, double *y)
{
    uint64_t row = index / width, col = index % width;
    /* Radiance's pix2loc for the standard -Y +X orientation */
    *x = ((double)col + .5) / width;
    *y = ((double)(height - 1 - row) + .5) / height;
}

int lumx_view_pixel_ray(const lumx_view *v, uint32_t width, uint32_t height, uint64_t index,
                        double org[3], double dir[3])
{
    double x, y, d;
    lumx_view_pixel_pos(width, height, index, &x, &y);
    if (!lumx_view_ray(v, x, y, org, dir, &d))
        return 0;
    if (d > FTINY)
        for (int k = 0; k < 3; k++)
            dir[k] *= d;
    return 1;
}

/* ---- formatting and location ---------------------------------------------------------- */

size_t lumx_view_format(const lumx_view *v, char *buf, size_t size)
{
    /* numbers in their shortest exact form, as everywhere in headers */
    const double x[] = {v->vp[0],   v->vp[1],   v->vp[2],   v->vdir[0] * v->vdist,
                        v->vdir[1] * v->vdist,  v->vdir[2] * v->vdist, v->vup[0],
                        v->vup[1],  v->vup[2],  v->horiz,   v->vert,   v->vfore,
                        v->vaft,    v->hoff,    v->voff};
    static const char *const key[] = {" -vp ", " ", " ", " -vd ", " ", " ", " -vu ", " ", " ",
                                      " -vh ", " -vv ", " -vo ", " -va ", " -vs ", " -vl "};
    char num[LUMX_NUM_BUF];
    size_t n = 0;
    int k = snprintf(buf, size, "-vt%c", (char)v->type);
    for (size_t i = 0; k >= 0 && i < sizeof x / sizeof x[0]; i++) {
        n += (size_t)k;
        k = snprintf(n < size ? buf + n : NULL, n < size ? size - n : 0, "%s%s", key[i],
                     lumx_num_shortest(x[i], num));
    }
    return k < 0 ? 0 : n + (size_t)k;
}

int lumx_view_locate(const lumx_view *v, const double p[3], double ip[3])
{
    if (!v->ready)
        return 0;
    double disp[3] = {p[0] - v->vp[0], p[1] - v->vp[1], p[2] - v->vp[2]}, d, d2;
    int beyond = 0;
    switch (v->type) {
    case LUMX_VIEW_PARALLEL: ip[2] = dot3(disp, v->vdir) - v->vfore; break;
    case LUMX_VIEW_PERSPECTIVE:
        d = dot3(disp, v->vdir);
        beyond = v->vaft > FTINY && d >= v->vaft;
        ip[2] = sqrt(dot3(disp, disp));
        if (d < -FTINY) { /* behind: fold the pyramid */
            ip[2] = -ip[2];
            d = -d;
        } else if (d <= FTINY) {
            return 0;
        }
        d = 1.0 / d;
        for (int k = 0; k < 3; k++)
            disp[k] *= d;
        if (ip[2] < 0.0)
            d = -d;
        ip[2] *= (1.0 - v->vfore * d);
        break;
    case LUMX_VIEW_HEMISPHERE:
        d = normalize3(disp);
        ip[2] = (dot3(disp, v->vdir) < 0.0 ? -d : d) - v->vfore;
        break;
    case LUMX_VIEW_CYLINDRICAL:
        d = dot3(disp, v->hvec);
        d2 = dot3(disp, v->vdir);
        ip[0] = 180.0 / M_PI * atan2(d, d2) / v->horiz + 0.5 - v->hoff;
        d2 = d * d + d2 * d2;
        if (d2 <= FTINY * FTINY)
            return 0;
        beyond = v->vaft > FTINY && d2 >= v->vaft * v->vaft;
        d = 1.0 / sqrt(d2);
        ip[1] = dot3(disp, v->vvec) * d / v->vn2 + 0.5 - v->voff;
        ip[2] = sqrt(dot3(disp, disp)) * (1.0 - v->vfore * d);
        goto gotall;
    case LUMX_VIEW_ANGULAR:
        ip[0] = 0.5 - v->hoff;
        ip[1] = 0.5 - v->voff;
        ip[2] = normalize3(disp) - v->vfore;
        d = dot3(disp, v->vdir);
        if (d >= 1.0 - FTINY)
            goto gotall;
        if (d <= -(1.0 - FTINY)) {
            ip[0] += 180.0 / v->horiz;
            goto gotall;
        }
        d = (180.0 / M_PI) * acos(d) / sqrt(1.0 - d * d);
        ip[0] += dot3(disp, v->hvec) * d / v->horiz;
        ip[1] += dot3(disp, v->vvec) * d / v->vert;
        goto gotall;
    case LUMX_VIEW_PLANISPHERE:
        ip[0] = 0.5 - v->hoff;
        ip[1] = 0.5 - v->voff;
        ip[2] = normalize3(disp) - v->vfore;
        d = dot3(disp, v->vdir);
        if (d >= 1.0 - FTINY)
            goto gotall;
        if (d <= -(1.0 - FTINY))
            return 0;
        ip[0] += dot3(disp, v->hvec) / ((1. + d) * sqrt(v->hn2));
        ip[1] += dot3(disp, v->vvec) / ((1. + d) * sqrt(v->vn2));
        goto gotall;
    default: return 0;
    }
    ip[0] = dot3(disp, v->hvec) / v->hn2 + 0.5 - v->hoff;
    ip[1] = dot3(disp, v->vvec) / v->vn2 + 0.5 - v->voff;
gotall:
    if (ip[2] <= 0.0)
        return 0;
    if (v->type != LUMX_VIEW_PERSPECTIVE && v->type != LUMX_VIEW_CYLINDRICAL)
        beyond = v->vaft > FTINY && ip[2] >= v->vaft - v->vfore;
    if (beyond)
        return 0;
    return !(ip[0] <= 0.0 || ip[0] >= 1.0 || ip[1] <= 0.0 || ip[1] >= 1.0);
}
