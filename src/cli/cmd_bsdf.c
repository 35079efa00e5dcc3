/* SPDX-License-Identifier: MIT */
/* lumx bsdf: Klems T (and R) matrices from WINDOW6 XML, and plain glazing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "lumx/lumx_bsdf.h"

typedef struct bsdf_args {
    lumx_bsdf_mopts mo;
    const char *to, *xml;
    int layer, list, glazing, up_given;
    double tvis, index;
    lumx_klems basis;
} bsdf_args;

/* X,Y,Z (commas or blanks between) */
static int parse_vec(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    double v[3];
    char *e;
    const char *p = s;
    for (int k = 0; k < 3; k++) {
        v[k] = strtod(p, &e);
        if (e == p || !isfinite(v[k]))
            return LUMX_EARG;
        p = e;
        while (*p == ' ' || (*p == ',' && k < 2))
            p++;
    }
    if (*p)
        return LUMX_EARG;
    memcpy(m, v, sizeof v);
    return 0;
}

static const cli_opt bsdf_opts[] = {
    CLI_COL(23),
    {"solar", 0, CLI_SET, CLI_AT(bsdf_args, mo.band), NULL, "the Solar band [Visible]",
     .ival = LUMX_BSDF_SOLAR},
    {"reflection", 0, CLI_ENUM, CLI_AT(bsdf_args, mo.kind), "SIDE",
     "a reflection matrix instead: room (the room side,\nrmtxop -rf) or outside (rmtxop -rb)",
     .names = (const cli_name[]){{"room", LUMX_BSDF_R_ROOM},
                                 {"outside", LUMX_BSDF_R_OUT},
                                 {NULL, 0}}},
    {"normal", 0, CLI_CALL, CLI_AT(bsdf_args, mo.normal), "X,Y,Z",
     "window normal pointing into the room [0,1,0]", .parse = parse_vec, .expect = "X,Y,Z"},
    {"up", 0, CLI_CALL, CLI_AT(bsdf_args, mo.up), "X,Y,Z",
     "up vector [0,0,1] (the default is Radiance's kbinS)", .parse = parse_vec,
     .expect = "X,Y,Z", CLI_SEEN(bsdf_args, up_given)},
    {"layer", 0, CLI_INT, CLI_AT(bsdf_args, layer), "N",
     "the N-th <Layer> of the file [the first with data]", .lo = 1, .hi = HUGE_VAL,
     .expect = "a number >= 1"},
    {"list", 0, CLI_FLAG, CLI_AT(bsdf_args, list), NULL,
     "describe the layers, blocks and bases, write nothing"},
    {"glazing", 0, CLI_DOUBLE, CLI_AT(bsdf_args, tvis), "TVIS",
     "a single uncoated pane with this normal transmittance", .lo = 0, .hi = 1,
     .flags = CLI_GT | CLI_LT, .expect = "a transmittance between 0 and 1",
     CLI_SEEN(bsdf_args, glazing)},
    {"index", 0, CLI_DOUBLE, CLI_AT(bsdf_args, index), "N", "its refractive index [1.52]",
     .lo = 1, .hi = 4, .expect = "a refractive index 1..4"},
    {"basis", 0, CLI_ENUM, CLI_AT(bsdf_args, basis), "B",
     "its Klems basis: full, half, quarter [full]",
     .names = (const cli_name[]){{"full", LUMX_KLEMS_FULL},
                                 {"half", LUMX_KLEMS_HALF},
                                 {"quarter", LUMX_KLEMS_QUARTER},
                                 {NULL, 0}}},
    {"xml", 0, CLI_STR, CLI_AT(bsdf_args, xml), "FILE", "also write the pane as WINDOW6 XML"},
    {"to", 0, CLI_STR, CLI_AT(bsdf_args, to), "FMT",
     "lmx, ascii, float, double [from OUT's extension;\n- = lmx]"},
    {0}};

void usage_bsdf(FILE *f)
{
    fputs("Usage: lumx bsdf [options] FILE.xml OUT\n"
          "       lumx bsdf --glazing TVIS [--index N] [--xml PANE.xml] [options] OUT\n"
          "       lumx bsdf --list FILE.xml\n\n"
          "The T matrix of the three-phase method from a WINDOW6/LBNL BSDF XML file\n"
          "with Klems bases, as Radiance's rmtxop/dctimestep build it: \"Transmission\n"
          "Front\" x the incident projected solid angle, or \"Transmission Back\" by\n"
          "reciprocity.  Rows = outgoing, columns = incident Klems bins of light\n"
          "entering the room through the window given by --normal/--up.  RGB,\n"
          "coefficients.  With --glazing: the T of a plain specular pane.\n\n"
          "Options:\n",
          f);
    cli_help(f, bsdf_opts);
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
    cli_state st;
    bsdf_args a = {.index = 1.52, .basis = LUMX_KLEMS_FULL};
    lumx_bsdf_mopts_init(&a.mo);
    int ret = cli_start(&st, "bsdf", bsdf_opts, &a, usage_bsdf, argc, argv);
    if (ret || st.done)
        goto out;
    lumx_bsdf_mopts mo = a.mo;
    const char *to = a.to, *xml = a.xml;
    int layer = a.layer, dolist = a.list, glazing = a.glazing;
    double tvis = a.tvis, index = a.index;
    lumx_klems basis = a.basis;
    int nargs = st.nops;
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
    if (!a.up_given) /* rfluxmtx's rule for a window whose normal is (nearly) vertical */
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
        rc = lumx_bsdf_read(&b, st.ops[0], layer, &st.opts);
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
    const char *outp = st.ops[nargs - 1];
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
    if (st.quiet < 2 && nneg)
        cli_error(&st, "%s: warning: %llu negative BSDF values made 0", st.ops[0],
                  (unsigned long long)nneg);
    if (st.quiet < 2 && mi.nneg)
        cli_error(&st, "%s: warning: %llu values fell below the extracted diffuse part and were "
                  "set to it (as Radiance does)",
                  st.ops[0], (unsigned long long)mi.nneg);
    ret = cli_emit(&st, src, outp, f);
out:
    cli_done(&st);
    return ret;
}
