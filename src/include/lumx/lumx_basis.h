/* SPDX-License-Identifier: MIT */
/*
 * Angular bases of the matrix method: Tregenza/Reinhart sky patches and Klems
 * window bins, in Radiance's ordering and frames (formats/radiance.md §4, §5).
 * Shared by the sky generator, the BSDF reader, the tracer and the checks in
 * matmul.  Pure functions, thread safe.
 *
 * World coordinates: +X east, +Y north, +Z up.  Angles are radians unless a
 * name says otherwise.
 */
#ifndef LUMX_BASIS_H
#define LUMX_BASIS_H

#include <stdint.h>

#include "lumx_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- sky patches: Reinhart MF:n (n = 1 is Tregenza) ------------------------
 * Index 0 is the ground patch; 1 .. 144n^2 are the sky rows from the horizon
 * up, each row starting at north (patch centred on azimuth 0) and turning
 * towards east; the last index, 144n^2 + 1, is the zenith cap.  So a basis
 * with the ground has 144n^2 + 2 entries (146, 578, 2306, ...). */

/* Entries including the ground patch. */
LUMX_API
uint64_t lumx_sky_count(int mf);
/* Row angular height alpha = 90 deg / (7 mf + 0.5), in radians. */
LUMX_API
double lumx_sky_alpha(int mf);
/* Patch of a direction from the ground towards the sky (need not be unit):
 * 0 for directions at or below the horizon. */
LUMX_API
uint64_t lumx_sky_patch(int mf, const double dir[3]);
/* Centre direction (unit) of a patch; the ground is (0,0,-1). */
LUMX_API
void lumx_sky_patch_dir(int mf, uint64_t patch, double dir[3]);
/* Solid angle of a patch (the ground: 2 pi). */
LUMX_API
double lumx_sky_patch_omega(int mf, uint64_t patch);
/* Altitude and azimuth bounds of a sky patch: alt in [alt0, alt1), azimuth
 * (from north towards east) in [az0, az1) where az0 may be negative (the
 * patch straddling north).  The zenith cap has az0 = 0, az1 = 2 pi.
 * Returns LUMX_EARG for the ground or an index out of range. */
LUMX_API
int lumx_sky_patch_bounds(int mf, uint64_t patch, double *alt0, double *alt1, double *az0,
                          double *az1);

/* Daylight coefficients of an unobstructed sensor facing n (need not be
 * unit): out[p] = integral over patch p of max(0, n.w) dw, the irradiance
 * per unit radiance of the patch, for every entry of the basis (the ground
 * patch 0 is the lower hemisphere).  Exact in azimuth, the midpoint rule in
 * sin(altitude) (exact for an upward sensor, where n.w is linear in it).
 * The sum of the row is pi.  out has lumx_sky_count(mf) entries. */
LUMX_API
int lumx_sky_sensor_coeffs(int mf, const double n[3], double *out);

/* ---- Klems bases -------------------------------------------------------------- */

#define LUMX_KLEMS_MAX_BANDS 46

typedef struct lumx_klems_basis {
    int nbands;
    double theta[LUMX_KLEMS_MAX_BANDS + 1]; /* band edges, radians, theta[0] = 0 */
    int nphi[LUMX_KLEMS_MAX_BANDS];
    int first[LUMX_KLEMS_MAX_BANDS]; /* index of the first bin of each band */
    int n;                           /* bins */
    char name[64];
} lumx_klems_basis;

/* The three standard bases (full 145, half 77, quarter 41); NULL otherwise. */
LUMX_API
const lumx_klems_basis *lumx_klems_std(lumx_klems k);
/* A custom basis from band edges (degrees, nbands+1 values from 0 to 90) and
 * azimuth divisions (as in an XML <AngleBasis>).  Validates everything. */
LUMX_API
LUMX_NODISCARD int lumx_klems_make(lumx_klems_basis *b, int nbands, const double *theta_deg,
                                   const int *nphi, const char *name);
/* Bin of polar angle theta and azimuth phi (radians, any phi); -1 if theta is
 * outside [0, pi/2].  A theta on a band edge belongs to the upper band. */
LUMX_API
int lumx_klems_bin(const lumx_klems_basis *b, double theta, double phi);
/* Band of a bin, its theta range and its phi centre and width. */
LUMX_API
void lumx_klems_bin_range(const lumx_klems_basis *b, int bin, double *theta0, double *theta1,
                          double *phi_c, double *phi_w);
/* Projected solid angle Lambda = pi (cos^2 t0 - cos^2 t1) / nphi (sum = pi). */
LUMX_API
double lumx_klems_lambda(const lumx_klems_basis *b, int bin);
/* The bin rotated by 180 degrees of azimuth within its band (reciprocity). */
LUMX_API
int lumx_klems_rotate180(const lumx_klems_basis *b, int bin);

/* ---- the window frame (§5.3) ---------------------------------------------------
 * Z = N, the window normal pointing INTO the room; X = up x N (normalised);
 * Y = N x X (the up vector made orthogonal to N).  A Klems direction is the
 * propagation direction of light into the room: theta from Z, phi from X
 * towards Y.  V, T and D all use this, so they chain without flips. */
typedef struct lumx_frame {
    double x[3], y[3], z[3];
} lumx_frame;

/* Build the frame; LUMX_EARG if N is zero or up is parallel to N. */
LUMX_API
LUMX_NODISCARD int lumx_frame_make(lumx_frame *f, const double normal[3], const double up[3]);
/* Default up for a normal as rfluxmtx picks it: +Z unless |N_z| >= 0.7, then +Y. */
LUMX_API
void lumx_frame_default_up(const double normal[3], double up[3]);
/* Bin of a light propagation direction (need not be unit); -1 if it does not
 * enter the room (dir . N <= 0). */
LUMX_API
int lumx_klems_bin_of_dir(const lumx_klems_basis *b, const lumx_frame *f, const double dir[3]);
/* A propagation direction in `bin` from two uniform numbers in [0,1):
 * cosine-weighted within the bin (uniform in cos^2 theta and in phi), as
 * rfluxmtx samples Klems senders.  Unit vector in world coordinates. */
LUMX_API
void lumx_klems_sample(const lumx_klems_basis *b, const lumx_frame *f, int bin, double u1,
                       double u2, double dir[3]);
/* Centre direction of a bin (theta and phi at the middle of their ranges;
 * the polar cap is the normal). */
LUMX_API
void lumx_klems_center(const lumx_klems_basis *b, const lumx_frame *f, int bin, double dir[3]);

#ifdef __cplusplus
}
#endif
#endif
