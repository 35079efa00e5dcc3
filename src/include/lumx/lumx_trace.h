/* SPDX-License-Identifier: MIT */
/*
 * The bundled ray tracer: Radiance scenes in, daylight (D) and view (V)
 * matrices out, each with a Monte Carlo error estimate.
 *
 *   D (window -> sky):   rows = Klems bins of a window group (the bin of the
 *                        propagation direction into the room), columns = sky
 *                        patches MF:n with the ground patch first.
 *   V (window -> room):  rows = sensors or pixels, columns = Klems bins of a
 *                        window group; irradiance (sensors) or radiance
 *                        (pixels) per unit window radiance.
 *
 * A scene is parsed once (lumx_scene_load*), then traced any number of times.
 * Work is cut into items (one matrix row and one batch of samples), each with
 * its own random stream derived from (seed, row, batch): the result does not
 * depend on the number of threads.  The error estimate comes from the spread
 * of independent batches.
 *
 * Ownership: `T **out` belongs to the caller and is freed with the matching
 * *_free (NULL-safe).  Inputs are borrowed for the call; a lumx_trace_result
 * keeps no pointer to the scene or the options.  A scene may be traced from
 * several threads at once (it is read-only after loading); other objects are
 * not thread safe.  Nothing read from a scene file is ever executed: the
 * generator lines `!genbox` and `!xform` are interpreted natively, every other
 * `!command` is refused.
 */
#ifndef LUMX_TRACE_H
#define LUMX_TRACE_H

#include <stddef.h>
#include <stdint.h>

#include "lumx_source.h"
#include "lumx_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- scenes ---------------------------------------------------------------- */

typedef struct lumx_scene lumx_scene;

/* An empty scene. */
LUMX_API
LUMX_NODISCARD int lumx_scene_new(lumx_scene **out);
/* Add the objects of a Radiance scene file ("-" = stdin).  Errors name the
 * file and line: unknown types, bad argument counts, undefined modifiers,
 * degenerate or non-planar polygons, unsupported commands.  `o` gives the
 * memory budget (NULL = default). */
LUMX_API
LUMX_NODISCARD int lumx_scene_load(lumx_scene *s, const char *path, const lumx_opts *o);
/* The same from a buffer (borrowed); `name` appears in messages.  Relative
 * file names in `!xform` lines are resolved against the current directory. */
LUMX_API
LUMX_NODISCARD int lumx_scene_load_mem(lumx_scene *s, const char *text, size_t len,
                                       const char *name, const lumx_opts *o);
LUMX_API
void lumx_scene_free(lumx_scene *s);

/* Counts of what was loaded (for reports and tests). */
typedef struct lumx_scene_info {
    size_t nsurfaces;  /* polygons, spheres, cylinders, cones, rings (and inverses) */
    size_t nmaterials; /* modifiers defined */
    size_t nsources;   /* distant `source` primitives */
    double bbox[6];    /* min xyz, max xyz of the surfaces (zeros when none) */
} lumx_scene_info;
LUMX_API
void lumx_scene_get_info(const lumx_scene *s, lumx_scene_info *info);

/* One surface as parsed, after genbox/xform expansion: type word ("polygon",
 * "sphere", ...), modifier and identifier names, real arguments.  Borrowed,
 * valid while the scene lives.  Returns LUMX_EARG past the end. */
typedef struct lumx_scene_object {
    const char *type, *modifier, *name;
    const double *args;
    size_t nargs;
    const char *file;
    uint64_t line;
} lumx_scene_object;
LUMX_API
LUMX_NODISCARD int lumx_scene_object_get(const lumx_scene *s, size_t i, lumx_scene_object *obj);

/* Read a sensor file: one sensor per line, "x y z dx dy dz" (more numbers on
 * a line are ignored, as rtrace does; blank lines and # comments skipped).
 * *pts gets 6 doubles per sensor (malloc'd, the caller frees). */
LUMX_API
LUMX_NODISCARD int lumx_points_read(const char *path, double **pts, uint64_t *n,
                                    const lumx_opts *o);
LUMX_API
LUMX_NODISCARD int lumx_points_parse(const char *text, size_t len, const char *name,
                                     double **pts, uint64_t *n, const lumx_opts *o);

/* ---- windows ----------------------------------------------------------------- */

/* A window group: the polygons whose modifier or identifier matches one of
 * the comma-separated shell patterns (fnmatch), e.g. "windowglow" or
 * "south_*,east_1".  Normal = area-weighted mean of the polygon normals (it
 * must point into the room); up = given, else the `#@rfluxmtx u=` directive
 * of the polygons, else +Z (+Y when |N_z| >= 0.7), as rfluxmtx does. */
typedef struct lumx_window_spec {
    const char *name;     /* group name for -o %s; NULL = the first pattern */
    const char *patterns; /* required */
    lumx_klems basis;     /* 0 = the directive's h=, else full */
    int has_up;
    double up[3];
} lumx_window_spec;

/* ---- tracing ---------------------------------------------------------------- */

typedef enum lumx_klems_sampling {
    LUMX_KSAMP_UNIFORM = 0, /* theta uniform in angle within the band (genklemsamp) */
    LUMX_KSAMP_COSINE       /* uniform in cos^2 theta, i.e. projected solid angle (rfluxmtx) */
} lumx_klems_sampling;

/* Distributed tracing (lumx_mpi.h makes one; NULL: this process traces every
 * row).  Rows are the rows of the matrices in result order (D: the Klems
 * bins of all window groups, stacked).  A row's record is its accumulators:
 * ncols x 3 doubles, then (s2, r1, r2) for each of ngrp statistics.  The
 * callbacks are made from the thread that called lumx_trace_*, except
 * row_done (any worker thread, concurrently). */
typedef struct lumx_trace_dist {
    void *ud;
    /* before tracing: the rows, the record length, 1 if the run has one round
     * (fixed samples: rows are final one by one) */
    int (*begin)(void *ud, uint64_t nrows, size_t n, int single_round);
    /* 1 if this process traces row `row` */
    int (*mine)(void *ud, uint64_t row);
    /* a row of this process is final (runs of one round: fixed samples) */
    int (*row_done)(void *ud, uint64_t row, const double *rec, size_t n);
    /* after the last round: fill every row that is not this process's, in
     * any order, through put (get reads one of this process's rows) */
    int (*exchange)(void *ud, uint64_t nrows, size_t n,
                    int (*get)(void *c, uint64_t row, double *rec),
                    int (*put)(void *c, uint64_t row, const double *rec), void *c);
    /* the largest v over all processes (stopping rules agree), the sum */
    double (*max)(void *ud, double v);
    uint64_t (*sum)(void *ud, uint64_t v);
} lumx_trace_dist;

typedef struct lumx_trace_opts {
    uint64_t seed;        /* same seed, same bytes (any thread count) */
    uint64_t samples;     /* per row, rounded up to batches x 2^k; 0 = default */
    unsigned batches;     /* independent batches for the error estimate [16] */
    double time_limit;    /* seconds; > 0: rounds of batches until the time is used */
    double target_error;  /* > 0: rounds until every row's relative SE of its sum <= this */
    int bounces;          /* diffuse/specular bounces [D: 1, V: 12; direct: D 0, V 1] */
    int direct;           /* 1: direct light only, the five-phase method's V_d and D_d:
                             past the gathering vertices (D: none, so the window's rays
                             see the sky straight; V: the sensor's hemisphere, or the
                             surface a pixel sees) every surface is black but for
                             straight transmission (glass, specular trans), as a black
                             room; give no bounces with it */
    int nee;              /* 1: sample windows at every vertex with MIS; 0: blind (--no-nee) */
    int split;            /* rays per diffuse hit at the first bounce (D) [32] */
    int sky;              /* V (sensors, pixels): two-phase daylight coefficients, the
                             columns the sky patches of mf (ground first) instead of
                             Klems bins.  The one window group is the portal: its
                             polygons are the glazing as modelled (glass, trans, a
                             Klems BSDF; void for an open opening), sampled by
                             next-event estimation
                             with the sky beyond them; paths cross them and go on
                             outside (ground, obstructions) to the sky */
    int mf;               /* D: Reinhart subdivision [1] */
    lumx_klems_sampling ksamp; /* D: direction sampling within a Klems bin */
    lumx_progress_fn progress; /* called from the calling thread, done/total rows x rounds */
    void *progress_ud;
    const lumx_trace_dist *dist; /* distributed tracing (lumx_mpi.h), NULL = all rows here */
} lumx_trace_opts;

LUMX_API
void lumx_trace_opts_init(lumx_trace_opts *t);

/* Monte Carlo error of one matrix: per row, the RMS over the columns of the
 * standard error of each element, and the relative standard error of the row
 * sum (0 when the sum is 0); both for the green component (index 1 of rgb). */
typedef struct lumx_trace_stats {
    uint64_t rows, cols;
    uint64_t samples;       /* per row */
    uint64_t batches;
    double seconds;         /* wall time of the tracing */
    uint64_t rays;          /* rays cast (primary, shadow, bounce) */
    double rms_error;       /* sqrt(mean over elements of SE^2) */
    double max_rel_rowsum;  /* largest relative SE of a row sum */
    double mean_rel_rowsum; /* mean over rows with a non-zero sum */
    const double *row_rms;  /* rows entries (borrowed) */
    const double *row_rel;  /* rows entries (borrowed) */
} lumx_trace_stats;

typedef struct lumx_trace_result lumx_trace_result;

/* D matrices, one per window group (D ignores the window polygons themselves:
 * rays start on them and go out). */
LUMX_API
LUMX_NODISCARD int lumx_trace_daylight(lumx_trace_result **out, const lumx_scene *sc,
                                       const lumx_window_spec *win, size_t nwin,
                                       const lumx_trace_opts *to, const lumx_opts *o);

/* V matrices from sensors (6 doubles each), one per window group. */
LUMX_API
LUMX_NODISCARD int lumx_trace_sensors(lumx_trace_result **out, const lumx_scene *sc,
                                      const double *pts, uint64_t npts,
                                      const lumx_window_spec *win, size_t nwin,
                                      const lumx_trace_opts *to, const lumx_opts *o);

/* V matrices for an image: one primary ray per pixel sample, from a ray
 * generator (pixel (x, y) with y = 0 the top scanline, sub-pixel u, v in
 * [0,1)).  The generator returns 0 and an origin and unit direction, or 1
 * when the pixel has no ray (outside a fisheye); it must be thread safe.
 * `view` is stored in the row axis (Radiance view options). */
typedef int (*lumx_pixel_ray_fn)(void *ud, uint32_t x, uint32_t y, double u, double v,
                                 double org[3], double dir[3]);
LUMX_API
LUMX_NODISCARD int lumx_trace_pixels(lumx_trace_result **out, const lumx_scene *sc,
                                     uint32_t width, uint32_t height, const char *view,
                                     lumx_pixel_ray_fn ray, void *ray_ud,
                                     const lumx_window_spec *win, size_t nwin,
                                     const lumx_trace_opts *to, const lumx_opts *o);

/* Direct sun coefficients C_ds (the five-phase method, ASE): rows = sensors
 * (6 doubles each), columns = the suns of `suns` (a sun axis: lumx sky
 * --suns), the irradiance at a sensor per unit radiance of a sun disc of
 * 0.533 deg: pi r^2 (r = 0.2665 deg, the solid angle gendaymtx -5 0.533 and
 * lumx sky --suns divide by) x the mean over `disc` directions spread evenly
 * over the disc (a Vogel spiral, the same for every sun) of
 * transmission x max(0, n.d), a direction counting only when nothing opaque
 * is in the way: light passes glass and pure specular trans (their angular
 * transmission, as Radiance's shadow rays), nothing else, and nothing is
 * reflected; plus the sun a BSDF surface (Klems, SM_BSDF) spreads into its
 * bins towards the sensor (over a fixed net of 16 x disc points on the BSDF
 * polygons, at most 65536; BSDF surfaces must be convex polygons).  So
 * C_ds . S_sun is the direct-sun irradiance (RGB), penumbrae resolved to
 * 1/disc.  Deterministic: no random numbers; the same bytes for
 * any thread count (o->threads). */
typedef struct lumx_trace_sun_stats {
    uint64_t rows, cols;
    unsigned disc;     /* directions per sensor and sun */
    uint64_t rays;     /* shadow rays cast */
    uint64_t lit;      /* elements with some sun */
    uint64_t partial;  /* of them, partly shaded (a penumbra) */
    double seconds;
} lumx_trace_sun_stats;
LUMX_API
LUMX_NODISCARD int lumx_trace_suns(lumx_source **out, lumx_trace_sun_stats *st,
                                   const lumx_scene *sc, const double *pts, uint64_t npts,
                                   const lumx_axis *suns, unsigned disc, const lumx_opts *o);
/* The same for the pixels of a view (rays from `ray`, one through each
 * pixel's centre, as lumx_trace_pixels): the first surface a pixel's ray
 * meets is a sensor of its normal on the side seen, and its diffuse
 * reflectance / pi makes the sun's irradiance there the radiance the pixel
 * sees (per unit sun radiance).  What is seen through glazing is not
 * followed (glazing counts only its own diffuse reflection, none for glass):
 * it stays in the three-phase term, as in the direct-only V of
 * lumx_trace_pixels with to->direct.  The sun's specular reflections are not
 * included.  Rows a
 * pixel axis (width x height, `view` stored), columns the suns. */
LUMX_API
LUMX_NODISCARD int lumx_trace_suns_pixels(lumx_source **out, lumx_trace_sun_stats *st,
                                          const lumx_scene *sc, uint32_t width, uint32_t height,
                                          const char *view, lumx_pixel_ray_fn ray, void *ray_ud,
                                          const lumx_axis *suns, unsigned disc,
                                          const lumx_opts *o);

LUMX_API
size_t lumx_trace_ngroups(const lumx_trace_result *r);
LUMX_API
const char *lumx_trace_group_name(const lumx_trace_result *r, size_t g);
/* Header of group g's matrix (axes, units coefficient, rgb, and the error
 * estimate in meta.trace.* keys).  Borrowed. */
LUMX_API
const lumx_header *lumx_trace_header(const lumx_trace_result *r, size_t g);
LUMX_API
void lumx_trace_get_stats(const lumx_trace_result *r, size_t g, lumx_trace_stats *st);
/* The matrix of group g as a source (float32, rgb); the data are copied, so
 * the source may outlive the result. */
LUMX_API
LUMX_NODISCARD int lumx_trace_source(lumx_source **out, const lumx_trace_result *r, size_t g);
/* Borrowed float64 data of group g, rows x cols x 3. */
LUMX_API
const double *lumx_trace_data(const lumx_trace_result *r, size_t g);
LUMX_API
void lumx_trace_free(lumx_trace_result *r);

#ifdef __cplusplus
}
#endif
#endif
