/* SPDX-License-Identifier: MIT */
/*
 * DAYSIM / Radiance WEA files (formats/radiance.md §7.1, §7.4): six header lines in
 * this order,
 *     place <city>_<country>
 *     latitude <deg north>
 *     longitude <deg WEST>
 *     time_zone <standard meridian, deg WEST>
 *     site_elevation <m>
 *     weather_data_file_units <1|2|3>
 * then one record per line, "month day hour v1 v2 [aod skycover]", the hour
 * a decimal local standard time used as it is (hourly files write x.5: the
 * middle of the hour).  The time stamp is that hour, rounded to the second.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fmt_weather.h"

static int wea_header(lumx_weather *w, const char *l, uint64_t line, const char *key, double *v)
{
    size_t k = strlen(key);
    if (strncasecmp(l, key, k) || (l[k] != ' ' && l[k] != '\t'))
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: expected \"%s <value>\"", w->name,
                         (unsigned long long)line, key);
    if (lumx_parse_double(l + k, v) < 0 || !isfinite(*v))
        return lumx_fail(LUMX_EFORMAT, "%s: line %llu: %s: expected a number", w->name,
                         (unsigned long long)line, key);
    return 0;
}

int lumx_wea_parse(weather_build *b, lumx_stream *s, const char *first)
{
    lumx_weather *w = b->w;
    snprintf(w->place, sizeof w->place, "%s", first[5] ? first + 6 : "");
    w->per_hour = 1;
    static const char *const keys[5] = {"latitude", "longitude", "time_zone", "site_elevation",
                                        "weather_data_file_units"};
    double v[5];
    uint64_t lineno = 1;
    const char *l;
    size_t len;
    int rc;
    char tmp[256];
    for (int k = 0; k < 5; k++) {
        rc = lumx_stream_getline(s, WEATHER_MAX_LINE, &l, &len);
        if (rc == 0)
            return lumx_fail(LUMX_ETRUNC, "%s: line %llu: the header ends early, expected %s",
                             w->name, (unsigned long long)lineno + 1, keys[k]);
        if (rc < 0)
            return rc;
        lineno++;
        len = weather_trim_cr(l, len);
        snprintf(tmp, sizeof tmp, "%.*s", (int)(len < sizeof tmp ? len : sizeof tmp - 1), l);
        LUMX_TRY(wea_header(w, tmp, lineno, keys[k], &v[k]));
    }
    w->lat = v[0];
    w->lon = -v[1];
    /* Radiance: time zone (float) = -meridian / 15 */
    w->tz = (float)(-v[2] / 15.0);
    w->elev = v[3];
    LUMX_TRY(weather_site_check(w, 2));
    if (v[4] != 1 && v[4] != 2 && v[4] != 3)
        return lumx_fail(LUMX_EFORMAT, "%s: line 6: weather_data_file_units must be 1, 2 or 3",
                         w->name);
    w->units = (lumx_weather_units)(int)v[4];
    while ((rc = lumx_stream_getline(s, WEATHER_MAX_LINE, &l, &len)) > 0) {
        lineno++;
        len = weather_trim_cr(l, len);
        const char *p = l, *end = l + len;
        double x[8];
        int n = 0, r;
        while (n < 8 && (r = lumx_scan_double(&p, end, &x[n])) > 0)
            n++;
        if (n == 0 && r == 0)
            continue; /* blank line */
        if (r < 0 || n < 5 || n > 7 || (n == 8 && r > 0))
            return lumx_fail(LUMX_EFORMAT,
                             "%s: line %llu: expected \"month day hour value value\" (5 to 7 "
                             "numbers)",
                             w->name, (unsigned long long)lineno);
        /* range first: a huge value must not reach the (int) conversion */
        if (x[0] != floor(x[0]) || x[1] != floor(x[1]) || !(x[0] >= 1 && x[0] <= 12) ||
            !(x[1] >= 1 && x[1] <= 31) || !weather_date_ok((int)x[0], (int)x[1]))
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: bad date %g %g", w->name,
                             (unsigned long long)lineno, x[0], x[1]);
        if (!(x[2] >= 0 && x[2] <= 24))
            return lumx_fail(LUMX_EFORMAT, "%s: line %llu: hour %g outside 0..24", w->name,
                             (unsigned long long)lineno, x[2]);
        lumx_weather_rec rec = {.month = (int)x[0], .day = (int)x[1], .line = lineno};
        if (rec.month == 2 && rec.day == 29)
            b->leap_year = -1;
        /* gendaymtx reads the hour as a float */
        rec.hour = (float)x[2];
        rec.minutes = round((double)rec.hour * 3600.0) / 60.0;
        rec.dew = NAN;
        rec.dir = (float)x[3];
        rec.dif = (float)x[4];
        LUMX_TRY(weather_value(b, &rec.dir, lineno, w->units == LUMX_WEATHER_DHOR_DHI
                                                        ? "direct horizontal value"
                                                        : "direct normal value"));
        LUMX_TRY(weather_value(b, &rec.dif, lineno, "diffuse horizontal value"));
        LUMX_TRY(weather_push(b, &rec));
    }
    return rc < 0 ? rc : 0;
}
