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

/* Beyond this many minutes (about 1900 years) a value is no time of a year:
 * it is still formatted and split, but without converting it to int. */
#define TIME_SANE 1e9

void lumx_time_split(double minutes, int year, int *month, int *day, double *hours)
{
    if (!(fabs(minutes) <= TIME_SANE)) {
        /* NaN, Inf or absurd: defined output, no overflowing conversion */
        *month = 1;
        *day = 1;
        *hours = minutes / 60.0;
        return;
    }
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

static int year_days(int year) { return lumx_is_leap(year) ? 366 : 365; }

void lumx_time_format(double minutes, int year, char *buf, size_t size)
{
    if (!(fabs(minutes) <= TIME_SANE)) {
        char num[LUMX_NUM_BUF];
        snprintf(buf, size, "%s min", lumx_num_shortest(minutes, num));
        return;
    }
    /* Whole microseconds, so that rounding carries into seconds, minutes,
     * hours and days consistently (59.9999999 s is the next minute, never
     * "60" or "24:00:59"). */
    int64_t us = llround(minutes * 60e6);
    const int64_t usday = INT64_C(86400000000);
    int64_t dayn = us >= 0 ? us / usday : -((-us + usday - 1) / usday);
    int64_t rem = us - dayn * usday;
    int hh = (int)(rem / INT64_C(3600000000));
    int mm = (int)(rem / 60000000 % 60);
    int64_t sus = rem % 60000000;
    int mo = 12, dd = 31;
    if (dayn == year_days(year) && rem == 0) {
        hh = 24; /* the end of the year: 12-31T24:00, not a day 32 */
    } else {
        int d = (int)dayn;
        mo = 1;
        while (mo < 12 && d >= days_in(year, mo)) {
            d -= days_in(year, mo);
            mo++;
        }
        dd = d + 1;
    }
    if (sus % 1000000)
        snprintf(buf, size, "%02d-%02dT%02d:%02d:%09.6f", mo, dd, hh, mm, (double)sus / 1e6);
    else if (sus)
        snprintf(buf, size, "%02d-%02dT%02d:%02d:%02d", mo, dd, hh, mm, (int)(sus / 1000000));
    else
        snprintf(buf, size, "%02d-%02dT%02d:%02d", mo, dd, hh, mm);
}

int lumx_time_parse(const char *s, int year, double *minutes)
{
    int mo, dd, hh, mm = 0, n = 0;
    double ss = 0;
    char sep;
    /* sscanf's %d has undefined behaviour on overflow: no field of a valid
     * time has more than a few digits, so refuse long runs up front */
    for (const char *q = s, *run = NULL; *q || run; q++) {
        int dig = *q >= '0' && *q <= '9';
        if (dig && !run)
            run = q;
        if (!dig && run) {
            if (q - run > 9 && !(run > s && run[-1] == '.'))
                return lumx_fail(LUMX_EARG, "bad time \"%.40s\": number too long", s);
            run = NULL;
        }
        if (!*q)
            break;
    }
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
        if (!(s[1] >= '0' && s[1] <= '9'))
            return lumx_fail(LUMX_EARG, "bad time: seconds expected after \"%.1s\"", s);
        ss = strtod(s + 1, &end);
        s = end;
    }
    while (*s == ' ')
        s++;
    if (*s)
        return lumx_fail(LUMX_EARG, "bad time: trailing \"%s\"", s);
    /* 24:00 (the end of a day) is the only hour 24 */
    if (mo < 1 || mo > 12 || dd < 1 || dd > days_in(year ? year : 2000, mo) || hh < 0 ||
        hh > 24 || mm < 0 || mm > 59 || !(ss >= 0 && ss < 60) || (hh == 24 && (mm || ss)))
        return lumx_fail(LUMX_EARG, "bad time: %02d-%02d %02d:%02d out of range", mo, dd, hh,
                         mm);
    if (mo == 2 && dd == 29 && year && !lumx_is_leap(year))
        return lumx_fail(LUMX_EARG, "bad time: Feb 29 in %d, not a leap year", year);
    *minutes = lumx_time_of(year, mo, dd, hh + mm / 60.0 + ss / 3600.0);
    return 0;
}
