/* SPDX-License-Identifier: MIT */
/* Internal: the Perez sky model of gendaymtx, split into a per-time-step
 * preparation and a per-patch evaluation (sky_perez.c), shared by the annual
 * matrix source (sky_matrix.c) and the one-moment vectors (sky_vec.c). */
#ifndef LUMX_SKY_INTERNAL_H
#define LUMX_SKY_INTERNAL_H

#include "../common/lumx_internal.h"
#include "lumx/lumx_basis.h"
#include "lumx/lumx_sky.h"

#define SKY_PI 3.14159265358979323846
/* Radiance's SUN_ANG_DEG / 2: the sun disc's angular radius, degrees */
#define SKY_SUN_HALF_DEG (0.533 / 2.)
#define SKY_EFFICACY 179.0 /* lm/W of equal-energy white (Radiance's WHTEFFICACY) */

/* Patch geometry as gendaymtx's rh_init stores it: single precision angles
 * and solid angles (the values it computes with), plus what the evaluation
 * needs per patch, in double. */
typedef struct sky_geom {
    int mf;
    size_t n;       /* patches with the ground: 144 mf^2 + 2 */
    size_t nrows;   /* rows of patches including the zenith cap: 7 mf + 1 */
    float *alt, *azi, *dom;
    double *cz, *sz;   /* cos, sin of the zenith angle pi/2 - alt */
    double *ca, *sa;   /* cos, sin of the azimuth */
    double *vec;       /* 3 per patch: the direction gendaymtx compares with the sun */
    double *tsin;      /* Radiance's table sine of the altitude (tcos.c, 1024 steps) */
    uint32_t *row;     /* row of each sky patch (0 for the ground, unused) */
    size_t *row_first; /* first patch of each row, nrows + 1 entries */
} sky_geom;

int sky_geom_init(sky_geom *g, int mf);
void sky_geom_free(sky_geom *g);

/* One time step's inputs, after the sequential state of gendaymtx (dew point
 * running mean, the leap-day shift of the julian date) was applied. */
typedef struct sky_step {
    int jd;             /* julian day for the sun and the eccentricity */
    double alt, azi;    /* sun (azimuth from north towards east, rotation applied) */
    double dir, dif;    /* the record's values as gendaymtx uses them */
    double dew;         /* dew point */
    int sun_in_sky;     /* alt > -0.2665 deg */
} sky_step;

/* The constant parts of a run. */
typedef struct sky_model {
    sky_geom g;
    lumx_weather_units units;
    int solar;
    float skycolor[3], suncolor[3], grefl[3];
    int sky_on, sun_on;      /* bright(skycolor) > 1e-4, bright(suncolor) > 1e-4 */
} sky_model;

/* What one column needs to evaluate any of its patches. */
typedef struct sky_col {
    int zero;        /* the whole column is 0 (no light) */
    int sky;         /* sky patches are nonzero */
    int uniform;     /* the Perez sky integrated to ~0: uniform sky */
    double pp[5];    /* Perez a..e */
    double csz, ssz; /* cos, sin of the (clamped) sun zenith angle */
    double caz, saz; /* cos, sin of the sun azimuth */
    double sf;       /* normalisation / 179 */
    float ground[3];
    double dir_illum; /* the direct normal illuminance (lux; -O1: 179 x W m-2) */
    int nsun;
    uint32_t sun_patch[4];
    float sun_add[4][3];
} sky_col;

/* The tile of h's grid at cursor (*ti, *tj) in canonical order: its corner
 * and size, the cursor moved on; 0 past the last tile. */
static inline int sky_tile_step(const lumx_header *h, uint64_t *ti, uint64_t *tj, uint64_t *r0,
                                uint64_t *c0, uint32_t *nr, uint32_t *nc)
{
    if (*ti >= lumx_header_tile_nrow(h))
        return 0;
    *r0 = *ti * h->tile_rows;
    *c0 = *tj * h->tile_cols;
    *nr = (uint32_t)LUMX_MIN((uint64_t)h->tile_rows, h->nrows - *r0);
    *nc = (uint32_t)LUMX_MIN((uint64_t)h->tile_cols, h->ncols - *c0);
    if (++*tj == lumx_header_tile_ncol(h)) {
        *tj = 0;
        ++*ti;
    }
    return 1;
}

/* The steps of every record of w (gendaymtx's sequential state resolved),
 * the "unusually bright" warnings counted into info (sky_matrix.c). */
void sky_steps_prepare(const lumx_weather *w, const lumx_sky_opts *so, sky_step *all,
                       lumx_sky_info *info);
/* The time axis of a sky's columns: w's series with the site; with keep,
 * the kept entries selected. */
int sky_time_axis(lumx_axis *a, const lumx_weather *w, const uint8_t *keep);

int sky_model_init(sky_model *m, int mf, const lumx_sky_opts *so, lumx_weather_units units);
void sky_model_free(sky_model *m);

/* Prepare a column.  With L non-NULL, the relative luminance of every patch
 * (float, as gendaymtx keeps it) is left in L[0..n) for sky_col_eval. */
void sky_col_prepare(const sky_model *m, const sky_step *st, sky_col *c, float *L);
/* Values of patches [p0, p1) of a column: out[(p - p0) * stride + k].  L is
 * what sky_col_prepare left, or NULL to recompute it (same values). */
void sky_col_eval(const sky_model *m, const sky_col *c, size_t p0, size_t p1, const float *L,
                  float *out, size_t stride);

/* Radiance's sun.c, angles in radians, longitude and meridian WEST positive
 * (as sun.c keeps them); sky_sazi is from SOUTH towards WEST as there. */
double sky_sdec(int jd);
double sky_stadj(int jd, double lon_w, double mer_w);
double sky_salt(double lat, double sd, double st);
double sky_sazi(double lat, double sd, double st);

/* Radiance's bright(): CIE Y of an RGB colour with its standard primaries. */
double sky_bright(const double rgb[3]);

#endif
