/* SPDX-License-Identifier: MIT */
/* Internal: the EPW and WEA readers (fmt_epw.c, fmt_wea.c) and what they share
 * (fmt_weather.c).  Not installed. */
#ifndef LUMX_FMT_WEATHER_H
#define LUMX_FMT_WEATHER_H

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_sky.h"

/* Longest line accepted in a weather file (EPW header lines can be long). */
#define WEATHER_MAX_LINE (1u << 16)

/* Growable record array with the memory budget checked before each growth. */
typedef struct weather_build {
    lumx_weather *w;
    size_t cap;
    const lumx_weather_opts *wo;
    const lumx_opts *o;
    int leap_year; /* a Feb 29 record's year (EPW), or -1 when one was seen in a WEA */
} weather_build;

/* Parsers: `first` is the first line (already read, without its newline). */
int lumx_epw_parse(weather_build *b, lumx_stream *s, const char *first);
int lumx_wea_parse(weather_build *b, lumx_stream *s, const char *first);

/* Append a record (dir, dif already checked). */
int weather_push(weather_build *b, const lumx_weather_rec *r);

/* Check one irradiance/illuminance value of line `line`: missing markers,
 * negative and impossible values become errors, or are fixed and counted
 * under the options.  `what` names the field in messages. */
int weather_value(weather_build *b, float *v, uint64_t line, const char *what);
/* A dew point (not missing): -70..70 C, else an error or, with --clamp, clamped. */
int weather_dew(weather_build *b, float *dew, uint64_t line);

/* Check the site (latitude, longitude east, time zone east, elevation). */
int weather_site_check(const lumx_weather *w, uint64_t line);

/* Validate a date: month 1..12, day within the month (Feb 29 allowed). */
int weather_date_ok(int month, int day);

/* After the last record: choose the year, compute time stamps from each
 * record's `minutes` field (which holds minutes from the start of its own day
 * until then), check that they go forward, find a regular step. */
int weather_finish(weather_build *b);

/* Strip a trailing '\r' (files written on Windows) by returning the length. */
static inline size_t weather_trim_cr(const char *l, size_t n)
{
    while (n && (l[n - 1] == '\r' || l[n - 1] == ' ' || l[n - 1] == '\t'))
        n--;
    return n;
}

#endif
