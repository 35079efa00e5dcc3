/* SPDX-License-Identifier: MIT */
/*
 * Klems BSDF surfaces in the tracer (Radiance's BSDF material with thickness
 * 0, formats/radiance.md §6): the XML's Visible blocks as four lobes, the
 * transmission and reflection towards each side, with what sampling needs.
 *
 * Directions: a bin is that of a light propagation direction in the frame of
 * the surface (Z = its normal, Radiance's front; Y = the up vector made
 * orthogonal; X = Y x Z), its Z component taken positive (§4.4: an incident
 * or outgoing vector on the back is the mirror of one on the front).  So the
 * T block "Transmission Front" (light from the outside, the back, into the
 * room) is used as written, f[o][i], and a clear pane is diagonal in every
 * block.  A missing transmission block comes from the other by reciprocity
 * (f'[o][i] = f[rot i][rot o], rot = 180 degrees of azimuth); a missing
 * reflection block reflects nothing.
 *
 * The radiance leaving in bin o is L_o = sum_i f[o][i] Lambda_i Lbar_i, with
 * Lbar_i the projected-solid-angle mean of the radiance arriving in bin i:
 * so a path samples the lobe and then the bin i with probability
 * f[o][i] Lambda_i / W (W = the sum over both lobes), a direction
 * cosine-weighted within it, and carries the weight W.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lumx/lumx_bsdf.h"
#include "trace_internal.h"

/* One lobe: light leaving on one side, by transmission or reflection. */
typedef struct tr_lobe {
    lumx_klems_basis in, out;
    double *f;   /* out.n x in.n, 1/sr; NULL: an empty lobe */
    double *cdf; /* per o, the running sum of f[o][i] Lambda_i over i */
} tr_lobe;

struct tr_klems {
    tr_lobe lobe[2][2]; /* [side the light leaves on: 0 front, 1 back][0 T, 1 R] */
    double up[3];
};

static int lobe_fill(tr_lobe *l, const lumx_bsdf_data *d, int recip)
{
    if (!d->present)
        return 0;
    l->in = recip ? d->out : d->in;
    l->out = recip ? d->in : d->out;
    int ni = l->in.n, no = l->out.n;
    l->f = lumx_malloc_array((size_t)ni * (size_t)no, sizeof(double));
    l->cdf = lumx_malloc_array((size_t)ni * (size_t)no, sizeof(double));
    if (!l->f || !l->cdf)
        return LUMX_ENOMEM;
    for (int o = 0; o < no; o++) {
        double s = 0;
        for (int i = 0; i < ni; i++) {
            /* reciprocity: the path reversed, both bins turned by 180 deg */
            double v = recip ? d->v[(size_t)lumx_klems_rotate180(&l->in, i) * (size_t)d->in.n +
                                    (size_t)lumx_klems_rotate180(&l->out, o)]
                             : d->v[(size_t)o * (size_t)ni + (size_t)i];
            l->f[(size_t)o * ni + i] = v;
            s += v * lumx_klems_lambda(&l->in, i);
            l->cdf[(size_t)o * ni + i] = s;
        }
    }
    return 0;
}

void tr_klems_free(tr_klems *k)
{
    if (!k)
        return;
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < 2; j++) {
            free(k->lobe[s][j].f);
            free(k->lobe[s][j].cdf);
        }
    free(k);
}

int tr_klems_new(tr_klems **out, const sc_material *m)
{
    *out = NULL;
    const lumx_bsdf_data *d = m->bsdf->d[LUMX_BSDF_VISIBLE];
    tr_klems *k = lumx_calloc(1, sizeof *k);
    if (!k)
        return LUMX_ENOMEM;
    memcpy(k->up, m->up, sizeof k->up);
    const lumx_bsdf_data *tf = &d[LUMX_BSDF_TRANS_FRONT], *tb = &d[LUMX_BSDF_TRANS_BACK];
    /* WINDOW's front is the outside: "Transmission Front" leaves on the
     * room side (Radiance's front), "Reflection Back" is the room side's */
    int rc = lobe_fill(&k->lobe[0][0], tf->present ? tf : tb, !tf->present);
    if (rc == 0)
        rc = lobe_fill(&k->lobe[1][0], tb->present ? tb : tf, !tb->present);
    if (rc == 0)
        rc = lobe_fill(&k->lobe[0][1], &d[LUMX_BSDF_REFL_BACK], 0);
    if (rc == 0)
        rc = lobe_fill(&k->lobe[1][1], &d[LUMX_BSDF_REFL_FRONT], 0);
    if (rc < 0) {
        tr_klems_free(k);
        return rc;
    }
    *out = k;
    return 0;
}

/* The bin of propagation direction p in basis b, Z made positive. */
static int mirror_bin(const lumx_klems_basis *b, const lumx_frame *fr, const double *p)
{
    double z = v_dot(p, fr->z), q[3];
    for (int k = 0; k < 3; k++)
        q[k] = z < 0 ? p[k] - 2 * z * fr->z[k] : p[k];
    return lumx_klems_bin_of_dir(b, fr, q);
}

double tr_klems_at(tr_kstate *st, const tr_klems *k, const double *gn, const double *d)
{
    memset(st, 0, sizeof *st);
    st->k = k;
    st->o[0] = st->o[1] = -1;
    if (lumx_frame_make(&st->fr, gn, k->up) < 0)
        return 0; /* the up vector along this normal: no frame, black */
    /* light leaves towards where the ray came from, along -d */
    st->side = v_dot(d, gn) < 0 ? 0 : 1;
    double p[3] = {-d[0], -d[1], -d[2]};
    for (int j = 0; j < 2; j++) {
        const tr_lobe *l = &k->lobe[st->side][j];
        if (!l->f)
            continue;
        int o = mirror_bin(&l->out, &st->fr, p);
        if (o < 0)
            continue;
        st->o[j] = o;
        st->w[j] = l->cdf[(size_t)o * l->in.n + (size_t)l->in.n - 1];
    }
    return st->w[0] + st->w[1];
}

int tr_klems_sample_lobe(const tr_kstate *st, int lobe, double u0, double u1, double *nd)
{
    const tr_lobe *l = &st->k->lobe[st->side][lobe];
    int o = st->o[lobe];
    if (o < 0 || !(st->w[lobe] > 0))
        return 0;
    const double *c = l->cdf + (size_t)o * l->in.n;
    double t = u0 * st->w[lobe];
    int lo = 0, hi = l->in.n - 1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (t < c[mid])
            hi = mid;
        else
            lo = mid + 1;
    }
    /* u0 reused within the bin: where it fell between the bin's bounds */
    double c0 = lo ? c[lo - 1] : 0, c1 = c[lo];
    double v0 = c1 > c0 ? fmin(fmax((t - c0) / (c1 - c0), 0), 0.99999999999) : 0.5;
    double q[3];
    lumx_klems_sample(&l->in, &st->fr, lo, v0, u1, q);
    /* the incident light propagates towards the side it leaves on (T) or
     * away from it (R); the ray goes against it */
    double want = (lobe == 0) == (st->side == 0) ? 1 : -1;
    double z = v_dot(q, st->fr.z);
    for (int k = 0; k < 3; k++) {
        double p = z * want < 0 ? q[k] - 2 * z * st->fr.z[k] : q[k];
        nd[k] = -p;
    }
    return 1;
}

int tr_klems_sample(const tr_kstate *st, double u0, double u1, double *nd)
{
    double w = st->w[0] + st->w[1];
    if (!(w > 0))
        return 0;
    double t = u0 * w;
    int lobe = t < st->w[0] ? 0 : 1;
    if (!(st->w[lobe] > 0))
        lobe = 1 - lobe;
    double v0 = lobe == 0 ? t / st->w[0] : (t - st->w[0]) / st->w[1];
    return tr_klems_sample_lobe(st, lobe, fmin(fmax(v0, 0), 0.99999999999), u1, nd);
}

double tr_klems_eval(const tr_kstate *st, const double *l, int *lobe_out)
{
    double nl = v_dot(l, st->fr.z);
    if (nl == 0)
        return 0;
    /* l points towards the light: on the side the light leaves on, R */
    int lsame = (nl > 0) == (st->side == 0);
    int lobe = lsame ? 1 : 0;
    if (lobe_out)
        *lobe_out = lobe;
    int o = st->o[lobe];
    if (o < 0 || !(st->w[lobe] > 0))
        return 0; /* a lobe left out (a portal's reflection alone) has no density */
    const tr_lobe *lb = &st->k->lobe[st->side][lobe];
    double p[3] = {-l[0], -l[1], -l[2]};
    int i = mirror_bin(&lb->in, &st->fr, p);
    if (i < 0)
        return 0;
    return lb->f[(size_t)o * lb->in.n + (size_t)i] * fabs(nl);
}

double tr_klems_value(const tr_klems *k, int side, int lobe, int o, int i)
{
    const tr_lobe *l = &k->lobe[side][lobe];
    if (!l->f || o < 0 || i < 0)
        return 0;
    return l->f[(size_t)o * l->in.n + (size_t)i];
}

int tr_klems_bin(const tr_klems *k, int side, int lobe, int in, const lumx_frame *fr,
                 const double *p)
{
    const tr_lobe *l = &k->lobe[side][lobe];
    if (!l->f)
        return -1;
    return mirror_bin(in ? &l->in : &l->out, fr, p);
}

int tr_klems_tables(tr_klems ***out, const lumx_scene *sc)
{
    *out = NULL;
    int any = 0;
    for (size_t i = 0; i < sc->nmat; i++)
        any |= sc->mat[i].type == SM_BSDF;
    if (!any)
        return 0;
    tr_klems **t = lumx_calloc(sc->nmat, sizeof *t);
    if (!t)
        return LUMX_ENOMEM;
    for (size_t i = 0; i < sc->nmat; i++) {
        if (sc->mat[i].type != SM_BSDF)
            continue;
        int rc = tr_klems_new(&t[i], &sc->mat[i]);
        if (rc < 0) {
            tr_klems_tables_free(t, sc);
            return rc;
        }
    }
    *out = t;
    return 0;
}

void tr_klems_tables_free(tr_klems **t, const lumx_scene *sc)
{
    if (!t)
        return;
    for (size_t i = 0; i < sc->nmat; i++)
        tr_klems_free(t[i]);
    free(t);
}
