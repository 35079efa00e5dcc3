/* SPDX-License-Identifier: MIT */
/* lumx convert: LMX <-> Radiance ascii/float/double, streaming. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct convert_args {
    const char *to;
    cli_keys keys;
} convert_args;

#define KEY(name, arg, help, meta)                                                            \
    {name, 0, CLI_CALL, CLI_AT(convert_args, keys), arg, help, .parse = cli_keys_opt,          \
     .ival = meta}

static const cli_opt convert_opts[] = {
    CLI_COL(21),
    {"to", 0, CLI_STR, CLI_AT(convert_args, to), "FMT", "lmx, ascii, float, double, npy or csv"},
    KEY("rows", "AXIS", "set the row axis, e.g. \"klems basis=full normal=0,1,0 up=0,0,1\"", 0),
    KEY("cols", "AXIS", "set the column axis, e.g. \"sky mf=4 ground=first\"", 0),
    KEY("units", "U", "radiance, irradiance, illuminance, luminance, coefficient", 0),
    KEY("components", "C", "rgb, y, xyz, spectral", 0),
    KEY("meta", "KEY=VALUE", "add free metadata (repeatable)", 1),
    {0}};

void usage_convert(FILE *f)
{
    fputs("Usage: lumx convert [options] IN OUT\n\n"
          "Convert a matrix between LMX and Radiance formats, streaming in bounded\n"
          "memory.  IN is a file, \"-\" (stdin) or \"!command\"; its format is detected\n"
          "from its content.  OUT's format comes from --to, else from its extension\n"
          "(.lmx = LMX, .txt/.dat/.vec = Radiance ascii, .npy = NumPy, .csv = CSV,\n"
          "anything else = Radiance float); for OUT \"-\" the default is LMX, or Radiance\n"
          "float when IN is LMX.\n\n"
          "Options:\n",
          f);
    cli_help(f, convert_opts);
}

int cmd_convert(int argc, char **argv)
{
    cli_state st;
    convert_args a = {0};
    int ret = cli_start(&st, "convert", convert_opts, &a, usage_convert, argc, argv);
    if (ret || st.done)
        goto out;
    const char *to = a.to;
    if (st.nops != 2) {
        ret = cli_usage_error(&st, usage_convert, "expected IN and OUT");
        goto out;
    }
    const char *in = st.ops[0], *outp = st.ops[1];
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
    f = cli_tty_format(&st, outp, f);
    int rc = 0;
    /* tile grid and element type requests the reader did not honour */
    if (st.opts.dtype && lumx_source_header(src)->dtype != st.opts.dtype)
        rc = lumx_cast_new(&src, src, st.opts.dtype);
    const lumx_header *sh = lumx_source_header(src);
    if (rc == 0 && f == LUMX_FMT_LMX && st.opts.tile_rows &&
        (sh->tile_rows != st.opts.tile_rows ||
         sh->tile_cols != CLI_MIN(st.opts.tile_cols, sh->ncols)))
        rc = lumx_retile_new(&src, src, st.opts.tile_rows, st.opts.tile_cols, &st.opts);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    lumx_header oh;
    if ((ret = cli_output_header(&st, lumx_source_header(src), &oh)) != 0) {
        lumx_source_free(src);
        goto out;
    }
    rc = cli_keys_apply(&a.keys, &oh);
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
    rc = lumx_source_set_axes(src, &oh.rows, &oh.cols);
    lumx_stream *os = NULL;
    if (rc == 0 && (ret = cli_open_output(&st, outp, lumx_format_is_binary(f), &os)) != 0) {
        lumx_header_free(&oh);
        lumx_source_free(src);
        goto out;
    }
    if (rc == 0)
        rc = cli_write_watched(&st, src, os, &oh, f);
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
