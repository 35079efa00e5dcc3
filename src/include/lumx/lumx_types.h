/* SPDX-License-Identifier: MIT */
/*
 * The matrix header: dimensions, element type, axis descriptors, units,
 * component meaning and free metadata (history, preserved Radiance lines).
 *
 * Ownership: a lumx_header owns everything it points to.  lumx_header_free()
 * releases it (NULL-safe); lumx_header_copy() makes an independent deep copy.
 * Functions taking `const lumx_header *` borrow it for the call only.
 * Thread safety: distinct headers may be used from distinct threads freely.
 */
#ifndef LUMX_TYPES_H
#define LUMX_TYPES_H

#include <stddef.h>
#include <stdint.h>

#include "lumx_err.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Element type of the stored data. */
typedef enum lumx_dtype { LUMX_F32 = 1, LUMX_F64 = 2 } lumx_dtype;

static inline size_t lumx_dtype_size(lumx_dtype t) { return t == LUMX_F64 ? 8 : 4; }
LUMX_API
const char *lumx_dtype_name(lumx_dtype t);

/* nrows of a stream whose length is known only at its end. */
#define LUMX_UNKNOWN UINT64_MAX

/* Hard bounds checked by every reader before allocating (formats/lmx.md §2). */
#define LUMX_MAX_NCOMP 1024u
#define LUMX_MAX_DIM (UINT64_C(1) << 40)

/* ---- axis descriptors (formats/lmx.md §4) -------------------------------- */

typedef enum lumx_axis_kind {
    LUMX_AXIS_INDEX = 0, /* plain index, no meaning recorded */
    LUMX_AXIS_KLEMS,     /* Klems angular basis bins of a window */
    LUMX_AXIS_SKY,       /* Tregenza/Reinhart sky patches */
    LUMX_AXIS_SENSOR,    /* sensor points */
    LUMX_AXIS_PIXEL,     /* image pixels, scanlines top to bottom */
    LUMX_AXIS_TIME,      /* time steps */
    LUMX_AXIS_SUN        /* sun positions (directions towards the sun) */
} lumx_axis_kind;

typedef enum lumx_klems {
    LUMX_KLEMS_NONE = 0,
    LUMX_KLEMS_FULL = 145,
    LUMX_KLEMS_HALF = 77,
    LUMX_KLEMS_QUARTER = 41
} lumx_klems;

typedef enum lumx_ground {
    LUMX_GROUND_NONE = 0, /* sky patches only */
    LUMX_GROUND_FIRST,    /* ground patch at index 0 (Radiance's order) */
    LUMX_GROUND_LAST      /* ground patch after the zenith */
} lumx_ground;

/* One contiguous run [first, first+count) of indices into a full series. */
typedef struct lumx_range {
    uint64_t first, count;
} lumx_range;

typedef struct lumx_axis {
    lumx_axis_kind kind;

    /* KLEMS: bins = klems, or nbins for a custom basis (klems == NONE). */
    lumx_klems klems;
    uint64_t nbins;
    int has_frame;    /* normal/up recorded */
    double normal[3]; /* window normal pointing into the room (formats/radiance.md §5.3) */
    double up[3];

    /* SKY: Reinhart subdivision (1 = Tregenza), where the ground sits. */
    int mf;
    lumx_ground ground;

    /* SENSOR: optional positions and directions, 6 doubles per sensor.
     * SUN: nbins suns, `points` their unit directions towards the sun (3
     * doubles per sun, x east, y north, z up), npoints of them once read;
     * mf > 0 when they are the centres of Reinhart MF:mf patches. */
    double *points;
    uint64_t npoints;

    /* PIXEL: image size and optional Radiance view options. */
    uint32_t width, height;
    char *view;

    /* TIME (local standard time, minutes from Jan 1 00:00 of `year`):
     * a regular series start + k*step, k < nfull, or an explicit list
     * times[0..nfull); `sel` selects the present entries (NULL = all). */
    int year; /* 0 = typical year, not a calendar year */
    double start, step;
    double *times;
    uint64_t nfull;
    lumx_range *sel;
    size_t nsel;
    int has_site;
    double tz;  /* hours east of UTC of the standard meridian */
    double lat; /* degrees north */
    double lon; /* degrees east */
    double elev;
} lumx_axis;

LUMX_API
void lumx_axis_init(lumx_axis *a);
LUMX_API
void lumx_axis_free(lumx_axis *a);
LUMX_API
LUMX_NODISCARD int lumx_axis_copy(lumx_axis *dst, const lumx_axis *src);

/* Number of entries the axis describes, or LUMX_UNKNOWN when it does not
 * fix one (INDEX, SENSOR without points). */
LUMX_API
uint64_t lumx_axis_count(const lumx_axis *a);

/* Check that an axis is consistent with a dimension of length n. */
LUMX_API
LUMX_NODISCARD int lumx_axis_check(const lumx_axis *a, uint64_t n, const char *what);

/* Can the columns `a` of a left operand be contracted against the rows `b` of
 * a right operand?  0 if yes; LUMX_EDIM with both descriptors in the message
 * if not.  INDEX on either side matches anything of the right length. */
LUMX_API
LUMX_NODISCARD int lumx_axis_chain(const lumx_axis *a, uint64_t na, const lumx_axis *b,
                                   uint64_t nb);

/* Short human description ("klems full normal=0,1,0 up=0,0,1"), written into
 * buf (always NUL-terminated).  Returns buf. */
LUMX_API
char *lumx_axis_describe(const lumx_axis *a, char *buf, size_t size);

/* Time of entry i (after selection) in minutes of the year, or NaN. */
LUMX_API
double lumx_axis_time(const lumx_axis *a, uint64_t i);

/* Index into the full series of entry i (after selection). */
LUMX_API
uint64_t lumx_axis_full_index(const lumx_axis *a, uint64_t i);

/* ---- units and components ----------------------------------------------- */

typedef enum lumx_units {
    LUMX_UNITS_UNKNOWN = 0,
    LUMX_UNITS_RADIANCE,    /* W sr-1 m-2 (Radiance "visible watts" or solar) */
    LUMX_UNITS_IRRADIANCE,  /* W m-2 */
    LUMX_UNITS_ILLUMINANCE, /* lux */
    LUMX_UNITS_LUMINANCE,   /* cd m-2 */
    LUMX_UNITS_COEFF        /* dimensionless coefficient (V, T, D matrices) */
} lumx_units;

typedef enum lumx_comps {
    LUMX_COMPS_UNKNOWN = 0,
    LUMX_COMPS_RGB,
    LUMX_COMPS_Y,
    LUMX_COMPS_XYZ,
    LUMX_COMPS_SPECTRAL
} lumx_comps;

LUMX_API
const char *lumx_units_name(lumx_units u);
LUMX_API
const char *lumx_comps_name(lumx_comps c);
LUMX_API
int lumx_units_parse(const char *s, lumx_units *out);
LUMX_API
int lumx_comps_parse(const char *s, lumx_comps *out);

/* ---- free metadata: an ordered list of key=value pairs ------------------- */

typedef struct lumx_kv {
    char *key;
    char *val;
} lumx_kv;

typedef struct lumx_meta {
    lumx_kv *v;
    size_t n, cap;
} lumx_meta;

LUMX_API
void lumx_meta_free(lumx_meta *m);
/* Drop every entry but the history lines (what a derived matrix keeps of
 * its input: how it was made, not claims about its values). */
LUMX_API
void lumx_meta_keep_history(lumx_meta *m);
LUMX_API
LUMX_NODISCARD int lumx_meta_copy(lumx_meta *dst, const lumx_meta *src);
/* Append (duplicates allowed: history and radiance lines repeat). */
LUMX_API
LUMX_NODISCARD int lumx_meta_add(lumx_meta *m, const char *key, const char *val);
/* Replace the first entry with this key, or append. */
LUMX_API
LUMX_NODISCARD int lumx_meta_set(lumx_meta *m, const char *key, const char *val);
/* First value for key, or NULL.  Borrowed. */
LUMX_API
const char *lumx_meta_get(const lumx_meta *m, const char *key);
/* Remove every entry with this key. */
LUMX_API
void lumx_meta_del(lumx_meta *m, const char *key);

/* Well-known keys of the free metadata. */
#define LUMX_KEY_HISTORY "history"   /* one command line per entry, oldest first */
#define LUMX_KEY_RADIANCE "radiance" /* a preserved Radiance header line */

/* ---- the header ---------------------------------------------------------- */

typedef struct lumx_header {
    uint64_t nrows; /* LUMX_UNKNOWN while a stream has not ended */
    uint64_t ncols;
    uint32_t ncomp;
    lumx_dtype dtype;
    /* The tile grid in which a source yields its chunks. */
    uint32_t tile_rows, tile_cols;
    lumx_axis rows, cols;
    lumx_units units;
    lumx_comps comps;
    double wavelengths[4]; /* spectral: long end, R/G, G/B, short end (nm) */
    lumx_meta meta;
} lumx_header;

LUMX_API
void lumx_header_init(lumx_header *h);
LUMX_API
void lumx_header_free(lumx_header *h);
LUMX_API
LUMX_NODISCARD int lumx_header_copy(lumx_header *dst, const lumx_header *src);

/* Validate dimensions, bounds and axes against the dimensions. */
LUMX_API
LUMX_NODISCARD int lumx_header_check(const lumx_header *h);

/* Append a history entry (a command line). */
LUMX_API
LUMX_NODISCARD int lumx_header_add_history(lumx_header *h, const char *cmdline);

/* Number of tile rows/cols of the grid (nrows known). */
LUMX_API
uint64_t lumx_header_tile_nrow(const lumx_header *h);
LUMX_API
uint64_t lumx_header_tile_ncol(const lumx_header *h);

/* Pick a tile grid for the header's shape: about `target_bytes` of raw data
 * per tile (0 = the default, 1 MiB), at most 1024 columns per tile. */
LUMX_API
void lumx_header_default_tiles(lumx_header *h, size_t target_bytes);
/* Fewer tile rows, when needed, so that a whole row of tiles (what row-major
 * readers and writers hold) takes at most a quarter of a memory budget of
 * `mem` bytes (0: no budget given, nothing changes); at least one row. */
LUMX_API
void lumx_header_fit_tiles(lumx_header *h, size_t mem);

/* Serialize the axis, units, components and meta into key=value text (the LMX
 * metadata block, formats/lmx.md §4) and back.  The text is malloc'd. */
LUMX_API
LUMX_NODISCARD int lumx_header_meta_format(const lumx_header *h, char **text, size_t *len);
LUMX_API
LUMX_NODISCARD int lumx_header_meta_parse(lumx_header *h, const char *text, size_t len);

/* ---- calendar (local standard time, no daylight saving) ------------------- */

/* 1 if `year` is a leap year (year 0, "typical year", is not). */
LUMX_API
int lumx_is_leap(int year);
/* Minutes from Jan 1 00:00 for a date and decimal hour. */
LUMX_API
double lumx_time_of(int year, int month, int day, double hours);
/* Split minutes of the year into month (1-12), day (1-31), decimal hours. */
LUMX_API
void lumx_time_split(double minutes, int year, int *month, int *day, double *hours);
/* "MM-DDTHH:MM" (":SS" added when not whole minutes). */
LUMX_API
void lumx_time_format(double minutes, int year, char *buf, size_t size);
/* Parse "MM-DDTHH:MM[:SS]" or "MM-DD HH:MM[:SS]" or "MM DD HH:MM". */
LUMX_API
LUMX_NODISCARD int lumx_time_parse(const char *s, int year, double *minutes);

#ifdef __cplusplus
}
#endif
#endif
