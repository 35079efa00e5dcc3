/* SPDX-License-Identifier: MIT */
/*
 * Internals of the tracer: geometry and BVH (trace_geom.c), sampling
 * (trace_sample.c), materials and estimators (trace_run.c).  Not installed.
 */
#ifndef TRACE_INTERNAL_H
#define TRACE_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "../../formats/fmt_scene.h"
#include "../common/lumx_internal.h"
#include "lumx/lumx_basis.h"
#include "lumx/lumx_trace.h"

/* ---- vectors ------------------------------------------------------------------ */
static inline double v_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void v_cross(double *c, const double *a, const double *b)
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    c[0] = t[0];
    c[1] = t[1];
    c[2] = t[2];
}
static inline void v_sub(double *c, const double *a, const double *b)
{
    c[0] = a[0] - b[0];
    c[1] = a[1] - b[1];
    c[2] = a[2] - b[2];
}
static inline void v_madd(double *c, const double *a, double s, const double *b)
{
    c[0] = a[0] + s * b[0];
    c[1] = a[1] + s * b[1];
    c[2] = a[2] + s * b[2];
}
static inline double v_norm(double *a)
{
    double l = sqrt(v_dot(a, a));
    if (l > 0) {
        a[0] /= l;
        a[1] /= l;
        a[2] /= l;
    }
    return l;
}
static inline double v_maxabs(const double *a)
{
    return fmax(fabs(a[0]), fmax(fabs(a[1]), fabs(a[2])));
}

/* An orthonormal basis around unit n without branches on near-axis cases
 * (Duff et al., "Building an orthonormal basis, revisited", JCGT 2017). */
static inline void tr_tangent_frame(const double *n, double *u, double *w)
{
    double sg = copysign(1.0, n[2]);
    double a = -1.0 / (sg + n[2]), b = n[0] * n[1] * a;
    u[0] = 1 + sg * n[0] * n[0] * a;
    u[1] = sg * b;
    u[2] = -sg * n[0];
    w[0] = b;
    w[1] = sg + n[1] * n[1] * a;
    w[2] = -n[1];
}

/* ---- primitives and the BVH -------------------------------------------------------- */

enum {
    TP_CONVEX = 1, /* polygon: convex, edge-function test */
    TP_TRANSP = 2, /* shadow rays pass it, attenuated (glass, pure transmission) */
};

typedef struct tr_prim {
    uint8_t type;  /* sc_type */
    uint8_t flags;
    uint8_t ax;    /* polygon: axis dropped for the 2D test */
    int8_t inward; /* bubble, tube, cup: normals point in */
    int32_t mat;   /* -1 = void */
    int32_t group; /* window group, -1 = none */
    uint32_t obj;  /* scene object */
    double n[3];   /* plane normal (polygon, ring), cylinder/cone unit axis */
    double d;      /* plane offset; cone/cylinder length */
    double c[3];   /* sphere/ring centre, cylinder/cone base point */
    double r0, r1; /* radii */
    double ext;    /* polygon extent, for tolerances */
    uint32_t v0, nv; /* polygon vertices in the vertex array */
    double area;
    double bmin[3], bmax[3];
} tr_prim;

typedef struct tr_node {
    double bmin[3], bmax[3];
    uint32_t left;  /* inner: first child (right = left + 1); leaf: first prim index */
    uint32_t count; /* 0 = inner */
} tr_node;

typedef struct tr_geom {
    tr_prim *prim;
    size_t nprim;
    double *vert; /* polygon vertices, 3 doubles each */
    size_t nvert;
    uint32_t *order; /* BVH leaf order -> prim */
    tr_node *node;
    size_t nnode;
    double scale; /* largest coordinate magnitude: relative epsilons */
    double eps;   /* scale * 1e-9 */
} tr_geom;

typedef struct tr_hit {
    double t;
    uint32_t prim;
    double p[3];
    double n[3]; /* geometric normal, unit, as the primitive defines it (outward) */
} tr_hit;

/* Build from scene objects; `keep(obj, ud)` decides which surfaces enter. */
int tr_geom_build(tr_geom *g, const lumx_scene *sc, int (*keep)(const sc_object *o, size_t i,
                                                                void *ud),
                  void *ud, const int32_t *group_of);
void tr_geom_free(tr_geom *g);
/* Nearest hit with tmin < t < tmax, skipping prim `skip` (planar origin
 * surface; UINT32_MAX = none).  1 = hit. */
int tr_intersect(const tr_geom *g, const double *o, const double *d, double tmin, double tmax,
                 uint32_t skip, tr_hit *h);
/* Shadow rays: 1 as soon as an opaque primitive (not TP_TRANSP) is met in
 * (tmin, tmax); else 0, with the TP_TRANSP hits (at most `max`, unordered)
 * in hits[] and their count in *nhits (more than max: reported blocked). */
int tr_occluded(const tr_geom *g, const double *o, const double *d, double tmin, double tmax,
                uint32_t skip, tr_hit *hits, int max, int *nhits);
/* Unit normal of primitive p at point q (outward as defined). */
void tr_prim_normal(const tr_prim *p, const double *q, double *n);
/* Intersect one primitive (for window pdf evaluation); 1 = hit, *t set. */
int tr_prim_hit(const tr_geom *g, const tr_prim *p, const double *o, const double *d, double tmin,
                double tmax, double *t);

/* Materials (trace_run.c): whether shadow rays pass m (glass, pure specular
 * trans), and the straight-through transmission of m for direction d at a
 * surface of geometric normal gn (Radiance's glass.c / normal.c). */
int tr_mat_transparent(const sc_material *m);
void tr_transmission(const sc_material *m, const double *d, const double *gn, double ts[3]);
/* The diffuse reflectance of m for a ray of direction d meeting geometric
 * normal gn, and the normal on the side the ray came from; 0 when m does
 * not reflect diffusely (black, a light source, glass). */
int tr_diffuse(const sc_material *m, const double *d, const double *gn, double rd[3],
               double n[3]);

/* ---- Klems BSDF surfaces (trace_klems.c) --------------------------------------------- */

typedef struct tr_klems tr_klems;

/* A BSDF surface met by a ray: its frame, the side the light leaves on (0
 * the front, where the normal points; 1 the back), the outgoing bin and the
 * weight of each lobe (0 transmission, 1 reflection). */
typedef struct tr_kstate {
    const tr_klems *k;
    lumx_frame fr;
    int side;
    int o[2];
    double w[2];
} tr_kstate;

/* The lobes of an SM_BSDF material (owned; tr_klems_free). */
int tr_klems_new(tr_klems **out, const sc_material *m);
void tr_klems_free(tr_klems *k);
/* Set up for a ray of direction d meeting a surface of (front) normal gn;
 * returns the total weight W (0: nothing leaves towards the ray). */
double tr_klems_at(tr_kstate *st, const tr_klems *k, const double *gn, const double *d);
/* A new ray direction (towards where the light comes from), the lobe chosen
 * by weight; the path's weight is W.  0 if none. */
int tr_klems_sample(const tr_kstate *st, double u0, double u1, double *nd);
/* The same within one lobe (weight st->w[lobe]). */
int tr_klems_sample_lobe(const tr_kstate *st, int lobe, double u0, double u1, double *nd);
/* f |n.l| for light arriving from direction l (towards the light); the lobe
 * it belongs to in *lobe (may be NULL).  The sampling density is this / W. */
double tr_klems_eval(const tr_kstate *st, const double *l, int *lobe);
/* A value f[o][i] of a lobe (0 when empty or a bin is -1), and the bin of a
 * propagation direction p in a lobe's incident (in = 1) or outgoing basis. */
double tr_klems_value(const tr_klems *k, int side, int lobe, int o, int i);
int tr_klems_bin(const tr_klems *k, int side, int lobe, int in, const lumx_frame *fr,
                 const double *p);
/* One table per material of the scene, NULL but for SM_BSDF ones. */
int tr_klems_tables(tr_klems ***out, const lumx_scene *sc);
void tr_klems_tables_free(tr_klems **t, const lumx_scene *sc);

/* ---- sampling ------------------------------------------------------------------------ */

static inline uint64_t tr_mix(uint64_t x)
{
    x ^= x >> 30;
    x *= UINT64_C(0xbf58476d1ce4e5b9);
    x ^= x >> 27;
    x *= UINT64_C(0x94d049bb133111eb);
    x ^= x >> 31;
    return x;
}
static inline uint64_t tr_hash3(uint64_t a, uint64_t b, uint64_t c)
{
    return tr_mix(tr_mix(tr_mix(a + UINT64_C(0x9e3779b97f4a7c15)) ^ b) ^ (c * UINT64_C(0xd6e8feb86659fd93)));
}

/* A sample of a randomised quasi-Monte Carlo batch: point `idx` of 2^k in
 * the batch; pairs of dimensions come from an Owen-scrambled Sobol' (0,2)
 * sequence with a per-pair shuffled index (padding); beyond 48 pairs, or in a
 * split sub-path, from a hash. */
#define TR_QMC_DIMS 48 /* pairs of dimensions from the scrambled sequence */

typedef struct tr_smp {
    uint64_t seed; /* per (row, batch) */
    uint32_t idx;
    uint32_t dim;
    uint64_t sub;        /* 0 = the main path; else a split sub-path id */
    const uint64_t *dimh; /* per pair: the scramble seed, tr_smp_seeds() */
} tr_smp;

/* The per-pair scramble seeds of a (row, batch) stream. */
void tr_smp_seeds(uint64_t seed, uint64_t dimh[TR_QMC_DIMS]);

void tr_smp_2d(tr_smp *s, double u[2]);
double tr_smp_1d(tr_smp *s);
/* Point j of a scrambled 2D net (for split directions at one hit). */
void tr_net_2d(uint64_t seed, uint32_t j, double u[2]);

#endif
