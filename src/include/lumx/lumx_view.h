/* SPDX-License-Identifier: MIT */
/*
 * Radiance views: the -vt/-vp/-vd/-vu/-vh/-vv/-vs/-vl/-vo/-va options and
 * -vf view files, their validation, and the ray of an image position, with
 * Radiance's pixel order and aspect rule (what rpict and vwrays do, from
 * Radiance's src/common/image.c and src/util/vwrays.c).
 *
 * Image coordinates: (x, y) in [0,1)^2, x from the left edge to the right,
 * y from the BOTTOM edge up (Radiance's convention).  Pixel (col, row) of a
 * W x H picture whose rows run top to bottom (a PIXEL axis, a -Y H +X W
 * picture) has its centre at x = (col + 0.5) / W, y = (H - 1 - row + 0.5) / H.
 *
 * Usage: lumx_view_init() gives Radiance's default view (-vtv -vp 0 0 0
 * -vd 0 1 0 -vu 0 0 1 -vh 45 -vv 45 -vo 0 -va 0 -vs 0 -vl 0); parse options
 * into it (later options override earlier ones, as in Radiance); then
 * lumx_view_setup() validates it and computes the image vectors.  The ray
 * functions need a view that went through lumx_view_setup().
 *
 * Ownership: a lumx_view is a plain value (no pointers): copy it freely.
 * Thread safety: parsing and setup touch only the view given (and the
 * thread's error message); a set-up view may be shared by any number of
 * threads calling the ray functions.
 */
#ifndef LUMX_VIEW_H
#define LUMX_VIEW_H

#include <stddef.h>
#include <stdint.h>

#include "lumx_err.h"

#ifdef __cplusplus
extern "C" {
#endif

/* View types: the letter after -vt. */
typedef enum lumx_view_type {
    LUMX_VIEW_PERSPECTIVE = 'v', /* -vtv */
    LUMX_VIEW_PARALLEL = 'l',    /* -vtl: -vh/-vv are world sizes */
    LUMX_VIEW_ANGULAR = 'a',     /* -vta: angular fisheye */
    LUMX_VIEW_HEMISPHERE = 'h',  /* -vth: hemispherical fisheye */
    LUMX_VIEW_PLANISPHERE = 's', /* -vts: planispheric (stereographic) fisheye */
    LUMX_VIEW_CYLINDRICAL = 'c'  /* -vtc: cylindrical panorama */
} lumx_view_type;

typedef struct lumx_view {
    lumx_view_type type;
    double vp[3];   /* -vp: view point */
    double vdir[3]; /* -vd: view direction (unit after setup) */
    double vup[3];  /* -vu: view up (unit after setup) */
    double vdist;   /* focal distance: |vd| as given (Radiance's vdist) */
    double horiz;   /* -vh: degrees (world units for -vtl) */
    double vert;    /* -vv */
    double hoff;    /* -vs: horizontal shift, in image widths */
    double voff;    /* -vl: vertical lift, in image heights */
    double vfore;   /* -vo: fore clipping distance */
    double vaft;    /* -va: aft clipping distance, 0 = none */
    /* computed by lumx_view_setup() */
    double hvec[3], vvec[3]; /* image plane vectors */
    double hn2, vn2;         /* their squared lengths (see Radiance's setview) */
    int ready;               /* 1 after a successful setup */
} lumx_view;

/* Radiance's default view (not set up). */
LUMX_API
void lumx_view_init(lumx_view *v);

/* Apply the view options in `text` to v: space-separated tokens, "-vt?",
 * "-vp x y z", "-vd x y z", "-vu x y z", "-vh a", "-vv a", "-vs s", "-vl l",
 * "-vo d", "-va d", and "-vf FILE" (read at that point, see
 * lumx_view_load()).  A leading "VIEW=" or program name (rvu, rpict, ...)
 * is skipped.  With `strict`, any other token is an error; without it other
 * options are skipped as Radiance does in picture headers and view files.
 * Malformed numbers are always errors.  `name` names the text in messages
 * (NULL = "view").  Returns the number of view options applied (>= 0), or
 * LUMX_EARG / LUMX_EIO / LUMX_EFORMAT with a message naming `name`
 * and the token.  Does not set up the view. */
LUMX_API
LUMX_NODISCARD int lumx_view_parse(lumx_view *v, const char *text, int strict,
                                   const char *name);

/* Apply one view option from an argument vector: argv[0] is "-vX..." and
 * its values follow.  Returns the number of argv entries used (>= 1),
 * 0 if argv[0] is not a view option (nothing changed), or <0 on a bad or
 * missing value (message names the option).  "-vf FILE" is handled. */
LUMX_API
LUMX_NODISCARD int lumx_view_parse_argv(lumx_view *v, int argc, char *const *argv);

/* Apply the views of a view file or picture: as Radiance's viewfile(),
 * every header line that starts with "VIEW=" or a Radiance program name
 * (rvu, rpict, rview, rpiece, rxpiece, pinterp, vwrays) is parsed (not
 * strictly), up to the blank line that ends a picture header or the end of
 * the file.  *found (may be NULL) gets the number of view lines used.  A
 * file with no view line is LUMX_EFORMAT ("no view in FILE").  If the file
 * is a picture and width/height are not NULL they get its resolution
 * (0 when it has none). */
LUMX_API
LUMX_NODISCARD int lumx_view_load(lumx_view *v, const char *path, int *found, uint32_t *width,
                                  uint32_t *height);

/* Validate and compute the image vectors (Radiance's setview): LUMX_EARG
 * with the reason for a zero or non-finite vector, an up vector parallel to
 * the direction, sizes out of range for the type (perspective: 0 < a < 180;
 * angular: <= 360; hemispherical: <= 180; planisphere: < 360; cylindrical:
 * -vh <= 360, -vv < 180; parallel: > 0), bad clipping distances, an unknown
 * type, a non-finite value. */
LUMX_API
LUMX_NODISCARD int lumx_view_setup(lumx_view *v);

/* The ray through image position (x, y) (see the top of this file; values
 * outside [0,1) are allowed, as Radiance allows them).  org and dir get the
 * origin (on the fore clipping plane) and the UNIT direction.  *maxlen (may
 * be NULL) gets the distance to the aft clipping plane along the ray, or 0
 * for none.  Returns 1 for a ray, 0 when the position has no ray (outside a
 * fisheye's circle; org and dir are then zero). */
LUMX_API
int lumx_view_ray(const lumx_view *v, double x, double y, double org[3], double dir[3],
                  double *maxlen);

/* Centre of pixel `index` of a W x H picture in Radiance's pixel order:
 * index = row * W + col, row 0 at the top (what vwrays emits first). */
LUMX_API
void lumx_view_pixel_pos(uint32_t width, uint32_t height, uint64_t index, double *x, double *y);

/* The ray vwrays writes for a pixel: the origin and direction of
 * lumx_view_ray() at the pixel centre, the direction scaled to the aft
 * clipping distance when there is one, and all six values zero when there
 * is no ray.  Returns 1 or 0 as lumx_view_ray(). */
LUMX_API
int lumx_view_pixel_ray(const lumx_view *v, uint32_t width, uint32_t height, uint64_t index,
                        double org[3], double dir[3]);

/* Radiance's normaspect() for a set-up view: with *pixaspect <= 0 it is set
 * to the pixel aspect the resolution gives; otherwise the larger of *width
 * and *height is reduced so the pixels have that aspect (height/width of a
 * pixel).  The default (vwrays, rpict) is 512 x 512 with aspect 1.  Returns
 * LUMX_EARG if a dimension would become 0 or exceed 2^20. */
LUMX_API
LUMX_NODISCARD int lumx_view_resolution(const lumx_view *v, double *pixaspect, uint32_t *width,
                                        uint32_t *height);

/* The view's aspect (height/width of the whole image: Radiance's
 * viewaspect()); the view must be set up. */
LUMX_API
double lumx_view_aspect(const lumx_view *v);

/* Format every option in Radiance's fprintview() order ("-vtv -vp x y z
 * -vd x y z -vu x y z -vh a -vv a -vo d -va d -vs s -vl l", no leading
 * space) into buf (always NUL-terminated), each number to 15 significant
 * digits, so the text parses back to the same view.  -vd is printed with
 * its length (the focal distance).  Returns the length it needed (like
 * snprintf). */
LUMX_API
size_t lumx_view_format(const lumx_view *v, char *buf, size_t size);

/* Where does world point p appear?  (Radiance's viewloc.)  ip gets the
 * image position x, y and the distance from the fore plane; returns 1 when p
 * is inside the image, beyond the fore plane and before the aft plane, 0
 * otherwise (ip is then meaningful only when p has an image position). */
LUMX_API
int lumx_view_locate(const lumx_view *v, const double p[3], double ip[3]);

#ifdef __cplusplus
}
#endif
#endif
