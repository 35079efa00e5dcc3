/* SPDX-License-Identifier: MIT */
/*
 * Geometry: Radiance primitives, ray intersection with relative tolerances,
 * and a binned-SAH bounding volume hierarchy.
 *
 * Tolerances are relative to the scene's largest coordinate (tr_geom.eps), so
 * a 2 km ground next to a 1 mm detail works: points on edges and vertices
 * count as inside (polygon edges are closed by eps), rays in the plane of a
 * polygon miss it, and a ray leaving a planar surface never meets that
 * surface again (the caller passes it as `skip`).
 */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "trace_internal.h"

/* ---- building primitives ------------------------------------------------------ */

static void box_add(double *bmin, double *bmax, const double *p, double pad)
{
    for (int k = 0; k < 3; k++) {
        bmin[k] = fmin(bmin[k], p[k] - pad);
        bmax[k] = fmax(bmax[k], p[k] + pad);
    }
}

static int make_polygon(tr_geom *g, tr_prim *p, const sc_object *o)
{
    uint32_t nv = o->nargs / 3;
    const double *v = o->args;
    double n[3] = {0, 0, 0}, e1[3], e2[3], c[3];
    v_sub(e1, v + 3, v);
    for (uint32_t i = 2; i < nv; i++) {
        v_sub(e2, v + 3 * i, v);
        v_cross(c, e1, e2);
        for (int k = 0; k < 3; k++)
            n[k] += c[k];
        memcpy(e1, e2, sizeof e1);
    }
    p->area = 0.5 * v_norm(n);
    memcpy(p->n, n, sizeof n);
    double off = 0;
    for (uint32_t i = 0; i < nv; i++)
        off += v_dot(n, v + 3 * i);
    p->d = off / nv;
    p->ax = fabs(n[1]) > fabs(n[0]) ? 1 : 0;
    if (fabs(n[2]) > fabs(n[p->ax]))
        p->ax = 2;
    p->v0 = (uint32_t)g->nvert;
    p->nv = nv;
    memcpy(g->vert + 3 * g->nvert, v, nv * 3 * sizeof(double));
    g->nvert += nv;
    p->ext = 0;
    for (uint32_t i = 0; i < nv; i++) {
        box_add(p->bmin, p->bmax, v + 3 * i, 0);
        for (int k = 0; k < 3; k++)
            p->ext = fmax(p->ext, fabs(v[3 * i + k] - v[k]));
    }
    /* convex iff every turn has the sign of the normal */
    int convex = 1;
    for (uint32_t i = 0; i < nv && convex; i++) {
        const double *a = v + 3 * i, *b = v + 3 * ((i + 1) % nv), *cc = v + 3 * ((i + 2) % nv);
        double ab[3], bc[3], x[3];
        v_sub(ab, b, a);
        v_sub(bc, cc, b);
        v_cross(x, ab, bc);
        if (v_dot(x, n) < -1e-12 * p->ext * p->ext)
            convex = 0;
    }
    if (convex)
        p->flags |= TP_CONVEX;
    return 0;
}

static void make_prim(tr_geom *g, tr_prim *p, const sc_object *o)
{
    const double *a = o->args;
    for (int k = 0; k < 3; k++) {
        p->bmin[k] = DBL_MAX;
        p->bmax[k] = -DBL_MAX;
    }
    p->type = (uint8_t)o->type;
    p->mat = o->mat;
    switch (o->type) {
    case SC_POLYGON: make_polygon(g, p, o); break;
    case SC_SPHERE:
    case SC_BUBBLE:
        memcpy(p->c, a, 3 * sizeof(double));
        p->r0 = a[3];
        p->inward = o->type == SC_BUBBLE;
        box_add(p->bmin, p->bmax, p->c, p->r0);
        break;
    case SC_CYLINDER:
    case SC_TUBE:
    case SC_CONE:
    case SC_CUP: {
        memcpy(p->c, a, 3 * sizeof(double));
        v_sub(p->n, a + 3, a);
        p->d = v_norm(p->n);
        p->r0 = a[6];
        p->r1 = (o->type == SC_CONE || o->type == SC_CUP) ? a[7] : a[6];
        p->inward = o->type == SC_TUBE || o->type == SC_CUP;
        box_add(p->bmin, p->bmax, a, p->r0);
        box_add(p->bmin, p->bmax, a + 3, p->r1);
        break;
    }
    case SC_RING:
        memcpy(p->c, a, 3 * sizeof(double));
        memcpy(p->n, a + 3, 3 * sizeof(double));
        v_norm(p->n);
        p->d = v_dot(p->n, p->c);
        p->r0 = a[6];
        p->r1 = a[7];
        p->area = M_PI * (p->r1 * p->r1 - p->r0 * p->r0);
        box_add(p->bmin, p->bmax, p->c, p->r1);
        break;
    default: break;
    }
}

/* ---- BVH ---------------------------------------------------------------------------- */

typedef struct build {
    tr_geom *g;
    double *cent; /* 3 per prim */
} build;

static double box_area(const double *mn, const double *mx)
{
    double d[3] = {fmax(0, mx[0] - mn[0]), fmax(0, mx[1] - mn[1]), fmax(0, mx[2] - mn[2])};
    return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
}

static void node_bounds(build *b, tr_node *nd, uint32_t first, uint32_t count)
{
    for (int k = 0; k < 3; k++) {
        nd->bmin[k] = DBL_MAX;
        nd->bmax[k] = -DBL_MAX;
    }
    for (uint32_t i = first; i < first + count; i++) {
        const tr_prim *p = &b->g->prim[b->g->order[i]];
        for (int k = 0; k < 3; k++) {
            nd->bmin[k] = fmin(nd->bmin[k], p->bmin[k]);
            nd->bmax[k] = fmax(nd->bmax[k], p->bmax[k]);
        }
    }
}

#define NBINS 16
#define LEAF 4

static void split_node(build *b, uint32_t ni, uint32_t first, uint32_t count, int depth)
{
    tr_geom *g = b->g;
    tr_node *nd = &g->node[ni];
    node_bounds(b, nd, first, count);
    nd->left = first;
    nd->count = count;
    if (count <= LEAF || depth > 60)
        return;
    double cmin[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, cmax[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
    for (uint32_t i = first; i < first + count; i++)
        box_add(cmin, cmax, b->cent + 3 * g->order[i], 0);
    double best = DBL_MAX;
    int bax = -1, bsplit = 0;
    for (int ax = 0; ax < 3; ax++) {
        double ext = cmax[ax] - cmin[ax];
        if (!(ext > 0))
            continue;
        uint32_t cnt[NBINS] = {0};
        double bmn[NBINS][3], bmx[NBINS][3];
        for (int k = 0; k < NBINS; k++)
            for (int j = 0; j < 3; j++) {
                bmn[k][j] = DBL_MAX;
                bmx[k][j] = -DBL_MAX;
            }
        for (uint32_t i = first; i < first + count; i++) {
            uint32_t pi = g->order[i];
            int k = (int)((b->cent[3 * pi + ax] - cmin[ax]) / ext * NBINS);
            k = k < 0 ? 0 : k >= NBINS ? NBINS - 1 : k;
            cnt[k]++;
            box_add(bmn[k], bmx[k], g->prim[pi].bmin, 0);
            box_add(bmn[k], bmx[k], g->prim[pi].bmax, 0);
        }
        /* sweep: cost of splitting after bin s */
        double rarea[NBINS];
        uint32_t rcnt[NBINS];
        double mn[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, mx[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
        uint32_t c = 0;
        for (int k = NBINS - 1; k > 0; k--) {
            if (cnt[k]) {
                box_add(mn, mx, bmn[k], 0);
                box_add(mn, mx, bmx[k], 0);
            }
            c += cnt[k];
            rcnt[k] = c;
            rarea[k] = c ? box_area(mn, mx) : 0;
        }
        for (int j = 0; j < 3; j++) {
            mn[j] = DBL_MAX;
            mx[j] = -DBL_MAX;
        }
        c = 0;
        for (int s = 0; s < NBINS - 1; s++) {
            if (cnt[s]) {
                box_add(mn, mx, bmn[s], 0);
                box_add(mn, mx, bmx[s], 0);
            }
            c += cnt[s];
            if (!c || !rcnt[s + 1])
                continue;
            double cost = c * box_area(mn, mx) + rcnt[s + 1] * rarea[s + 1];
            if (cost < best) {
                best = cost;
                bax = ax;
                bsplit = s;
            }
        }
    }
    if (bax < 0 || best >= count * box_area(nd->bmin, nd->bmax))
        return; /* not worth splitting (or all centroids equal) */
    double ext = cmax[bax] - cmin[bax];
    uint32_t i = first, j = first + count;
    while (i < j) {
        uint32_t pi = g->order[i];
        int k = (int)((b->cent[3 * pi + bax] - cmin[bax]) / ext * NBINS);
        k = k < 0 ? 0 : k >= NBINS ? NBINS - 1 : k;
        if (k <= bsplit)
            i++;
        else {
            g->order[i] = g->order[--j];
            g->order[j] = pi;
        }
    }
    uint32_t nl = i - first;
    if (nl == 0 || nl == count)
        return;
    uint32_t l = (uint32_t)g->nnode;
    g->nnode += 2;
    nd->left = l;
    nd->count = 0;
    split_node(b, l, first, nl, depth + 1);
    split_node(b, l + 1, i, count - nl, depth + 1);
}

int tr_geom_build(tr_geom *g, const lumx_scene *sc,
                  int (*keep)(const sc_object *o, size_t i, void *ud), void *ud,
                  const int32_t *group_of)
{
    memset(g, 0, sizeof *g);
    size_t n = 0, nv = 0;
    for (size_t i = 0; i < sc->nobj; i++)
        if (sc->obj[i].type != SC_SOURCE && keep(&sc->obj[i], i, ud)) {
            n++;
            if (sc->obj[i].type == SC_POLYGON)
                nv += sc->obj[i].nargs / 3;
        }
    g->prim = lumx_calloc(n ? n : 1, sizeof *g->prim);
    g->vert = lumx_malloc_array(nv ? 3 * nv : 1, sizeof(double));
    g->order = lumx_malloc_array(n ? n : 1, sizeof(uint32_t));
    g->node = lumx_malloc_array(n ? 2 * n : 1, sizeof(tr_node));
    double *cent = lumx_malloc_array(n ? 3 * n : 1, sizeof(double));
    if (!g->prim || !g->vert || !g->order || !g->node || !cent) {
        free(cent);
        tr_geom_free(g);
        return LUMX_ENOMEM;
    }
    g->scale = 1;
    for (size_t i = 0; i < sc->nobj; i++) {
        const sc_object *o = &sc->obj[i];
        if (o->type == SC_SOURCE || !keep(o, i, ud))
            continue;
        tr_prim *p = &g->prim[g->nprim];
        make_prim(g, p, o);
        p->obj = (uint32_t)i;
        p->group = group_of ? group_of[i] : -1;
        for (int k = 0; k < 3; k++) {
            cent[3 * g->nprim + k] = 0.5 * (p->bmin[k] + p->bmax[k]);
            g->scale = fmax(g->scale, fmax(fabs(p->bmin[k]), fabs(p->bmax[k])));
        }
        g->order[g->nprim] = (uint32_t)g->nprim;
        g->nprim++;
    }
    g->eps = g->scale * 1e-9;
    build b = {.g = g, .cent = cent};
    g->nnode = 1;
    if (g->nprim)
        split_node(&b, 0, 0, (uint32_t)g->nprim, 0);
    else {
        memset(&g->node[0], 0, sizeof g->node[0]);
        for (int k = 0; k < 3; k++) {
            g->node[0].bmin[k] = 1;
            g->node[0].bmax[k] = -1;
        }
    }
    free(cent);
    return 0;
}

void tr_geom_free(tr_geom *g)
{
    free(g->prim);
    free(g->vert);
    free(g->order);
    free(g->node);
    memset(g, 0, sizeof *g);
}

/* ---- intersection ---------------------------------------------------------------------- */

static int in_polygon(const tr_geom *g, const tr_prim *p, const double *q)
{
    int a0 = p->ax == 0 ? 1 : 0, a1 = p->ax == 2 ? 1 : 2;
    const double *v = g->vert + 3 * p->v0;
    uint32_t nv = p->nv;
    double x = q[a0], y = q[a1];
    /* closed edges: a point within tol of an edge is inside */
    double tol = 1e-9 * (p->ext + fmax(fabs(x), fabs(y))) + g->eps * 1e-3;
    if (p->flags & TP_CONVEX) {
        double s = p->n[p->ax] > 0 ? 1 : -1;
        if (p->ax == 1)
            s = -s; /* dropping y flips the orientation of (z, x) -> (x, z) */
        for (uint32_t i = 0; i < nv; i++) {
            const double *a = v + 3 * i, *b = v + 3 * ((i + 1) % nv);
            double ex = b[a0] - a[a0], ey = b[a1] - a[a1];
            double cr = ex * (y - a[a1]) - ey * (x - a[a0]);
            double el = sqrt(ex * ex + ey * ey);
            if (s * cr < -tol * el)
                return 0;
        }
        return 1;
    }
    int inside = 0;
    for (uint32_t i = 0, j = nv - 1; i < nv; j = i++) {
        double xi = v[3 * i + a0], yi = v[3 * i + a1], xj = v[3 * j + a0], yj = v[3 * j + a1];
        if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi)
            inside = !inside;
    }
    if (inside)
        return 1;
    for (uint32_t i = 0, j = nv - 1; i < nv; j = i++) {
        double xi = v[3 * i + a0], yi = v[3 * i + a1], xj = v[3 * j + a0], yj = v[3 * j + a1];
        double ex = xj - xi, ey = yj - yi, l2 = ex * ex + ey * ey;
        double t = l2 > 0 ? ((x - xi) * ex + (y - yi) * ey) / l2 : 0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double dx = xi + t * ex - x, dy = yi + t * ey - y;
        if (dx * dx + dy * dy <= tol * tol)
            return 1;
    }
    return 0;
}

/* Smallest root of a t^2 + 2 b t + c = 0 in (tmin, tmax), stable form. */
static int quad_root(double a, double b, double c, double tmin, double tmax, double *t)
{
    if (a == 0)
        return 0;
    double disc = b * b - a * c;
    if (disc < 0)
        return 0;
    double sq = sqrt(disc);
    double q = b > 0 ? -(b + sq) : -(b - sq);
    double t0 = q / a, t1 = q != 0 ? c / q : t0;
    if (t0 > t1) {
        double x = t0;
        t0 = t1;
        t1 = x;
    }
    if (t0 > tmin && t0 < tmax) {
        *t = t0;
        return 1;
    }
    if (t1 > tmin && t1 < tmax) {
        *t = t1;
        return 2;
    }
    return 0;
}

int tr_prim_hit(const tr_geom *g, const tr_prim *p, const double *o, const double *d, double tmin,
                double tmax, double *tout)
{
    switch (p->type) {
    case SC_POLYGON:
    case SC_RING: {
        double dn = v_dot(p->n, d);
        if (fabs(dn) < 1e-15)
            return 0; /* in the plane: grazing rays miss */
        double t = (p->d - v_dot(p->n, o)) / dn;
        if (!(t > tmin && t < tmax))
            return 0;
        double q[3];
        v_madd(q, o, t, d);
        if (p->type == SC_POLYGON) {
            if (!in_polygon(g, p, q))
                return 0;
        } else {
            double r[3];
            v_sub(r, q, p->c);
            double r2 = v_dot(r, r);
            double tol = 1e-9 * p->r1;
            if (r2 > (p->r1 + tol) * (p->r1 + tol) ||
                (p->r0 > 0 && r2 < (p->r0 - tol) * (p->r0 - tol)))
                return 0;
        }
        *tout = t;
        return 1;
    }
    case SC_SPHERE:
    case SC_BUBBLE: {
        double oc[3];
        v_sub(oc, o, p->c);
        return quad_root(v_dot(d, d), v_dot(oc, d), v_dot(oc, oc) - p->r0 * p->r0, tmin, tmax,
                         tout) > 0;
    }
    case SC_CYLINDER:
    case SC_TUBE:
    case SC_CONE:
    case SC_CUP: {
        /* |q_perp|^2 = (r0 + k h)^2, h = q . axis, q = o - c + t d */
        double oc[3];
        v_sub(oc, o, p->c);
        double k = (p->r1 - p->r0) / p->d;
        double dh = v_dot(d, p->n), oh = v_dot(oc, p->n);
        double dp[3], op[3];
        v_madd(dp, d, -dh, p->n);
        v_madd(op, oc, -oh, p->n);
        double rr = p->r0 + k * oh;
        double a = v_dot(dp, dp) - k * k * dh * dh;
        double b = v_dot(op, dp) - rr * k * dh;
        double c = v_dot(op, op) - rr * rr;
        double lo = tmin;
        for (int pass = 0; pass < 2; pass++) {
            double t;
            if (!quad_root(a, b, c, lo, tmax, &t))
                return 0;
            double h = oh + t * dh;
            /* the radius must be >= 0 there (the other nappe of a cone) */
            if (h >= 0 && h <= p->d && p->r0 + k * h >= 0) {
                *tout = t;
                return 1;
            }
            lo = t;
        }
        return 0;
    }
    default: return 0;
    }
}

void tr_prim_normal(const tr_prim *p, const double *q, double *n)
{
    switch (p->type) {
    case SC_POLYGON:
    case SC_RING: memcpy(n, p->n, 3 * sizeof(double)); return;
    case SC_SPHERE:
    case SC_BUBBLE: v_sub(n, q, p->c); break;
    default: {
        double r[3];
        v_sub(r, q, p->c);
        double h = v_dot(r, p->n);
        double k = (p->r1 - p->r0) / p->d;
        v_madd(n, r, -h, p->n); /* radial */
        double rl = v_norm(n);
        (void)rl;
        /* the cone's surface tilts by -k along the axis */
        v_madd(n, n, -k, p->n);
        break;
    }
    }
    v_norm(n);
    if (p->inward)
        for (int k = 0; k < 3; k++)
            n[k] = -n[k];
}

static int box_hit(const tr_node *nd, const double *o, const double *inv, double tmin, double tmax)
{
    for (int k = 0; k < 3; k++) {
        double t0 = (nd->bmin[k] - o[k]) * inv[k], t1 = (nd->bmax[k] - o[k]) * inv[k];
        if (t0 > t1) {
            double x = t0;
            t0 = t1;
            t1 = x;
        }
        /* NaN (origin on a slab with a zero direction) leaves the bounds alone */
        if (t0 > tmin)
            tmin = t0;
        if (t1 < tmax)
            tmax = t1;
    }
    return tmin <= tmax * (1 + 4 * DBL_EPSILON);
}

int tr_intersect(const tr_geom *g, const double *o, const double *d, double tmin, double tmax,
                 uint32_t skip, tr_hit *h)
{
    if (!g->nprim)
        return 0;
    double inv[3];
    for (int k = 0; k < 3; k++)
        inv[k] = 1.0 / d[k];
    uint32_t stack[128];
    int sp = 0;
    uint32_t best = UINT32_MAX;
    double bt = tmax;
    stack[sp++] = 0;
    while (sp) {
        const tr_node *nd = &g->node[stack[--sp]];
        if (!box_hit(nd, o, inv, tmin, bt))
            continue;
        if (nd->count) {
            for (uint32_t i = nd->left; i < nd->left + nd->count; i++) {
                uint32_t pi = g->order[i];
                if (pi == skip)
                    continue;
                double t;
                if (tr_prim_hit(g, &g->prim[pi], o, d, tmin, bt, &t)) {
                    bt = t;
                    best = pi;
                }
            }
        } else if (sp + 2 <= 128) {
            /* nearer child last so it is popped first */
            const tr_node *l = &g->node[nd->left];
            int ax = 0;
            double ext = 0;
            for (int k = 0; k < 3; k++)
                if (nd->bmax[k] - nd->bmin[k] > ext) {
                    ext = nd->bmax[k] - nd->bmin[k];
                    ax = k;
                }
            int left_first = (l->bmin[ax] + l->bmax[ax]) <=
                             (g->node[nd->left + 1].bmin[ax] + g->node[nd->left + 1].bmax[ax]);
            if ((d[ax] >= 0) == left_first) {
                stack[sp++] = nd->left + 1;
                stack[sp++] = nd->left;
            } else {
                stack[sp++] = nd->left;
                stack[sp++] = nd->left + 1;
            }
        }
    }
    if (best == UINT32_MAX)
        return 0;
    h->t = bt;
    h->prim = best;
    v_madd(h->p, o, bt, d);
    tr_prim_normal(&g->prim[best], h->p, h->n);
    return 1;
}

int tr_occluded(const tr_geom *g, const double *o, const double *d, double tmin, double tmax,
                uint32_t skip, tr_hit *hits, int max, int *nhits)
{
    *nhits = 0;
    if (!g->nprim)
        return 0;
    double inv[3];
    for (int k = 0; k < 3; k++)
        inv[k] = 1.0 / d[k];
    uint32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp) {
        const tr_node *nd = &g->node[stack[--sp]];
        if (!box_hit(nd, o, inv, tmin, tmax))
            continue;
        if (nd->count) {
            for (uint32_t i = nd->left; i < nd->left + nd->count; i++) {
                uint32_t pi = g->order[i];
                double t;
                if (pi == skip || !tr_prim_hit(g, &g->prim[pi], o, d, tmin, tmax, &t))
                    continue;
                if (!(g->prim[pi].flags & TP_TRANSP) || *nhits >= max)
                    return 1;
                tr_hit *h = &hits[(*nhits)++];
                h->t = t;
                h->prim = pi;
                v_madd(h->p, o, t, d);
                tr_prim_normal(&g->prim[pi], h->p, h->n);
            }
        } else if (sp + 2 <= 128) {
            stack[sp++] = nd->left + 1;
            stack[sp++] = nd->left;
        }
    }
    return 0;
}
