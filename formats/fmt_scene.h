/* SPDX-License-Identifier: MIT */
/*
 * The parsed form of a Radiance scene (formats/fmt_scene.c), shared with the
 * tracer (src/trace).  Not installed.
 *
 * Every surface refers to its material by index (-1 = void: an invisible
 * surface, e.g. a window sample polygon).  Aliases are resolved at load time,
 * so `mat` is always a real material.  Arguments are exactly what Radiance
 * would read after genbox/xform expansion (12 significant digits, as those
 * programs print them).
 */
#ifndef FMT_SCENE_H
#define FMT_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "lumx/lumx_trace.h"

typedef enum sc_type {
    SC_POLYGON = 0,
    SC_SPHERE,
    SC_BUBBLE,
    SC_CYLINDER,
    SC_TUBE,
    SC_CONE,
    SC_CUP,
    SC_RING,
    SC_SOURCE,
    SC_NSURF
} sc_type;

typedef enum sc_mtype {
    SM_PLASTIC = 0,
    SM_METAL,
    SM_TRANS,
    SM_GLASS,
    SM_GLOW,
    SM_LIGHT,
    SM_BSDF, /* Klems BSDF from a WINDOW6 XML (Radiance's BSDF, thickness 0) */
    SM_NMAT
} sc_mtype;

struct lumx_bsdf;

typedef struct sc_material {
    sc_mtype type;
    char *name;
    double a[7]; /* the real arguments */
    int na;
    uint32_t file;
    uint64_t line;
    struct lumx_bsdf *bsdf; /* SM_BSDF: the XML's Visible blocks (owned) */
    double up[3];           /* SM_BSDF: the up vector (after xform) */
} sc_material;

/* An `#@rfluxmtx` directive in force for the surfaces after it in a file. */
typedef struct sc_directive {
    lumx_klems basis; /* 0 = not given */
    int has_up;
    double up[3];
} sc_directive;

typedef struct sc_object {
    sc_type type;
    int32_t mat;       /* material index, -1 = void */
    int32_t directive; /* -1 = none */
    char *modname;     /* the modifier as written (after aliases: the alias name) */
    char *name;
    double *args;
    uint32_t nargs;
    uint32_t file;
    uint64_t line;
} sc_object;

struct lumx_scene {
    sc_object *obj;
    size_t nobj, capobj;
    sc_material *mat;
    size_t nmat, capmat;
    /* aliases: name -> material index */
    char **alias_name;
    int32_t *alias_mat;
    size_t nalias, capalias;
    sc_directive *dir;
    size_t ndir, capdir;
    char **files;
    size_t nfiles, capfiles;
    uint64_t total_args; /* for the memory budget */
    size_t budget;
};

/* Name of a surface type ("polygon", ...). */
const char *lumx_sc_type_name(sc_type t);

#endif
