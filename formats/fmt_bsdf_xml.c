/* SPDX-License-Identifier: MIT */
/*
 * WINDOW6 / LBNL BSDF XML (formats/radiance.md §6.1, §6.3), read with libxml2.
 *
 * Structure: WindowElement / Optical / Layer / DataDefinition
 * (IncidentDataStructure Columns|Rows, AngleBasis...) and WavelengthData
 * (Wavelength Visible|Solar, WavelengthDataBlock (WavelengthDataDirection,
 * ColumnAngleBasis, RowAngleBasis, ScatteringData)).  Element names are
 * matched without their namespace, children in any order.  ScatteringData
 * is numbers separated by white space and/or commas (a trailing comma is
 * fine); with Columns, value k is (outgoing k / n_in, incident k mod n_in).
 *
 * Safety: no network, no DTD, no entity substitution; the file size and the
 * matrices are checked against the memory budget before allocation.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_bsdf.h"

#define MAX_XML_BYTES (UINT64_C(1) << 30)
#define MAX_BASES 16

static pthread_once_t xml_once = PTHREAD_ONCE_INIT;
static void xml_init(void) { xmlInitParser(); }

/* libxml2 reports some problems (encoding errors) through its generic error
 * function even with XML_PARSE_NOERROR; the library must not print, so the
 * thread's handlers are silenced during a parse and restored after it. */
static void quiet_generic(void *ctx, const char *msg, ...)
{
    (void)ctx;
    (void)msg;
}

static void quiet_structured(void *ctx, xmlErrorPtr e)
{
    (void)ctx;
    (void)e;
}

typedef struct xml_ctx {
    const char *name;
    lumx_klems_basis bases[MAX_BASES];
    int nbases;
    const lumx_opts *o;
} xml_ctx;

static const xmlNode *child(const xmlNode *n, const char *name)
{
    for (const xmlNode *c = n ? n->children : NULL; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE && !strcmp((const char *)c->name, name))
            return c;
    return NULL;
}

static const xmlNode *next_named(const xmlNode *n, const char *name)
{
    for (const xmlNode *c = n->next; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE && !strcmp((const char *)c->name, name))
            return c;
    return NULL;
}

static unsigned long line_of(const xmlNode *n) { return n ? (unsigned long)xmlGetLineNo(n) : 0; }

/* The trimmed text of an element into buf ("" if absent). */
static const char *text(const xmlNode *n, char *buf, size_t size)
{
    buf[0] = 0;
    if (!n)
        return buf;
    xmlChar *t = xmlNodeGetContent(n);
    if (!t)
        return buf;
    const char *p = (const char *)t;
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
        p++;
    size_t len = strlen(p);
    while (len && (p[len - 1] == ' ' || p[len - 1] == '\t' || p[len - 1] == '\n' ||
                   p[len - 1] == '\r'))
        len--;
    if (len >= size)
        len = size - 1;
    memcpy(buf, p, len);
    buf[len] = 0;
    xmlFree(t);
    return buf;
}

static int parse_num(const char *s, double *v)
{
    char *e;
    *v = strtod(s, &e);
    while (*e == ' ' || *e == '\t' || *e == '\n' || *e == '\r')
        e++;
    return e != s && !*e && isfinite(*v) ? 0 : -1;
}

/* ---- angle bases --------------------------------------------------------------- */

static const lumx_klems_basis *find_basis(const xml_ctx *x, const char *name)
{
    static const struct {
        const char *name;
        lumx_klems k;
    } std[3] = {{"LBNL/Klems Full", LUMX_KLEMS_FULL},
                {"LBNL/Klems Half", LUMX_KLEMS_HALF},
                {"LBNL/Klems Quarter", LUMX_KLEMS_QUARTER}};
    /* as Radiance: a declared basis with a standard name is the standard one */
    for (int i = 0; i < 3; i++)
        if (!strcasecmp(name, std[i].name))
            return lumx_klems_std(std[i].k);
    for (int i = 0; i < x->nbases; i++)
        if (!strcasecmp(name, x->bases[i].name))
            return &x->bases[i];
    return NULL;
}

static int load_basis(xml_ctx *x, const xmlNode *ab)
{
    char name[256], t[64];
    text(child(ab, "AngleBasisName"), name, sizeof name);
    if (!name[0])
        return lumx_fail(LUMX_EFORMAT, "%s: line %lu: <AngleBasis> without <AngleBasisName>",
                         x->name, line_of(ab));
    if (find_basis(x, name))
        return 0;
    if (x->nbases == MAX_BASES)
        return lumx_fail(LUMX_ELIMIT, "%s: line %lu: more than %d angle bases", x->name,
                         line_of(ab), MAX_BASES);
    double theta[LUMX_KLEMS_MAX_BANDS + 1];
    int nphi[LUMX_KLEMS_MAX_BANDS], nb = 0;
    theta[0] = 0;
    for (const xmlNode *b = child(ab, "AngleBasisBlock"); b; b = next_named(b, "AngleBasisBlock")) {
        unsigned long ln = line_of(b);
        if (nb == LUMX_KLEMS_MAX_BANDS)
            return lumx_fail(LUMX_ELIMIT, "%s: line %lu: basis \"%s\" has more than %d bands",
                             x->name, ln, name, LUMX_KLEMS_MAX_BANDS);
        const xmlNode *tb = child(b, "ThetaBounds");
        double lo, hi, np;
        if (!tb || parse_num(text(child(tb, "UpperTheta"), t, sizeof t), &hi) < 0)
            return lumx_fail(LUMX_EFORMAT,
                             "%s: line %lu: <AngleBasisBlock> needs <ThetaBounds> with a numeric "
                             "<UpperTheta>",
                             x->name, ln);
        if (nb > 0) {
            if (parse_num(text(child(tb, "LowerTheta"), t, sizeof t), &lo) < 0)
                return lumx_fail(LUMX_EFORMAT, "%s: line %lu: <LowerTheta> is not a number",
                                 x->name, ln);
            if (fabs(lo - theta[nb]) > 1e-6 * fmax(1, fabs(lo)))
                return lumx_fail(LUMX_EFORMAT,
                                 "%s: line %lu: LowerTheta %g does not continue the previous "
                                 "band's UpperTheta %g",
                                 x->name, ln, lo, theta[nb]);
        }
        if (parse_num(text(child(b, "nPhis"), t, sizeof t), &np) < 0 || np != floor(np) ||
            np < 1 || np > 10000 || (np == 1 && nb > 0))
            return lumx_fail(LUMX_EFORMAT,
                             "%s: line %lu: <nPhis> must be an integer 1..10000 (1 only for the "
                             "first band)",
                             x->name, ln);
        nphi[nb] = (int)np;
        theta[++nb] = hi;
    }
    if (nb == 0)
        return lumx_fail(LUMX_EFORMAT, "%s: line %lu: basis \"%s\" has no <AngleBasisBlock>",
                         x->name, line_of(ab), name);
    if (lumx_klems_make(&x->bases[x->nbases], nb, theta, nphi, name) < 0)
        return lumx_fail_prefix(LUMX_EFORMAT, "%s: line %lu", x->name, line_of(ab));
    x->nbases++;
    return 0;
}

/* ---- scattering data --------------------------------------------------------------- */

static int load_values(const xml_ctx *x, const xmlNode *sd, lumx_bsdf_data *d, int rows_in)
{
    const uint64_t ni = (uint64_t)d->in.n, no = (uint64_t)d->out.n, n = ni * no;
    LUMX_TRY(lumx_budget_check(n * sizeof(float), x->o, x->name, "a BSDF matrix"));
    d->v = lumx_malloc_array((size_t)n, sizeof(float));
    if (!d->v)
        return LUMX_ENOMEM;
    /* line numbers: the text starts on the line of the start tag (libxml2's
     * own line of a long text node is where its first chunk ended) */
    unsigned long line = line_of(sd);
    d->line = line;
    xmlChar *content = xmlNodeGetContent(sd);
    if (!content)
        return LUMX_ENOMEM;
    const char *p = (const char *)content;
    uint64_t k = 0;
    int rc = 0;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n' || *p == ',') {
            line += *p == '\n';
            p++;
        }
        if (!*p)
            break;
        char *e;
        double v = strtod(p, &e);
        if (e == p || !isfinite(v) || (*e && *e != ' ' && *e != '\t' && *e != '\r' &&
                                       *e != '\n' && *e != ',')) {
            const char *q = p;
            while (*q && *q != ' ' && *q != '\t' && *q != '\n' && *q != ',' && q - p < 24)
                q++;
            rc = lumx_fail(LUMX_EFORMAT, "%s: line %lu: ScatteringData value %llu is not a number: "
                                         "\"%.*s\"",
                           x->name, line, (unsigned long long)k + 1, (int)(q - p), p);
            break;
        }
        if (fabs(v) > 1e30) {
            rc = lumx_fail(LUMX_ERANGE, "%s: line %lu: ScatteringData value %llu (%g) is "
                                        "implausibly large (more than 1e30)",
                           x->name, line, (unsigned long long)k + 1, v);
            break;
        }
        if (k == n) {
            rc = lumx_fail(LUMX_EDIM,
                           "%s: line %lu: ScatteringData has more than %llu values (%llu x %llu "
                           "for its bases)",
                           x->name, line, (unsigned long long)n, (unsigned long long)no,
                           (unsigned long long)ni);
            break;
        }
        if (v < 0) {
            v = 0; /* as Radiance: no negative BSDF values */
            d->nneg++;
        }
        if (rows_in) /* value k is (incident k / n_out, outgoing k mod n_out) */
            d->v[(k % no) * ni + k / no] = (float)v;
        else
            d->v[k] = (float)v;
        k++;
        p = e;
    }
    xmlFree(content);
    if (rc == 0 && k < n)
        rc = lumx_fail(LUMX_EDIM,
                       "%s: line %lu: ScatteringData has %llu values, its bases need %llu (%llu "
                       "outgoing x %llu incident)",
                       x->name, d->line, (unsigned long long)k, (unsigned long long)n,
                       (unsigned long long)no, (unsigned long long)ni);
    return rc;
}

static int load_block(xml_ctx *x, lumx_bsdf *b, const xmlNode *wdb, lumx_bsdf_band band,
                      int rows_in)
{
    char t[256];
    unsigned long ln = line_of(wdb);
    static const char *const dirs[4] = {"Transmission Front", "Transmission Back",
                                        "Reflection Front", "Reflection Back"};
    text(child(wdb, "WavelengthDataDirection"), t, sizeof t);
    int k;
    for (k = 0; k < 4; k++)
        if (!strcasecmp(t, dirs[k]))
            break;
    if (k == 4)
        return lumx_fail(LUMX_EFORMAT,
                         "%s: line %lu: <WavelengthDataDirection> \"%s\" (expected Transmission "
                         "or Reflection, Front or Back)",
                         x->name, ln, t);
    lumx_bsdf_data *d = &b->d[band][k];
    if (d->present)
        return lumx_fail(LUMX_EFORMAT, "%s: line %lu: a second %s \"%s\" block (the first at "
                                       "line %llu)",
                         x->name, ln, band == LUMX_BSDF_SOLAR ? "Solar" : "Visible", dirs[k],
                         (unsigned long long)d->line);
    const char *which[2] = {"ColumnAngleBasis", "RowAngleBasis"};
    lumx_klems_basis *dst[2] = {&d->in, &d->out};
    for (int i = 0; i < 2; i++) {
        text(child(wdb, which[i]), t, sizeof t);
        if (!t[0])
            return lumx_fail(LUMX_EFORMAT, "%s: line %lu: missing <%s>", x->name, ln, which[i]);
        const lumx_klems_basis *kb = find_basis(x, t);
        if (!kb)
            return lumx_fail(LUMX_EFORMAT, "%s: line %lu: <%s> \"%s\" is not a declared Klems "
                                           "basis",
                             x->name, ln, which[i], t);
        *dst[i] = *kb;
    }
    const xmlNode *sd = child(wdb, "ScatteringData");
    if (!sd)
        return lumx_fail(LUMX_EFORMAT, "%s: line %lu: missing <ScatteringData>", x->name, ln);
    d->present = 1;
    return load_values(x, sd, d, rows_in);
}

static int has_data(const xmlNode *layer)
{
    return child(layer, "DataDefinition") && child(layer, "WavelengthData");
}

static int load_layer(xml_ctx *x, lumx_bsdf *b, const xmlNode *layer)
{
    char t[256];
    text(child(child(layer, "Material"), "Name"), b->material, sizeof b->material);
    const xmlNode *dd = child(layer, "DataDefinition");
    if (!dd)
        return lumx_fail(LUMX_EFORMAT, "%s: line %lu: <Layer> without <DataDefinition>", x->name,
                         line_of(layer));
    text(child(dd, "IncidentDataStructure"), t, sizeof t);
    int rows_in;
    if (!strcasecmp(t, "Columns"))
        rows_in = 0;
    else if (!strcasecmp(t, "Rows"))
        rows_in = 1;
    else if (!strncasecmp(t, "TensorTree", 10))
        return lumx_fail(LUMX_ENOTSUP,
                         "%s: line %lu: a tensor-tree BSDF (%s): the matrix method needs a "
                         "Klems basis (resample it to Klems, e.g. with Radiance's bsdf2klems)",
                         x->name, line_of(dd), t);
    else
        return lumx_fail(LUMX_EFORMAT,
                         "%s: line %lu: <IncidentDataStructure> \"%s\" (expected Columns or "
                         "Rows)",
                         x->name, line_of(dd), t);
    for (const xmlNode *ab = child(dd, "AngleBasis"); ab; ab = next_named(ab, "AngleBasis"))
        LUMX_TRY(load_basis(x, ab));
    int nblocks = 0;
    for (const xmlNode *wd = child(layer, "WavelengthData"); wd; wd = next_named(wd, "WavelengthData")) {
        text(child(wd, "Wavelength"), t, sizeof t);
        lumx_bsdf_band band;
        if (!strcasecmp(t, "Visible"))
            band = LUMX_BSDF_VISIBLE;
        else if (!strcasecmp(t, "Solar"))
            band = LUMX_BSDF_SOLAR;
        else
            continue; /* NIR, CIE-X, CIE-Z, ... */
        for (const xmlNode *wdb = child(wd, "WavelengthDataBlock"); wdb;
             wdb = next_named(wdb, "WavelengthDataBlock")) {
            LUMX_TRY(load_block(x, b, wdb, band, rows_in));
            nblocks++;
        }
    }
    if (!nblocks)
        return lumx_fail(LUMX_EFORMAT, "%s: line %lu: no Visible or Solar <WavelengthDataBlock>",
                         x->name, line_of(layer));
    return 0;
}

int lumx_bsdf_read_mem(lumx_bsdf **out, const void *buf, size_t len, const char *name, int layer,
                       const lumx_opts *o)
{
    *out = NULL;
    pthread_once(&xml_once, xml_init);
    if (len > INT32_MAX)
        return lumx_fail(LUMX_ELIMIT, "%s: XML larger than 2 GiB", name);
    lumx_bsdf *b = lumx_calloc(1, sizeof *b);
    if (!b)
        return LUMX_ENOMEM;
    snprintf(b->name, sizeof b->name, "%s", name);
    xml_ctx *x = lumx_calloc(1, sizeof *x);
    xmlParserCtxtPtr pc = xmlNewParserCtxt();
    if (!x || !pc) {
        free(x);
        if (pc)
            xmlFreeParserCtxt(pc);
        lumx_bsdf_free(b);
        return lumx_fail(LUMX_ENOMEM, "%s: cannot start the XML parser", name);
    }
    x->name = b->name;
    x->o = o;
    int rc = 0;
    xmlGenericErrorFunc old_g = xmlGenericError;
    void *old_gctx = xmlGenericErrorContext;
    xmlStructuredErrorFunc old_s = xmlStructuredError;
    void *old_sctx = xmlStructuredErrorContext;
    xmlSetGenericErrorFunc(NULL, quiet_generic);
    xmlSetStructuredErrorFunc(NULL, quiet_structured);
    xmlDocPtr doc = xmlCtxtReadMemory(pc, buf, (int)len, name, NULL,
                                      XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING |
                                          XML_PARSE_BIG_LINES | XML_PARSE_NOCDATA);
    xmlSetGenericErrorFunc(old_gctx, old_g);
    xmlSetStructuredErrorFunc(old_sctx, old_s);
    if (!doc) {
        xmlErrorPtr e = xmlCtxtGetLastError(pc);
        char msg[256] = "malformed XML";
        if (e && e->message) {
            snprintf(msg, sizeof msg, "%s", e->message);
            size_t l = strlen(msg);
            while (l && msg[l - 1] == '\n')
                msg[--l] = 0;
            for (char *q = msg; *q; q++)
                if (*q == '\n' || *q == '\r')
                    *q = ' ';
        }
        rc = lumx_fail(LUMX_EFORMAT, "%s: line %d: malformed XML: %s", name, e ? e->line : 0, msg);
        goto done;
    }
    const xmlNode *root = xmlDocGetRootElement(doc);
    if (!root || strcmp((const char *)root->name, "WindowElement")) {
        rc = lumx_fail(LUMX_EFORMAT, "%s: line %lu: the top element is not <WindowElement>", name,
                       line_of(root));
        goto done;
    }
    char t[64];
    const xmlNode *ft = child(root, "FileType");
    if (ft && strcmp(text(ft, t, sizeof t), "BSDF")) {
        rc = lumx_fail(LUMX_EFORMAT, "%s: line %lu: <FileType> is \"%s\", not BSDF", name,
                       line_of(ft), t);
        goto done;
    }
    const xmlNode *opt = child(root, "Optical");
    if (!opt) {
        rc = lumx_fail(LUMX_EFORMAT, "%s: line %lu: no <Optical> element", name, line_of(root));
        goto done;
    }
    const xmlNode *pick = NULL;
    int idx = 0;
    for (const xmlNode *l = child(opt, "Layer"); l; l = next_named(l, "Layer")) {
        idx++;
        if (!pick && (layer ? idx == layer : has_data(l))) {
            pick = l;
            b->layer = idx;
        }
    }
    b->nlayers = idx;
    if (!idx) {
        rc = lumx_fail(LUMX_EFORMAT, "%s: line %lu: <Optical> has no <Layer>", name, line_of(opt));
    } else if (!pick) {
        rc = layer ? lumx_fail(LUMX_EARG, "%s: layer %d asked for, the file has %d", name, layer,
                               idx)
                   : lumx_fail(LUMX_EFORMAT, "%s: no <Layer> has BSDF data", name);
    } else {
        rc = load_layer(x, b, pick);
    }
done:
    if (doc)
        xmlFreeDoc(doc);
    xmlFreeParserCtxt(pc);
    free(x);
    if (rc < 0) {
        lumx_bsdf_free(b);
        return rc;
    }
    *out = b;
    return 0;
}

int lumx_bsdf_read(lumx_bsdf **out, const char *path, int layer, const lumx_opts *o)
{
    *out = NULL;
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_read(&s, path, 0));
    return lumx_bsdf_read_stream(out, s, layer, o);
}

int lumx_bsdf_read_stream(lumx_bsdf **out, lumx_stream *s, int layer, const lumx_opts *o)
{
    *out = NULL;
    /* the whole file in memory (libxml2 builds a tree anyway) */
    size_t cap = 1 << 16, len = 0, got;
    int64_t size = lumx_stream_size(s);
    if (size >= 0)
        cap = (size_t)size + 1;
    int rc = 0;
    if ((uint64_t)cap > MAX_XML_BYTES)
        rc = lumx_fail(LUMX_ELIMIT, "%s: an XML BSDF of more than 1 GiB", lumx_stream_name(s));
    if (rc == 0)
        rc = lumx_budget_check(cap, o, lumx_stream_name(s), "the XML file");
    char *buf = rc == 0 ? lumx_malloc(cap) : NULL;
    if (rc == 0 && !buf)
        rc = LUMX_ENOMEM;
    while (rc == 0) {
        if (len == cap) {
            if ((uint64_t)cap * 2 > MAX_XML_BYTES) {
                rc = lumx_fail(LUMX_ELIMIT, "%s: an XML BSDF of more than 1 GiB",
                               lumx_stream_name(s));
                break;
            }
            if ((rc = lumx_budget_check(cap * 2, o, lumx_stream_name(s), "the XML file")) < 0)
                break;
            char *nb = lumx_realloc(buf, cap * 2);
            if (!nb) {
                rc = LUMX_ENOMEM;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        if ((rc = lumx_stream_read(s, buf + len, cap - len, &got)) < 0)
            break;
        if (got == 0)
            break;
        len += got;
    }
    if (rc == 0)
        rc = lumx_bsdf_read_mem(out, buf, len, lumx_stream_name(s), layer, o);
    free(buf);
    lumx_stream_close(s);
    return rc;
}

void lumx_bsdf_free(lumx_bsdf *b)
{
    if (!b)
        return;
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 4; k++)
            free(b->d[i][k].v);
    free(b);
}
