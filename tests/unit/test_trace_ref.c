/* SPDX-License-Identifier: MIT */
/*
 * lumx's tracer against Radiance's own D and V of the reference room
 * ($SHARED/reference/room1; its README.md gives every command), within the
 * combined Monte Carlo error of both.  Every comparison is a z-score,
 * (lumx - Radiance) / sqrt(var_lumx + var_Radiance):
 *
 *  - var_lumx from lumx's own batch estimates: a row's sum has its relative
 *    error; the RMS error of a row's elements is spread over them as its
 *    noise is spread (see d_compare, v_compare).  lumx traces enough samples
 *    that this is a modest part of the total: per cell a median of 23 % for
 *    D and 21 % for V, 2-11 % for V's row sums.
 *  - var_Radiance from a model of how the reference was made, built from
 *    Radiance's settings and the scene, never from lumx's value of the
 *    compared quantity ("D's noise" and "V's noise" below).  The model is
 *    checked on Radiance's output alone: the room, the window, the ground and
 *    the sensors are symmetric under x -> 4 - x, which maps a Klems bin phi
 *    to 180 - phi and a sky patch's azimuth to its negative, so differences
 *    between mirrored parts of the reference are pure noise: their median |z|
 *    must be that of a normal law, 0.674 (measured 0.644 for D, 0.705 for V).
 *
 * A check is only as good as the biases it catches, so after the honest
 * comparison each test injects biases into lumx's results and requires the
 * same comparison to fail: 3 % and 5 % on any one sensor, walls of
 * reflectance 0.45 instead of 0.5 (traced), 3 % on a single row of D (each
 * row in turn), 5 % of every patch's value moved to its neighbour in
 * altitude and in azimuth, the ground's reflection off the cosine law, and
 * 10 % of one row moved between two of its patches.
 *
 * Tolerances:
 *  - a row's sum (D: its scale, below) within 4.5 standard errors: 6.8e-6
 *    per row for a normal law, 1e-3 over the 150 rows; quantities made of a
 *    few rays are skewed, so their z-scores go through skew_z first.  A 3 %
 *    bias is 6.5-9 standard errors on the least precise rows (D's rows that
 *    straddle the horizon, V's back sensors) and 12 or more on the others,
 *    but for D's row 0, the bin around the normal, which loses 3 % of its
 *    rays past the ground's edge: 3.8 there, too few.
 *  - a row's chi-square over its cells as a Wilson-Hilferty normal deviate,
 *    at most 4.5 (one-sided, 3.4e-6 per row).
 *  - the median |z| over all cells: see median_ok.
 *  - no cell beyond 6.5 standard errors, a gross local error: 4e-11 per cell
 *    for a normal law, < 1e-3 over D's 170000 cells.
 * False alarms, measured: none in 30 runs with other seeds of lumx
 * (LUMX_TEST_SEED=k sets it); against references drawn from the noise models
 * (for D a re-run of Radiance's sampling, N rays and 9 x 9 strata per ground
 * hit, for V compound Poisson paths), 1 in 300 for D (a row whose misses were
 * 4 sigma many) and none in 1000 for V.
 */
#include <sys/stat.h>

#include "testutil.h"


static const char *shared_dir(void)
{
    static char buf[1024];
    const char *s = getenv("SHARED");
    struct stat st;
    if (!s || !*s)
        return NULL;
    snprintf(buf, sizeof buf, "%s/reference/room1", s);
    if (stat(buf, &st) != 0)
        return NULL;
    return buf;
}

/* A missing reference is a skip: cmocka reports it through TAP
 * (tests/unit/tap.sh), so the automake summary counts it. */
#define SKIP_WITHOUT_SHARED(dir, what)                                                             \
    do {                                                                                           \
        if (!(dir)) {                                                                              \
            fprintf(stderr,                                                                        \
                    "SKIPPED: $SHARED/reference/room1 is not there (SHARED=%s): "                  \
                    "the %s comparison with Radiance did not run\n",                               \
                    getenv("SHARED") ? getenv("SHARED") : "unset", what);                          \
            skip();                                                                                \
        }                                                                                          \
    } while (0)

static uint64_t test_seed(void)
{
    const char *s = getenv("LUMX_TEST_SEED");
    return s && *s ? strtoull(s, NULL, 10) : 1;
}

/* The scene files; `mat` replaces the file named `mat_file` when not NULL. */
static lumx_scene *load_scene(const char *dir, const char *const *files, const char *mat_file,
                              const char *mat)
{
    lumx_scene *s;
    assert_ok(lumx_scene_new(&s));
    for (int i = 0; files[i]; i++) {
        if (mat && !strcmp(files[i], mat_file)) {
            assert_ok(lumx_scene_load_mem(s, mat, strlen(mat), mat_file, NULL));
            continue;
        }
        char p[1200];
        snprintf(p, sizeof p, "%s/scene/%s", dir, files[i]);
        assert_ok(lumx_scene_load(s, p, NULL));
    }
    return s;
}

/* The green component of a reference matrix. */
static double *load_ref(const char *dir, const char *name, uint64_t rows, uint64_t cols)
{
    char p[1200];
    snprintf(p, sizeof p, "%s/matrices/%s", dir, name);
    lumx_opts o;
    lumx_opts_init(&o);
    lumx_source *src;
    assert_ok(lumx_open(&src, p, 0, &o));
    assert_int_equal(lumx_source_header(src)->ncols, cols);
    assert_int_equal(lumx_source_header(src)->ncomp, 3);
    void *raw;
    assert_ok(lumx_source_slurp(src, LUMX_F64, &o, &raw));
    double *data = raw;
    assert_int_equal(lumx_source_header(src)->nrows, rows);
    lumx_source_free(src);
    for (uint64_t i = 0; i < rows * cols; i++)
        data[i] = data[3 * i + 1];
    return data;
}

static double *green_of(const lumx_trace_result *r)
{
    const lumx_header *h = lumx_trace_header(r, 0);
    size_t n = (size_t)(h->nrows * h->ncols);
    double *g = malloc(n * sizeof *g);
    assert_non_null(g);
    const double *x = lumx_trace_data(r, 0);
    for (size_t i = 0; i < n; i++)
        g[i] = x[3 * i + 1];
    return g;
}

/* The reflectance of a grey plastic in a material file ("void plastic NAME
 * 0 0 5 r g b spec rough"), which the models below need to be purely
 * diffuse. */
static double mat_refl(const char *dir, const char *file, const char *name)
{
    char p[1200];
    snprintf(p, sizeof p, "%s/scene/%s", dir, file);
    size_t len;
    char *text = slurp_file(p, &len);
    assert_non_null(text);
    text[len] = 0;
    char *save = NULL, *tok[1024];
    int n = 0;
    for (char *t = strtok_r(text, " \t\r\n", &save); t && n < 1024;
         t = strtok_r(NULL, " \t\r\n", &save))
        tok[n++] = t;
    double refl = -1;
    for (int i = 0; i + 10 < n; i++)
        if (!strcmp(tok[i + 1], "plastic") && !strcmp(tok[i + 2], name)) {
            assert_string_equal(tok[i + 5], "5");
            double r = atof(tok[i + 6]), g = atof(tok[i + 7]), b = atof(tok[i + 8]);
            assert_true(r == g && g == b);
            assert_true(atof(tok[i + 9]) == 0 && atof(tok[i + 10]) == 0);
            refl = g;
        }
    free(text);
    if (!(refl >= 0))
        fail_msg("%s: no grey plastic %s", p, name);
    return refl;
}

/* ---- geometry the models need (convex polygons of the scene) ------------------------ */

typedef struct poly {
    int n;
    double v[8][3];
    double nrm[3]; /* unit, from the vertex order */
} poly;

static void get_poly(const lumx_scene *s, const char *name, poly *p)
{
    lumx_scene_object ob;
    for (size_t i = 0; lumx_scene_object_get(s, i, &ob) == 0; i++) {
        if (strcmp(ob.name, name) != 0)
            continue;
        assert_string_equal(ob.type, "polygon");
        assert_true(ob.nargs % 3 == 0 && ob.nargs / 3 >= 3 && ob.nargs / 3 <= 8);
        p->n = (int)(ob.nargs / 3);
        memcpy(p->v, ob.args, ob.nargs * sizeof(double));
        double nn[3] = {0, 0, 0};
        for (int k = 0; k < p->n; k++) {
            const double *a = p->v[k], *b = p->v[(k + 1) % p->n];
            nn[0] += (a[1] - b[1]) * (a[2] + b[2]);
            nn[1] += (a[2] - b[2]) * (a[0] + b[0]);
            nn[2] += (a[0] - b[0]) * (a[1] + b[1]);
        }
        double l = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        for (int k = 0; k < 3; k++)
            p->nrm[k] = nn[k] / l;
        return;
    }
    fail_msg("no polygon %s in the scene", name);
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Does the ray o + t d, t > 0, cross the (convex) polygon? */
static int poly_hit(const poly *p, const double *o, const double *d)
{
    double den = dot3(d, p->nrm);
    if (den == 0)
        return 0;
    double w[3] = {p->v[0][0] - o[0], p->v[0][1] - o[1], p->v[0][2] - o[2]};
    double t = dot3(w, p->nrm) / den;
    if (!(t > 0))
        return 0;
    double x[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    for (int k = 0; k < p->n; k++) {
        const double *a = p->v[k], *b = p->v[(k + 1) % p->n];
        double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double q[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
        double c[3] = {e[1] * q[2] - e[2] * q[1], e[2] * q[0] - e[0] * q[2],
                       e[0] * q[1] - e[1] * q[0]};
        if (dot3(c, p->nrm) < 0)
            return 0;
    }
    return 1;
}

/* A point of a quadrilateral by bilinear interpolation (s, t in [0,1]). */
static void quad_point(const poly *p, double s, double t, double *x)
{
    assert_int_equal(p->n, 4);
    for (int k = 0; k < 3; k++)
        x[k] = (1 - s) * (1 - t) * p->v[0][k] + s * (1 - t) * p->v[1][k] + s * t * p->v[2][k] +
               (1 - s) * t * p->v[3][k];
}

/* Radiance's ambient divisions per axis at a diffuse hit of reflectance
 * `refl` reached by a ray of weight `rw` (ambcomp.c, samp_hemi, with -aa 0 as
 * rcontrib forces it): the weight is capped at 0.8 refl rw / (ad lw) and the
 * hit gets floor(sqrt(ad wt) + 0.5)^2 stratified samples, at least one. */
static int rad_ndiv(double ad, double lw, double rw, double refl)
{
    double wt = rw, cap = refl * 0.8 * rw / (ad * lw);
    if (wt > cap)
        wt = cap;
    int n = (int)(sqrt(ad * wt) + 0.5);
    return n < 1 ? 1 : n;
}

/* Radiance's concentric map of the unit square onto the unit disk
 * (disk2square.c, after Shirley and Chiu): square rings max(|a|, |b|) = r
 * go to circles of radius r. */
static void concentric(double u, double v, double *x, double *y)
{
    double a = 2 * u - 1, b = 2 * v - 1, r, phi;
    if (fabs(a) > fabs(b)) {
        r = a;
        phi = M_PI / 4 * b / a;
    } else if (b != 0) {
        r = b;
        phi = M_PI / 2 - M_PI / 4 * a / b;
    } else {
        *x = *y = 0;
        return;
    }
    *x = r * cos(phi);
    *y = r * sin(phi);
}

/* ---- statistics ------------------------------------------------------------------------ */

/* The k-th smallest of a[0..n) (a is reordered; Hoare's selection). */
static double select_kth(double *a, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        double piv = a[lo + (hi - lo) / 2];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < piv)
                i++;
            while (a[j] > piv)
                j--;
            if (i <= j) {
                double t = a[i];
                a[i] = a[j];
                a[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return a[k];
    }
    return a[k];
}

static double median_abs(const double *z, size_t n)
{
    if (!n)
        return 0;
    double *a = malloc(n * sizeof *a);
    assert_non_null(a);
    for (size_t i = 0; i < n; i++)
        a[i] = fabs(z[i]);
    double m = select_kth(a, n, n / 2);
    if (n % 2 == 0) {
        double lo = a[0]; /* the largest of the lower half */
        for (size_t i = 1; i < n / 2; i++)
            lo = fmax(lo, a[i]);
        m = 0.5 * (m + lo);
    }
    free(a);
    return m;
}

/* A chi-square of df degrees of freedom as a normal deviate (Wilson and
 * Hilferty). */
static double wh_z(double chi2, double df)
{
    double a = 2 / (9 * df);
    return (cbrt(chi2 / df) - (1 - a)) / sqrt(a);
}

/* A z-score of a skewed quantity (skewness g, e.g. a count of a few rays) as
 * a normal deviate: the Wilson-Hilferty cube root for a gamma law of that
 * skewness, z - g (z^2 - 1) / 6 for small g.  A z below the law's support
 * (an impossible deficit) is very significant. */
static double skew_z(double z, double g)
{
    if (fabs(g) < 1e-6)
        return z;
    double t = 1 + g * z / 2;
    if (!(t > 0))
        return g > 0 ? -1e3 : 1e3;
    return 6 / g * (cbrt(t) - 1 + g * g / 36);
}

#define Z_SUM 4.5  /* a row's sum (two-sided) */
#define Z_CHI 4.5  /* a row's chi-square (one-sided) */
#define Z_CELL 6.5 /* any one cell */
#define Z_MOM 4.0  /* D's direction moments summed over rows (each two-sided) */

/* The median |z| of n cells: 0.674 for the right noise model.  The bounds let
 * the model be 15 % off in sigma (those here are within 5 % on Radiance's own
 * mirrored parts), plus 4 standard errors of a median of n (0.787 / sqrt(n)).
 * An overstated sigma hides biases (the median was 0.36 once), an understated
 * one raises false alarms. */
static int median_ok(double med, size_t n)
{
    double se = 0.787 / sqrt((double)n);
    return med >= 0.674 / 1.15 - 4 * se && med <= 0.674 * 1.15 + 4 * se;
}

/* A verdict: how many criteria failed, the first few in words. */
typedef struct verdict {
    int nfail;
    char msg[1024];
    size_t len;
} verdict;

static void vfail(verdict *v, const char *fmt, ...) LUMX_PRINTF(2, 3);
static void vfail(verdict *v, const char *fmt, ...)
{
    if (v->nfail++ < 4 && v->len < sizeof v->msg - 2) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(v->msg + v->len, sizeof v->msg - v->len - 1, fmt, ap);
        va_end(ap);
        if (k > 0)
            v->len += (size_t)k;
        if (v->len > sizeof v->msg - 3)
            v->len = sizeof v->msg - 3;
        v->msg[v->len++] = ';';
        v->msg[v->len++] = ' ';
        v->msg[v->len] = 0;
    }
}

/* ---- D ---------------------------------------------------------------------------------
 * D's noise.  window_mf4_nr.dmx is genklemsamp -c 1000 | rcontrib -c 1000 with
 * rcontrib's defaults -ab 1 -ad 350 -lw 2e-3.  A row averages N = 1000 independent
 * rays whose directions are uniform in theta and in phi within the Klems bin
 * (genklemsamp.pl: Kpol and Kazi from independent uniform numbers) and whose origins
 * cover the window.  A ray reaches the sky glow (1 in the patch of its direction),
 * or hits the ground (a 2 km square), or passes beyond its edge (0: up to 3 % of
 * the rays of the bins that straddle the horizon).  On the ground, plastic of
 * reflectance rho, Radiance samples the sky once (-ab 1) with n x n stratified
 * cosine-weighted directions (a jittered grid through the concentric map, turned at
 * random), each adding rho / n^2 to the patch it reaches; n = 9 from -ad 350 -lw
 * 2e-3 (rad_ndiv).  The probabilities come from geometry: a bin's directions by
 * quadrature (refined along its edges, which are also sampled densely for patches it
 * only grazes), the ground from its polygon seen from four origins on the window, a
 * stratum's share of a patch from the patch's cosine-weighted solid angle w.  A
 * patch is at most 8 % of a stratum, so it receives at most one of a hit's samples:
 * a Bernoulli count of mean n^2 w (a whole altitude row spans many strata: the sum
 * over strata of q (1 - q)).
 *
 * Radiance's sampler also trades away samples that come too close to their
 * neighbours (ambcomp.c, ambcollision).  That pushes the outer ring of strata
 * outwards, so the reflected light of the lowest MF:4 rows comes out 1.8, 1.5, 1.2
 * and 0.8 % above its cosine share (and ~0.2 % below it from 13 to 35 degrees): a
 * re-implementation of the sampler, run on 4e6 hemispheres, gives these figures,
 * and the reference's reflected light, summed over its 64 rows that see only the
 * ground, is 2.3, 2.0, 1.5 and 0.5 % above the cosine law there.  That is the 1.5-2
 * % by which it differs from lumx's, whose ground reflection follows the cosine law
 * within lumx's noise (0.05-0.8 % per altitude row).  It is below 0.1 sigma in any
 * cell; see D_REFL_TOL for the sum over rows.
 *
 * D's statistics, per row:
 *  - scale.  A row straddling the horizon sums to 0.2 + 0.8 x (its rays' share that
 *    reached the sky), a binomial uncertain by 2 %, so its sum cannot show a 3 %
 *    bias.  But the light the ground reflects outside the bin's direct footprint F
 *    tells how many rays reached the ground: Q = sum + kappa sum_off, kappa = (1 -
 *    rho) / (rho W_off) (W_off: the cosine share outside F), counts each ray that
 *    reached the sky or the ground as 1, so Radiance's Q is 1 - misses / N, uncertain
 *    by the misses (0.2-0.55 %, skewed: a few rays) and otherwise nearly exact; rows
 *    that see only sky or only ground sum to exactly 1 and rho (float rounding).
 *  - shape.  Cells: single patches, or runs of neighbouring patches of one altitude
 *    row merged until Radiance's expected count E^2 / var reaches NEFF_MIN, but kept
 *    under a tenth of a stratum (the Bernoulli count); their chi-square, for the cells
 *    that direct light reaches and for the others.  Patches that no direct ray
 *    reaches in a row that sees only sky must be 0 in both.
 *  - direction.  The first moment of the direct light (over F) along altitude and
 *    along azimuth at the bin's centre; a systematic drift of the sky (5 % of every
 *    patch moved to its neighbour is 0.3-1 sigma per row) shows in their z summed
 *    over the 81 rows that see the sky, divided by 9 (|sum| <= Z_MOM), and a drift
 *    that differs from row to row in their chi-square.
 */

#define D_N 1000        /* rays per row of the reference (rcontrib -c 1000) */
#define D_QM 160        /* quadrature per bin: theta and phi steps */
#define D_QM_EDGE 16    /* the outer steps split that many times */
#define D_EDGE 1024     /* samples along each edge of a bin */
#define NEFF_MIN 10     /* a cell's expected count E^2 / var: skew_z handles its skew */
#define CELL_STRATA 0.1 /* a cell's share of a stratum: Bernoulli within ~5 % */
#define F32_REL 0x1p-23 /* the reference is float32: twice its rounding, as a sigma */
/* The ground's reflected light, summed over the rows that see only the ground:
 * its mean sine of altitude (0.6666 for the cosine law).  Radiance's noise
 * there is 0.015 %, its sampler's bias -0.027 % (see above), lumx's own noise
 * less; measured +0.028 % (lumx is at the cosine law to 0.001 %).  A tolerance
 * rather than a z-score because of that bias: 0.1 %, three times the
 * difference; 7 % too much light at the zenith against the horizon is 0.8 %. */
#define D_REFL_TOL 1e-3

typedef struct dmodel {
    uint64_t nr, nc;
    int mf;
    double rho;    /* ground reflectance */
    int ns2;       /* strata of a ground hit */
    double *p;     /* nr x nc: a ray goes straight to the patch */
    double *g, *m; /* per row: a ray hits the ground; passes beyond it */
    double *w;     /* nc: cosine share of each sky patch */
    int *band;     /* nc: altitude row 1 .. 7 mf + 1, 0 for the ground column */
    double *u;     /* nc x 3: patch centres */
    int nbands;
    double wband[64], vband[64]; /* altitude rows: cosine share, variance of the count */
    int *mirror;                 /* the row mirrored by x -> 4 - x */
    /* what the comparisons need, per row */
    double *kappa, *vq, *qk3; /* scale: kappa; Radiance's variance, third cumulant of Q */
    size_t *f0;               /* the direct footprint: [f0[i], f0[i + 1]) into fk, fc */
    uint32_t *fk;             /* its patches */
    double *fc;               /* 2 per patch: projections on the altitude and azimuth directions */
    int *mom;                 /* 1: the direction moments apply */
    double *mvar;             /* 2 per row: Radiance's variance of the moments */
    /* cells: row i's are [cell0[i], cell0[i + 1]), patches [ck0, ck1) */
    size_t *cell0;
    uint32_t *ck0, *ck1;
    double *cexp;  /* Radiance's expectation */
    double *cvar;  /* Radiance's variance */
    double *ck3;   /* Radiance's third cumulant (counts of a few rays are skewed) */
    uint8_t *cdir; /* direct light reaches it */
    size_t ncells;
} dmodel;

static void d_model_free(dmodel *dm)
{
    void *ptrs[] = {dm->p,   dm->g,    dm->m,    dm->w,   dm->band, dm->u,    dm->mirror, dm->kappa,
                    dm->vq,  dm->f0,   dm->fk,   dm->fc,  dm->mom,  dm->mvar, dm->cell0,  dm->ck0,
                    dm->ck1, dm->cexp, dm->cvar, dm->ck3, dm->cdir, dm->qk3};
    for (size_t i = 0; i < sizeof ptrs / sizeof *ptrs; i++)
        free(ptrs[i]);
}

/* Per ray, the expectation and second moment of a patch's value. */
static void d_moments(const dmodel *dm, uint64_t i, uint64_t k, double *e, double *e2)
{
    double p = dm->p[i * dm->nc + k], g = dm->g[i];
    *e = p + g * dm->rho * dm->w[k];
    *e2 = p + g * dm->rho * dm->rho * dm->w[k] / dm->ns2;
}

/* Share of the stratum [x0, x0 + h] x [y0, y0 + h] inside the square ring
 * r0 < max(|a|, |b|) <= r1 of [-1, 1]^2. */
static double ring_share(double x0, double y0, double h, double r0, double r1)
{
    double a[2];
    for (int s = 0; s < 2; s++) {
        double r = s ? r1 : r0;
        double lx = fmax(0, fmin(x0 + h, r) - fmax(x0, -r));
        double ly = fmax(0, fmin(y0 + h, r) - fmax(y0, -r));
        a[s] = lx * ly;
    }
    return (a[1] - a[0]) / (h * h);
}

static void d_model(dmodel *dm, const char *dir, const lumx_scene *sc)
{
    memset(dm, 0, sizeof *dm);
    const lumx_klems_basis *kb = lumx_klems_std(LUMX_KLEMS_FULL);
    dm->mf = 4;
    dm->nr = (uint64_t)kb->n;
    dm->nc = lumx_sky_count(dm->mf);
    dm->rho = mat_refl(dir, "ground.mat", "ground_mat");
    int n = rad_ndiv(350, 2e-3, 1, dm->rho);
    assert_int_equal(n, 9); /* the weight is capped at 0.229: floor(sqrt(80) + .5) */
    dm->ns2 = n * n;
    const uint64_t NR = dm->nr, NC = dm->nc;
    dm->p = calloc(NR * NC, sizeof(double));
    dm->g = calloc(NR, sizeof(double));
    dm->m = calloc(NR, sizeof(double));
    dm->w = calloc(NC, sizeof(double));
    dm->band = calloc(NC, sizeof(int));
    dm->u = calloc(NC * 3, sizeof(double));
    dm->mirror = calloc(NR, sizeof(int));
    assert_true(dm->p && dm->g && dm->m && dm->w && dm->band && dm->u && dm->mirror);
    /* the patches */
    double alpha = lumx_sky_alpha(dm->mf);
    dm->nbands = 7 * dm->mf + 2;
    for (uint64_t k = 1; k < NC; k++) {
        double a0, a1, z0, z1;
        assert_ok(lumx_sky_patch_bounds(dm->mf, k, &a0, &a1, &z0, &z1));
        dm->band[k] = (int)floor(a0 / alpha + 0.5) + 1;
        double sw = sin(a1) * sin(a1) - sin(a0) * sin(a0);
        dm->w[k] = sw * (z1 - z0) / (2 * M_PI);
        dm->wband[dm->band[k]] = sw;
        assert_true(dm->ns2 * dm->w[k] < 0.1);
        lumx_sky_patch_dir(dm->mf, k, dm->u + 3 * k);
    }
    /* an altitude row is the square ring cos(a1) < r <= cos(a0) of the
     * concentric map: the variance of its count, strata by strata */
    for (int b = 1; b < dm->nbands; b++) {
        double a0 = (b - 1) * alpha, a1 = fmin(b * alpha, M_PI / 2), h = 2.0 / n, v = 0;
        for (int ii = 0; ii < n; ii++)
            for (int jj = 0; jj < n; jj++) {
                double q = ring_share(-1 + ii * h, -1 + jj * h, h, cos(a1), cos(a0));
                v += q * (1 - q);
            }
        dm->vband[b] = v;
    }
    /* the rays: genklemsamp -vd 0 -1 0 (README) leaves the window along -y,
     * the Klems directions are those into the room, +y, up +z */
    poly win, gnd;
    get_poly(sc, "window_glazing", &win);
    get_poly(sc, "ground_plane", &gnd);
    const double N[3] = {0, 1, 0}, up[3] = {0, 0, 1};
    lumx_frame fr;
    assert_ok(lumx_frame_make(&fr, N, up));
    double org[4][3];
    for (int a = 0; a < 4; a++)
        quad_point(&win, 0.25 + 0.5 * (a & 1), 0.25 + 0.5 * (a >> 1), org[a]);
    /* the quadrature: D_QM midpoints per axis, the outer two intervals split
     * D_QM_EDGE times so that thin overlaps along a bin's edges are seen */
    double qf[D_QM + 2 * D_QM_EDGE], qw[D_QM + 2 * D_QM_EDGE];
    int nq = 0;
    for (int j = 0; j < D_QM; j++) {
        int sub = j == 0 || j == D_QM - 1 ? D_QM_EDGE : 1;
        for (int t = 0; t < sub; t++) {
            qf[nq] = (j + (t + 0.5) / sub) / D_QM;
            qw[nq++] = 1.0 / ((double)D_QM * sub);
        }
    }
    const double token = 0.25 / ((double)D_QM * D_QM_EDGE);
    for (uint64_t i = 0; i < NR; i++) {
        double t0, t1, pc, pw;
        lumx_klems_bin_range(kb, (int)i, &t0, &t1, &pc, &pw);
        double *p = dm->p + i * NC;
        for (int e = 0; e < nq * nq + 4 * D_EDGE; e++) {
            double th, ph, wq = 0;
            if (e < nq * nq) {
                th = t0 + qf[e / nq] * (t1 - t0);
                ph = pc + (qf[e % nq] - 0.5) * pw;
                wq = qw[e / nq] * qw[e % nq];
            } else {
                int s = (e - nq * nq) / D_EDGE;
                double f = ((e - nq * nq) % D_EDGE + 0.5) / D_EDGE;
                th = s == 0 ? t0 : s == 1 ? t1 : t0 + f * (t1 - t0);
                ph = s < 2 ? pc + (f - 0.5) * pw : pc + (s == 2 ? -0.5 : 0.5) * pw;
            }
            double d[3];
            for (int k = 0; k < 3; k++)
                d[k] = -(sin(th) * cos(ph) * fr.x[k] + sin(th) * sin(ph) * fr.y[k] +
                         cos(th) * fr.z[k]);
            if (e >= nq * nq) {
                /* on an edge: a patch the quadrature missed overlaps the bin by
                 * less than half a refined interval along it */
                if (d[2] > 0) {
                    uint64_t k = lumx_sky_patch(dm->mf, d);
                    if (p[k] == 0)
                        p[k] = token;
                }
                continue;
            }
            if (d[2] > 0) {
                p[lumx_sky_patch(dm->mf, d)] += wq;
            } else if (d[2] < 0) {
                int h = 0;
                for (int a = 0; a < 4; a++)
                    h += poly_hit(&gnd, org[a], d);
                dm->g[i] += wq * h / 4;
                dm->m[i] += wq * (4 - h) / 4;
            }
        }
        int b = 0;
        while (b + 1 < kb->nbands && (int)i >= kb->first[b + 1])
            b++;
        int nb = kb->nphi[b], j = (int)i - kb->first[b];
        dm->mirror[i] = kb->first[b] + ((nb / 2 - j) % nb + nb) % nb;
    }
    /* the cells */
    dm->cell0 = calloc(NR + 1, sizeof(size_t));
    size_t cap = NR * NC;
    dm->ck0 = malloc(cap * sizeof(uint32_t));
    dm->ck1 = malloc(cap * sizeof(uint32_t));
    assert_true(dm->cell0 && dm->ck0 && dm->ck1);
    size_t nc = 0;
    for (uint64_t i = 0; i < NR; i++) {
        dm->cell0[i] = nc;
        uint64_t k = 1;
        while (k < NC) {
            int b = dm->band[k];
            uint64_t kend = k;
            while (kend < NC && dm->band[kend] == b)
                kend++;
            size_t band_first = nc;
            uint64_t k0 = 0;
            double E = 0, E2 = 0, sw = 0;
            int open = 0;
            for (; k < kend; k++) {
                double e, e2;
                d_moments(dm, i, k, &e, &e2);
                if (e == 0)
                    continue; /* no ray goes there: checked to be 0 */
                if (open && sw + dm->ns2 * dm->w[k] > CELL_STRATA) {
                    dm->ck0[nc] = (uint32_t)k0;
                    dm->ck1[nc++] = (uint32_t)k;
                    open = 0;
                }
                if (!open) {
                    k0 = k;
                    E = E2 = sw = 0;
                    open = 1;
                }
                E += e;
                E2 += e2;
                sw += dm->ns2 * dm->w[k];
                if (E * E / ((E2 - E * E) / D_N) >= NEFF_MIN) {
                    dm->ck0[nc] = (uint32_t)k0;
                    dm->ck1[nc++] = (uint32_t)(k + 1);
                    open = 0;
                }
            }
            if (open) {
                if (nc > band_first)
                    dm->ck1[nc - 1] = (uint32_t)kend; /* the rest joins the last cell */
                else {
                    dm->ck0[nc] = (uint32_t)k0;
                    dm->ck1[nc++] = (uint32_t)kend;
                }
            }
            assert_true(nc <= cap);
            k = kend;
        }
        /* a cell still short of NEFF_MIN (an altitude row that the bin only
         * touches) joins its neighbour in the row: the patches between them
         * are ones no ray reaches, 0 in both */
        size_t c = dm->cell0[i];
        while (c < nc && nc - dm->cell0[i] > 1) {
            double E = 0, E2 = 0;
            for (uint64_t kk = dm->ck0[c]; kk < dm->ck1[c]; kk++) {
                double e, e2;
                d_moments(dm, i, kk, &e, &e2);
                E += e;
                E2 += e2;
            }
            if (E * E / ((E2 - E * E) / D_N) >= NEFF_MIN) {
                c++;
                continue;
            }
            if (c > dm->cell0[i]) {
                dm->ck1[c - 1] = dm->ck1[c]; /* into the one before */
            } else {
                dm->ck0[c + 1] = dm->ck0[c]; /* the first: into the next */
            }
            memmove(dm->ck0 + c, dm->ck0 + c + 1, (nc - c - 1) * sizeof *dm->ck0);
            memmove(dm->ck1 + c, dm->ck1 + c + 1, (nc - c - 1) * sizeof *dm->ck1);
            nc--;
            if (c > dm->cell0[i])
                c--; /* look at the merged one again */
        }
    }
    dm->cell0[NR] = nc;
    dm->ncells = nc;
    dm->cexp = malloc((nc + 1) * sizeof(double));
    dm->cvar = malloc((nc + 1) * sizeof(double));
    dm->ck3 = malloc((nc + 1) * sizeof(double));
    dm->cdir = malloc(nc + 1);
    assert_true(dm->cexp && dm->cvar && dm->ck3 && dm->cdir);
    for (uint64_t i = 0; i < NR; i++)
        for (size_t c = dm->cell0[i]; c < dm->cell0[i + 1]; c++) {
            double E = 0, E2 = 0, E3 = 0, x = dm->rho / dm->ns2;
            int direct = 0;
            for (uint64_t k = dm->ck0[c]; k < dm->ck1[c]; k++) {
                double e, e2;
                d_moments(dm, i, k, &e, &e2);
                E += e;
                E2 += e2;
                /* a ray's value is 1 (direct), rho / n^2 (one sample), or 0 */
                E3 += dm->p[i * NC + k] + dm->g[i] * x * x * x * dm->ns2 * dm->w[k];
                direct |= dm->p[i * NC + k] > 0;
            }
            dm->cexp[c] = E;
            dm->cvar[c] = fmax(0, E2 - E * E) / D_N;
            dm->ck3[c] = (E3 - 3 * E2 * E + 2 * E * E * E) / ((double)D_N * D_N);
            dm->cdir[c] = (uint8_t)direct;
        }
    /* scale and direction */
    const double rho = dm->rho, S = dm->ns2;
    dm->kappa = calloc(NR, sizeof(double));
    dm->vq = calloc(NR, sizeof(double));
    dm->qk3 = calloc(NR, sizeof(double));
    dm->f0 = calloc(NR + 1, sizeof(size_t));
    dm->mom = calloc(NR, sizeof(int));
    dm->mvar = calloc(2 * NR, sizeof(double));
    size_t nf = 0;
    for (uint64_t i = 0; i < NR * NC; i++)
        nf += dm->p[i] > 0;
    dm->fk = malloc((nf + 1) * sizeof(uint32_t));
    dm->fc = malloc(2 * (nf + 1) * sizeof(double));
    assert_true(dm->kappa && dm->vq && dm->qk3 && dm->f0 && dm->mom && dm->mvar && dm->fk &&
                dm->fc);
    nf = 0;
    for (uint64_t i = 0; i < NR; i++) {
        const double *p = dm->p + i * NC, g = dm->g[i], m = dm->m[i];
        dm->f0[i] = nf;
        double woff = 0, vf = 0, mu[3] = {0, 0, 0};
        for (uint64_t k = 1; k < NC; k++) {
            if (!(p[k] > 0)) {
                woff += dm->w[k];
                continue;
            }
            dm->fk[nf++] = (uint32_t)k;
            vf += S * dm->w[k] * (1 - S * dm->w[k]);
            for (int c = 0; c < 3; c++)
                mu[c] += p[k] * dm->u[3 * k + c];
        }
        dm->kappa[i] = g > 0 ? (1 - rho) / (rho * woff) : 0;
        dm->vq[i] = (m * (1 - m) + (g > 0 ? g * pow((1 - rho) / woff, 2) * vf / (S * S) : 0)) / D_N;
        /* the misses, a binomial of a few rays, make -Q skewed */
        dm->qk3[i] = m * (1 - m) * (1 - 2 * m) / ((double)D_N * D_N);
        double h = sqrt(mu[0] * mu[0] + mu[1] * mu[1]), l = sqrt(dot3(mu, mu));
        dm->mom[i] = nf > dm->f0[i] && h > 0.05 * l;
        if (!dm->mom[i])
            continue;
        /* unit vectors towards higher altitude and towards east at the centre */
        double ev[2][3] = {{-mu[0] * mu[2] / (h * l), -mu[1] * mu[2] / (h * l), h / l},
                           {mu[1] / h, -mu[0] / h, 0}};
        for (int t = 0; t < 2; t++) {
            double e1 = 0, e2 = 0;
            for (size_t x = dm->f0[i]; x < nf; x++) {
                uint64_t k = dm->fk[x];
                double cc = dot3(dm->u + 3 * k, ev[t]), e, ee;
                d_moments(dm, i, k, &e, &ee);
                dm->fc[2 * x + t] = cc;
                e1 += e * cc;
                e2 += ee * cc * cc;
            }
            dm->mvar[2 * i + t] = fmax(0, e2 - e1 * e1) / D_N;
        }
    }
    dm->f0[NR] = nf;
}

typedef struct dfig {
    double qz_max, chi_max, zcell_max, zalt, zaz, zmom, med, refl;
    int qz_row, chi_row;
    size_t ncells, nmom;
    double *qz; /* if not NULL: every row's scale z */
} dfig;

/* lumx against Radiance: the figures, and the criteria that fail in v. */
static void d_compare(const dmodel *dm, const double *A, const lumx_trace_stats *st,
                      const double *R, verdict *v, dfig *f, int verbose)
{
    const uint64_t NR = dm->nr, NC = dm->nc;
    double *qzrows = f->qz;
    memset(f, 0, sizeof *f);
    f->qz = qzrows;
    double *z = calloc(dm->ncells + 1, sizeof *z), *vl = calloc(NC, sizeof *vl);
    double *rate = calloc(NR, sizeof *rate), *rowsum = calloc(NR, sizeof *rowsum);
    double *share = calloc(dm->ncells + 1, sizeof *share);
    assert_true(z && vl && rate && rowsum && share);
    /* lumx's variance per unit of reflected light, from the rows that see
     * only the ground (their median: every ground hit splits the same way) */
    size_t nrate = 0, nz = 0;
    for (uint64_t i = 0; i < NR; i++) {
        for (uint64_t k = 1; k < NC; k++)
            rowsum[i] += A[i * NC + k];
        if (dm->f0[i + 1] == dm->f0[i] && rowsum[i] > 0)
            rate[nrate++] = (double)NC * st->row_rms[i] * st->row_rms[i] / rowsum[i];
    }
    double cref = nrate ? median_abs(rate, nrate) : 0;
    double salt = 0, saz = 0, chimom = 0, gm[2][2] = {{0, 0}, {0, 0}};
    for (uint64_t i = 0; i < NR; i++) {
        const double *a = A + i * NC, *r = R + i * NC, *p = dm->p + i * NC;
        if (dm->f0[i + 1] == dm->f0[i] && dm->g[i] > 0.999)
            for (uint64_t k = 1; k < NC; k++) {
                gm[0][0] += a[k] * dm->u[3 * k + 2];
                gm[0][1] += a[k];
                gm[1][0] += r[k] * dm->u[3 * k + 2];
                gm[1][1] += r[k];
            }
        const size_t f0 = dm->f0[i], f1 = dm->f0[i + 1];
        if (a[0] != 0 || r[0] != 0)
            vfail(v, "D row %llu: ground column %g vs Radiance %g, not 0", (unsigned long long)i,
                  a[0], r[0]);
        /* lumx's element variances, spread as its noise is: with the value,
         * at one rate for direct light and another for reflected light; the
         * model's value (scaled to lumx's row), as a value low by chance must
         * not get a low variance too */
        double sa = rowsum[i], tot = (double)NC * st->row_rms[i] * st->row_rms[i];
        double psum = 0, grw = dm->g[i] * dm->rho;
        for (size_t x = f0; x < f1; x++)
            psum += p[dm->fk[x]];
        double es = psum + grw > 0 ? sa / (psum + grw) : 0, ad = es * psum;
        double cr = ad > 0 ? cref : sa > ad ? tot / (sa - ad) : 0;
        double cd = ad > 0 ? fmax(0, tot - cr * (sa - ad)) / ad : 0;
        for (uint64_t k = 1; k < NC; k++)
            vl[k] = es * (cd * p[k] + cr * grw * dm->w[k]);
        /* scale */
        double sr = 0, offa = 0, offr = 0, vloff = 0;
        for (uint64_t k = 1; k < NC; k++) {
            sr += r[k];
            if (p[k] > 0)
                continue;
            offa += a[k];
            offr += r[k];
            vloff += vl[k];
            if (dm->g[i] == 0 && (a[k] != 0 || r[k] != 0))
                vfail(v, "D row %llu patch %llu: %g vs Radiance %g where no ray goes",
                      (unsigned long long)i, (unsigned long long)k, a[k], r[k]);
        }
        double kappa = dm->kappa[i];
        double qa = sa + kappa * offa, qr = sr + kappa * offr;
        double vr = dm->vq[i] + (F32_REL * (1 + kappa) * sr) * (F32_REL * (1 + kappa) * sr);
        double vq = st->row_rel[i] * sa + kappa * sqrt(vloff); /* a bound: correlated */
        double qs = sqrt(vr + vq * vq);
        double qz = skew_z((qa - qr) / qs, dm->qk3[i] / (qs * qs * qs));
        if (f->qz)
            f->qz[i] = qz;
        if (!(fabs(qz) <= fabs(f->qz_max))) {
            f->qz_max = qz;
            f->qz_row = (int)i;
        }
        /* shape: the cells that direct light reaches, and the others.  In a
         * row that straddles the horizon the reflected cells share one
         * binomial, the number of rays that reached the ground (a 3 sigma one
         * raises their chi-square by ~12 %): their common scale is taken out
         * (the scale statistic tests it), leaving their shape. */
        double chi[2] = {0, 0}, zu = 0, uu = 0;
        size_t nci[2] = {0, 0};
        for (size_t c = dm->cell0[i]; c < dm->cell0[i + 1]; c++) {
            double xa = 0, xr = 0, xl = 0;
            for (uint64_t k = dm->ck0[c]; k < dm->ck1[c]; k++) {
                xa += a[k];
                xr += r[k];
                xl += vl[k];
            }
            double sd = sqrt(dm->cvar[c] + xl + (F32_REL * xr) * (F32_REL * xr));
            double zc = skew_z((xa - xr) / sd, -dm->ck3[c] / (sd * sd * sd));
            share[nz] = xl / (dm->cvar[c] + xl);
            z[nz++] = zc;
            chi[dm->cdir[c]] += zc * zc;
            nci[dm->cdir[c]]++;
            if (!dm->cdir[c]) {
                zu += zc * dm->cexp[c] / sd;
                uu += dm->cexp[c] * dm->cexp[c] / (sd * sd);
            }
            if (!(fabs(zc) <= fabs(f->zcell_max)))
                f->zcell_max = zc;
        }
        if (dm->g[i] > 0 && dm->g[i] < 0.999 && nci[0] > 1 && uu > 0) {
            chi[0] -= zu * zu / uu;
            nci[0]--;
        }
        for (int t = 0; t < 2; t++) {
            double cz = nci[t] ? wh_z(chi[t], (double)nci[t]) : 0;
            if (nci[t] && !(cz <= f->chi_max)) {
                f->chi_max = cz;
                f->chi_row = (int)i;
            }
        }
        /* direction of the direct light */
        if (dm->mom[i]) {
            for (int t = 0; t < 2; t++) {
                double xa = 0, xr = 0, xl = 0, fs = 0;
                for (size_t x = f0; x < f1; x++) {
                    uint64_t k = dm->fk[x];
                    double cc = dm->fc[2 * x + t];
                    xa += a[k] * cc;
                    xr += r[k] * cc;
                    xl += vl[k] * cc * cc;
                    fs += fabs(r[k]);
                }
                double zm =
                    (xa - xr) / sqrt(dm->mvar[2 * i + t] + xl + (F32_REL * fs) * (F32_REL * fs));
                if (t)
                    saz += zm;
                else
                    salt += zm;
                chimom += zm * zm;
            }
            f->nmom++;
        }
    }
    f->ncells = nz;
    f->med = median_abs(z, nz);
    f->zalt = salt / sqrt((double)f->nmom);
    f->zaz = saz / sqrt((double)f->nmom);
    f->zmom = wh_z(chimom, 2.0 * f->nmom);
    f->refl = (gm[0][0] / gm[0][1]) / (gm[1][0] / gm[1][1]) - 1;
    if (verbose)
        fprintf(stderr,
                "D vs Radiance: scale, worst row %d: z %.2f; shape, worst row %d: chi-square z "
                "%.2f; %zu cells: median |z| %.3f, largest %.2f, lumx's share of the variance "
                "%.0f %% (median); direction over %zu rows: altitude %.2f, azimuth %.2f, "
                "chi-square z %.2f; the ground's light: mean sine of altitude %+.3f %%\n",
                f->qz_row, f->qz_max, f->chi_row, f->chi_max, nz, f->med, f->zcell_max,
                100 * median_abs(share, nz), f->nmom, f->zalt, f->zaz, f->zmom, 100 * f->refl);
    /* written so that a NaN fails */
    if (!(fabs(f->qz_max) <= Z_SUM))
        vfail(v, "D row %d: scale %.2f standard errors off", f->qz_row, f->qz_max);
    if (!(f->chi_max <= Z_CHI))
        vfail(v, "D row %d: its cells' chi-square is %.2f sigma high", f->chi_row, f->chi_max);
    if (!(fabs(f->zcell_max) <= Z_CELL))
        vfail(v, "D: a cell %.2f standard errors off", f->zcell_max);
    if (!median_ok(f->med, nz))
        vfail(v, "D: median |z| %.3f over %zu cells", f->med, nz);
    if (!(fabs(f->zalt) <= Z_MOM && fabs(f->zaz) <= Z_MOM && f->zmom <= Z_CHI))
        vfail(v, "D: the direct light drifts (altitude %.2f, azimuth %.2f, chi-square %.2f)",
              f->zalt, f->zaz, f->zmom);
    if (!(fabs(f->refl) <= D_REFL_TOL))
        vfail(v, "D: the ground's reflected light is %+.3f %% off in altitude", 100 * f->refl);
    free(z);
    free(vl);
    free(rate);
    free(rowsum);
    free(share);
}

/* The model against Radiance alone: mirrored rows' altitude-row sums. */
static int d_selfcheck(const dmodel *dm, const double *R, double *medp)
{
    const uint64_t NC = dm->nc;
    double *z = malloc(dm->nr * 64 * sizeof *z);
    assert_non_null(z);
    size_t nz = 0;
    for (uint64_t i = 0; i < dm->nr; i++) {
        uint64_t j = (uint64_t)dm->mirror[i];
        if (j <= i)
            continue;
        double br[2][64] = {{0}}, bp[2][64] = {{0}};
        for (int s = 0; s < 2; s++)
            for (uint64_t k = 1; k < NC; k++) {
                br[s][dm->band[k]] += R[(s ? j : i) * NC + k];
                bp[s][dm->band[k]] += dm->p[(s ? j : i) * NC + k];
            }
        for (int b = 1; b < dm->nbands; b++) {
            double var = 0;
            for (int s = 0; s < 2; s++) {
                double g = dm->g[s ? j : i], e = bp[s][b] + g * dm->rho * dm->wband[b];
                double e2 = bp[s][b] + g * pow(dm->rho / dm->ns2, 2) *
                                           (dm->vband[b] + pow(dm->ns2 * dm->wband[b], 2));
                var += fmax(0, e2 - e * e) / D_N;
            }
            if (var > 0)
                z[nz++] = (br[0][b] - br[1][b]) / sqrt(var);
        }
    }
    double med = median_abs(z, nz), chi = 0;
    for (size_t k = 0; k < nz; k++)
        chi += z[k] * z[k];
    fprintf(stderr,
            "D noise model on Radiance alone: %zu mirrored altitude-row sums, median |z| %.3f, "
            "chi-square z %.2f\n",
            nz, med, wh_z(chi, (double)nz));
    free(z);
    *medp = med;
    return median_ok(med, nz);
}

/* lumx's D.  Its direct light (stratified directions) has a few % of
 * Radiance's variance per cell at 2048 samples.  Its reflected light, the
 * split directions at each ground hit, is like Radiance's a count per patch:
 * 2048 x 128 samples against Radiance's 1000 x 81 leave lumx ~25 % of a
 * reflected cell's variance (4 times as many would cost 4 times the time). */
#define D_SAMPLES 2048
#define D_SPLIT 128

/* A row's weight moved from its brightest patch to the brighter neighbour,
 * as a share of the row: 10 % is 5-9 of Radiance's sigmas in each of the two
 * cells, caught in at least 90 % of the rows (97 % measured); 5 % is 3-5
 * sigma, at the limit of the reference's 1000 rays (caught in 55 of 81). */
#define LOCAL_MOVE 0.10

/* 5 % of each patch's value moved to its neighbour above (altitude, up = 1)
 * or to the next patch of its altitude row (azimuth, towards east). */
static void d_drift(const dmodel *dm, double *B, const double *A, int up)
{
    const uint64_t NC = dm->nc;
    memcpy(B, A, dm->nr * NC * sizeof *B);
    for (uint64_t k = 1; k + 1 < NC; k++) {
        uint64_t to;
        if (up) {
            double a0, a1, z0, z1, d[3];
            assert_ok(lumx_sky_patch_bounds(dm->mf, k, &a0, &a1, &z0, &z1));
            double alt = a1 + 0.5 * lumx_sky_alpha(dm->mf), az = 0.5 * (z0 + z1);
            d[0] = cos(alt) * sin(az);
            d[1] = cos(alt) * cos(az);
            d[2] = sin(alt);
            to = lumx_sky_patch(dm->mf, d);
        } else if (dm->band[k + 1] == dm->band[k]) {
            to = k + 1;
        } else {
            to = k; /* the last of a row goes to its first */
            while (dm->band[to - 1] == dm->band[k])
                to--;
        }
        for (uint64_t i = 0; i < dm->nr; i++) {
            double x = 0.05 * A[i * NC + k];
            B[i * NC + k] -= x;
            B[i * NC + to] += x;
        }
    }
}

static void test_daylight_vs_radiance(void **state)
{
    (void)state;
    const char *dir = shared_dir();
    SKIP_WITHOUT_SHARED(dir, "D");
    static const char *const files[] = {"ground.mat", "ground.rad", "sky_glow.rad", "window.rad",
                                        NULL};
    lumx_scene *sc = load_scene(dir, files, NULL, NULL);
    dmodel dm;
    d_model(&dm, dir, sc);
    const uint64_t NR = dm.nr, NC = dm.nc;
    double *R = load_ref(dir, "window_mf4_nr.dmx", NR, NC);
    double med;
    if (!d_selfcheck(&dm, R, &med))
        fail_msg("D's noise model does not describe Radiance's own spread (median |z| %.3f)", med);

    lumx_window_spec w = {.patterns = "window_glazing"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.mf = dm.mf;
    to.samples = D_SAMPLES;
    to.split = D_SPLIT;
    to.seed = test_seed();
    lumx_trace_result *r;
    assert_ok(lumx_trace_daylight(&r, sc, &w, 1, &to, NULL));
    lumx_trace_stats st;
    lumx_trace_get_stats(r, 0, &st);
    assert_int_equal(st.rows, NR);
    assert_int_equal(st.cols, NC);
    double *A = green_of(r);
    fprintf(stderr, "D: lumx %llu samples per row (split %d) in %.1f s\n",
            (unsigned long long)st.samples, D_SPLIT, st.seconds);
    verdict v = {0};
    dfig f = {0};
    d_compare(&dm, A, &st, R, &v, &f, 1);
    if (v.nfail)
        fail_msg("D vs Radiance: %s", v.msg);

    /* biases the comparison must catch */
    double *B = malloc(NR * NC * sizeof *B);
    assert_non_null(B);
    double *qz = malloc(NR * sizeof *qz);
    assert_non_null(qz);
    int caught = 0, zrow = 0;
    double zmin = INFINITY;
    char missed[256] = "";
    for (uint64_t i = 0; i < NR; i++) {
        memcpy(B, A, NR * NC * sizeof *B);
        for (uint64_t k = 0; k < NC; k++)
            B[i * NC + k] *= 1.03;
        verdict vb = {0};
        f.qz = qz;
        d_compare(&dm, B, &st, R, &vb, &f, 0);
        f.qz = NULL;
        caught += vb.nfail > 0;
        if (!vb.nfail && strlen(missed) < sizeof missed - 8)
            snprintf(missed + strlen(missed), sizeof missed - strlen(missed), " %llu",
                     (unsigned long long)i);
        if (fabs(qz[i]) < zmin) {
            zmin = fabs(qz[i]);
            zrow = (int)i;
        }
    }
    fprintf(stderr,
            "D, 3 %% on one row: caught for %d of %llu rows (missed:%s); its scale z >= %.1f "
            "(row %d)\n",
            caught, (unsigned long long)NR, caught < (int)NR ? missed : " none", zmin, zrow);
    /* the rows that straddle the horizon lose up to 3 % of their rays past
     * the ground's edge: that count, which Radiance's rows do not show, makes
     * their scale uncertain by 0.2-0.55 %; 3 % is 5.4 of those sigmas on the
     * worst row, 0, where this reference happens to have fewer than expected */
    if (caught < (int)NR - 2)
        fail_msg("D: a 3 %% bias on a single row went unnoticed in %d rows", (int)NR - caught);
    free(qz);
    for (int up = 0; up < 2; up++) {
        d_drift(&dm, B, A, up);
        verdict vb = {0};
        d_compare(&dm, B, &st, R, &vb, &f, 0);
        fprintf(stderr, "D, 5 %% of every patch moved %s: %s (direction z %.1f, %.1f)\n",
                up ? "up" : "east", vb.nfail ? "caught" : "MISSED", f.zalt, f.zaz);
        if (!vb.nfail)
            fail_msg("D: a drift of the sky went unnoticed");
    }
    {
        /* the ground's reflection off the cosine law: 7 % more light at the
         * zenith than at the horizon, the row sums kept */
        memcpy(B, A, NR * NC * sizeof *B);
        for (uint64_t i = 0; i < NR; i++)
            if (dm.f0[i + 1] == dm.f0[i])
                for (uint64_t k = 1; k < NC; k++)
                    B[i * NC + k] *= 1 + 0.07 * (dm.u[3 * k + 2] - 2.0 / 3);
        verdict vb = {0};
        d_compare(&dm, B, &st, R, &vb, &f, 0);
        fprintf(stderr, "D, the ground's light 7 %% off the cosine law: %s (%+.2f %%)\n",
                vb.nfail ? "caught" : "MISSED", 100 * f.refl);
        if (!vb.nfail)
            fail_msg("D: the ground's reflection off the cosine law went unnoticed");
    }
    caught = 0;
    int nlocal = 0;
    for (uint64_t i = 0; i < NR; i++) {
        uint64_t kmax = 1;
        double s = 0;
        for (uint64_t k = 1; k < NC; k++) {
            s += A[i * NC + k];
            if (A[i * NC + k] > A[i * NC + kmax])
                kmax = k;
        }
        if (!(dm.p[i * NC + kmax] > 0))
            continue; /* rows that see only the ground: no patch holds that much */
        /* to the brighter of its neighbours in its altitude row */
        uint64_t dst = kmax - 1;
        if (kmax + 1 < NC && dm.band[kmax + 1] == dm.band[kmax] &&
            (dm.band[kmax - 1] != dm.band[kmax] || A[i * NC + kmax + 1] > A[i * NC + kmax - 1]))
            dst = kmax + 1;
        memcpy(B, A, NR * NC * sizeof *B);
        B[i * NC + kmax] -= LOCAL_MOVE * s;
        B[i * NC + dst] += LOCAL_MOVE * s;
        verdict vb = {0};
        d_compare(&dm, B, &st, R, &vb, &f, 0);
        caught += vb.nfail > 0;
        nlocal++;
    }
    fprintf(stderr, "D, %.0f %% of a row moved to the next patch: caught for %d of %d rows\n",
            100 * LOCAL_MOVE, caught, nlocal);
    if (caught < nlocal * 9 / 10)
        fail_msg("D: weight moved within a row went unnoticed in %d rows", nlocal - caught);
    free(B);
    free(A);
    free(R);
    d_model_free(&dm);
    lumx_trace_free(r);
    lumx_scene_free(sc);
}

/* ---- V ---------------------------------------------------------------------------------
 * V's noise.  photocells_uhq.vmx is rcontrib -I+ -ab 12 -ad 400000 -lw 1e-6.  A sensor
 * is a Lambertian hit of reflectance pi (rcontrib's irradiance mode), so it gets n0^2
 * stratified cosine-weighted samples, n0 = 632 (rad_ndiv), each of weight w0 = pi /
 * n0^2.  A sample that sees the window adds w0 to its bin; each stratum holds one
 * sample, so a bin's count varies only through the strata its outline cuts: sum q (1 -
 * q) over them (q: the stratum's share of the bin), computed on Radiance's lattice
 * (for V_TURNS turns of it, as Radiance turns it at random).  A sample that hits the
 * ceiling or a wall (plastic 0.8, 0.5) gets 2 x 2 sub-samples there (rad_ndiv), each
 * of weight w0 rho / 4, and single samples from then on; Russian roulette (-lw) lifts
 * every weight below lw = 1e-6 to lw (surviving with probability weight / lw).  So
 * the light reflected once by the ceiling comes in paths of weight wc = w0 0.8 / 4 =
 * 1.57e-6 and all other reflected light in paths of weight lw (walls: w0 0.5 / 4 < lw;
 * two reflections or more: less still; the upward sensors do not see the floor).  A
 * bin's reflected part is a sum of independent paths: variance lw I + (wc - lw) C, I
 * its reflected light (Radiance's value less its direct part), C the part reflected
 * once by the ceiling, from lumx tracing the room with black walls and floor (it only
 * decides which of the two weights applies; its error moves sigma by a fraction of
 * its own).  40-45 % of the back sensors' bins are whole multiples of 1e-6 in the
 * reference: paths of weight lw only, as the model says.  The paths are many (I /
 * lw: hundreds to thousands per bin), so V's z-scores are normal.
 *
 * V's statistics, per sensor: its row sum; its bins' chi-square; lumx's variance
 * spread over the bins in proportion to value plus reflected part (next-event
 * estimation gets the direct part almost exactly).
 */

#define V_SAMPLES 262144 /* lumx's V: a median of 21 % of a bin's variance */
#define V_AUX 65536      /* the ceiling-only runs and the traced bias */
#define V_TURNS 3
#define V_SUB 4        /* sub-samples per axis of a stratum that an outline cuts */
#define ASCII_REL 1e-6 /* the reference is printed with 7 digits: its rounding, as a sigma */

typedef struct vmodel {
    uint64_t ns, nb;
    double w0, lw, wc;
    double *dir;   /* ns x nb: the direct part, as Radiance's strata sample it */
    double *sdir;  /* ns x nb: sum of q (1 - q) over the strata a bin's outline cuts */
    double *swin;  /* ns: the same for the whole window */
    double *ceil1; /* ns x nb: light reflected once by the ceiling */
    int *mirror;   /* nb: the bin mirrored by x -> 4 - x */
} vmodel;

static void v_model_free(vmodel *vm)
{
    free(vm->dir);
    free(vm->sdir);
    free(vm->swin);
    free(vm->ceil1);
    free(vm->mirror);
}

static int v_label(const poly *win, const lumx_frame *fr, const lumx_klems_basis *kb,
                   const double *pt, const double *d)
{
    if (!poly_hit(win, pt, d))
        return -1;
    double prop[3] = {-d[0], -d[1], -d[2]};
    return lumx_klems_bin_of_dir(kb, fr, prop);
}

static void v_dir_of(const double *ux, const double *uy, const double *n, double u, double w,
                     double *d)
{
    double x, y;
    concentric(u, w, &x, &y);
    double z = sqrt(fmax(0, 1 - x * x - y * y));
    for (int k = 0; k < 3; k++)
        d[k] = x * ux[k] + y * uy[k] + z * n[k];
}

/* Radiance's strata of sensor s's hemisphere against the window's bins. */
static void v_lattice(vmodel *vm, uint64_t s, const poly *win, const lumx_frame *fr,
                      const lumx_klems_basis *kb, const double *pt, int n0)
{
    const uint64_t NB = vm->nb;
    double n[3] = {pt[3], pt[4], pt[5]}, l = sqrt(dot3(n, n));
    for (int k = 0; k < 3; k++)
        n[k] /= l;
    double e[3] = {fabs(n[0]) < 0.6, fabs(n[0]) >= 0.6, 0}, t1[3], t2[3];
    double en = dot3(e, n);
    for (int k = 0; k < 3; k++)
        t1[k] = e[k] - en * n[k];
    l = sqrt(dot3(t1, t1));
    for (int k = 0; k < 3; k++)
        t1[k] /= l;
    t2[0] = n[1] * t1[2] - n[2] * t1[1];
    t2[1] = n[2] * t1[0] - n[0] * t1[2];
    t2[2] = n[0] * t1[1] - n[1] * t1[0];
    const int M = n0 + 1;
    int16_t *lab = malloc((size_t)M * M * sizeof *lab);
    assert_non_null(lab);
    double *dir = vm->dir + s * NB, *sdir = vm->sdir + s * NB, wt = 1.0 / V_TURNS;
    for (int turn = 0; turn < V_TURNS; turn++) {
        double psi = (turn + 0.5) * (M_PI / 2) / V_TURNS, ux[3], uy[3];
        for (int k = 0; k < 3; k++)
            ux[k] = cos(psi) * t1[k] + sin(psi) * t2[k];
        uy[0] = n[1] * ux[2] - n[2] * ux[1];
        uy[1] = n[2] * ux[0] - n[0] * ux[2];
        uy[2] = n[0] * ux[1] - n[1] * ux[0];
        for (int I = 0; I < M; I++)
            for (int J = 0; J < M; J++) {
                double d[3];
                v_dir_of(ux, uy, n, (double)J / n0, (double)I / n0, d);
                lab[I * M + J] = (int16_t)v_label(win, fr, kb, pt, d);
            }
        for (int I = 0; I < n0; I++)
            for (int J = 0; J < n0; J++) {
                int c0 = lab[I * M + J], c1 = lab[I * M + J + 1], c2 = lab[(I + 1) * M + J],
                    c3 = lab[(I + 1) * M + J + 1];
                if (c0 == c1 && c0 == c2 && c0 == c3) {
                    if (c0 >= 0)
                        dir[c0] += wt * vm->w0;
                    continue;
                }
                int bins[V_SUB * V_SUB], cnt[V_SUB * V_SUB], nl = 0, in = 0;
                for (int a = 0; a < V_SUB * V_SUB; a++) {
                    double d[3];
                    v_dir_of(ux, uy, n, (J + (a % V_SUB + 0.5) / V_SUB) / n0,
                             (I + (a / V_SUB + 0.5) / V_SUB) / n0, d);
                    int b = v_label(win, fr, kb, pt, d), x = 0;
                    if (b < 0)
                        continue;
                    in++;
                    while (x < nl && bins[x] != b)
                        x++;
                    if (x == nl) {
                        bins[nl] = b;
                        cnt[nl++] = 0;
                    }
                    cnt[x]++;
                }
                for (int x = 0; x < nl; x++) {
                    double q = (double)cnt[x] / (V_SUB * V_SUB);
                    dir[bins[x]] += wt * vm->w0 * q;
                    sdir[bins[x]] += wt * q * (1 - q);
                }
                double q = (double)in / (V_SUB * V_SUB);
                vm->swin[s] += wt * q * (1 - q);
            }
    }
    free(lab);
}

typedef struct vfig {
    double zsum[8], chiz[8], sa[8], sr[8];
    double med, zmax;
    size_t n;
} vfig;

static void v_compare(const vmodel *vm, const double *A, const lumx_trace_stats *st,
                      const double *R, verdict *v, vfig *f, int verbose)
{
    const uint64_t NB = vm->nb;
    memset(f, 0, sizeof *f);
    assert_true(vm->ns <= 8);
    double *z = calloc(vm->ns * NB, sizeof *z), *share = calloc(vm->ns * NB, sizeof *share);
    assert_true(z && share);
    size_t nz = 0;
    for (uint64_t s = 0; s < vm->ns; s++) {
        const double *a = A + s * NB, *r = R + s * NB, *dir = vm->dir + s * NB,
                     *sdir = vm->sdir + s * NB, *c1 = vm->ceil1 + s * NB;
        double sa = 0, sr = 0, sd = 0, sc = 0, den = 0;
        for (uint64_t b = 0; b < NB; b++) {
            sa += a[b];
            sr += r[b];
            sd += dir[b];
            sc += c1[b];
            den += a[b] + fmax(0, a[b] - dir[b]);
        }
        f->sa[s] = sa;
        f->sr[s] = sr;
        if (sd == 0) {
            /* a sensor that does not see the window: the rooftop one, outside */
            for (uint64_t b = 0; b < NB; b++)
                if (a[b] != 0 || r[b] != 0)
                    vfail(v, "V sensor %llu bin %llu: %g vs Radiance %g, not 0",
                          (unsigned long long)s, (unsigned long long)b, a[b], r[b]);
            continue;
        }
        double tot = (double)NB * st->row_rms[s] * st->row_rms[s], chi = 0;
        size_t nbin = 0;
        for (uint64_t b = 0; b < NB; b++) {
            double vr = vm->w0 * vm->w0 * sdir[b] + vm->lw * fmax(0, r[b] - dir[b]) +
                        (vm->wc - vm->lw) * c1[b] + pow(ASCII_REL * r[b], 2);
            double vl = den > 0 ? tot * (a[b] + fmax(0, a[b] - dir[b])) / den : 0;
            if (!(vr + vl > 0)) {
                if (a[b] != r[b])
                    vfail(v, "V sensor %llu bin %llu: %g vs Radiance %g", (unsigned long long)s,
                          (unsigned long long)b, a[b], r[b]);
                continue;
            }
            double zb = (a[b] - r[b]) / sqrt(vr + vl);
            share[nz] = vl / (vr + vl);
            z[nz++] = zb;
            chi += zb * zb;
            nbin++;
            if (fabs(zb) > fabs(f->zmax))
                f->zmax = zb;
        }
        double vr = vm->w0 * vm->w0 * vm->swin[s] + vm->lw * fmax(0, sr - sd) +
                    (vm->wc - vm->lw) * sc + pow(ASCII_REL * sr, 2);
        double vl = pow(st->row_rel[s] * sa, 2);
        f->zsum[s] = (sa - sr) / sqrt(vr + vl);
        f->chiz[s] = wh_z(chi, (double)nbin);
        if (verbose)
            fprintf(stderr,
                    "V vs Radiance: sensor %llu: sum %.5f vs %.5f (%+.2f %%, sigma %.2f %% of "
                    "which lumx %.0f %%), z %.2f; %zu bins: chi-square z %.2f\n",
                    (unsigned long long)s, sa, sr, 100 * (sa / sr - 1), 100 * sqrt(vr + vl) / sr,
                    100 * vl / (vr + vl), f->zsum[s], nbin, f->chiz[s]);
        if (!(fabs(f->zsum[s]) <= Z_SUM))
            vfail(v, "V sensor %llu: sum %.5f vs Radiance %.5f, %.2f standard errors",
                  (unsigned long long)s, sa, sr, f->zsum[s]);
        if (!(f->chiz[s] <= Z_CHI))
            vfail(v, "V sensor %llu: its bins' chi-square is %.2f sigma high",
                  (unsigned long long)s, f->chiz[s]);
    }
    f->n = nz;
    f->med = median_abs(z, nz);
    if (verbose)
        fprintf(stderr,
                "V vs Radiance: %zu bins: median |z| %.3f, largest %.2f, lumx's share of the "
                "variance %.0f %% (median)\n",
                nz, f->med, f->zmax, 100 * median_abs(share, nz));
    if (!median_ok(f->med, nz))
        vfail(v, "V: median |z| %.3f over %zu bins", f->med, nz);
    if (!(fabs(f->zmax) <= Z_CELL))
        vfail(v, "V: a bin %.2f standard errors off", f->zmax);
    free(z);
    free(share);
}

/* The model against Radiance alone: mirrored bins. */
static int v_selfcheck(const vmodel *vm, const double *R, double *medp)
{
    const uint64_t NB = vm->nb;
    double *z = malloc(vm->ns * NB * sizeof *z), chi = 0;
    assert_non_null(z);
    size_t nz = 0;
    for (uint64_t s = 0; s < vm->ns; s++)
        for (uint64_t b = 0; b < NB; b++) {
            uint64_t m = (uint64_t)vm->mirror[b];
            if (m <= b)
                continue;
            double var = 0;
            for (int t = 0; t < 2; t++) {
                uint64_t x = s * NB + (t ? m : b);
                var += vm->w0 * vm->w0 * vm->sdir[x] + vm->lw * fmax(0, R[x] - vm->dir[x]) +
                       (vm->wc - vm->lw) * vm->ceil1[x] + pow(ASCII_REL * R[x], 2);
            }
            if (var > 0) {
                z[nz] = (R[s * NB + b] - R[s * NB + m]) / sqrt(var);
                chi += z[nz] * z[nz];
                nz++;
            }
        }
    double med = median_abs(z, nz);
    fprintf(stderr,
            "V noise model on Radiance alone: %zu mirrored bins, median |z| %.3f, chi-square z "
            "%.2f\n",
            nz, med, wh_z(chi, (double)nz));
    free(z);
    *medp = med;
    return median_ok(med, nz);
}

static char *room_mat(double wall, double floor, double ceiling)
{
    static char buf[512];
    snprintf(buf, sizeof buf,
             "void plastic wall_mat 0 0 5 %.17g %.17g %.17g 0 0\n"
             "void plastic floor_mat 0 0 5 %.17g %.17g %.17g 0 0\n"
             "void plastic ceiling_mat 0 0 5 %.17g %.17g %.17g 0 0\n",
             wall, wall, wall, floor, floor, floor, ceiling, ceiling, ceiling);
    return buf;
}

static lumx_trace_result *trace_v(const char *dir, const char *mat, const double *pts,
                                  uint64_t npts, uint64_t samples, int bounces)
{
    static const char *const files[] = {"room.mat", "room.rad", "southwall.rad", "windowglow.rad",
                                        NULL};
    lumx_scene *sc = load_scene(dir, files, "room.mat", mat);
    lumx_window_spec w = {.patterns = "windowglow"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.samples = samples;
    to.bounces = bounces;
    to.seed = test_seed();
    lumx_trace_result *r;
    assert_ok(lumx_trace_sensors(&r, sc, pts, npts, &w, 1, &to, NULL));
    lumx_scene_free(sc);
    return r;
}

/* V's noise model for the sensors pts, from the reference's settings. */
static void v_model(vmodel *vm, const char *dir, const double *pts, uint64_t npts)
{
    const lumx_klems_basis *kb = lumx_klems_std(LUMX_KLEMS_FULL);
    const uint64_t NB = (uint64_t)kb->n;
    memset(vm, 0, sizeof *vm);
    vm->ns = npts;
    vm->nb = NB;
    vm->lw = 1e-6;
    const double ad = 400000;
    int n0 = rad_ndiv(ad, vm->lw, 1, M_PI);
    assert_int_equal(n0, 632);
    vm->w0 = M_PI / ((double)n0 * n0);
    double rc = mat_refl(dir, "room.mat", "ceiling_mat"),
           rw = mat_refl(dir, "room.mat", "wall_mat"), rf = mat_refl(dir, "room.mat", "floor_mat");
    int nc = rad_ndiv(ad, vm->lw, vm->w0, rc);
    vm->wc = fmax(vm->lw, vm->w0 * rc / (nc * nc));
    /* the first reflection is on the ceiling or a wall, the second anywhere
     * but on the same plane (walls see each other) */
    const double refl[3] = {rc, rw, rf};
    for (int x = 0; x < 2; x++) {
        int n1 = rad_ndiv(ad, vm->lw, vm->w0, refl[x]);
        double w1 = vm->w0 * refl[x] / (n1 * n1);
        if (x == 1)
            assert_true(w1 < vm->lw); /* walls: once-reflected light is rouletted to lw */
        for (int y = x == 0; y < 3; y++) {
            int n2 = rad_ndiv(ad, vm->lw, w1, refl[y]);
            assert_true(w1 * refl[y] / (n2 * n2) < vm->lw); /* two reflections */
        }
    }
    for (uint64_t s = 0; s < npts; s++) /* upward sensors above the floor: it is not seen */
        assert_true(pts[6 * s + 3] == 0 && pts[6 * s + 4] == 0 && pts[6 * s + 5] > 0 &&
                    pts[6 * s + 2] > 0);
    vm->dir = calloc(npts * NB, sizeof(double));
    vm->sdir = calloc(npts * NB, sizeof(double));
    vm->swin = calloc(npts, sizeof(double));
    vm->mirror = calloc(NB, sizeof(int));
    assert_true(vm->dir && vm->sdir && vm->swin && vm->mirror);
    for (int b = 0; b < kb->nbands; b++)
        for (int j = 0; j < kb->nphi[b]; j++)
            vm->mirror[kb->first[b] + j] =
                kb->first[b] + ((kb->nphi[b] / 2 - j) % kb->nphi[b] + kb->nphi[b]) % kb->nphi[b];
    static const char *const files[] = {"windowglow.rad", NULL};
    lumx_scene *sc = load_scene(dir, files, NULL, NULL);
    poly win;
    get_poly(sc, "window_glow", &win);
    lumx_scene_free(sc);
    /* klems_full.cal kbinS: normal +y into the room, up +z */
    const double N[3] = {0, 1, 0}, up[3] = {0, 0, 1};
    lumx_frame fr;
    assert_ok(lumx_frame_make(&fr, N, up));
    for (uint64_t s = 0; s < npts; s++)
        v_lattice(vm, s, &win, &fr, kb, pts + 6 * s, n0);
    /* the ceiling's once-reflected light: same seed, so the direct parts of
     * the two runs are the same numbers */
    const char *mat = room_mat(0, 0, rc);
    lumx_trace_result *r1 = trace_v(dir, mat, pts, npts, V_AUX, 1);
    lumx_trace_result *r2 = trace_v(dir, mat, pts, npts, V_AUX, 2);
    const double *x1 = lumx_trace_data(r1, 0), *x2 = lumx_trace_data(r2, 0);
    vm->ceil1 = calloc(npts * NB, sizeof(double));
    assert_non_null(vm->ceil1);
    for (uint64_t i = 0; i < npts * NB; i++)
        vm->ceil1[i] = fmax(0, x2[3 * i + 1] - x1[3 * i + 1]);
    lumx_trace_free(r1);
    lumx_trace_free(r2);
}

static void test_sensors_vs_radiance(void **state)
{
    (void)state;
    const char *dir = shared_dir();
    SKIP_WITHOUT_SHARED(dir, "V");
    char p[1200];
    snprintf(p, sizeof p, "%s/scene/photocells.pts", dir);
    double *pts;
    uint64_t npts;
    assert_ok(lumx_points_read(p, &pts, &npts, NULL));
    assert_int_equal(npts, 6);
    const uint64_t NB = (uint64_t)lumx_klems_std(LUMX_KLEMS_FULL)->n;
    double *R = load_ref(dir, "photocells_uhq.vmx", npts, NB);
    vmodel vm;
    v_model(&vm, dir, pts, npts);
    double med;
    if (!v_selfcheck(&vm, R, &med))
        fail_msg("V's noise model does not describe Radiance's own spread (median |z| %.3f)", med);

    lumx_trace_result *r = trace_v(dir, NULL, pts, npts, V_SAMPLES, -1);
    lumx_trace_stats st;
    lumx_trace_get_stats(r, 0, &st);
    double *A = green_of(r);
    fprintf(stderr, "V: lumx %llu samples per sensor in %.1f s\n", (unsigned long long)st.samples,
            st.seconds);
    verdict v = {0};
    vfig f;
    v_compare(&vm, A, &st, R, &v, &f, 1);
    if (v.nfail)
        fail_msg("V vs Radiance: %s", v.msg);

    /* biases the comparison must catch */
    double *B = malloc(npts * NB * sizeof *B);
    assert_non_null(B);
    for (uint64_t s = 0; s < npts; s++) {
        if (!(f.sr[s] > 0))
            continue;
        for (int q = 0; q < 2; q++) {
            double scale = q ? 1.05 : 1.03;
            memcpy(B, A, npts * NB * sizeof *B);
            for (uint64_t b = 0; b < NB; b++)
                B[s * NB + b] *= scale;
            verdict vb = {0};
            vfig fb;
            v_compare(&vm, B, &st, R, &vb, &fb, 0);
            fprintf(stderr, "V, %.0f %% on sensor %llu: %s (sum z %.1f)\n", 100 * (scale - 1),
                    (unsigned long long)s, vb.nfail ? "caught" : "MISSED", fb.zsum[s]);
            if (!vb.nfail)
                fail_msg("V: a %.0f %% bias on sensor %llu went unnoticed", 100 * (scale - 1),
                         (unsigned long long)s);
        }
    }
    {
        double rw = mat_refl(dir, "room.mat", "wall_mat");
        lumx_trace_result *rb = trace_v(dir,
                                        room_mat(0.9 * rw, mat_refl(dir, "room.mat", "floor_mat"),
                                                 mat_refl(dir, "room.mat", "ceiling_mat")),
                                        pts, npts, V_AUX, -1);
        lumx_trace_stats sb;
        lumx_trace_get_stats(rb, 0, &sb);
        double *Ab = green_of(rb);
        verdict vb = {0};
        vfig fb;
        v_compare(&vm, Ab, &sb, R, &vb, &fb, 0);
        fprintf(stderr, "V, walls %.2f instead of %.2f: %s (sum z", 0.9 * rw, rw,
                vb.nfail ? "caught" : "MISSED");
        for (uint64_t s = 1; s < npts; s++)
            fprintf(stderr, " %.1f", fb.zsum[s]);
        fprintf(stderr, ")\n");
        if (!vb.nfail)
            fail_msg("V: walls of reflectance %.2f went unnoticed", 0.9 * rw);
        free(Ab);
        lumx_trace_free(rb);
    }
    free(B);
    free(A);
    free(R);
    free(pts);
    v_model_free(&vm);
    lumx_trace_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_daylight_vs_radiance),
        cmocka_unit_test(test_sensors_vs_radiance),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
