/* SPDX-License-Identifier: MIT */
/* lumx view: Radiance views — show a view, make its rays (what vwrays does). */
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_view(FILE *f)
{
    fprintf(f,
            "Usage: lumx view rays [VIEW options] [-x W] [-y H] [-pa A] [-d] [-ff|-fd|-fa] OUT\n"
            "       lumx view show [VIEW options] [-x W] [-y H] [-pa A]\n\n"
            "Radiance views.  VIEW options are Radiance's: -vt{v|l|a|h|s|c} -vp x y z\n"
            "-vd x y z -vu x y z -vh a -vv a -vs s -vl l -vo d -va d, and -vf FILE (a view\n"
            "file or a picture with a VIEW= line); later options override earlier ones.\n"
            "A plain argument ending in .vf, .hdr or .pic is read as with -vf.\n\n"
            "rays: one ray per pixel in Radiance's order (top scanline first, left to\n"
            "right), the X or Y size reduced to fit the pixel aspect -pa [1] (0 = keep\n"
            "both), exactly as vwrays.  OUT is a matrix: rows = W*H pixels (a pixel axis\n"
            "carrying the view), 2 columns (origin, direction) of 3 components; LMX for\n"
            ".lmx or \"-\", else a Radiance float matrix (--to lmx|float|double|ascii).\n"
            "-ff, -fd, -fa write vwrays' headerless float, double or ascii records instead\n"
            "(what rtrace/rcontrib -ff read).  Pixels without a ray (outside a fisheye)\n"
            "are all zeros; with -va the direction has the length of the ray.\n"
            "-d prints only the picture size (\"-x W -y H\"), as vwrays -d.\n\n"
            "show: print the view with every option, its aspect and the picture size.\n\n"
            "Options:\n"
            "  -x W, -y H         picture size [512 x 512]\n"
            "  -pa A              pixel aspect (height/width) [1]\n"
            "  --to FMT           lmx, float, double or ascii\n\n" CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1 };

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

int cmd_view(int argc, char **argv)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "view", argc, argv);
    int ret = EXIT_OK, c;
    char **rest = NULL;
    if (argc < 2 || (strcmp(argv[1], "rays") && strcmp(argv[1], "show"))) {
        if (argc >= 2 && !strcmp(argv[1], "--help")) {
            usage_view(stdout);
            goto out;
        }
        ret = cli_usage_error(&st, usage_view, "expected a subcommand: rays or show");
        goto out;
    }
    int rays = !strcmp(argv[1], "rays");
    /* View options, -pa and -f? do not fit getopt: take them out first, in
     * order, and hand the rest to getopt. */
    lumx_view v;
    lumx_view_init(&v);
    double pa = 1;
    char rawfmt = 0;
    rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) {
        ret = cli_fail(&st, LUMX_ENOMEM);
        goto out;
    }
    int nrest = 0;
    rest[nrest++] = argv[1];
    for (int i = 2; i < argc; i++) {
        int n = lumx_view_parse_argv(&v, argc - i, argv + i);
        if (n < 0) {
            /* a bad option is a usage error; an unreadable -vf file a data error */
            ret = n == LUMX_EARG ? cli_usage_error(&st, NULL, "%s", lumx_errmsg())
                                 : cli_fail(&st, n);
            goto out;
        }
        if (n > 0) {
            i += n - 1;
            continue;
        }
        /* a view file or picture named plainly applies in its place */
        if (ends_with(argv[i], ".vf") ||
            ((ends_with(argv[i], ".hdr") || ends_with(argv[i], ".pic")) &&
             (!rays || i + 1 < argc))) {
            int rc = lumx_view_load(&v, argv[i], NULL, NULL, NULL);
            if (rc < 0) {
                ret = cli_fail(&st, rc);
                goto out;
            }
            continue;
        }
        if (!strcmp(argv[i], "-pa")) {
            if (i + 1 >= argc || lumx_parse_double(argv[i + 1], &pa) < 0 || pa < 0) {
                ret = cli_usage_error(&st, usage_view, "-pa: expected a pixel aspect >= 0");
                goto out;
            }
            i++;
            continue;
        }
        if (!strcmp(argv[i], "-ff") || !strcmp(argv[i], "-fd") || !strcmp(argv[i], "-fa")) {
            rawfmt = argv[i][2];
            continue;
        }
        rest[nrest++] = argv[i];
    }
    const char *to = NULL;
    uint64_t xr = 512, yr = 512;
    int dims = 0;
    optind = 1;
    while ((c = getopt_long(nrest, rest, "x:y:dfq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case 'x':
        case 'y':
            if (lumx_parse_u64(optarg, c == 'x' ? &xr : &yr) < 0 || (c == 'x' ? xr : yr) < 1 ||
                (c == 'x' ? xr : yr) > LUMX_IMAGE_MAX_DIM) {
                ret = cli_usage_error(&st, usage_view, "-%c: expected 1..%u", c,
                                      LUMX_IMAGE_MAX_DIM);
                goto out;
            }
            break;
        case 'd': dims = 1; break;
        case OPT_TO: to = optarg; break;
        case OPT_HELP: usage_view(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_view, "bad option"); goto out;
        }
    }
    const char *outp = NULL;
    for (int i = optind; i < nrest; i++) {
        if (rays && !outp && i == nrest - 1) {
            outp = rest[i];
        } else {
            ret = cli_usage_error(&st, usage_view, "unexpected argument \"%s\"", rest[i]);
            goto out;
        }
    }
    int rc = lumx_view_setup(&v);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    uint32_t w = (uint32_t)xr, h = (uint32_t)yr;
    if ((rc = lumx_view_resolution(&v, &pa, &w, &h)) < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    if (!rays || dims) {
        if (dims) {
            printf("-x %u -y %u%s\n", w, h, v.vaft > 1e-6 ? " -ld+" : "");
        } else {
            char buf[512];
            lumx_view_format(&v, buf, sizeof buf);
            printf("VIEW= %s\naspect: %.6g (height/width)\npicture: -x %u -y %u (pixel aspect "
                   "%.6g)\n",
                   buf, lumx_view_aspect(&v), w, h, pa);
        }
        goto out;
    }
    if (!outp) {
        ret = cli_usage_error(&st, usage_view, "expected OUT");
        goto out;
    }
    lumx_stream *os = NULL;
    if (rawfmt) {
        if ((ret = cli_open_output(&st, outp, rawfmt != 'a', &os)) != 0)
            goto out;
        rc = 0;
        char line[256];
        for (uint64_t p = 0; p < (uint64_t)w * h && rc == 0; p++) {
            double o[3], d[3];
            lumx_view_pixel_ray(&v, w, h, p, o, d);
            if (rawfmt == 'a') {
                int n = snprintf(line, sizeof line, "%.5e %.5e %.5e %.5e %.5e %.5e\n", o[0], o[1],
                                 o[2], d[0], d[1], d[2]);
                rc = lumx_stream_write(os, line, (size_t)n);
            } else if (rawfmt == 'd') {
                double r6[6] = {o[0], o[1], o[2], d[0], d[1], d[2]};
                rc = lumx_stream_write(os, r6, sizeof r6);
            } else {
                float r6[6] = {(float)o[0], (float)o[1], (float)o[2],
                               (float)d[0], (float)d[1], (float)d[2]};
                rc = lumx_stream_write(os, r6, sizeof r6);
            }
        }
        ret = cli_finish_output(&st, os, rc);
        goto out;
    }
    lumx_format f = LUMX_FMT_AUTO;
    if (to && lumx_format_parse(to, &f) < 0) {
        ret = cli_usage_error(&st, usage_view, "%s", lumx_errmsg());
        goto out;
    }
    if (f == LUMX_FMT_AUTO) {
        f = lumx_format_from_name(outp);
        if (f == LUMX_FMT_AUTO)
            f = LUMX_FMT_LMX;
    }
    lumx_source *src;
    if ((rc = lumx_rays_source_new(&src, &v, w, h, st.opts.dtype ? st.opts.dtype : LUMX_F32)) < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    if (f == LUMX_FMT_LMX && st.opts.tile_rows &&
        (rc = lumx_retile_new(&src, src, st.opts.tile_rows, st.opts.tile_cols, &st.opts)) < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    lumx_header oh;
    if ((ret = cli_output_header(&st, lumx_source_header(src), &oh)) == 0) {
        if ((ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(&st, os, lumx_write(src, os, &oh, f, &st.opts));
        lumx_header_free(&oh);
    }
    lumx_source_free(src);
out:
    free(rest);
    cli_done(&st);
    return ret;
}
