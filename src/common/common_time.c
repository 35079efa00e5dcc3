/* SPDX-License-Identifier: MIT */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lumx_internal.h"

static const int mdays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};

int lumx_is_leap(int year)
{
    if (year <= 0)
        return 0;
    return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
}

static int days_in(int year, int month)
{
    return mdays[month - 1] + (month == 2 && lumx_is_leap(year));
}

double lumx_time_of(int year, int month, int day, double hours)
{
    int d = 0;
    for (int m = 1; m < month && m <= 12; m++)
        d += days_in(year, m);
    return ((double)(d + day - 1) * 24.0 + hours) * 60.0;
}

void lumx_time_split(double minutes, int year, int *month, int *day, double *hours)
{
    double dayf = floor(minutes / 1440.0);
    int d = (int)dayf, m = 1;
    while (m < 12 && d >= days_in(year, m)) {
        d -= days_in(year, m);
        m++;
    }
    *month = m;
    *day = d + 1;
    *hours = (minutes - dayf * 1440.0) / 60.0;
}

void lumx_time_format(double minutes, int year, char *buf, size_t size)
{
    int mo, dd;
    double h;
    lumx_time_split(minutes, year, &mo, &dd, &h);
    double secs = h * 3600.0;
    long s = lround(secs);
    int hh = (int)(s / 3600), mm = (int)(s / 60 % 60), ss = (int)(s % 60);
    if (fabs(secs - (double)s) > 1e-6)
        snprintf(buf, size, "%02d-%02dT%02d:%02d:%09.6f", mo, dd, hh, mm,
                 fmod(secs, 60.0));
    else if (ss)
        snprintf(buf, size, "%02d-%02dT%02d:%02d:%02d", mo, dd, hh, mm, ss);
    else
        snprintf(buf, size, "%02d-%02dT%02d:%02d", mo, dd, hh, mm);
}

int lumx_time_parse(const char *s, int year, double *minutes)
{
    int mo, dd, hh, mm = 0, n = 0;
    double ss = 0;
    char sep;
    /* accepted: MM-DDTHH:MM[:SS], MM-DD HH:MM[:SS], MM DD HH[:MM[:SS]] */
    if (sscanf(s, " %d-%d%c%d:%d%n", &mo, &dd, &sep, &hh, &mm, &n) == 5 &&
        (sep == 'T' || sep == ' ')) {
    } else if (n = 0, sscanf(s, " %d %d %d:%d%n", &mo, &dd, &hh, &mm, &n) == 4) {
    } else if (n = 0, mm = 0, sscanf(s, " %d %d %d%n", &mo, &dd, &hh, &n) == 3) {
    } else {
        return lumx_fail(LUMX_EARG, "bad time \"%s\": expected MM-DDTHH:MM", s);
    }
    s += n;
    if (*s == ':') {
        char *end;
        ss = strtod(s + 1, &end);
        s = end;
    }
    while (*s == ' ')
        s++;
    if (*s)
        return lumx_fail(LUMX_EARG, "bad time: trailing \"%s\"", s);
    if (mo < 1 || mo > 12 || dd < 1 || dd > days_in(year ? year : 2000, mo) || hh < 0 ||
        hh > 24 || mm < 0 || mm > 59 || ss < 0 || ss >= 60)
        return lumx_fail(LUMX_EARG, "bad time: %02d-%02d %02d:%02d out of range", mo, dd, hh,
                         mm);
    if (mo == 2 && dd == 29 && year && !lumx_is_leap(year))
        return lumx_fail(LUMX_EARG, "bad time: Feb 29 in %d, not a leap year", year);
    *minutes = lumx_time_of(year, mo, dd, hh + mm / 60.0 + ss / 3600.0);
    return 0;
}
