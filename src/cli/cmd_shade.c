/* SPDX-License-Identifier: MIT */
/* lumx shade: the three-phase product with shades that change over time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_shade(FILE *f)
{
    fprintf(f,
            "Usage: lumx shade [options] SCHEDULE SKY BAND [BAND ...]\n\n"
            "The three-phase product for windows split into bands whose shades change\n"
            "with time (what Radiance's dctimestep cannot do in one pass):\n"
            "  I[:, t] = sum over bands b of  V_b . T_b[state(b, t)] . D_b . S[:, t]\n"
            "BAND is V,D,T0[,T1,...]: the band's view and daylight matrices and one T\n"
            "per shade state (matrix files or WINDOW6 BSDF XML).  SCHEDULE is a matrix\n"
            "of one row per band and one column per time step of SKY, 1 component,\n"
            "holding the state index (0, 1, ...) of the band at that step.  SKY is\n"
            "read once, in its own tile order (a pipe will do); each step costs one\n"
            "product, whatever the number of states, and night steps cost nothing.\n\n"
            "Options:\n"
            "  -o FILE     output [- = stdout]\n"
            "  --to FMT    lmx, ascii, float, double\n"
            "  --exact     float64 throughout\n"
            "  --force-chain  multiply even when the axis descriptors do not chain\n\n"
            CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1, OPT_EXACT, OPT_FORCE_CHAIN };

int cli_open_operand(cli_state *st, const char *name, const lumx_axis *frame, lumx_source **out);

int cmd_shade(int argc, char **argv)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"exact", no_argument, NULL, OPT_EXACT},
                                          {"force-chain", no_argument, NULL, OPT_FORCE_CHAIN},
                                          {"output", required_argument, NULL, 'o'},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "shade", argc, argv);
    const char *to = NULL, *outp = "-";
    lumx_matmul_opts mo = {0};
    int c, ret = EXIT_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case OPT_TO: to = optarg; break;
        case OPT_EXACT: mo.precision = LUMX_PREC_EXACT; break;
        case OPT_FORCE_CHAIN: mo.force = 1; break;
        case 'o': outp = optarg; break;
        case OPT_HELP: usage_shade(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_shade, "bad option"); goto out;
        }
    }
    size_t nb = (size_t)(argc - optind - 2);
    if (argc - optind < 3 || nb > 256) {
        ret = cli_usage_error(&st, usage_shade, "expected SCHEDULE SKY and 1 to 256 bands");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    lumx_source *sched_src = NULL, *sky = NULL;
    lumx_shade_band *bands = lumx_calloc(nb, sizeof *bands);
    uint8_t *sched = NULL;
    double *sv = NULL;
    if (!bands) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        goto out;
    }
    if ((ret = cli_open_input(&st, argv[optind + 1], &sky)) != 0)
        goto done;
    uint64_t N = lumx_source_header(sky)->ncols;
    if ((ret = cli_open_input(&st, argv[optind], &sched_src)) != 0)
        goto done;
    int rc = 0;
    if (lumx_source_header(sched_src)->nrows != nb || lumx_source_header(sched_src)->ncols != N || lumx_source_header(sched_src)->ncomp != 1)
        rc = lumx_fail(LUMX_EDIM, "%s: the schedule must be %zu x %llu x 1 (bands x time steps "
                                  "of %s), it is %llu x %llu x %u",
                       argv[optind], nb, (unsigned long long)N, argv[optind + 1],
                       (unsigned long long)lumx_source_header(sched_src)->nrows,
                       (unsigned long long)lumx_source_header(sched_src)->ncols, lumx_source_header(sched_src)->ncomp);
    if (rc == 0)
        rc = lumx_source_slurp(sched_src, LUMX_F64, &st.opts, (void **)&sv);
    if (rc == 0 && !(sched = lumx_malloc(nb * N + 1)))
        rc = LUMX_ENOMEM;
    for (uint64_t i = 0; rc == 0 && i < nb * N; i++) {
        if (!(sv[i] >= 0 && sv[i] < 256 && sv[i] == floor(sv[i])))
            rc = lumx_fail(LUMX_EFORMAT, "%s: band %llu, step %llu: %g is not a state index 0..255",
                           argv[optind], (unsigned long long)(i / N), (unsigned long long)(i % N),
                           sv[i]);
        else
            sched[i] = (uint8_t)sv[i];
    }
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto done;
    }
    for (size_t b = 0; b < nb && ret == 0; b++) {
        char *spec = lumx_strdup(argv[optind + 2 + (int)b]);
        char *names[260];
        size_t n = 0;
        for (char *tok = strtok(spec, ","); tok && n < 260; tok = strtok(NULL, ","))
            names[n++] = tok;
        if (n < 3) {
            ret = cli_usage_error(&st, usage_shade,
                                  "band %zu (bands count from 0): expected V,D,T0[,T1...], "
                                  "got \"%s\"",
                                  b, argv[optind + 2 + (int)b]);
            free(spec);
            break;
        }
        bands[b].t = lumx_calloc(n - 2, sizeof *bands[b].t);
        ret = bands[b].t ? 0 : cli_fail(&st, LUMX_ENOMEM);
        if (ret == 0)
            ret = cli_open_operand(&st, names[0], NULL, &bands[b].v);
        if (ret == 0)
            ret = cli_open_operand(&st, names[1], NULL, &bands[b].d);
        for (size_t k = 2; ret == 0 && k < n; k++) {
            ret = cli_open_operand(&st, names[k], &lumx_source_header(bands[b].v)->cols, &bands[b].t[k - 2]);
            if (ret == 0)
                bands[b].nstates++;
        }
        free(spec);
    }
    if (ret)
        goto done;
    /* as timestep: a sensor V gives irradiance, an image V radiance */
    int sensor_rows = lumx_source_header(bands[0].v)->rows.kind == LUMX_AXIS_SENSOR;
    int pixel_rows = lumx_source_header(bands[0].v)->rows.kind == LUMX_AXIS_PIXEL;
    int sky_radiance = lumx_source_header(sky)->units == LUMX_UNITS_RADIANCE;
    lumx_source *r = NULL;
    rc = lumx_shade_new(&r, bands, nb, sched, sky, &mo, &st.opts);
    if (rc == 0 && sky_radiance && (sensor_rows || pixel_rows))
        rc = lumx_source_set_units(r, sensor_rows ? LUMX_UNITS_IRRADIANCE : LUMX_UNITS_RADIANCE);
    sky = NULL;
    for (size_t b = 0; b < nb; b++) {
        free(bands[b].t);
        bands[b].t = NULL;
        bands[b].v = bands[b].d = NULL;
        bands[b].nstates = 0;
    }
    if (rc < 0) {
        lumx_source_free(r);
        ret = cli_fail(&st, rc);
        goto done;
    }
    ret = cli_emit(&st, r, outp, f);
done:
    for (size_t b = 0; b < nb; b++) {
        lumx_source_free(bands[b].v);
        lumx_source_free(bands[b].d);
        for (size_t k = 0; k < bands[b].nstates; k++)
            lumx_source_free(bands[b].t[k]);
        free(bands[b].t);
    }
    free(bands);
    free(sched);
    free(sv);
    lumx_source_free(sched_src);
    lumx_source_free(sky);
out:
    cli_done(&st);
    return ret;
}
