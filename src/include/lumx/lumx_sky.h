/* SPDX-License-Identifier: MIT */
/*
 * Skies: weather files (EPW, WEA), the annual sky matrix of the Perez
 * all-weather model as Radiance's gendaymtx makes it, and sky vectors for one
 * moment (CIE skies as gensky + genskyvec make them, Perez as gendaymtx
 * makes one column).  formats/radiance.md §4, §7-9.
 *
 * Conventions: world +X east, +Y north, +Z up; sky patches in Radiance's
 * order (lumx_basis.h); longitudes degrees EAST, time zones hours EAST of
 * UTC, times local standard time (formats/lmx.md §4.1).  Sky values are
 * radiances in W sr-1 m-2: "visible watts" (x 179 = cd m-2) unless solar
 * output is asked for.
 *
 * Ownership: lumx_weather objects belong to the caller (lumx_weather_free);
 * a sky source borrows nothing (it copies what it needs from the weather).
 * Thread safety: distinct objects may be used from distinct threads.
 */
#ifndef LUMX_SKY_H
#define LUMX_SKY_H

#include <stdint.h>

#include "lumx_source.h"
#include "lumx_stream.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- weather files ------------------------------------------------------------ */

typedef enum lumx_weather_kind { LUMX_WEATHER_EPW = 1, LUMX_WEATHER_WEA = 2 } lumx_weather_kind;

/* What the two values of a record are (WEA weather_data_file_units). */
typedef enum lumx_weather_units {
    LUMX_WEATHER_DNI_DHI = 1,   /* direct normal, diffuse horizontal irradiance (W m-2) */
    LUMX_WEATHER_DHOR_DHI = 2,  /* direct horizontal, diffuse horizontal irradiance */
    LUMX_WEATHER_ILLUM = 3      /* direct normal, diffuse horizontal illuminance (lux) */
} lumx_weather_units;

typedef struct lumx_weather_rec {
    int month, day;  /* 1-based */
    float hour;      /* local standard decimal hour at which the sky is computed: the
                        middle of the record's interval (EPW hour h -> h - 0.5 for
                        hourly files); a WEA hour as written */
    double minutes;  /* the time stamp: minutes from Jan 1 00:00 (= hour, rounded to
                        the second) */
    float dir, dif;  /* the two values, in the file's units */
    float dew;       /* dew point (deg C) as read; NAN when absent or missing */
    uint64_t line;   /* line in the file, for messages */
} lumx_weather_rec;

typedef struct lumx_weather {
    lumx_weather_kind kind;
    lumx_weather_units units;
    char place[128];  /* "city_country" */
    double lat;       /* degrees north */
    double lon;       /* degrees east */
    double tz;        /* hours east of UTC of the standard meridian */
    double elev;      /* m */
    int year;         /* 0: a typical year; else the (leap) year of a Feb 29 record */
    int per_hour;     /* records per hour (EPW DATA PERIODS; 1 for WEA) */
    double step;      /* minutes between time stamps when regular, else 0 */
    lumx_weather_rec *rec;
    size_t n;
    size_t nexpected; /* records the EPW's DATA PERIODS promise (one period, a
                       * non-leap year; more with a Feb 29 record); 0 unknown */
    /* Problems counted instead of failing (see lumx_weather_opts). */
    uint64_t nfilled;   /* missing values replaced by 0 */
    uint64_t nclamped;  /* negative or impossible values clamped */
    char first_problem[256]; /* "line N: ..." of the first one, "" if none */
    char name[256];     /* file name for messages */
} lumx_weather;

typedef struct lumx_weather_opts {
    /* Missing-value markers (EPW 9999, or any value >= 9999 W m-2 / 999999 lux)
     * are an error with the file and line, unless fill_missing: then they
     * become 0 and are counted. */
    int fill_missing;
    /* Negative irradiances and values above 1.035 x the solar constant
     * (1415 W m-2, 132 klux) are an error, unless clamp: then they are
     * clamped into range and counted. */
    int clamp;
} lumx_weather_opts;

/* Read an EPW or a WEA file, told apart by the first line ("LOCATION," or
 * "place ").  Borrows the stream.  Every error names the file and the line.
 * The records must go forward in time.  LUMX_ELIMIT when the records would
 * exceed the memory budget of `o` (may be NULL). */
LUMX_API
LUMX_NODISCARD int lumx_weather_read(lumx_weather **out, lumx_stream *s,
                                     const lumx_weather_opts *wo, const lumx_opts *o);
/* Open a path ("-" = stdin) and read it. */
LUMX_API
LUMX_NODISCARD int lumx_weather_open(lumx_weather **out, const char *path,
                                     const lumx_weather_opts *wo, const lumx_opts *o);
LUMX_API
void lumx_weather_free(lumx_weather *w);

/* ---- the sun (Radiance's src/gen/sun.c algorithm) ---------------------------- */

/* Day of the year 1..365 for a month and day, not counting Feb 29 (as
 * Radiance's jdate; gendaymtx adds 1 after a Feb 29 record). */
LUMX_API
int lumx_sun_julian(int month, int day);
/* Solar altitude and azimuth (radians; azimuth from north towards east) for a
 * site (lat deg north, lon deg east, tz hours east), a julian day and a local
 * standard decimal hour. */
LUMX_API
void lumx_sun_position(double lat, double lon, double tz, int jday, double hour, double *alt,
                       double *azi);

/* ---- the annual sky matrix ----------------------------------------------------- */

typedef struct lumx_sky_opts {
    int mf;               /* Reinhart subdivision, 1 = Tregenza [1] */
    double ground[3];     /* ground reflectance [0.2 0.2 0.2] */
    double skycolor[3];   /* sky colour [0.960 1.004 1.118] */
    int sun_only;         /* -d: sky and ground 0, only the direct sun */
    int sky_only;         /* -s: no direct sun in the patches (the ground keeps it) */
    double rotation;      /* -r: degrees, the sky turns counter-clockwise seen from above */
    int solar;            /* -O1: solar radiance (irradiance x 179 as "illuminance") */
    int daylight_only;    /* -u: omit time steps with the sun below -0.2665 deg; they
                             stay in the time axis, unselected */
    double dew_point;     /* deg C; NAN: the file's (EPW: mean of 3 records), else 11 */
} lumx_sky_opts;

LUMX_API
void lumx_sky_opts_init(lumx_sky_opts *so);

/* What happened while the matrix was set up (counted, not fatal). */
typedef struct lumx_sky_info {
    uint64_t nsteps;    /* records in the weather file */
    uint64_t ncols;     /* columns of the matrix (daylight only: fewer) */
    uint64_t nbright;   /* records with direct > 20 W m-2 (or 20*179 lux) while the
                           sun is down (gendaymtx's "unusually bright" warning) */
    char first_bright[128];
} lumx_sky_info;

/* The annual sky matrix as a source: rows = sky patches of MF `so->mf` with
 * the ground first (144 mf^2 + 2), columns = time steps, 3 components (RGB),
 * float32, units radiance.  Headers: rows "sky mf=N ground=first"; columns a
 * time axis with the site (and a selection with daylight_only).
 *
 * The values are gendaymtx's (formats/radiance.md §8), computed with the same
 * single-precision steps so they agree with its output to float rounding.
 * Columns are independent: they are computed on o->threads threads, and the
 * values do not depend on the thread count or on the tile grid.
 *
 * Tile grid: o->tile_rows x o->tile_cols when given; by default whole columns
 * (tile_rows = all patches) in tiles of about 1 MiB, which costs one Perez
 * evaluation per value; other grids cost two.  Random access is supported. */
LUMX_API
LUMX_NODISCARD int lumx_sky_matrix_new(lumx_source **out, const lumx_weather *w,
                                       const lumx_sky_opts *so, const lumx_opts *o);
/* Counters of a sky matrix source (LUMX_EARG for another source). */
LUMX_API
LUMX_NODISCARD int lumx_sky_matrix_info(const lumx_source *s, lumx_sky_info *info);

/* The sun alone at sun resolution, for the direct-sun part of the five-phase
 * method and for ASE: rows = suns, columns = the time steps (as the sky
 * matrix's, `so->daylight_only` too), RGB radiance of a disc of 0.533 deg
 * (solid angle pi (0.2665 pi/180)^2, gendaymtx -5 0.533): the direct normal
 * illuminance / 179 / that solid angle, times the sun colour (1,1,1).
 *   suns_mf = 0: one sun per lit step (the sun up, > -0.2665 deg, and direct
 *     > 1e-4), at its own position, as gendaymtx -D writes them;
 *   suns_mf = n: the centres of the Reinhart MF:n patches, each lit step's sun
 *     in the nearest one, as gendaymtx -5 0.533 -d -m n puts it; only the
 *     patches that receive a sun are rows.
 * Rows: a sun axis with the directions (and mf=n).  Each column has at most
 * one nonzero row; tiles without a sun are zero tiles.  so->mf, the sky and
 * ground colours and sun_only / sky_only are not used. */
LUMX_API
LUMX_NODISCARD int lumx_sun_matrix_new(lumx_source **out, const lumx_weather *w,
                                       const lumx_sky_opts *so, int suns_mf, const lumx_opts *o);

/* ---- one moment: sky vectors ------------------------------------------------ */

typedef enum lumx_skyvec_type {
    LUMX_SKYVEC_CIE_CLEAR = 1,        /* gensky +s / -s */
    LUMX_SKYVEC_CIE_OVERCAST = 2,     /* gensky -c */
    LUMX_SKYVEC_UNIFORM = 3,          /* gensky -u */
    LUMX_SKYVEC_CIE_INTERMEDIATE = 4, /* gensky +i / -i */
    LUMX_SKYVEC_PEREZ = 5             /* Perez from direct and diffuse (gendaymtx) */
} lumx_skyvec_type;

typedef struct lumx_skyvec_opts {
    lumx_skyvec_type type;
    int month, day;
    double hour;          /* local standard decimal hour (or solar, see solar_time) */
    int solar_time;       /* the hour is solar time (gensky +HH) */
    double lat, lon, tz;  /* site [gensky's: 37.8152 N, 122.0409 W, UTC-8] */
    int sun;              /* CIE clear / intermediate: include the sun [1] */
    double ground_refl;   /* CIE: gensky -g [0.2] */
    double turbidity;     /* CIE: gensky -t [2.45] */
    double zenith;        /* CIE: zenith radiance W sr-1 m-2, 0 = gensky's formula */
    double solar_rad;     /* CIE: solar radiance W sr-1 m-2, 0 = gensky's formula */
    int mf;               /* genskyvec -m [4] */
    double skycolor[3];   /* genskyvec -c [0.960 1.004 1.118] */
    int sun_only;         /* genskyvec -d: sky patches 0, sun kept */
    int sky_only;         /* Perez: no direct sun in the patches (gendaymtx -s) */
    double rotation;      /* degrees counter-clockwise about the zenith [0] */
    /* Perez: values as for a WEA record of `units`, the dew point, the ground */
    lumx_weather_units units;
    double dir, dif;
    double dew_point;     /* NAN = 11 */
    double ground[3];     /* Perez ground reflectance [0.2 0.2 0.2] */
    int solar;            /* Perez: solar instead of visible radiance */
} lumx_skyvec_opts;

LUMX_API
void lumx_skyvec_opts_init(lumx_skyvec_opts *vo);

/* Facts about the computed moment. */
typedef struct lumx_skyvec_info {
    double alt, azi;      /* sun, radians (azimuth from north towards east) */
    double solar_hour;    /* local solar time */
    double zenith, ground;/* CIE: zenith and ground radiance (as gensky prints them) */
    double solar_rad;     /* CIE: solar radiance, 0 without a sun */
} lumx_skyvec_info;

/* Compute a sky vector: out[patch*3 + k] for the lumx_sky_count(mf) patches,
 * ground first.  CIE and uniform skies follow gensky (its printed precision
 * included: the sky description goes through text in Radiance) and are
 * discretised as genskyvec does: 16 deterministic samples per patch averaged,
 * times the sky colour, and the sun spread over the 3 nearest patch centres
 * within 30 degrees with weights 1/(angle + 0.02).  Perez is one column of
 * lumx_sky_matrix_new for the given values.  `out` has room for
 * lumx_sky_count(mf) * 3 doubles. */
LUMX_API
LUMX_NODISCARD int lumx_skyvec_compute(const lumx_skyvec_opts *vo, double *out,
                                       lumx_skyvec_info *info);

/* The same as a one-column source (time axis of one step at the moment,
 * with the site; sky axis; RGB radiance; float32). */
LUMX_API
LUMX_NODISCARD int lumx_skyvec_new(lumx_source **out, const lumx_skyvec_opts *vo,
                                   lumx_skyvec_info *info);

#ifdef __cplusplus
}
#endif
#endif
