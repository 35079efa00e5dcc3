/* SPDX-License-Identifier: MIT */
/*
 * EnergyPlus weather (EPW) files, read directly (no epw2wea step).
 *
 * Header: LOCATION (site), then DESIGN CONDITIONS, TYPICAL/EXTREME PERIODS,
 * GROUND TEMPERATURES, HOLIDAYS/DAYLIGHT SAVINGS, COMMENTS 1, COMMENTS 2 and
 * DATA PERIODS (records per hour), in this order.  Records have 35 comma
 * separated fields (32 at least: some converters drop the last three).  Used:
 * 1-5 date and time, 8 dew point, 15 direct normal and 16 diffuse horizontal
 * irradiance.  Missing markers: 9999 (irradiance), 99.9 (dew point).
 *
 * Time convention: an hourly record "hour h" covers h-1 .. h and is stamped,
 * and its sky computed, at h - 0.5 (what gendaymtx and epw2wea do).  A record
 * of a sub-hourly file (N per hour) with minute m covers the N-th of an hour
 * ending at (h-1):m (minute 0 is read as 60) and is stamped at its middle,
 * (h-1):m - 30/N min; gendaymtx computes those at the end instead.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fmt_weather.h"

#define EPW_FIELDS 35
#define EPW_MIN_FIELDS 32

/* Split s at commas in place; returns the number of fields (at most max). */
static size_t split(char *s, char **f, size_t max)
{
    size_t n = 0;
    for (;;) {
        if (n == max)
            return max + 1;
        f[n++] = s;
        char *c = strchr(s, ',');
        if (!c)
            return n;
        *c = 0;
        s = c + 1;
    }
}

static int epw_fail(const lumx_weather *w, uint64_t line, const char *what)
{
    return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s", w->name, (unsigned long long)line, what);
}

static int num(const lumx_weather *w, uint64_t line, const char *field, const char *what,
               double *v)
{
    if (lumx_parse_double(field, v) < 0 || !isfinite(*v))
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s: expected a number, got \"%.40s\"",
                         w->name, (unsigned long long)line, what, field);
    return 0;
}

static int integer(const lumx_weather *w, uint64_t line, const char *field, const char *what,
                   int lo, int hi, int *v)
{
    if (lumx_parse_int(field, v) < 0 || *v < lo || *v > hi)
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s: expected an integer %d..%d, got "
                                       "\"%.40s\"",
                         w->name, (unsigned long long)line, what, lo, hi, field);
    return 0;
}

static int is_blank(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return !*s;
}

/* Read the next line into a private copy (NUL-terminated, '\r' trimmed). */
static int next_line(lumx_stream *s, uint64_t *lineno, char **buf, size_t *cap)
{
    const char *l;
    size_t len;
    int rc = lumx_stream_getline(s, WEATHER_MAX_LINE, &l, &len);
    if (rc <= 0)
        return rc;
    (*lineno)++;
    len = weather_trim_cr(l, len);
    if (len + 1 > *cap) {
        char *nb = lumx_realloc(*buf, len + 1);
        if (!nb)
            return LUMX_ENOMEM;
        *buf = nb;
        *cap = len + 1;
    }
    memcpy(*buf, l, len);
    (*buf)[len] = 0;
    return 1;
}

int lumx_epw_parse(weather_build *b, lumx_stream *s, const char *first)
{
    lumx_weather *w = b->w;
    w->units = LUMX_WEATHER_DNI_DHI;
    uint64_t lineno = 1;
    char *buf = lumx_strdup(first), *f[EPW_FIELDS + 1];
    size_t cap = buf ? strlen(buf) + 1 : 0;
    if (!buf)
        return LUMX_ENOMEM;
    int rc = 0;
    double v[4];
    /* LOCATION,city,state,country,source,WMO,lat,lon,tz,elev */
    size_t nf = split(buf, f, EPW_FIELDS);
    if (nf < 10) {
        rc = epw_fail(w, 1, "LOCATION needs 10 fields (city, state, "
                                                 "country, source, WMO, latitude, longitude, "
                                                 "time zone, elevation)");
        goto out;
    }
    static const char *const site[4] = {"latitude", "longitude", "time zone", "elevation"};
    for (int k = 0; k < 4 && rc == 0; k++)
        rc = num(w, 1, f[6 + k], site[k], &v[k]);
    if (rc < 0)
        goto out;
    snprintf(w->place, sizeof w->place, "%.60s_%.60s", f[1], f[3]);
    w->lat = v[0];
    w->lon = v[1];
    /* Radiance keeps the time zone as a float; so do we (it sets the meridian) */
    w->tz = (float)v[2];
    w->elev = v[3];
    if ((rc = weather_site_check(w, 1)) < 0)
        goto out;
    static const char *const want[7] = {"DESIGN CONDITIONS", "TYPICAL/EXTREME PERIODS",
                                        "GROUND TEMPERATURES", "HOLIDAYS/DAYLIGHT SAVINGS",
                                        "COMMENTS 1", "COMMENTS 2", "DATA PERIODS"};
    for (int k = 0; k < 7; k++) {
        rc = next_line(s, &lineno, &buf, &cap);
        if (rc == 0)
            rc = lumx_fail(LUMX_ETRUNC, "%s: line %llu: the header ends early, expected %s",
                           w->name, (unsigned long long)lineno + 1, want[k]);
        if (rc < 0)
            goto out;
        size_t wl = strlen(want[k]);
        if (strncasecmp(buf, want[k], wl) || buf[wl] != ',') {
            rc = lumx_fail(LUMX_EFORMAT, "%s: line %llu: expected \"%s,\"", w->name,
                           (unsigned long long)lineno, want[k]);
            goto out;
        }
    }
    /* DATA PERIODS,count,records per hour,name,start day,start,end,... */
    nf = split(buf, f, EPW_FIELDS);
    int nper = 0, nperiods = 0;
    if (nf < 3 ||
        (rc = integer(w, lineno, f[1], "DATA PERIODS count", 1, 1000, &nperiods)) < 0 ||
        (rc = integer(w, lineno, f[2], "records per hour", 1, 60, &nper)) < 0) {
        if (rc == 0)
            rc = epw_fail(w, lineno, "DATA PERIODS needs a count and the records per hour");
        goto out;
    }
    if (60 % nper) {
        rc = epw_fail(w, lineno, "records per hour must divide 60 (1, 2, 3, 4, 5, 6, 10, 12, ...)");
        goto out;
    }
    w->per_hour = nper;
    const double step = 60.0 / nper;
    /* one period from M/D to M/D: how many records it promises, so that a
     * file cut short is said (the records themselves are all well-formed) */
    int m0, d0, m1, d1;
    if (nperiods == 1 && nf >= 7 && sscanf(f[5], " %d/%d", &m0, &d0) == 2 &&
        sscanf(f[6], " %d/%d", &m1, &d1) == 2 && weather_date_ok(m0, d0) &&
        weather_date_ok(m1, d1)) {
        static const int cum[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
        int a = cum[m0 - 1] + d0, z = cum[m1 - 1] + d1;
        int days = z >= a ? z - a + 1 : 365 - a + z + 1;
        w->nexpected = (size_t)days * 24 * (size_t)nper;
    }
    while ((rc = next_line(s, &lineno, &buf, &cap)) > 0) {
        if (is_blank(buf))
            continue;
        nf = split(buf, f, EPW_FIELDS);
        if (nf < EPW_MIN_FIELDS || nf > EPW_FIELDS) {
            rc = lumx_fail(LUMX_EFORMAT,
                           "%s: line %llu: expected %d fields (at least %d), got %s%zu",
                           w->name, (unsigned long long)lineno, EPW_FIELDS, EPW_MIN_FIELDS,
                           nf > EPW_FIELDS ? "more than " : "", nf > EPW_FIELDS ? EPW_FIELDS : nf);
            break;
        }
        int year, mo, da, hr, mi;
        if ((rc = integer(w, lineno, f[0], "year", -9999, 9999, &year)) < 0 ||
            (rc = integer(w, lineno, f[1], "month", 1, 12, &mo)) < 0 ||
            (rc = integer(w, lineno, f[2], "day", 1, 31, &da)) < 0 ||
            (rc = integer(w, lineno, f[3], "hour", 1, 24, &hr)) < 0 ||
            (rc = integer(w, lineno, f[4], "minute", 0, 60, &mi)) < 0)
            break;
        if (!weather_date_ok(mo, da)) {
            rc = lumx_fail(LUMX_EFORMAT, "%s: line %llu: there is no day %d in month %d",
                           w->name, (unsigned long long)lineno, da, mo);
            break;
        }
        if (mo == 2 && da == 29)
            b->leap_year = year;
        lumx_weather_rec r = {.month = mo, .day = da, .line = lineno};
        /* minutes from the start of the day; weather_finish adds the date */
        double end = nper == 1 ? 60.0 : (mi == 0 ? 60.0 : (double)mi);
        if (nper > 1 && fmod(end, step) != 0) {
            rc = lumx_fail(LUMX_EFORMAT,
                           "%s: line %llu: minute %d is not a multiple of %g (%d records per "
                           "hour)",
                           w->name, (unsigned long long)lineno, mi, step, nper);
            break;
        }
        double mid = (hr - 1) * 60.0 + end - step / 2;
        r.minutes = mid;
        r.hour = nper == 1 ? (float)(hr - 1) + 0.5f : (float)(mid / 60.0);
        double dew, dni, dhi;
        if (is_blank(f[7])) {
            r.dew = NAN;
        } else {
            if ((rc = num(w, lineno, f[7], "dew point", &dew)) < 0)
                break;
            r.dew = dew >= 99.9 - 1e-9 ? NAN : (float)dew;
            if (!isnan(r.dew) && (rc = weather_dew(b, &r.dew, lineno)) < 0)
                break;
        }
        /* empty irradiance fields count as missing */
        if (is_blank(f[14])) {
            dni = 9999;
        } else if ((rc = num(w, lineno, f[14], "direct normal irradiance", &dni)) < 0) {
            break;
        }
        if (is_blank(f[15])) {
            dhi = 9999;
        } else if ((rc = num(w, lineno, f[15], "diffuse horizontal irradiance", &dhi)) < 0) {
            break;
        }
        r.dir = (float)dni;
        r.dif = (float)dhi;
        if ((rc = weather_value(b, &r.dir, lineno, "direct normal irradiance")) < 0 ||
            (rc = weather_value(b, &r.dif, lineno, "diffuse horizontal irradiance")) < 0 ||
            (rc = weather_push(b, &r)) < 0)
            break;
    }
    if (rc == 0 && b->leap_year && w->nexpected)
        w->nexpected += 24 * (size_t)nper;
out:
    free(buf);
    return rc < 0 ? rc : 0;
}
