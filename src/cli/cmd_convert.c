/* SPDX-License-Identifier: MIT */
/* lumx convert: LMX <-> Radiance ascii/float/double, streaming. */
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_convert(FILE *f)
{
    fprintf(f,
            "Usage: lumx convert [options] IN OUT\n\n"
            "Convert a matrix between LMX and Radiance formats, streaming in bounded\n"
            "memory.  IN is a file, \"-\" (stdin) or \"!command\"; its format is detected\n"
            "from its content.  OUT's format comes from --to, else from its extension\n"
            "(.lmx = LMX, .txt/.dat/.vec = Radiance ascii, .npy = NumPy, .csv = CSV,\n"
            "anything else = Radiance float); for OUT \"-\" the default is LMX, or Radiance\n"
            "float when IN is LMX.\n\n"
            "Options:\n"
            "  --to FMT           lmx, ascii, float, double, npy or csv\n"
            "  --rows AXIS        set the row axis, e.g. \"klems basis=full normal=0,1,0 up=0,0,1\"\n"
            "  --cols AXIS        set the column axis, e.g. \"sky mf=4 ground=first\"\n"
            "  --units U          radiance, irradiance, illuminance, luminance, coefficient\n"
            "  --components C     rgb, y, xyz, spectral\n"
            "  --meta KEY=VALUE   add free metadata (repeatable)\n\n" CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1, OPT_ROWS, OPT_COLS, OPT_UNITS, OPT_COMPS, OPT_META };

int cmd_convert(int argc, char **argv)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"rows", required_argument, NULL, OPT_ROWS},
                                          {"cols", required_argument, NULL, OPT_COLS},
                                          {"units", required_argument, NULL, OPT_UNITS},
                                          {"components", required_argument, NULL, OPT_COMPS},
                                          {"meta", required_argument, NULL, OPT_META},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "convert", argc, argv);
    const char *to = NULL;
    const char *sets[64][2];
    int nsets = 0, c, ret = EXIT_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case OPT_TO: to = optarg; break;
        case OPT_ROWS:
        case OPT_COLS:
        case OPT_UNITS:
        case OPT_COMPS:
        case OPT_META:
            if (nsets == 64) {
                ret = cli_usage_error(&st, NULL, "too many header options");
                goto out;
            }
            sets[nsets][0] = c == OPT_ROWS    ? "rows"
                             : c == OPT_COLS  ? "cols"
                             : c == OPT_UNITS ? "units"
                             : c == OPT_COMPS ? "components"
                                              : NULL;
            sets[nsets][1] = optarg;
            nsets++;
            break;
        case OPT_HELP: usage_convert(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_convert, "bad option"); goto out;
        }
    }
    if (argc - optind != 2) {
        ret = cli_usage_error(&st, usage_convert, "expected IN and OUT");
        goto out;
    }
    const char *in = argv[optind], *outp = argv[optind + 1];
    lumx_format f = LUMX_FMT_AUTO;
    if (to && lumx_format_parse(to, &f) < 0) {
        ret = cli_usage_error(&st, usage_convert, "%s", lumx_errmsg());
        goto out;
    }
    lumx_source *src;
    if ((ret = cli_open_input(&st, in, &src)) != 0)
        goto out;
    if (f == LUMX_FMT_AUTO) {
        f = lumx_format_from_name(outp);
        if (f == LUMX_FMT_AUTO)
            f = lumx_source_format(src) == LUMX_FMT_LMX ? LUMX_FMT_RAD_FLOAT : LUMX_FMT_LMX;
    }
    int rc = 0;
    /* tile grid and element type requests the reader did not honour */
    if (st.opts.dtype && src->hdr.dtype != st.opts.dtype)
        rc = lumx_cast_new(&src, src, st.opts.dtype);
    if (rc == 0 && f == LUMX_FMT_LMX && st.opts.tile_rows &&
        (src->hdr.tile_rows != st.opts.tile_rows ||
         src->hdr.tile_cols != LUMX_MIN(st.opts.tile_cols, src->hdr.ncols)))
        rc = lumx_retile_new(&src, src, st.opts.tile_rows, st.opts.tile_cols, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    lumx_header oh;
    if ((ret = cli_output_header(&st, &src->hdr, &oh)) != 0) {
        lumx_source_free(src);
        goto out;
    }
    for (int i = 0; i < nsets && rc == 0; i++) {
        if (sets[i][0]) {
            rc = cli_set_header_key(&oh, sets[i][0], sets[i][1]);
        } else {
            const char *eq = strchr(sets[i][1], '=');
            if (!eq || eq == sets[i][1]) {
                rc = lumx_fail(LUMX_EARG, "--meta wants KEY=VALUE, got \"%s\"", sets[i][1]);
            } else {
                char key[128];
                snprintf(key, sizeof key, "meta.%.*s", (int)(eq - sets[i][1]), sets[i][1]);
                rc = lumx_meta_add(&oh.meta, key, eq + 1);
            }
        }
    }
    if (rc == 0)
        rc = lumx_header_check(&oh);
    if (rc < 0) {
        ret = rc == LUMX_ENOMEM ? cli_fail(&st, rc)
                                : cli_usage_error(&st, NULL, "%s", lumx_errmsg());
        lumx_header_free(&oh);
        lumx_source_free(src);
        goto out;
    }
    /* the source carries the axes the writer checks against */
    lumx_axis_free(&src->hdr.rows);
    lumx_axis_free(&src->hdr.cols);
    if (lumx_axis_copy(&src->hdr.rows, &oh.rows) < 0 || lumx_axis_copy(&src->hdr.cols, &oh.cols) < 0)
        rc = LUMX_ENOMEM;
    lumx_stream *os = NULL;
    if (rc == 0 && (ret = cli_open_output(&st, outp, lumx_format_is_binary(f), &os)) != 0) {
        lumx_header_free(&oh);
        lumx_source_free(src);
        goto out;
    }
    if (rc == 0)
        rc = lumx_write(src, os, &oh, f, &st.opts);
    if (rc < 0 && !os) {
        ret = cli_fail(&st, rc);
    } else {
        ret = cli_finish_output(&st, os, rc);
    }
    lumx_header_free(&oh);
    lumx_source_free(src);
out:
    cli_done(&st);
    return ret;
}
