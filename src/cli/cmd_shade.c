/* SPDX-License-Identifier: MIT */
/* lumx shade: the three-phase product with shades that change over time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct shade_args {
    cli_out out;
    lumx_matmul_opts mo;
} shade_args;

static const cli_opt shade_opts[] = {
    CLI_COL(14),
    CLI_USE(shade_args, out, cli_out_opts),
    {"exact", 0, CLI_SET, CLI_AT(shade_args, mo.precision), NULL, "float64 throughout",
     .ival = LUMX_PREC_EXACT},
    {"force-chain", 0, CLI_FLAG, CLI_AT(shade_args, mo.force), NULL,
     "multiply even when the axis descriptors do not chain"},
    {0}};

void usage_shade(FILE *f)
{
    fputs("Usage: lumx shade [options] SCHEDULE SKY BAND [BAND ...]\n\n"
          "The three-phase product for windows split into bands whose shades change\n"
          "with time (what Radiance's dctimestep cannot do in one pass):\n"
          "  I[:, t] = sum over bands b of  V_b . T_b[state(b, t)] . D_b . S[:, t]\n"
          "BAND is V,D,T0[,T1,...]: the band's view and daylight matrices and one T\n"
          "per shade state (matrix files or WINDOW6 BSDF XML).  SCHEDULE is a matrix\n"
          "of one row per band and one column per time step of SKY, 1 component,\n"
          "holding the state index (0, 1, ...) of the band at that step.  SKY is\n"
          "read once, in its own tile order (a pipe will do); each step costs one\n"
          "product, whatever the number of states, and night steps cost nothing.\n\n"
          "Options:\n",
          f);
    cli_help(f, shade_opts);
}

/* One matrix of a band, or a BSDF XML file as its T in `frame`. */
static int open_operand(cli_state *st, const char *name, const lumx_axis *frame,
                        lumx_source **out)
{
    lumx_opts io = cli_input_opts(st);
    int rc = lumx_open_operand(out, name, frame, LUMX_BSDF_VISIBLE, LUMX_STREAM_ALLOW_CMD, &io);
    return rc < 0 ? cli_fail(st, rc) : 0;
}

int cmd_shade(int argc, char **argv)
{
    cli_state st;
    shade_args a = {.out.path = "-"};
    int ret = cli_start(&st, "shade", shade_opts, &a, usage_shade, argc, argv);
    if (ret || st.done)
        goto out;
    char **ops = st.ops;
    size_t nb = (size_t)(st.nops - 2);
    if (st.nops < 3 || nb > 256) {
        ret = cli_usage_error(&st, usage_shade, "expected SCHEDULE SKY and 1 to 256 bands");
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, a.out.path, a.out.to, &f)) != 0)
        goto out;
    lumx_source *sched_src = NULL, *sky = NULL;
    lumx_shade_band *bands = cli_calloc(nb, sizeof *bands);
    uint8_t *sched = NULL;
    double *sv = NULL;
    if (!bands) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        goto out;
    }
    if ((ret = cli_open_input(&st, ops[1], &sky)) != 0)
        goto done;
    uint64_t N = lumx_source_header(sky)->ncols;
    if ((ret = cli_open_input(&st, ops[0], &sched_src)) != 0)
        goto done;
    int rc = 0;
    const lumx_header *sh = lumx_source_header(sched_src);
    if (sh->nrows != nb || sh->ncols != N || sh->ncomp != 1)
        rc = lumx_fail(LUMX_EDIM, "%s: the schedule must be %zu x %llu x 1 (bands x time steps "
                                  "of %s), it is %llu x %llu x %u",
                       ops[0], nb, (unsigned long long)N, ops[1],
                       (unsigned long long)sh->nrows, (unsigned long long)sh->ncols, sh->ncomp);
    if (rc == 0)
        rc = lumx_source_slurp(sched_src, LUMX_F64, &st.opts, (void **)&sv);
    if (rc == 0 && !(sched = cli_calloc(nb * N + 1, 1)))
        rc = LUMX_ENOMEM;
    for (uint64_t i = 0; rc == 0 && i < nb * N; i++) {
        if (!(sv[i] >= 0 && sv[i] < 256 && sv[i] == floor(sv[i])))
            rc = lumx_fail(LUMX_EFORMAT, "%s: band %llu, step %llu: %g is not a state index 0..255",
                           ops[0], (unsigned long long)(i / N), (unsigned long long)(i % N),
                           sv[i]);
        else
            sched[i] = (uint8_t)sv[i];
    }
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto done;
    }
    for (size_t b = 0; b < nb && ret == 0; b++) {
        char *spec = cli_strdup(ops[2 + b]);
        if (!spec) {
            ret = cli_fail(&st, LUMX_ENOMEM);
            break;
        }
        char *names[260];
        size_t n = 0;
        for (char *tok = strtok(spec, ","); tok && n < 260; tok = strtok(NULL, ","))
            names[n++] = tok;
        if (n < 3) {
            ret = cli_usage_error(&st, usage_shade,
                                  "band %zu (bands count from 0): expected V,D,T0[,T1...], "
                                  "got \"%s\"",
                                  b, ops[2 + b]);
            free(spec);
            break;
        }
        bands[b].t = cli_calloc(n - 2, sizeof *bands[b].t);
        ret = bands[b].t ? 0 : cli_fail(&st, LUMX_ENOMEM);
        if (ret == 0)
            ret = open_operand(&st, names[0], NULL, &bands[b].v);
        if (ret == 0)
            ret = open_operand(&st, names[1], NULL, &bands[b].d);
        for (size_t k = 2; ret == 0 && k < n; k++) {
            ret = open_operand(&st, names[k], &lumx_source_header(bands[b].v)->cols,
                               &bands[b].t[k - 2]);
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
    rc = lumx_shade_new(&r, bands, nb, sched, sky, &a.mo, &st.opts);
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
    ret = cli_emit(&st, r, a.out.path, f);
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
