/* SPDX-License-Identifier: MIT */
/* lumx bsdf: Klems T (and R) matrices from WINDOW6 XML, and plain glazing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"
#include "lumx/lumx_bsdf.h"

void usage_bsdf(FILE *f)
{
    fprintf(f,
            "Usage: lumx bsdf [options] FILE.xml OUT\n"
            "       lumx bsdf --glazing TVIS [--index N] [--xml PANE.xml] [options] OUT\n"
            "       lumx bsdf --list FILE.xml\n\n"
            "The T matrix of the three-phase method from a WINDOW6/LBNL BSDF XML file\n"
            "with Klems bases, as Radiance's rmtxop/dctimestep build it: \"Transmission\n"
            "Front\" x the incident projected solid angle, or \"Transmission Back\" by\n"
            "reciprocity.  Rows = outgoing, columns = incident Klems bins of light\n"
            "entering the room through the window given by --normal/--up.  RGB,\n"
            "coefficients.  With --glazing: the T of a plain specular pane.\n\n"
            "Options:\n"
            "  --solar              the Solar band [Visible]\n"
            "  --reflection SIDE    a reflection matrix instead: room (the room side,\n"
            "                       rmtxop -rf) or outside (rmtxop -rb)\n"
            "  --normal X,Y,Z       window normal pointing into the room [0,1,0]\n"
            "  --up X,Y,Z           up vector [0,0,1] (the default is Radiance's kbinS)\n"
            "  --layer N            the N-th <Layer> of the file [the first with data]\n"
            "  --list               describe the layers, blocks and bases, write nothing\n"
            "  --glazing TVIS       a single uncoated pane with this normal transmittance\n"
            "  --index N            its refractive index [1.52]\n"
            "  --basis B            its Klems basis: full, half, quarter [full]\n"
            "  --xml FILE           also write the pane as WINDOW6 XML\n"
            "  --to FMT             lmx, ascii, float, double [from OUT's extension;\n"
            "                       - = lmx]\n\n" CLI_GLOBAL_HELP);
}

enum { OPT_SOLAR = 1, OPT_REFL, OPT_NORMAL, OPT_UP, OPT_LAYER, OPT_LIST, OPT_GLAZING, OPT_INDEX,
       OPT_BASIS, OPT_XML, OPT_TO };

static int parse_vec(const char *s, double v[3])
{
    char *e;
    const char *p = s;
    for (int k = 0; k < 3; k++) {
        v[k] = strtod(p, &e);
        if (e == p || !isfinite(v[k]))
            return -1;
        p = e;
        while (*p == ' ' || (*p == ',' && k < 2))
            p++;
    }
    return *p ? -1 : 0;
}

static void list(const lumx_bsdf *b)
{
    static const char *const dirs[4] = {"Transmission Front", "Transmission Back",
                                        "Reflection Front", "Reflection Back"};
    printf("file:      %s\nlayer:     %d of %d%s%s\n", b->name, b->layer, b->nlayers,
           b->material[0] ? ", " : "", b->material);
    for (int band = 0; band < 2; band++)
        for (int k = 0; k < 4; k++) {
            const lumx_bsdf_data *d = &b->d[band][k];
            if (!d->present)
                continue;
            double mx = 0, hemi = 0;
            for (int o = 0; o < d->out.n; o++)
                for (int i = 0; i < d->in.n; i++)
                    mx = fmax(mx, d->v[(size_t)o * d->in.n + i]);
            /* hemispherical value at normal incidence: sum_o BSDF(o, 0) Lambda(o) */
            for (int o = 0; o < d->out.n; o++)
                hemi += d->v[(size_t)o * d->in.n] * lumx_klems_lambda(&d->out, o);
            printf("%-8s %-18s %d x %d (out %s, in %s), line %llu, max %g, normal-incidence "
                   "total %.4f%s\n",
                   band ? "Solar" : "Visible", dirs[k], d->out.n, d->in.n, d->out.name, d->in.name,
                   (unsigned long long)d->line, mx, hemi, d->nneg ? ", negatives made 0" : "");
        }
}

int cmd_bsdf(int argc, char **argv)
{
    static const struct option lopts[] = {{"solar", no_argument, NULL, OPT_SOLAR},
                                          {"reflection", required_argument, NULL, OPT_REFL},
                                          {"normal", required_argument, NULL, OPT_NORMAL},
                                          {"up", required_argument, NULL, OPT_UP},
                                          {"layer", required_argument, NULL, OPT_LAYER},
                                          {"list", no_argument, NULL, OPT_LIST},
                                          {"glazing", required_argument, NULL, OPT_GLAZING},
                                          {"index", required_argument, NULL, OPT_INDEX},
                                          {"basis", required_argument, NULL, OPT_BASIS},
                                          {"xml", required_argument, NULL, OPT_XML},
                                          {"to", required_argument, NULL, OPT_TO},
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "bsdf", argc, argv);
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    const char *to = NULL, *xml = NULL;
    int c, ret = EXIT_OK, layer = 0, dolist = 0, glazing = 0, up_given = 0;
    double tvis = 0, index = 1.52;
    lumx_klems basis = LUMX_KLEMS_FULL;
    optind = 1;
    while ((c = getopt_long(argc, argv, "fq", lopts, NULL)) != -1) {
        int gl = cli_global_opt(&st, c, optarg);
        if (gl < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (gl)
            continue;
        switch (c) {
        case OPT_SOLAR: mo.band = LUMX_BSDF_SOLAR; break;
        case OPT_REFL:
            if (!strcmp(optarg, "room"))
                mo.kind = LUMX_BSDF_R_ROOM;
            else if (!strcmp(optarg, "outside"))
                mo.kind = LUMX_BSDF_R_OUT;
            else {
                ret = cli_usage_error(&st, usage_bsdf, "--reflection: expected room or outside");
                goto out;
            }
            break;
        case OPT_NORMAL:
        case OPT_UP:
            if (parse_vec(optarg, c == OPT_NORMAL ? mo.normal : mo.up) < 0) {
                ret = cli_usage_error(&st, usage_bsdf, "--normal/--up: expected X,Y,Z");
                goto out;
            }
            up_given |= c == OPT_UP;
            break;
        case OPT_LAYER:
            if (lumx_parse_int(optarg, &layer) < 0 || layer < 1) {
                ret = cli_usage_error(&st, usage_bsdf, "--layer: expected a number >= 1");
                goto out;
            }
            break;
        case OPT_LIST: dolist = 1; break;
        case OPT_GLAZING:
            if (lumx_parse_double(optarg, &tvis) < 0 || !(tvis > 0) || tvis >= 1) {
                ret = cli_usage_error(&st, usage_bsdf, "--glazing: expected a transmittance "
                                                       "between 0 and 1");
                goto out;
            }
            glazing = 1;
            break;
        case OPT_INDEX:
            if (lumx_parse_double(optarg, &index) < 0 || !(index >= 1) || index > 4) {
                ret = cli_usage_error(&st, usage_bsdf, "--index: expected a refractive index "
                                                       "1..4");
                goto out;
            }
            break;
        case OPT_BASIS:
            if (!strcmp(optarg, "full"))
                basis = LUMX_KLEMS_FULL;
            else if (!strcmp(optarg, "half"))
                basis = LUMX_KLEMS_HALF;
            else if (!strcmp(optarg, "quarter"))
                basis = LUMX_KLEMS_QUARTER;
            else {
                ret = cli_usage_error(&st, usage_bsdf, "--basis: expected full, half or quarter");
                goto out;
            }
            break;
        case OPT_XML: xml = optarg; break;
        case OPT_TO: to = optarg; break;
        case OPT_HELP: usage_bsdf(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_bsdf, "bad option"); goto out;
        }
    }
    int nargs = argc - optind;
    if (dolist ? nargs != 1 || glazing : glazing ? nargs != 1 : nargs != 2) {
        ret = cli_usage_error(&st, usage_bsdf, dolist    ? "--list takes FILE.xml"
                                               : glazing ? "with --glazing, expected OUT only"
                                                         : "expected FILE.xml and OUT");
        goto out;
    }
    if (!glazing && (xml || index != 1.52)) {
        ret = cli_usage_error(&st, usage_bsdf, "--xml and --index go with --glazing");
        goto out;
    }
    if (!up_given) /* rfluxmtx's rule for a window whose normal is (nearly) vertical */
        lumx_frame_default_up(mo.normal, mo.up);
    lumx_frame fr;
    if (lumx_frame_make(&fr, mo.normal, mo.up) < 0) {
        ret = cli_usage_error(&st, usage_bsdf, "%s", lumx_errmsg());
        goto out;
    }
    lumx_bsdf *b = NULL;
    int rc;
    if (glazing) {
        lumx_glazing g;
        if ((rc = lumx_glazing_init(&g, tvis, index)) < 0) {
            ret = cli_usage_error(&st, usage_bsdf, "%s", lumx_errmsg());
            goto out;
        }
        rc = lumx_glazing_bsdf(&b, &g, basis);
    } else {
        rc = lumx_bsdf_read(&b, argv[optind], layer, &st.opts);
    }
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    if (dolist) {
        list(b);
        lumx_bsdf_free(b);
        goto out;
    }
    if (xml) {
        lumx_stream *xs;
        if ((ret = cli_open_output(&st, xml, 0, &xs)) != 0 ||
            (ret = cli_finish_output(&st, xs, lumx_bsdf_write_xml(b, xs))) != 0) {
            lumx_bsdf_free(b);
            goto out;
        }
    }
    const char *outp = argv[argc - 1];
    lumx_format f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, &f) < 0) {
        ret = cli_usage_error(&st, usage_bsdf, "%s", lumx_errmsg());
        lumx_bsdf_free(b);
        goto out;
    }
    if (f == LUMX_FMT_AUTO)
        f = LUMX_FMT_LMX;
    lumx_source *src;
    lumx_bsdf_minfo mi;
    rc = lumx_bsdf_matrix_new(&src, b, &mo, &mi);
    uint64_t nneg = 0;
    for (int band = 0; band < 2; band++)
        for (int k = 0; k < 4; k++)
            nneg += b->d[band][k].nneg;
    lumx_bsdf_free(b);
    if (rc < 0) {
        ret = cli_fail(&st, rc);
        goto out;
    }
    if (!st.quiet && nneg)
        cli_error(&st, "%s: warning: %llu negative BSDF values made 0", argv[optind],
                  (unsigned long long)nneg);
    if (!st.quiet && mi.nneg)
        cli_error(&st, "%s: warning: %llu values fell below the extracted diffuse part and were "
                  "set to it (as Radiance does)",
                  argv[optind], (unsigned long long)mi.nneg);
    lumx_header oh;
    if ((ret = cli_output_header(&st, lumx_source_header(src), &oh)) == 0) {
        lumx_stream *os;
        if ((ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(&st, os, lumx_write(src, os, &oh, f, &st.opts));
        lumx_header_free(&oh);
    }
    lumx_source_free(src);
out:
    cli_done(&st);
    return ret;
}
