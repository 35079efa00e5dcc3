/* SPDX-License-Identifier: MIT */
/* lumx weather --clear: a clear-sky weather year (WEA) for any site, so the
 * method runs without a weather file.  ASHRAE's clear-sky model (2013
 * Handbook of Fundamentals, ch. 14, with its 2013 air-mass exponents): Eb = E0 exp(-taub m^ab),
 * Ed = E0 exp(-taud m^ad), with the air mass of Kasten & Young (1989). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "lumx/lumx_sky.h"

typedef struct weather_args {
    int clear;
    double lat, lon, tz, elev, taub, taud;
    const char *place;
} weather_args;

#define NUMBER(name, member, arg, help)                                                       \
    {name, 0, CLI_DOUBLE, CLI_AT(weather_args, member), arg, help}

static const cli_opt weather_opts[] = {
    CLI_COL(21),
    {"clear", 0, CLI_FLAG, CLI_AT(weather_args, clear), NULL,
     "the clear-sky year (the only kind so far)"},
    NUMBER("lat", lat, "DEG", "latitude, north [37.72]"),
    NUMBER("lon", lon, "DEG", "longitude, EAST [-122.22]"),
    NUMBER("tz", tz, "H", "standard time zone, hours EAST of UTC [-8]"),
    NUMBER("elev", elev, "M", "site elevation [0]"),
    {"place", 0, CLI_STR, CLI_AT(weather_args, place), "NAME", "place name [clear_sky]"},
    {"taub", 0, CLI_DOUBLE, CLI_AT(weather_args, taub), "T",
     "ASHRAE beam and diffuse optical depths [0.40, 2.30]", .label = "--taub T, --taud T"},
    NUMBER("taud", taud, "T", NULL),
    {0}};

void usage_weather(FILE *f)
{
    fputs("Usage: lumx weather --clear [options] OUT.wea\n\n"
          "Write a clear-sky weather year as a WEA file (what lumx sky and gendaymtx\n"
          "read): hourly direct normal and diffuse horizontal irradiance from ASHRAE's\n"
          "clear-sky model (2013 Handbook: Eb = E0 exp(-taub m^ab), Ed = E0 exp(-taud m^ad); air mass\n"
          "of Kasten & Young), the sun from Radiance's algorithm, stamped at half past\n"
          "each hour of a typical year (no leap day).\n\n"
          "Options:\n",
          f);
    cli_help(f, weather_opts);
}

int cmd_weather(int argc, char **argv)
{
    cli_state st;
    weather_args a = {.lat = 37.72, .lon = -122.22, .tz = -8, .taub = 0.40, .taud = 2.30,
                      .place = "clear_sky"};
    int ret = cli_start(&st, "weather", weather_opts, &a, usage_weather, argc, argv);
    if (ret || st.done)
        goto out;
    double lat = a.lat, lon = a.lon, tz = a.tz, elev = a.elev, taub = a.taub, taud = a.taud;
    const char *place = a.place;
    if (!a.clear || st.nops != 1) {
        ret = cli_usage_error(&st, usage_weather, "expected --clear and OUT");
        goto out;
    }
    if (fabs(lat) > 90 || fabs(lon) > 180 || fabs(tz) > 14 || !(taub > 0) || !(taud > 0) ||
        strpbrk(place, " \t\n")) {
        ret = cli_usage_error(&st, usage_weather, "site out of range (|lat| <= 90, |lon| <= 180, "
                                                  "|tz| <= 14, positive depths, a place name "
                                                  "without spaces)");
        goto out;
    }
    cli_text b;
    if (cli_text_open(&b) < 0) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        goto out;
    }
    /* WEA: longitude and time zone counted WEST positive, the meridian in degrees */
    fprintf(b.f, "place %s\nlatitude %.4f\nlongitude %.4f\ntime_zone %.1f\n"
                         "site_elevation %.1f\nweather_data_file_units 1\n",
                     place, lat, -lon, -15 * tz, elev);
    static const int mdays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    double ab = 1.454 - 0.406 * taub - 0.268 * taud + 0.021 * taub * taud;
    double ad = 0.507 + 0.205 * taub - 0.080 * taud - 0.190 * taub * taud;
    int doy = 0;
    for (int mo = 1; mo <= 12; mo++)
        for (int d = 1; d <= mdays[mo - 1]; d++) {
            doy++;
            double e0 = 1367.0 * (1 + 0.033 * cos(2 * M_PI * (doy - 3) / 365.0));
            for (int h = 0; h < 24; h++) {
                double hour = h + 0.5, alt, azi, dni = 0, dhi = 0;
                lumx_sun_position(lat, lon, tz, lumx_sun_julian(mo, d), hour, &alt, &azi);
                double zdeg = 90 - alt * 180 / M_PI;
                if (zdeg < 90) {
                    double m = 1 / (cos(zdeg * M_PI / 180) + 0.50572 * pow(96.07995 - zdeg, -1.6364));
                    dni = e0 * exp(-taub * pow(m, ab));
                    dhi = e0 * exp(-taud * pow(m, ad));
                }
                fprintf(b.f, "%d %d %.3f %.0f %.0f\n", mo, d, hour, dni, dhi);
            }
        }
    size_t len;
    char *text = cli_text_take(&b, &len);
    if (!text) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        goto out;
    }
    lumx_stream *os;
    if ((ret = cli_open_output(&st, st.ops[0], 0, &os)) == 0)
        ret = cli_finish_output(&st, os, lumx_stream_write(os, text, len));
    free(text);
out:
    cli_done(&st);
    return ret;
}
