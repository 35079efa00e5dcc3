/* SPDX-License-Identifier: MIT */
/* lumx lux / comp: component transforms (the role of rmtxop -c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct comp_args {
    cli_out out;
    int force_units; /* lux: 1 luminance, 2 illuminance */
    const char *mtx, *tocomps;
} comp_args;

static const cli_opt lux_opts[] = {
    CLI_COL(16),
    CLI_USE(comp_args, out, cli_out_opts),
    {"luminance", 0, CLI_SET, CLI_AT(comp_args, force_units), NULL,
     "label the result cd/m2 whatever the input units", .ival = 1},
    {"illuminance", 0, CLI_SET, CLI_AT(comp_args, force_units), NULL,
     "label the result lux whatever the input units", .ival = 2},
    {0}};

static const cli_opt comp_opts[] = {
    CLI_COL(19),
    CLI_USE(comp_args, out, cli_out_opts),
    {"matrix", 'm', CLI_STR, CLI_AT(comp_args, mtx), "MATRIX", "the coefficients",
     .label = "-m MATRIX"},
    {"to-comps", 0, CLI_STR, CLI_AT(comp_args, tocomps), "NAME",
     "Y (RGB -> Y), XYZ (RGB -> XYZ), RGB (XYZ -> RGB)"},
    {0}};

void usage_lux(FILE *f)
{
    fputs("Usage: lumx lux [options] IN\n\n"
          "RGB radiance or irradiance to luminance (cd/m2) or illuminance (lux):\n"
          "179 lm/W x (0.265105820 R + 0.670105820 G + 0.064788360 B), Radiance's\n"
          "exact weights.  Radiance becomes luminance, anything else illuminance\n"
          "(irradiance from a sensor V matrix); a 1-component input is multiplied\n"
          "by 179.\n\n"
          "Options:\n",
          f);
    cli_help(f, lux_opts);
}

void usage_comp(FILE *f)
{
    fputs("Usage: lumx comp [options] (-m MATRIX | --to-comps Y|XYZ|RGB) IN\n\n"
          "Transform the components of every element: out[k] = sum_j M[k][j] in[j].\n"
          "MATRIX lists rows separated by ';', values by spaces or commas, e.g.\n"
          "\"0.265 0.670 0.065\" (3 -> 1) or \"1 0 0; 0 1 0\".  Y and XYZ use\n"
          "Radiance's primaries (no 179 factor: use lux for photometric units).\n\n"
          "Options:\n",
          f);
    cli_help(f, comp_opts);
}

static int invert3(const double m[9], double r[9])
{
    double d = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
               m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (fabs(d) < 1e-12)
        return -1;
    r[0] = (m[4] * m[8] - m[5] * m[7]) / d;
    r[1] = (m[2] * m[7] - m[1] * m[8]) / d;
    r[2] = (m[1] * m[5] - m[2] * m[4]) / d;
    r[3] = (m[5] * m[6] - m[3] * m[8]) / d;
    r[4] = (m[0] * m[8] - m[2] * m[6]) / d;
    r[5] = (m[2] * m[3] - m[0] * m[5]) / d;
    r[6] = (m[3] * m[7] - m[4] * m[6]) / d;
    r[7] = (m[1] * m[6] - m[0] * m[7]) / d;
    r[8] = (m[0] * m[4] - m[1] * m[3]) / d;
    return 0;
}

static int run(int argc, char **argv, int lux)
{
    const char *name = lux ? "lux" : "comp";
    void (*usage)(FILE *) = lux ? usage_lux : usage_comp;
    cli_state st;
    comp_args a = {.out.path = "-"};
    int ret = cli_start(&st, name, lux ? lux_opts : comp_opts, &a, usage, argc, argv);
    if (ret || st.done)
        goto out;
    const char *mtx = a.mtx, *tocomps = a.tocomps;
    int force_units = a.force_units;
    if (st.nops != 1 || (!lux && !mtx == !tocomps)) {
        ret = cli_usage_error(&st, usage, lux ? "expected one input"
                                              : "expected -m MATRIX or --to-comps, and one input");
        goto out;
    }
    const char *inp = st.ops[0];
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    lumx_source *in;
    if ((ret = cli_open_input(&st, inp, &in)) != 0)
        goto out;
    uint32_t nin = lumx_source_header(in)->ncomp, nout = 0;
    double m[4096];
    lumx_comps comps = LUMX_COMPS_UNKNOWN;
    lumx_units units = lumx_source_header(in)->units;
    lumx_comps cin = lumx_source_header(in)->comps;
    if (lux && (units == LUMX_UNITS_ILLUMINANCE || units == LUMX_UNITS_LUMINANCE)) {
        lumx_source_free(in);
        ret = cli_fail(&st, lumx_fail(LUMX_EARG, "%s: already photometric (units %s): lux "
                                                 "would multiply by 179 again",
                                      inp, lumx_units_name(units)));
        goto out;
    }
    if (lux) {
        if (nin == 3 && cin == LUMX_COMPS_XYZ) {
            /* Y is the luminous component already */
            m[0] = m[2] = 0;
            m[1] = LUMX_WHTEFFICACY;
        } else if (nin == 3) {
            m[0] = LUMX_WHTEFFICACY * LUMX_CIE_RF;
            m[1] = LUMX_WHTEFFICACY * LUMX_CIE_GF;
            m[2] = LUMX_WHTEFFICACY * LUMX_CIE_BF;
        } else if (nin == 1) {
            m[0] = LUMX_WHTEFFICACY;
        } else {
            lumx_source_free(in);
            ret = cli_usage_error(&st, NULL, "%s: lux needs 3 (RGB) or 1 components, not %u",
                                  inp, nin);
            goto out;
        }
        nout = 1;
        comps = LUMX_COMPS_Y;
        units = force_units == 1 ? LUMX_UNITS_LUMINANCE
                : force_units == 2 ? LUMX_UNITS_ILLUMINANCE
                : lumx_source_header(in)->units == LUMX_UNITS_RADIANCE ? LUMX_UNITS_LUMINANCE
                                                       : LUMX_UNITS_ILLUMINANCE;
    } else if (tocomps) {
        if (nin != 3) {
            lumx_source_free(in);
            ret = cli_usage_error(&st, NULL, "%s: --to-comps needs 3 components", inp);
            goto out;
        }
        /* from what the input says it holds (unlabelled: RGB, or XYZ for
         * --to-comps RGB, as before labels existed) */
        lumx_comps want = !strcmp(tocomps, "Y")     ? LUMX_COMPS_Y
                          : !strcmp(tocomps, "XYZ") ? LUMX_COMPS_XYZ
                          : !strcmp(tocomps, "RGB") ? LUMX_COMPS_RGB
                                                    : LUMX_COMPS_UNKNOWN;
        if (want != LUMX_COMPS_UNKNOWN &&
            (cin == want ||
             (cin != LUMX_COMPS_UNKNOWN && cin != LUMX_COMPS_RGB && cin != LUMX_COMPS_XYZ))) {
            lumx_source_free(in);
            ret = cli_fail(&st, lumx_fail(LUMX_EARG, "%s: components %s cannot become %s",
                                          inp, lumx_comps_name(cin), tocomps));
            goto out;
        }
        if (!strcmp(tocomps, "Y") && cin == LUMX_COMPS_XYZ) {
            m[0] = m[2] = 0;
            m[1] = 1;
            nout = 1;
            comps = LUMX_COMPS_Y;
        } else if (!strcmp(tocomps, "Y")) {
            memcpy(m, lumx_rgb2xyz + 3, 3 * sizeof *m);
            nout = 1;
            comps = LUMX_COMPS_Y;
        } else if (!strcmp(tocomps, "XYZ")) {
            memcpy(m, lumx_rgb2xyz, 9 * sizeof *m);
            nout = 3;
            comps = LUMX_COMPS_XYZ;
        } else if (!strcmp(tocomps, "RGB")) {
            if (invert3(lumx_rgb2xyz, m) < 0)
                abort();
            nout = 3;
            comps = LUMX_COMPS_RGB;
        } else {
            lumx_source_free(in);
            ret = cli_usage_error(&st, usage, "--to-comps: Y, XYZ or RGB, not \"%s\"", tocomps);
            goto out;
        }
    } else {
        size_t nv = 0;
        uint32_t rows = 1;
        const char *p = mtx;
        while (*p) {
            while (*p == ' ' || *p == ',' || *p == '\t')
                p++;
            if (*p == ';') {
                rows++;
                p++;
                continue;
            }
            if (!*p)
                break;
            char *e;
            double v = strtod(p, &e);
            if (e == p || !isfinite(v) || nv == sizeof m / sizeof *m) {
                lumx_source_free(in);
                ret = cli_usage_error(&st, usage, "-m: bad number at \"%.20s\"", p);
                goto out;
            }
            m[nv++] = v;
            p = e;
        }
        if (nv != (size_t)rows * nin) {
            lumx_source_free(in);
            ret = cli_usage_error(&st, usage, "-m: %zu values in %u rows for %u input components "
                                              "(each row needs %u)",
                                  nv, rows, nin, nin);
            goto out;
        }
        nout = rows;
    }
    lumx_source *r;
    int rc = lumx_comp_new(&r, in, m, nout, comps, units);
    ret = rc < 0 ? cli_fail(&st, rc) : cli_emit(&st, r, a.out.path, f);
out:
    cli_done(&st);
    return ret;
}

int cmd_lux(int argc, char **argv) { return run(argc, argv, 1); }
int cmd_comp(int argc, char **argv) { return run(argc, argv, 0); }
