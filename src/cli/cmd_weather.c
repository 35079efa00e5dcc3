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

void usage_weather(FILE *f)
{
    fprintf(f,
            "Usage: lumx weather --clear [options] OUT.wea\n\n"
            "Write a clear-sky weather year as a WEA file (what lumx sky and gendaymtx\n"
            "read): hourly direct normal and diffuse horizontal irradiance from ASHRAE's\n"
            "clear-sky model (2013 Handbook: Eb = E0 exp(-taub m^ab), Ed = E0 exp(-taud m^ad); air mass\n"
            "of Kasten & Young), the sun from Radiance's algorithm, stamped at half past\n"
            "each hour of a typical year (no leap day).\n\n"
            "Options:\n"
            "  --clear            the clear-sky year (the only kind so far)\n"
            "  --lat DEG          latitude, north [37.72]\n"
            "  --lon DEG          longitude, EAST [-122.22]\n"
            "  --tz H             standard time zone, hours EAST of UTC [-8]\n"
            "  --elev M           site elevation [0]\n"
            "  --place NAME       place name [clear_sky]\n"
            "  --taub T, --taud T ASHRAE beam and diffuse optical depths [0.40, 2.30]\n\n"
            CLI_GLOBAL_HELP);
}

enum { OPT_CLEAR = 1, OPT_LAT, OPT_LON, OPT_TZ, OPT_ELEV, OPT_PLACE, OPT_TAUB, OPT_TAUD };

int cmd_weather(int argc, char **argv)
{
    static const struct option lopts[] = {{"clear", no_argument, NULL, OPT_CLEAR},
                                          {"lat", required_argument, NULL, OPT_LAT},
                                          {"lon", required_argument, NULL, OPT_LON},
                                          {"tz", required_argument, NULL, OPT_TZ},
                                          {"elev", required_argument, NULL, OPT_ELEV},
                                          {"place", required_argument, NULL, OPT_PLACE},
                                          {"taub", required_argument, NULL, OPT_TAUB},
                                          {"taud", required_argument, NULL, OPT_TAUD},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "weather", argc, argv);
    double lat = 37.72, lon = -122.22, tz = -8, elev = 0, taub = 0.40, taud = 2.30;
    const char *place = "clear_sky";
    int c, ret = EXIT_OK, clear = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        double *dst = c == OPT_LAT    ? &lat
                      : c == OPT_LON  ? &lon
                      : c == OPT_TZ   ? &tz
                      : c == OPT_ELEV ? &elev
                      : c == OPT_TAUB ? &taub
                      : c == OPT_TAUD ? &taud
                                      : NULL;
        if (dst) {
            if (lumx_parse_double(optarg, dst) < 0 || !isfinite(*dst)) {
                ret = cli_usage_error(&st, usage_weather, "expected a number, got \"%s\"", optarg);
                goto out;
            }
            continue;
        }
        switch (c) {
        case OPT_CLEAR: clear = 1; break;
        case OPT_PLACE: place = optarg; break;
        case OPT_HELP: usage_weather(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_weather, "bad option"); goto out;
        }
    }
    if (!clear || argc - optind != 1) {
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
    if ((ret = cli_open_output(&st, argv[optind], 0, &os)) == 0)
        ret = cli_finish_output(&st, os, lumx_stream_write(os, text, len));
    free(text);
out:
    cli_done(&st);
    return ret;
}
