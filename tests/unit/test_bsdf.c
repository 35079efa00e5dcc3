/* SPDX-License-Identifier: MIT */
/* BSDF XML: reading (quirks and errors), T/R construction, glazing. */
#include "testutil.h"

#include "lumx/lumx_bsdf.h"

/* ---- XML text builder ---------------------------------------------------------------- */

static const char *std_name(const lumx_klems_basis *kb) { return kb->name; }

/* An AngleBasis element; `swap` puts nPhis after ThetaBounds. */
static void xml_basis(tbuf *b, const lumx_klems_basis *kb, int swap)
{
    tb_printf(b, "<AngleBasis><AngleBasisName>%s</AngleBasisName>\n", std_name(kb));
    for (int i = 0; i < kb->nbands; i++) {
        double lo = round(kb->theta[i] * 180 / M_PI * 1e6) / 1e6;
        double hi = round(kb->theta[i + 1] * 180 / M_PI * 1e6) / 1e6;
        if (swap)
            tb_printf(b, "<AngleBasisBlock><Theta>%g</Theta><ThetaBounds><LowerTheta>%g</LowerTheta>"
                         "<UpperTheta>%g</UpperTheta></ThetaBounds><nPhis>%d</nPhis>"
                         "</AngleBasisBlock>\n",
                      (lo + hi) / 2, lo, hi, kb->nphi[i]);
        else
            tb_printf(b, "<AngleBasisBlock>\n\t<Theta>%g</Theta>\n\t<nPhis>%d</nPhis>\n"
                         "\t<ThetaBounds>\n\t\t<LowerTheta>%g</LowerTheta>\n"
                         "\t\t<UpperTheta>%g</UpperTheta>\n\t</ThetaBounds>\n</AngleBasisBlock>\n",
                      (lo + hi) / 2, kb->nphi[i], lo, hi);
    }
    tb_printf(b, "</AngleBasis>\n");
}

static void xml_head(tbuf *b, const char *ids)
{
    tb_printf(b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                 "<WindowElement xmlns=\"http://windows.lbl.gov\" "
                 "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
                 "xsi:schemaLocation=\"http://windows.lbl.gov\nBSDF-v1.4.xsd\">\n"
                 "<WindowElementType>System</WindowElementType>\n<Optical>\n<Layer>\n"
                 "<Material><Name>Test</Name></Material>\n<DataDefinition>\n"
                 "<IncidentDataStructure>%s</IncidentDataStructure>\n",
              ids);
}

/* A WavelengthData block; values v[o * nin + i] written in `ids` order with
 * separator `sep` (e.g. ", " with a trailing comma). */
static void xml_block(tbuf *b, const char *wl, const char *dir, const lumx_klems_basis *in,
                      const lumx_klems_basis *out, const float *v, int rows, const char *sep)
{
    tb_printf(b, "<WavelengthData>\n<LayerNumber>System</LayerNumber>\n"
                 "<Wavelength unit=\"Integral\">%s</Wavelength>\n<WavelengthDataBlock>\n"
                 "<WavelengthDataDirection>%s</WavelengthDataDirection>\n"
                 "<ColumnAngleBasis>%s</ColumnAngleBasis>\n<RowAngleBasis>%s</RowAngleBasis>\n"
                 "<ScatteringDataType>BTDF</ScatteringDataType>\n<ScatteringData>\n",
              wl, dir, in->name, out->name);
    int ni = in->n, no = out->n;
    if (!rows) {
        for (int o = 0; o < no; o++) {
            for (int i = 0; i < ni; i++)
                tb_printf(b, "%.9g%s", (double)v[o * ni + i], sep);
            tb_printf(b, "\n");
        }
    } else {
        for (int i = 0; i < ni; i++) {
            for (int o = 0; o < no; o++)
                tb_printf(b, "%.9g%s", (double)v[o * ni + i], sep);
            tb_printf(b, "\n");
        }
    }
    tb_printf(b, "</ScatteringData>\n</WavelengthDataBlock>\n</WavelengthData>\n");
}

static void xml_tail(tbuf *b) { tb_printf(b, "</Layer>\n</Optical>\n</WindowElement>\n"); }

static int read_xml(const tbuf *b, lumx_bsdf **out, int layer)
{
    return lumx_bsdf_read_mem(out, b->s, b->n, "t.xml", layer, NULL);
}

static float *random_bsdf(int ni, int no, uint64_t seed, double lo, double hi)
{
    float *v = malloc((size_t)ni * no * sizeof(float));
    for (int k = 0; k < ni * no; k++)
        v[k] = (float)(lo + (hi - lo) * (double)(test_rand(&seed) >> 11) / 9007199254740992.0);
    return v;
}

static float *matrix_of(const lumx_bsdf *b, const lumx_bsdf_mopts *mo, lumx_bsdf_minfo *mi,
                        uint64_t *nr, uint64_t *nc)
{
    lumx_source *s;
    assert_ok(lumx_bsdf_matrix_new(&s, b, mo, mi));
    void *data;
    assert_ok(lumx_source_slurp(s, LUMX_F32, NULL, &data));
    *nr = lumx_source_header(s)->nrows;
    *nc = lumx_source_header(s)->ncols;
    assert_int_equal(lumx_source_header(s)->units, LUMX_UNITS_COEFF);
    assert_int_equal(lumx_source_header(s)->rows.kind, LUMX_AXIS_KLEMS);
    assert_true(lumx_source_header(s)->rows.has_frame);
    lumx_source_free(s);
    return data;
}

/* ---- reading and building T ------------------------------------------------------------ */

static void test_front_and_reciprocity(void **state)
{
    (void)state;
    const lumx_klems_basis *q = lumx_klems_std(LUMX_KLEMS_QUARTER);
    const int n = q->n;
    /* values below 0.01/pi somewhere, so no diffuse part is taken out */
    float *x = random_bsdf(n, n, 7, 0.0, 3.0);
    x[5] = 0;
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    lumx_bsdf_minfo mi;
    uint64_t nr, nc;
    /* "Transmission Front": T[o][i] = BTDF[o][i] x Lambda(i), no transpose */
    for (int ids = 0; ids < 2; ids++) {
        tbuf b = {0};
        xml_head(&b, ids ? "Rows" : "Columns");
        xml_basis(&b, q, ids);
        tb_printf(&b, "</DataDefinition>\n");
        xml_block(&b, "Visible", "Transmission Front", q, q, x, ids, ids ? " " : ", ");
        xml_tail(&b);
        lumx_bsdf *bs;
        assert_ok(read_xml(&b, &bs, 0));
        assert_int_equal(bs->layer, 1);
        assert_string_equal(bs->material, "Test");
        float *t = matrix_of(bs, &mo, &mi, &nr, &nc);
        assert_int_equal(nr, 41);
        assert_int_equal(nc, 41);
        assert_false(mi.reciprocity);
        assert_near(mi.diffuse, 0, 0, 0);
        for (int o = 0; o < n; o++)
            for (int i = 0; i < n; i++)
                for (int k = 0; k < 3; k++)
                    assert_true(t[(o * n + i) * 3 + k] ==
                                (float)(x[o * n + i] * lumx_klems_lambda(q, i)));
        free(t);
        lumx_bsdf_free(bs);
        free(b.s);
    }
    /* only "Transmission Back": transpose and turn both bins by 180 degrees */
    tbuf b = {0};
    xml_head(&b, "Columns");
    tb_printf(&b, "</DataDefinition>\n");
    xml_block(&b, "Visible", "Transmission Back", q, q, x, 0, " ");
    xml_tail(&b);
    lumx_bsdf *bs;
    assert_ok(read_xml(&b, &bs, 0));
    float *t = matrix_of(bs, &mo, &mi, &nr, &nc);
    assert_true(mi.reciprocity);
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) {
            float want = (float)(x[lumx_klems_rotate180(q, c) * n + lumx_klems_rotate180(q, r)] *
                                 lumx_klems_lambda(q, c));
            assert_true(t[(r * n + c) * 3] == want);
        }
    free(t);
    /* asking for what is not there */
    mo.kind = LUMX_BSDF_R_ROOM;
    lumx_source *s;
    assert_fails(lumx_bsdf_matrix_new(&s, bs, &mo, &mi), LUMX_EFORMAT);
    mo.kind = LUMX_BSDF_T;
    mo.band = LUMX_BSDF_SOLAR;
    assert_fails(lumx_bsdf_matrix_new(&s, bs, &mo, &mi), LUMX_EFORMAT);
    assert_non_null(strstr(lumx_errmsg(), "no Solar transmission block"));
    lumx_bsdf_free(bs);
    free(b.s);
    free(x);
}

static void test_bases_bands_layers(void **state)
{
    (void)state;
    /* a custom basis declared in the file, T of 9 x 41 (rows custom), and a
     * Solar block next to a Visible one; a first layer without data */
    static const double th[4] = {0, 30, 60, 90};
    static const int np[3] = {1, 4, 4};
    lumx_klems_basis cb;
    assert_ok(lumx_klems_make(&cb, 3, th, np, "My Basis"));
    const lumx_klems_basis *q = lumx_klems_std(LUMX_KLEMS_QUARTER);
    float *vis = random_bsdf(q->n, cb.n, 3, 0, 1), *sol = random_bsdf(q->n, cb.n, 4, 0, 1);
    tbuf b = {0};
    tb_printf(&b, "<?xml version=\"1.0\"?>\n<WindowElement>\n<FileType>BSDF</FileType>\n<Optical>\n"
                  "<Layer><Material><Name>glass</Name></Material></Layer>\n<Layer>\n"
                  "<DataDefinition>\n<IncidentDataStructure>Columns</IncidentDataStructure>\n");
    xml_basis(&b, &cb, 1);
    tb_printf(&b, "</DataDefinition>\n");
    xml_block(&b, "Solar", "Transmission Front", q, &cb, sol, 0, ",");
    xml_block(&b, "NIR", "Transmission Front", q, &cb, sol, 0, ",");
    xml_block(&b, "Visible", "Transmission Front", q, &cb, vis, 0, ",\t");
    xml_tail(&b);
    lumx_bsdf *bs;
    assert_ok(read_xml(&b, &bs, 0));
    assert_int_equal(bs->nlayers, 2);
    assert_int_equal(bs->layer, 2);
    assert_true(bs->d[LUMX_BSDF_VISIBLE][LUMX_BSDF_TRANS_FRONT].present);
    assert_true(bs->d[LUMX_BSDF_SOLAR][LUMX_BSDF_TRANS_FRONT].present);
    assert_int_equal(bs->d[0][0].out.n, 9);
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    lumx_bsdf_minfo mi;
    uint64_t nr, nc;
    for (int band = 0; band < 2; band++) {
        mo.band = (lumx_bsdf_band)band;
        float *t = matrix_of(bs, &mo, &mi, &nr, &nc);
        assert_int_equal(nr, 9);
        assert_int_equal(nc, 41);
        const float *src = band ? sol : vis;
        for (int o = 0; o < 9; o++)
            for (int i = 0; i < 41; i++)
                assert_true(t[(o * 41 + i) * 3 + 1] ==
                            (float)(src[o * 41 + i] * lumx_klems_lambda(q, i)));
        free(t);
    }
    lumx_source *s;
    mo.band = LUMX_BSDF_VISIBLE;
    assert_ok(lumx_bsdf_matrix_new(&s, bs, &mo, &mi));
    assert_int_equal(lumx_source_header(s)->rows.klems, LUMX_KLEMS_NONE);
    assert_int_equal(lumx_source_header(s)->rows.nbins, 9);
    assert_int_equal(lumx_source_header(s)->cols.klems, LUMX_KLEMS_QUARTER);
    lumx_source_free(s);
    lumx_bsdf_free(bs);
    /* the first layer has no data */
    assert_fails(read_xml(&b, &bs, 1), LUMX_EFORMAT);
    assert_non_null(strstr(lumx_errmsg(), "without <DataDefinition>"));
    assert_fails(read_xml(&b, &bs, 3), LUMX_EARG);
    free(b.s);
    free(vis);
    free(sol);
}

static void test_diffuse_extraction(void **state)
{
    (void)state;
    /* every value above 0.01/pi: Radiance takes the (perturbed) minimum out as
     * a Lambertian part and adds it back */
    const lumx_klems_basis *h = lumx_klems_std(LUMX_KLEMS_HALF);
    const int n = h->n;
    float *x = random_bsdf(n, n, 11, 0.02, 0.05);
    for (int i = 0; i < n; i++)
        x[i * n + i] = 5.0f;
    tbuf b = {0};
    xml_head(&b, "Columns");
    tb_printf(&b, "</DataDefinition>\n");
    xml_block(&b, "Visible", "Transmission Front", h, h, x, 0, " ");
    xml_tail(&b);
    lumx_bsdf *bs;
    assert_ok(read_xml(&b, &bs, 0));
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    lumx_bsdf_minfo mi;
    uint64_t nr, nc;
    float *t = matrix_of(bs, &mo, &mi, &nr, &nc);
    float mn = 1;
    for (int k = 0; k < n * n; k++)
        mn = fminf(mn, x[k]);
    /* the extracted part is the minimum within the perturbation (3e-4) */
    assert_near(mi.diffuse, mn, 3.1e-4, 0);
    for (int o = 0; o < n; o++)
        for (int i = 0; i < n; i++) {
            double want = x[o * n + i] * lumx_klems_lambda(h, i);
            /* 3.1e-4: entries within the perturbation of the minimum are set
             * to it; 1e-6 elsewhere (float rounding of the subtraction) */
            double tol = x[o * n + i] < mn * 1.001 ? 3.1e-4 : 1e-6;
            for (int k = 0; k < 3; k++)
                assert_near(t[(o * n + i) * 3 + k], want, tol, 0);
        }
    free(t);
    lumx_bsdf_free(bs);
    free(b.s);
    free(x);
}

static void expect_xml_error(const char *text, int code, const char *want)
{
    lumx_bsdf *bs = NULL;
    int rc = lumx_bsdf_read_mem(&bs, text, strlen(text), "t.xml", 0, NULL);
    if (rc != code || !strstr(lumx_errmsg(), want))
        fail_msg("expected %d with \"%s\", got %d: %s", code, want, rc, lumx_errmsg());
    assert_null(bs);
}

static void test_xml_errors(void **state)
{
    (void)state;
    const lumx_klems_basis *q = lumx_klems_std(LUMX_KLEMS_QUARTER);
    float *x = random_bsdf(41, 41, 1, 0, 1);
    tbuf b = {0};
    xml_head(&b, "Columns");
    tb_printf(&b, "</DataDefinition>\n");
    xml_block(&b, "Visible", "Transmission Front", q, q, x, 0, " ");
    xml_tail(&b);
    char *good = b.s;
    /* <ScatteringData> is on line 19, then one line per row of values */
    char *p;
    /* one value short */
    char *t = strdup(good);
    p = strstr(t, "</ScatteringData>");
    char *tail = p - 2, *u = tail - 1; /* rows end "value \n" */
    while (*u != ' ')
        u--;
    memmove(u, tail, strlen(tail) + 1);
    expect_xml_error(t, LUMX_EDIM, "ScatteringData has 1680 values, its bases need 1681");
    free(t);
    /* one value too many */
    t = malloc(strlen(good) + 8);
    p = strstr(good, "</ScatteringData>");
    snprintf(t, strlen(good) + 8, "%.*s 0.5\n%s", (int)(p - good), good, p);
    expect_xml_error(t, LUMX_EDIM, "line 61: ScatteringData has more than 1681 values");
    free(t);
    /* not a number, with its line */
    t = strdup(good);
    p = strstr(t, "<ScatteringData>\n") + 17;
    p = strchr(p, '\n') + 1; /* second row of values: line 21 */
    memcpy(p, "abc", 3);
    expect_xml_error(t, LUMX_EFORMAT, "line 21: ScatteringData value 42 is not a number");
    free(t);
    /* malformed XML */
    t = strdup(good);
    p = strstr(t, "</RowAngleBasis>");
    memcpy(p, "</RowAngleBasiX>", 16);
    expect_xml_error(t, LUMX_EFORMAT, "line 17: malformed XML");
    free(t);
    expect_xml_error("<WindowElement><Optical><Layer>", LUMX_EFORMAT, "malformed XML");
    expect_xml_error("", LUMX_EFORMAT, "malformed XML");
    expect_xml_error("<?xml version=\"1.0\"?>\n<Window/>", LUMX_EFORMAT, "not <WindowElement>");
    expect_xml_error("<WindowElement><FileType>Glazing</FileType></WindowElement>", LUMX_EFORMAT,
                     "<FileType> is \"Glazing\"");
    expect_xml_error("<WindowElement><Optical/></WindowElement>", LUMX_EFORMAT, "has no <Layer>");
    expect_xml_error("<WindowElement>\n<Optical><Layer><DataDefinition><IncidentDataStructure>"
                     "TensorTree4</IncidentDataStructure></DataDefinition><WavelengthData/>"
                     "</Layer></Optical></WindowElement>",
                     LUMX_ENOTSUP, "line 2: a tensor-tree BSDF (TensorTree4): the matrix method "
                                   "needs a Klems basis");
    /* missing pieces */
    t = strdup(good);
    p = strstr(t, "<ColumnAngleBasis>");
    memcpy(p, "<ColumnAngleBasiz>", 18);
    p = strstr(p, "</ColumnAngleBasis>");
    memcpy(p, "</ColumnAngleBasiz>", 19);
    expect_xml_error(t, LUMX_EFORMAT, "line 14: missing <ColumnAngleBasis>");
    free(t);
    t = strdup(good);
    p = strstr(t, "LBNL/Klems Quarter</RowAngleBasis>");
    memcpy(p, "LBNL/Klems Eighth_", 18);
    expect_xml_error(t, LUMX_EFORMAT, "<RowAngleBasis> \"LBNL/Klems Eighth_\" is not a declared Klems basis");
    free(t);
    /* the same block twice */
    b = (tbuf){0};
    xml_head(&b, "Columns");
    tb_printf(&b, "</DataDefinition>\n");
    xml_block(&b, "Visible", "Transmission Front", q, q, x, 0, " ");
    xml_block(&b, "Visible", "Transmission Front", q, q, x, 0, " ");
    xml_tail(&b);
    expect_xml_error(b.s, LUMX_EFORMAT, "a second Visible \"Transmission Front\" block");
    free(b.s);
    /* a custom basis whose bands do not join */
    b = (tbuf){0};
    xml_head(&b, "Columns");
    tb_printf(&b, "<AngleBasis><AngleBasisName>Odd</AngleBasisName>\n"
                  "<AngleBasisBlock><nPhis>1</nPhis><ThetaBounds><LowerTheta>0</LowerTheta>"
                  "<UpperTheta>40</UpperTheta></ThetaBounds></AngleBasisBlock>\n"
                  "<AngleBasisBlock><nPhis>4</nPhis><ThetaBounds><LowerTheta>45</LowerTheta>"
                  "<UpperTheta>90</UpperTheta></ThetaBounds></AngleBasisBlock></AngleBasis>\n"
                  "</DataDefinition><WavelengthData/></Layer></Optical></WindowElement>\n");
    expect_xml_error(b.s, LUMX_EFORMAT, "line 12: LowerTheta 45 does not continue");
    free(b.s);
    free(good);
    free(x);
}

/* ---- glazing ------------------------------------------------------------------------- */

static void test_glazing(void **state)
{
    (void)state;
    lumx_glazing g;
    /* a lossless pane: T(0) = 2n / (n^2 + 1), and T + R = 1 at every angle */
    assert_ok(lumx_glazing_init(&g, 2 * 1.5 / (1.5 * 1.5 + 1), 1.5));
    assert_near(g.a0, 1, 0, 0x1p-50); /* a few ulps: a0 solves a quadratic; measured 0 */
    for (int d = 0; d <= 90; d += 5) {
        double tau, rho;
        lumx_glazing_at(&g, d * M_PI / 180, &tau, &rho);
        assert_near(tau + rho, 1, 0, 0x1p-50); /* algebraically 1: a few ulps (1 measured) */
    }
    assert_fails(lumx_glazing_init(&g, 0.93, 1.5), LUMX_EARG);
    assert_fails(lumx_glazing_init(&g, 0.8, 0.9), LUMX_EARG);
    /* an absorbing pane: T(0) = tvis, T decreasing with the angle, T + R < 1 */
    assert_ok(lumx_glazing_init(&g, 0.8, 1.52));
    double prev = 1, tau, rho;
    lumx_glazing_at(&g, 0, &tau, &rho);
    assert_near(tau, 0.8, 0, 0x1p-50); /* a few ulps, as a0; 1 measured */
    for (int d = 0; d <= 90; d += 3) {
        lumx_glazing_at(&g, d * M_PI / 180, &tau, &rho);
        /* slack of a few ulps: at grazing T + R comes within 3e-16 of 1 */
        assert_true(tau <= prev + 1e-15 && tau + rho < 1 + 0x1p-50);
        prev = tau;
    }
    /* cos(90 deg) is 6.1e-17 in double, not 0, and T falls as cos^2
     * there: 6e-31 measured */
    assert_near(tau, 0, 0, 3e-30);
    /* the Klems T is diagonal, each bin the cos-weighted mean of T(theta) over
     * it, lying between T at the band's edges */
    lumx_bsdf *bs;
    assert_ok(lumx_glazing_bsdf(&bs, &g, LUMX_KLEMS_FULL));
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    uint64_t nr, nc;
    float *t = matrix_of(bs, &mo, NULL, &nr, &nc);
    const lumx_klems_basis *f = lumx_klems_std(LUMX_KLEMS_FULL);
    for (int r = 0; r < 145; r++)
        for (int c = 0; c < 145; c++) {
            if (r != c) {
                assert_true(t[(r * 145 + c) * 3] == 0);
                continue;
            }
            double t0, t1, pc, pw, a, b2;
            lumx_klems_bin_range(f, r, &t0, &t1, &pc, &pw);
            lumx_glazing_at(&g, t0, &a, &rho);
            lumx_glazing_at(&g, t1, &b2, &rho);
            /* slack: the float storage of a value below 1 (2^-24); the means
             * measured stay 9e-5 inside */
            assert_true(t[(r * 145 + c) * 3] <= a + 0x1p-24 && t[(r * 145 + c) * 3] >= b2 - 0x1p-24);
        }
    /* the quadrature against a fine midpoint rule on the last band (75-90) */
    double sum = 0, w = 0;
    for (int k = 0; k < 100000; k++) {
        double th = (75 + 15 * (k + 0.5) / 100000) * M_PI / 180;
        lumx_glazing_at(&g, th, &tau, &rho);
        sum += tau * cos(th) * sin(th);
        w += cos(th) * sin(th);
    }
    /* 1.2e-7: the float storage (2^-24) of a mean whose Gauss-Legendre and
     * 1e5-step midpoint rules agree far closer; measured 2.2e-8 */
    assert_near(t[(144 * 145 + 144) * 3], sum / w, 0x1p-23, 0);
    /* written as WINDOW6 XML and read back: the same T, bit for bit */
    const char *path = tmp_path("pane.xml");
    lumx_stream *s;
    assert_ok(lumx_stream_open_write(&s, path, 0));
    assert_ok(lumx_bsdf_write_xml(bs, s));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    lumx_bsdf *back;
    assert_ok(lumx_bsdf_read(&back, path, 0, NULL));
    for (int k = 0; k < 4; k++) {
        assert_true(back->d[0][k].present);
        assert_memory_equal(back->d[0][k].v, bs->d[0][k].v, 145 * 145 * sizeof(float));
    }
    float *t2 = matrix_of(back, &mo, NULL, &nr, &nc);
    assert_memory_equal(t, t2, 145 * 145 * 3 * sizeof(float));
    /* reflection: diagonal too, R(0) of the pane */
    mo.kind = LUMX_BSDF_R_ROOM;
    float *rr = matrix_of(back, &mo, NULL, &nr, &nc);
    lumx_glazing_at(&g, 0, &tau, &rho);
    assert_near(rr[0], rho, 2e-4, 0); /* 2e-4: bin 0 spans 0..5 degrees */
    free(rr);
    free(t2);
    free(t);
    lumx_bsdf_free(back);
    lumx_bsdf_free(bs);
    /* half and quarter bases */
    assert_ok(lumx_glazing_bsdf(&bs, &g, LUMX_KLEMS_QUARTER));
    assert_int_equal(bs->d[0][0].in.n, 41);
    lumx_bsdf_free(bs);
    assert_fails(lumx_glazing_bsdf(&bs, &g, LUMX_KLEMS_NONE), LUMX_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_front_and_reciprocity), cmocka_unit_test(test_bases_bands_layers),
        cmocka_unit_test(test_diffuse_extraction),    cmocka_unit_test(test_xml_errors),
        cmocka_unit_test(test_glazing),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
