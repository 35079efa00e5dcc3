/* SPDX-License-Identifier: MIT */
/*
 * BSDFs for the matrix method: WINDOW6/LBNL XML files with Klems bases, the T
 * (and R) matrices Radiance builds from them, and plain specular glazing
 * (formats/radiance.md §6).
 *
 * Naming: blocks are named as the XML names them (WINDOW's orientation:
 * "front" is the outside).  Radiance swaps them: WINDOW "Transmission
 * Front" is Radiance's back-incident transmission tb, and so on (§6.2).
 *
 * Ownership: a lumx_bsdf belongs to the caller (lumx_bsdf_free); sources
 * made from it copy what they need.  Thread safety: a lumx_bsdf may be read
 * from several threads; the XML reader may be called from several threads.
 */
#ifndef LUMX_BSDF_H
#define LUMX_BSDF_H

#include <stdint.h>

#include "lumx_basis.h"
#include "lumx_source.h"
#include "lumx_stream.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum lumx_bsdf_block {
    LUMX_BSDF_TRANS_FRONT = 0, /* "Transmission Front" (Radiance tb) */
    LUMX_BSDF_TRANS_BACK = 1,  /* "Transmission Back"  (Radiance tf) */
    LUMX_BSDF_REFL_FRONT = 2,  /* "Reflection Front"   (Radiance rb) */
    LUMX_BSDF_REFL_BACK = 3    /* "Reflection Back"    (Radiance rf) */
} lumx_bsdf_block;

typedef enum lumx_bsdf_band { LUMX_BSDF_VISIBLE = 0, LUMX_BSDF_SOLAR = 1 } lumx_bsdf_band;

/* One WavelengthDataBlock: a BSDF (1/sr) on Klems bases. */
typedef struct lumx_bsdf_data {
    int present;
    lumx_klems_basis in;  /* ColumnAngleBasis: incident directions */
    lumx_klems_basis out; /* RowAngleBasis: outgoing directions */
    float *v;             /* out.n x in.n values, v[o * in.n + i]; negatives made 0 */
    uint64_t line;        /* line of the ScatteringData element */
    uint64_t nneg;        /* negative values made 0 (as Radiance does) */
} lumx_bsdf_data;

typedef struct lumx_bsdf {
    char name[256];             /* file name for messages */
    char material[256];         /* Material/Name, "" when absent */
    int nlayers;                /* <Layer> elements in <Optical> */
    int layer;                  /* the one read, 1-based */
    lumx_bsdf_data d[2][4];     /* [band][block] */
} lumx_bsdf;

/* Read a WINDOW6 XML BSDF (libxml2; no network, no DTD).  layer = 1-based
 * <Layer> to read, 0 = the first one with data.  Errors name the file and the
 * line: malformed XML, a missing element, a basis that is not Klems (tensor
 * trees: LUMX_ENOTSUP, the matrix method needs Klems), ScatteringData whose
 * count does not match its bases or that is not numeric.  Visible and Solar
 * blocks are kept; other wavelengths (NIR, CIE-X/Z colour) are ignored. */
LUMX_API
LUMX_NODISCARD int lumx_bsdf_read(lumx_bsdf **out, const char *path, int layer,
                                  const lumx_opts *o);
/* The same from an open stream (a pipe, a "!command"), which it closes. */
LUMX_API
LUMX_NODISCARD int lumx_bsdf_read_stream(lumx_bsdf **out, lumx_stream *s, int layer,
                                         const lumx_opts *o);
LUMX_API
LUMX_NODISCARD int lumx_bsdf_read_mem(lumx_bsdf **out, const void *buf, size_t len,
                                      const char *name, int layer, const lumx_opts *o);
LUMX_API
void lumx_bsdf_free(lumx_bsdf *b);

/* Which matrix to build. */
typedef enum lumx_bsdf_kind {
    LUMX_BSDF_T = 0,       /* transmission into the room: the T of V T D s */
    LUMX_BSDF_R_ROOM = 1,  /* reflection on the room side (Radiance rmtxop -rf) */
    LUMX_BSDF_R_OUT = 2    /* reflection on the outside (rmtxop -rb) */
} lumx_bsdf_kind;

typedef struct lumx_bsdf_mopts {
    lumx_bsdf_kind kind;
    lumx_bsdf_band band;
    double normal[3]; /* window normal INTO the room [0,1,0] */
    double up[3];     /* [0,0,1] */
} lumx_bsdf_mopts;

LUMX_API
void lumx_bsdf_mopts_init(lumx_bsdf_mopts *mo);

/* What the construction did. */
typedef struct lumx_bsdf_minfo {
    int reciprocity;    /* T came from "Transmission Back" by reciprocity */
    double diffuse;     /* Lambertian part taken out and added back (Radiance's
                           minimum extraction), as a BSDF (1/sr); 0 if none */
    uint64_t nneg;      /* entries that became negative when it was taken out */
} lumx_bsdf_minfo;

/* The matrix Radiance's cm_loadBTDF / cm_loadBRDF builds (rmtxop FILE.xml):
 *   T[o][i] = (BTDF[o][i] + diffuse) x Lambda_in(i)  from "Transmission Front";
 *   from "Transmission Back" only, by reciprocity (transpose and 180 degrees of
 *   azimuth):  T[r][c] = (BTDF_back[rot c][rot r] + diffuse) x Lambda(c).
 * Radiance first takes the smallest (slightly perturbed) value out as a
 * Lambertian part when it exceeds 0.01/pi and adds it back; this is
 * reproduced, so values agree with rmtxop to float rounding.  RGB float32,
 * units coefficient, rows = outgoing and columns = incident Klems bins with
 * the window frame of `mo`.  LUMX_EFORMAT when the block is absent. */
LUMX_API
LUMX_NODISCARD int lumx_bsdf_matrix_new(lumx_source **out, const lumx_bsdf *b,
                                        const lumx_bsdf_mopts *mo, lumx_bsdf_minfo *info);

/* ---- plain specular glazing ------------------------------------------------------ */

/* A single uncoated pane of refractive index n whose normal-incidence
 * transmittance is tvis: Fresnel reflection at both faces (s and p averaged),
 * multiple reflections inside, and absorption a0^(1 / cos theta_t) along the
 * refracted path, a0 solved so that tau(0) = tvis.  tvis may not exceed the
 * lossless pane's 2n / (n^2 + 1) (0.9216 for n = 1.52): LUMX_EARG. */
typedef struct lumx_glazing {
    double tvis, n;
    double a0; /* internal transmittance at normal incidence */
} lumx_glazing;

LUMX_API
LUMX_NODISCARD int lumx_glazing_init(lumx_glazing *g, double tvis, double n);
/* Transmittance and reflectance at incidence angle theta (radians). */
LUMX_API
void lumx_glazing_at(const lumx_glazing *g, double theta, double *tau, double *rho);
/* A BSDF of the pane on a standard Klems basis: Visible, the four blocks,
 * diagonal (a specular pane keeps the direction: bin i goes to bin i),
 * BTDF = bin average of tau (weighted by cos theta dw) / Lambda. */
LUMX_API
LUMX_NODISCARD int lumx_glazing_bsdf(lumx_bsdf **out, const lumx_glazing *g, lumx_klems basis);

/* Write a BSDF as WINDOW6-style XML (what lumx_bsdf_read reads back): the
 * layer's bases and every present Visible/Solar block. */
LUMX_API
LUMX_NODISCARD int lumx_bsdf_write_xml(const lumx_bsdf *b, lumx_stream *s);

#ifdef __cplusplus
}
#endif
#endif
