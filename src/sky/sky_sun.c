/* SPDX-License-Identifier: MIT */
/*
 * Solar position: the simple algorithm of Radiance's src/gen/sun.c that
 * gensky (without -y) and gendaymtx use (formats/radiance.md §8.2):
 * declination 0.4093 sin(2 pi (J - 81) / 365), equation of time
 * 0.170 sin(4 pi (J - 80) / 373) - 0.129 sin(2 pi (J - 8) / 355), and the
 * standard-meridian correction.  Reproducing those tools needs exactly this,
 * not a more accurate ephemeris.
 */
#include <math.h>

#include "sky_internal.h"

int lumx_sun_julian(int month, int day)
{
    static const short mo_da[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
    if (month < 1 || month > 12)
        return day;
    return mo_da[month - 1] + day;
}

double sky_stadj(int jd, double lon_w, double mer_w)
{
    return 0.170 * sin((4. * SKY_PI / 373.) * (jd - 80)) -
           0.129 * sin((2. * SKY_PI / 355.) * (jd - 8)) + (12. / SKY_PI) * (mer_w - lon_w);
}

double sky_sdec(int jd) { return 0.4093 * sin((2. * SKY_PI / 365.) * (jd - 81)); }

double sky_salt(double lat, double sd, double st)
{
    return asin(sin(lat) * sin(sd) - cos(lat) * cos(sd) * cos(st * (SKY_PI / 12.)));
}

double sky_sazi(double lat, double sd, double st)
{
    return -atan2(cos(sd) * sin(st * (SKY_PI / 12.)),
                  -cos(lat) * sin(sd) - sin(lat) * cos(sd) * cos(st * (SKY_PI / 12.)));
}

void lumx_sun_position(double lat, double lon, double tz, int jday, double hour, double *alt,
                       double *azi)
{
    /* gendaymtx: latitude and longitude in degrees converted with pi/180, the
     * meridian -15 x the (float) time zone */
    double lat_r = lat * (SKY_PI / 180.), lon_w = -lon * (SKY_PI / 180.);
    double mer_w = (-15. * (double)(float)tz) * (SKY_PI / 180.);
    double sd = sky_sdec(jday), st = hour + sky_stadj(jday, lon_w, mer_w);
    *alt = sky_salt(lat_r, sd, st);
    *azi = sky_sazi(lat_r, sd, st) + SKY_PI;
}
