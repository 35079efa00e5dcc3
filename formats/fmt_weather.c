/* SPDX-License-Identifier: MIT */
/*
 * Weather files: dispatch between EPW and WEA, and the checks both share
 * (formats/radiance.md §7).  Every value the sky model uses is checked
 * here, so the model never sees a missing marker or an impossible value.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fmt_weather.h"

/* 1.035 x the solar constant: above the extraterrestrial value even at
 * perihelion (eccentricity factor 1.0344). */
#define MAX_IRRAD (1367.0 * 1.035)
#define MAX_ILLUM (127500.0 * 1.035)

int weather_date_ok(int month, int day)
{
    static const int mdays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    return month >= 1 && month <= 12 && day >= 1 && day <= mdays[month - 1];
}

int weather_site_check(const lumx_weather *w, uint64_t line)
{
    const char *what = NULL;
    if (!(w->lat >= -90 && w->lat <= 90))
        what = "latitude outside -90..90";
    else if (!(w->lon >= -180 && w->lon <= 180))
        what = "longitude outside -180..180";
    else if (!(w->tz >= -12 && w->tz <= 14))
        what = "time zone outside -12..+14 hours";
    else if (!(w->elev >= -1000 && w->elev <= 9999.9))
        what = "elevation outside -1000..9999.9 m";
    if (what)
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s", w->name, (unsigned long long)line,
                         what);
    return 0;
}

static void note_problem(weather_build *b, uint64_t line, const char *fmt, double v,
                         const char *what)
{
    lumx_weather *w = b->w;
    if (!w->first_problem[0])
        snprintf(w->first_problem, sizeof w->first_problem, "line %llu: %s %s %g",
                 (unsigned long long)line, what, fmt, v);
}

int weather_dew(weather_build *b, float *dew, uint64_t line)
{
    /* EPW's documented range (the fits of the luminous efficacies behave
     * only for real dew points; found by fuzzing: 80 C made a negative sky) */
    double x = *dew;
    if (x >= -70 && x <= 70)
        return 0;
    if (!b->wo || !b->wo->clamp)
        return lumx_fail(LUMX_ERANGE,
                         "%s: line %llu: dew point of %g C is impossible (EPW: -70 to 70); "
                         "--clamp clamps such values",
                         b->w->name, (unsigned long long)line, x);
    note_problem(b, line, "clamped from", x, "dew point");
    b->w->nclamped++;
    *dew = x < -70 ? -70.0f : 70.0f;
    return 0;
}

int weather_value(weather_build *b, float *v, uint64_t line, const char *what)
{
    lumx_weather *w = b->w;
    int illum = w->units == LUMX_WEATHER_ILLUM;
    double missing = illum ? 999999.0 : 9999.0, top = illum ? MAX_ILLUM : MAX_IRRAD;
    double x = *v;
    if (!isfinite(x))
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s is not a finite number", w->name,
                         (unsigned long long)line, what);
    if (x >= missing) {
        if (!b->wo || !b->wo->fill_missing)
            return lumx_fail(LUMX_EFORMAT,
                             "%s: line %llu: %s is missing (%g); --fill-missing makes such "
                             "values 0",
                             w->name, (unsigned long long)line, what, x);
        note_problem(b, line, "missing, made 0:", x, what);
        w->nfilled++;
        *v = 0;
        return 0;
    }
    if (x < 0 || x > top) {
        if (!b->wo || !b->wo->clamp)
            return lumx_fail(LUMX_ERANGE,
                             "%s: line %llu: %s of %g %s is impossible (%s); --clamp clamps "
                             "such values",
                             w->name, (unsigned long long)line, what, x, illum ? "lux" : "W/m2",
                             x < 0 ? "negative" : "above the solar constant");
        note_problem(b, line, "clamped from", x, what);
        w->nclamped++;
        *v = x < 0 ? 0.0f : (float)top;
    }
    return 0;
}

int weather_push(weather_build *b, const lumx_weather_rec *r)
{
    lumx_weather *w = b->w;
    if (w->n == b->cap) {
        size_t nc = b->cap ? b->cap * 2 : 1024;
        LUMX_TRY(lumx_budget_check((uint64_t)nc * sizeof *r, b->o, w->name, "the weather records"));
        void *p = lumx_realloc(w->rec, nc * sizeof *r);
        if (!p)
            return LUMX_ENOMEM;
        w->rec = p;
        b->cap = nc;
    }
    w->rec[w->n++] = *r;
    return 0;
}

int weather_finish(weather_build *b)
{
    lumx_weather *w = b->w;
    if (w->n == 0)
        return lumx_fail(LUMX_EFORMAT, "%s: no data records", w->name);
    /* A Feb 29 record makes the series a leap year: keep its year when it is
     * one, else (WEA, or an EPW year field that is not a leap year) 2000. */
    w->year = 0;
    if (b->leap_year)
        w->year = b->leap_year > 0 && lumx_is_leap(b->leap_year) ? b->leap_year : 2000;
    for (size_t i = 0; i < w->n; i++) {
        lumx_weather_rec *r = &w->rec[i];
        double t = lumx_time_of(w->year, r->month, r->day, 0) + r->minutes;
        r->minutes = t;
        if (i && !(t > w->rec[i - 1].minutes))
            return lumx_fail(LUMX_EFORMAT,
                             "%s: line %llu: the time %02d-%02d %.4g h does not come after the "
                             "previous record's",
                             w->name, (unsigned long long)r->line, r->month, r->day,
                             (double)r->hour);
    }
    w->step = 0;
    if (w->n > 1) {
        double st = w->rec[1].minutes - w->rec[0].minutes;
        int regular = 1;
        for (size_t i = 2; i < w->n && regular; i++)
            regular = w->rec[i].minutes - w->rec[i - 1].minutes == st;
        if (regular)
            w->step = st;
    } else {
        w->step = 60.0 / (w->per_hour > 0 ? w->per_hour : 1);
    }
    return 0;
}

int lumx_weather_read(lumx_weather **out, lumx_stream *s, const lumx_weather_opts *wo,
                      const lumx_opts *o)
{
    *out = NULL;
    lumx_weather *w = lumx_calloc(1, sizeof *w);
    if (!w)
        return LUMX_ENOMEM;
    snprintf(w->name, sizeof w->name, "%s", lumx_stream_name(s));
    weather_build b = {.w = w, .wo = wo, .o = o};
    const char *line;
    size_t len;
    int rc = lumx_stream_getline(s, WEATHER_MAX_LINE, &line, &len);
    if (rc == 0)
        rc = lumx_fail(LUMX_EFORMAT, "%s: empty file, expected an EPW or WEA weather file",
                       w->name);
    if (rc > 0) {
        /* a UTF-8 byte order mark (some Windows tools write one) is not content */
        if (len >= 3 && !memcmp(line, "\xEF\xBB\xBF", 3)) {
            line += 3;
            len -= 3;
        }
        char *first = lumx_strndup(line, weather_trim_cr(line, len));
        if (!first) {
            rc = LUMX_ENOMEM;
        } else if (!strncasecmp(first, "LOCATION,", 9)) {
            w->kind = LUMX_WEATHER_EPW;
            rc = lumx_epw_parse(&b, s, first);
        } else if (!strncasecmp(first, "place ", 6) || !strcasecmp(first, "place")) {
            w->kind = LUMX_WEATHER_WEA;
            rc = lumx_wea_parse(&b, s, first);
        } else {
            rc = lumx_fail(LUMX_EFORMAT,
                           "%s: line 1: expected \"LOCATION,\" (EPW) or \"place \" (WEA)",
                           w->name);
        }
        free(first);
    }
    if (rc == 0)
        rc = weather_finish(&b);
    if (rc < 0) {
        lumx_weather_free(w);
        return rc;
    }
    *out = w;
    return 0;
}

int lumx_weather_open(lumx_weather **out, const char *path, const lumx_weather_opts *wo,
                      const lumx_opts *o)
{
    *out = NULL;
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_read(&s, path, 0));
    int rc = lumx_weather_read(out, s, wo, o);
    lumx_stream_close(s);
    return rc;
}

void lumx_weather_free(lumx_weather *w)
{
    if (!w)
        return;
    free(w->rec);
    free(w);
}
