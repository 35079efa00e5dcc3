/* SPDX-License-Identifier: MIT */
/* The tracer: scene parsing (genbox, xform), geometry, determinism, and
 * estimators against closed forms. */
#include "testutil.h"

#include "../../src/trace/trace_internal.h"

static lumx_scene *load(const char *text)
{
    lumx_scene *s;
    assert_ok(lumx_scene_new(&s));
    int rc = lumx_scene_load_mem(s, text, strlen(text), "t.rad", NULL);
    if (rc < 0)
        fail_msg("load failed: %s", lumx_errmsg());
    return s;
}

/* Load must fail with a message containing every string of want[]. */
static void load_fails(const char *text, const char *w1, const char *w2)
{
    lumx_scene *s;
    assert_ok(lumx_scene_new(&s));
    int rc = lumx_scene_load_mem(s, text, strlen(text), "bad.rad", NULL);
    if (rc >= 0)
        fail_msg("loaded, expected an error with \"%s\": %s", w1, text);
    if (w1 && !strstr(lumx_errmsg(), w1))
        fail_msg("message \"%s\" lacks \"%s\"", lumx_errmsg(), w1);
    if (w2 && !strstr(lumx_errmsg(), w2))
        fail_msg("message \"%s\" lacks \"%s\"", lumx_errmsg(), w2);
    lumx_scene_free(s);
}

static void obj(const lumx_scene *s, size_t i, lumx_scene_object *o)
{
    assert_ok(lumx_scene_object_get(s, i, o));
}

static void test_parse_basic(void **state)
{
    (void)state;
    lumx_scene *s = load("# a comment\n"
                         "void plastic grey 0 0 5 .5 .5 .5 0 0\n"
                         "void alias wall grey\n"
                         "wall polygon p1\n0\n0\n12 0 0 0  1 0 0  1 1 0  0 1 0\n"
                         "grey sphere 's 1' 0 0 4 1 2 3 .5\n"
                         "void glow sky_glow 0 0 4 1 1 1 0\n"
                         "sky_glow source sky 0 0 4 0 0 1 180\n"
                         "grey ring r1 0 0 8 0 0 1 0 0 1 0 2\n"
                         "grey cone c1 0 0 8 0 0 0 0 0 1 1 0.5\n"
                         "grey cylinder y1 0 0 7 0 0 0 0 0 1 .2\n"
                         "void polygon winsample 0 0 9 0 0 0 1 0 0 0 1 0\n");
    lumx_scene_info in;
    lumx_scene_get_info(s, &in);
    assert_int_equal(in.nsurfaces, 6);
    assert_int_equal(in.nsources, 1);
    lumx_scene_object o;
    obj(s, 1, &o);
    assert_string_equal(o.type, "sphere");
    assert_string_equal(o.name, "s 1"); /* quoted words, as fgetword */
    assert_int_equal(o.line, 8);
    obj(s, 0, &o);
    assert_string_equal(o.modifier, "wall");
    assert_int_equal(o.nargs, 12);
    assert_near(in.bbox[3], 2, 0, 0); /* the ring's outer radius */
    lumx_scene_free(s);
}

static void test_parse_errors(void **state)
{
    (void)state;
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm mesh x 0 0 0\n", "bad.rad: line 2",
               "unknown or unsupported type \"mesh\"");
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm mesh x 0 0 0\n", "supported: polygon", NULL);
    load_fails("void plastic m 0 0 4 1 1 1 0\n", "line 1", "expected 0 string and 5 real");
    load_fails("nomat polygon p 0 0 9 0 0 0 1 0 0 0 1 0\n", "undefined modifier \"nomat\"",
               "line 1");
    load_fails("void plastic m 0 0 5 1 1 1 0 0\n\n\nm polygon p 0 0 9 0 0 0 1 0 0 2 0 0\n",
               "line 4", "degenerate polygon");
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm polygon p 0 0 12 0 0 0 1 0 0 1 1 0.1 0 1 0\n",
               "non-planar polygon", "line 2");
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm polygon p 0 0 10 0 0 0 1 0 0 1 1 0 0\n",
               "3n >= 9", NULL);
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm sphere s 0 0 4 0 0 0 -1\n", "radius", NULL);
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm sphere s 0 0 4 0 0 0 x\n", "expected a number",
               "line 2");
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm sphere s 0 0 4 0 0 nan 1\n", "expected a number",
               NULL);
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm sphere s 0 1 4 0 0 0 1\n", "integer", NULL);
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm sphere s 0 0 4 0 0\n", "file ends", NULL);
    load_fails("void plastic m 0 0 5 1 1 1 0 0\nm plastic m2 0 0 5 1 1 1 0 0\n",
               "conflicting material", NULL);
    load_fails("void brightfunc f 2 a b 0 0\n", "unknown or unsupported type", NULL);
    /* commands: only genbox and xform, nothing runs */
    load_fails("!cat /etc/passwd\n", "line 1", "never executes");
    load_fails("\n!genbox m b 1 1 1 | cat\n", "line 2", "only \"| xform\"");
    load_fails("!xform -t 1 0 0\n", "standard input", NULL);
    load_fails("!xform -q 1 no.rad\n", "command line error", NULL);
    load_fails("!xform -t 1 0 0 /nonexistent/file.rad\n", "line 1", NULL);
    load_fails("!genbox m b 1 0 1\n", "positive", NULL);
    load_fails("void plastic m 0 0 5 1 1 1 0 0\n!genbox m b 1 1 1 -r .1 -i\n", "tessellated", NULL);
    load_fails("!genbox nomat b 1 1 1\n", "undefined modifier", "line 1");
}

/* genbox.c's vertex rule for face (a, b, c, d): bit i of a vertex picks the
 * far side of axis i (inverted by -i). */
static void test_genbox(void **state)
{
    (void)state;
    lumx_scene *s = load("void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w room 4 6 2.5 -i\n");
    lumx_scene_info in;
    lumx_scene_get_info(s, &in);
    assert_int_equal(in.nsurfaces, 6);
    static const char *names[6] = {"room.1540", "room.4620", "room.2310",
                                   "room.3267", "room.5137", "room.6457"};
    static const int faces[6][4] = {{1, 5, 4, 0}, {4, 6, 2, 0}, {2, 3, 1, 0},
                                    {3, 2, 6, 7}, {5, 1, 3, 7}, {6, 4, 5, 7}};
    const double size[3] = {4, 6, 2.5};
    for (int f = 0; f < 6; f++) {
        lumx_scene_object o;
        obj(s, (size_t)f, &o);
        assert_string_equal(o.name, names[f]);
        assert_int_equal(o.nargs, 12);
        for (int v = 0; v < 4; v++)
            for (int k = 0; k < 3; k++) {
                int far = ((faces[f][v] >> k) & 1) ^ 1;
                assert_near(o.args[3 * v + k], far ? size[k] : 0, 0, 0);
            }
        /* -i: normals point into the box */
        double e1[3], e2[3], n[3], c[3] = {2, 3, 1.25};
        v_sub(e1, o.args + 3, o.args);
        v_sub(e2, o.args + 6, o.args);
        v_cross(n, e1, e2);
        double r[3];
        v_sub(r, c, o.args);
        assert_true(v_dot(n, r) > 0);
    }
    lumx_scene_free(s);
    /* bevels: 6 + 12 + 8 faces; rounded: 6 faces, 12 cylinders, 8 spheres */
    s = load("void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w b 1 2 3 -b .1\n");
    lumx_scene_get_info(s, &in);
    assert_int_equal(in.nsurfaces, 26);
    lumx_scene_free(s);
    s = load("void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w b 1 2 3 -r .1\n");
    lumx_scene_get_info(s, &in);
    assert_int_equal(in.nsurfaces, 26);
    lumx_scene_object o;
    obj(s, 6, &o);
    assert_string_equal(o.type, "cylinder");
    assert_string_equal(o.name, "b.st"); /* let[070], let[071] */
    assert_near(o.args[6], 0.1, 0, 0);
    obj(s, 25, &o);
    assert_string_equal(o.type, "sphere");
    lumx_scene_free(s);
}

/* A BSDF material: the XML read at load time; an !xform turns its up
 * vector with the surfaces; the tracer's lobes are the XML's blocks in the
 * frame of the surface (a pane's T lobe of an outgoing bin sums to that
 * bin's row of T, its transmission; the back side's T by reciprocity when
 * the XML has no Transmission Back). */
static void test_bsdf_material(void **state)
{
    (void)state;
    lumx_glazing g;
    assert_ok(lumx_glazing_init(&g, 0.7, 1.52));
    lumx_bsdf *bs;
    assert_ok(lumx_glazing_bsdf(&bs, &g, LUMX_KLEMS_QUARTER));
    char xml[512]; /* tmp_path's buffer is reused */
    snprintf(xml, sizeof xml, "%s", tmp_path("bpane.xml"));
    lumx_stream *st;
    assert_ok(lumx_stream_open_write(&st, xml, 0));
    assert_ok(lumx_bsdf_write_xml(bs, st));
    assert_ok(lumx_stream_commit(st));
    lumx_stream_close(st);
    char sub[1024];
    snprintf(sub, sizeof sub, "void BSDF b 6 0 %s 0 0 1 . 0 0\nb polygon p 0 0 12 0 0 0 1 0 0 1 0 1 0 0 1\n", xml);
    const char *path = tmp_path("bsub.rad");
    write_file(path, sub, strlen(sub));
    char text[2048];
    snprintf(text, sizeof text, "!xform -rx 90 %s\n", path);
    lumx_scene *s = load(text);
    assert_int_equal(s->nmat, 1);
    assert_int_equal(s->mat[0].type, SM_BSDF);
    /* (0,0,1) turned 90 degrees about x: (0,-1,0) to the %.12g of xform */
    assert_near(s->mat[0].up[0], 0, 0, 1e-12);
    assert_near(s->mat[0].up[1], -1, 0, 1e-12);
    assert_near(s->mat[0].up[2], 0, 0, 1e-12);
    lumx_scene_free(s);
    snprintf(text, sizeof text, "void BSDF b 6 0 %s 0 0 1 . 0 0\n", xml);
    s = load(text);
    tr_klems *k;
    assert_ok(tr_klems_new(&k, &s->mat[0]));
    /* a ray from the front (+y side of a surface of normal +y, up +z) along
     * -y: light leaving to the front, straight along +y: bin 0 */
    double n[3] = {0, 1, 0}, d[3] = {0, -1, 0};
    tr_kstate ks;
    double w = tr_klems_at(&ks, k, n, d);
    assert_int_equal(ks.side, 0);
    assert_int_equal(ks.o[0], 0);
    /* w[0] = sum_i f[0][i] Lambda_i: the pane's tau averaged over bin 0, as
     * stored in float (2^-24 a value, one bin on the diagonal) */
    const lumx_klems_basis *qb = lumx_klems_std(LUMX_KLEMS_QUARTER);
    double t0 = bs->d[0][LUMX_BSDF_TRANS_FRONT].v[0] * lumx_klems_lambda(qb, 0);
    assert_near(ks.w[0], t0, 0x1p-23, 0);
    assert_true(ks.w[1] > 0 && w > ks.w[0]);
    /* a sampled transmission continues straight through: the ray goes on
     * along d, within bin 0's cap (theta < 9 deg) */
    double nd[3];
    assert_true(tr_klems_sample_lobe(&ks, 0, 0.3, 0.7, nd));
    assert_true(nd[1] < -cos(9 * M_PI / 180));
    /* and reflection turns it back to the front */
    assert_true(tr_klems_sample_lobe(&ks, 1, 0.3, 0.7, nd));
    assert_true(nd[1] > cos(9 * M_PI / 180));
    /* the density of what is sampled is f |cos| / W */
    int lobe;
    double f = tr_klems_eval(&ks, nd, &lobe);
    assert_int_equal(lobe, 1);
    assert_true(f > 0);
    tr_klems_free(k);
    lumx_scene_free(s);
    /* only "Transmission Front", values that say where they are: the back
     * side's T is the path reversed, f'[o][i] = f[rot i][rot o] (exact) */
    lumx_bsdf_data *tf = &bs->d[0][LUMX_BSDF_TRANS_FRONT];
    int nb = tf->in.n;
    for (int o = 0; o < nb; o++)
        for (int i = 0; i < nb; i++)
            tf->v[o * nb + i] = (float)(o * 100 + i);
    bs->d[0][LUMX_BSDF_TRANS_BACK].present = 0;
    sc_material m = {.type = SM_BSDF, .bsdf = bs, .up = {0, 0, 1}};
    assert_ok(tr_klems_new(&k, &m));
    int bad = 0;
    for (int o = 0; o < nb; o++)
        for (int i = 0; i < nb; i++) {
            bad += tr_klems_value(k, 0, 0, o, i) != o * 100 + i;
            bad += tr_klems_value(k, 1, 0, o, i) !=
                   lumx_klems_rotate180(qb, i) * 100 + lumx_klems_rotate180(qb, o);
        }
    assert_int_equal(bad, 0);
    assert_true(lumx_klems_rotate180(qb, 1) != 1); /* the check can tell */
    tr_klems_free(k);
    lumx_bsdf_free(bs);
}

static void test_xform(void **state)
{
    (void)state;
    const char *sub = "void plastic m 0 0 5 .5 .5 .5 0 0\n"
                      "m polygon tri 0 0 9 1 0 0  0 1 0  0 0 1\n"
                      "m sphere ball 0 0 4 1 2 3 .5\n"
                      "m ring disc 0 0 8 0 0 0 0 0 1 0 1\n";
    const char *path = tmp_path("sub.rad");
    write_file(path, sub, strlen(sub));
    char text[2048];
    /* order: translate then rotate about z by 90 degrees: (1,0,0) -> (1,1,0)... */
    snprintf(text, sizeof text, "!xform -n p -t 1 0 0 -rz 90 %s\n", path);
    lumx_scene *s = load(text);
    lumx_scene_object o;
    obj(s, 0, &o);
    assert_string_equal(o.name, "p.tri");
    /* (1,0,0) + t = (2,0,0) -> rz 90 -> (0,2,0); 1e-15: cos(90 deg) is
     * 6.1e-17 in double, so a 0 comes out 1.2e-16 (and %.12g rounds the
     * rest to the exact values) */
    assert_near(o.args[0], 0, 0, 1e-15);
    assert_near(o.args[1], 2, 0, 1e-15);
    obj(s, 1, &o);
    assert_near(o.args[0], -2, 0, 1e-15); /* (2,2,3) -> (-2,2,3) */
    assert_near(o.args[1], 2, 0, 1e-15);
    assert_near(o.args[2], 3, 0, 1e-15);
    lumx_scene_free(s);
    /* scale scales radii; a mirror reverses the vertex order; -I inverts */
    snprintf(text, sizeof text, "!xform -s 2 -mx %s\n", path);
    s = load(text);
    obj(s, 0, &o);
    assert_near(o.args[0], 0, 0, 0); /* last vertex (0,0,1) first, scaled */
    assert_near(o.args[2], 2, 0, 0);
    assert_near(o.args[6], -2, 0, 0); /* (1,0,0) mirrored and scaled, last */
    obj(s, 1, &o);
    assert_near(o.args[3], 1.0, 0, 0);
    assert_near(o.args[0], -2, 0, 0);
    lumx_scene_free(s);
    snprintf(text, sizeof text, "void plastic other 0 0 5 1 1 1 0 0\n!xform -I -m other %s\n", path);
    s = load(text);
    obj(s, 1, &o);
    assert_string_equal(o.type, "bubble");
    assert_string_equal(o.modifier, "other");
    obj(s, 2, &o);
    assert_near(o.args[5], -1, 0, 0); /* the ring's normal flips */
    lumx_scene_free(s);
    /* arrays and pipes: -a 3 -t 1 0 0 gives copies at 0, 1, 2; | xform adds */
    snprintf(text, sizeof text, "!xform -a 3 -t 1 0 0 %s | xform -n q -t 0 0 10\n", path);
    s = load(text);
    lumx_scene_info in;
    lumx_scene_get_info(s, &in);
    assert_int_equal(in.nsurfaces, 9);
    obj(s, 3, &o);
    assert_string_equal(o.name, "q.a1.tri");
    assert_near(o.args[0], 2, 0, 0); /* exact: translations of small integers */
    assert_near(o.args[2], 10, 0, 0);
    lumx_scene_free(s);
    /* -i N repeats the transforms after it; genbox through a pipe */
    s = load("void plastic m 0 0 5 1 1 1 0 0\n!genbox m b 1 1 1 | xform -i 2 -t 1 0 0 -rz 90\n");
    obj(s, 0, &o);
    /* vertex 1 = (1,0,0): t -> (2,0,0), rz -> (0,2,0), t -> (1,2,0), rz -> (-2,1,0) */
    assert_near(o.args[0], -2, 0, 1e-15); /* as the rz 90 above */
    assert_near(o.args[1], 1, 0, 1e-15);
    lumx_scene_free(s);
    /* -i 7 is the transforms written out 7 times (the repeat is computed by
     * squaring, Radiance multiplies 7 times); 1e-13: 7 products of terms
     * below 8 in size, each rounded to 1e-16 relative */
    char rep[512] = "";
    for (int k = 0; k < 7; k++)
        strcat(rep, " -rz 30 -t 1 0.5 0 -s 1.1");
    snprintf(text, sizeof text, "!xform -i 7 -rz 30 -t 1 0.5 0 -s 1.1 %s\n", path);
    s = load(text);
    snprintf(text, sizeof text, "!xform%s %s\n", rep, path);
    lumx_scene *t = load(text);
    for (int k = 0; k < 3; k++) {
        lumx_scene_object a, b;
        obj(s, (size_t)k, &a);
        obj(t, (size_t)k, &b);
        assert_int_equal(a.nargs, b.nargs);
        for (size_t j = 0; j < a.nargs; j++)
            assert_near(a.args[j], b.args[j], 0, 1e-13);
    }
    lumx_scene_free(t);
    lumx_scene_free(s);
    /* a million repeats of 1/1000000 of a turn, in each of 1000 copies (the
     * inner -i takes over from the array's), is a whole turn: the fuzzer
     * timed out on this when each repeat was a product; 1e-9: the angle's
     * rounding, 1e-22, times a million, plus 20 squarings */
    snprintf(text, sizeof text, "!xform -a 1000 -i 1000000 -rz 0.00036 %s\n", path);
    s = load(text);
    lumx_scene_get_info(s, &in);
    assert_int_equal(in.nsurfaces, 3000);
    obj(s, 3, &o);
    assert_string_equal(o.name, "a1.tri");
    assert_near(o.args[0], 1, 0, 1e-9);
    assert_near(o.args[1], 0, 0, 1e-9);
    lumx_scene_free(s);
}

static void test_directive_and_points(void **state)
{
    (void)state;
    lumx_scene *s = load("#@rfluxmtx h=kq u=-Y\nvoid glow g 0 0 4 1 1 1 0\n"
                         "g polygon w 0 0 12 0 0 1 0 0 2 1 0 2 1 0 1\n");
    assert_int_equal(s->ndir, 1);
    assert_int_equal(s->dir[0].basis, LUMX_KLEMS_QUARTER);
    assert_near(s->dir[0].up[1], -1, 0, 0);
    assert_int_equal(s->obj[0].directive, 0);
    lumx_scene_free(s);
    const char *pts = "# sensors\n1 2 3 0 0 2\n\n4 5 6 0 1 0 extra\n";
    double *p;
    uint64_t n;
    assert_ok(lumx_points_parse(pts, strlen(pts), "p.pts", &p, &n, NULL));
    assert_int_equal(n, 2);
    assert_near(p[5], 1, 0, 0); /* normalised */
    assert_near(p[9], 0, 0, 0);
    free(p);
    assert_true(lumx_points_parse("1 2 3 0 0\n", 10, "p.pts", &p, &n, NULL) < 0);
    assert_non_null(strstr(lumx_errmsg(), "p.pts: line 1"));
    assert_true(lumx_points_parse("1 2 3 0 0 0\n", 12, "p.pts", &p, &n, NULL) < 0);
}

/* ---- geometry ------------------------------------------------------------------ */

static int keep_all(const sc_object *o, size_t i, void *ud)
{
    (void)o;
    (void)i;
    (void)ud;
    return 1;
}

static void test_geometry(void **state)
{
    (void)state;
    /* two coplanar unit squares sharing an edge, a huge ground, a tiny box */
    lumx_scene *s = load("void plastic m 0 0 5 .5 .5 .5 0 0\n"
                         "m polygon a 0 0 12 0 0 1  1 0 1  1 1 1  0 1 1\n"
                         "m polygon b 0 0 12 1 0 1  2 0 1  2 1 1  1 1 1\n"
                         "m polygon g 0 0 12 -1000 -1000 0 1000 -1000 0 1000 1000 0 -1000 1000 0\n"
                         "!genbox m tiny .001 .001 .001 | xform -t 5 5 0.5\n"
                         "m sphere sp 0 0 4 10 0 0 1\n"
                         "m cylinder cy 0 0 7 20 0 0 20 0 2 .5\n"
                         "m cone co 0 0 8 30 0 0 30 0 2 1 0\n"
                         "m ring ri 0 0 8 40 0 1 0 0 1 .5 1\n");
    tr_geom g;
    assert_ok(tr_geom_build(&g, s, keep_all, NULL, NULL));
    tr_hit h;
    double down[3] = {0, 0, -1};
    /* rays exactly through the shared edge and the shared vertex hit (at z=1) */
    double o1[3] = {1, 0.5, 2}, o2[3] = {1, 1, 2}, o3[3] = {2, 1, 2};
    /* distances to 1e-15: a few ulps of the handful of double operations
     * of a hit on coordinates of a few units (measured exact) */
    assert_true(tr_intersect(&g, o1, down, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 1, 0, 1e-15);
    assert_true(tr_intersect(&g, o2, down, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 1, 0, 1e-15);
    assert_true(tr_intersect(&g, o3, down, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 1, 0, 1e-15);
    /* a grazing ray in the plane of the squares misses them and the ground too */
    double og[3] = {-1, 0.5, 1}, dx[3] = {1, 0, 0};
    int hit = tr_intersect(&g, og, dx, 0, 9.5, UINT32_MAX, &h);
    assert_false(hit);
    /* the 1 mm box next to the 2 km ground */
    double ot[3] = {5.0005, 5.0005, 2};
    assert_true(tr_intersect(&g, ot, down, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 2 - 0.501, 0, 1e-15);
    /* leaving the ground upward does not hit it again */
    double op[3] = {300, 300, 0}, up[3] = {0, 0, 1};
    assert_false(tr_intersect(&g, op, up, g.eps, INFINITY, UINT32_MAX, &h));
    /* quadrics: distances from the side */
    double os[3] = {10, -5, 0}, dy[3] = {0, 1, 0};
    assert_true(tr_intersect(&g, os, dy, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 4, 0, 1e-14); /* quadrics: a square root on top, 1e-14 */
    assert_near(h.n[1], -1, 0, 1e-14);
    double oc[3] = {20, -5, 1};
    assert_true(tr_intersect(&g, oc, dy, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 4.5, 0, 1e-14);
    double ok[3] = {30, -5, 1}; /* cone radius 0.5 at half height */
    assert_true(tr_intersect(&g, ok, dy, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 4.5, 0, 1e-14);
    double oh[3] = {40, 0, 2}; /* the ring's hole lets the ray through to the ground */
    assert_true(tr_intersect(&g, oh, down, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 2, 0, 1e-15);
    double orr[3] = {40.75, 0, 2};
    assert_true(tr_intersect(&g, orr, down, 0, INFINITY, UINT32_MAX, &h));
    assert_near(h.t, 1, 0, 1e-15);
    /* the BVH agrees with brute force on random rays */
    uint64_t seed = 7;
    for (int i = 0; i < 20000; i++) {
        double o[3], d[3];
        for (int k = 0; k < 3; k++) {
            o[k] = ((double)(test_rand(&seed) >> 11) * 0x1p-53) * 50 - 5;
            d[k] = ((double)(test_rand(&seed) >> 11) * 0x1p-53) - 0.5;
        }
        v_norm(d);
        double bt = INFINITY;
        for (size_t p = 0; p < g.nprim; p++) {
            double t;
            if (tr_prim_hit(&g, &g.prim[p], o, d, 1e-9, bt, &t))
                bt = t;
        }
        int hh = tr_intersect(&g, o, d, 1e-9, INFINITY, UINT32_MAX, &h);
        assert_int_equal(hh, isfinite(bt));
        if (hh) /* exact: the BVH runs the same primitive test */
            assert_near(h.t, bt, 0, 0);
    }
    tr_geom_free(&g);
    lumx_scene_free(s);
}

/* ---- estimators ------------------------------------------------------------------- */

/* A closed room with a window 1 mm in front of the y = 0 wall (normal +y
 * into the room; a window coplanar with a wall would tie with it). */
static const char *ROOM = "void plastic w 0 0 5 .5 .5 .5 0 0\n"
                          "void glow g 0 0 4 1 1 1 0\n"
                          "!genbox w room 4 6 2.5 -i\n"
                          "g polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n";

/* Projected solid angle of a polygon from p onto the plane of normal n
 * (Lambert's formula): the irradiance from a radiance-1 emitter. */
static double lambert(const double *p, const double *n, const double (*v)[3], int nv)
{
    double s = 0;
    for (int i = 0; i < nv; i++) {
        double a[3], b[3], c[3];
        v_sub(a, v[i], p);
        v_sub(b, v[(i + 1) % nv], p);
        v_norm(a);
        v_norm(b);
        v_cross(c, a, b);
        double g = acos(fmax(-1, fmin(1, v_dot(a, b))));
        v_norm(c);
        s += g * v_dot(n, c);
    }
    return fabs(s) / 2;
}

static double row_sum(const lumx_trace_result *r, size_t g, uint64_t row)
{
    lumx_trace_stats st;
    lumx_trace_get_stats(r, g, &st);
    const double *d = lumx_trace_data(r, g);
    double s = 0;
    for (uint64_t j = 0; j < st.cols; j++)
        s += d[(row * st.cols + j) * 3 + 1];
    return s;
}

static void direct_vs_lambert(const char *scene)
{
    lumx_scene *s = load(scene);
    /* sensors at odd positions and tilts, one very close to the window */
    double pts[] = {2, 1, 0.8, 0, 0, 1, 1, 3, 1.5, 0.3, -0.8, 0.2, 3.3, 0.05, 1.5, 0, -1, 0,
                    0.7, 0.2, 2.2, 0, 0, -1};
    for (int i = 0; i < 4; i++)
        v_norm(pts + 6 * i + 3);
    const double W[4][3] = {{0.5, .001, 1}, {0.5, .001, 2}, {3.5, .001, 2}, {3.5, .001, 1}};
    lumx_window_spec w = {.patterns = "g"};
    for (int nee = 1; nee >= 0; nee--) {
        lumx_trace_opts to;
        lumx_trace_opts_init(&to);
        to.bounces = 1; /* direct only: the sensor's own hemisphere */
        to.samples = nee ? 4096 : 65536;
        to.nee = nee;
        lumx_trace_result *r;
        assert_ok(lumx_trace_sensors(&r, s, pts, 4, &w, 1, &to, NULL));
        lumx_trace_stats st;
        lumx_trace_get_stats(r, 0, &st);
        for (int i = 0; i < 4; i++) {
            double want = lambert(pts + 6 * i, pts + 6 * i + 3, W, 4);
            double got = row_sum(r, 0, (uint64_t)i);
            /* within 5 estimated standard errors (plus float rounding of the
             * sums); a sensor above the window's top edge looking down still
             * sees part of it */
            double se = st.row_rel[i] * got;
            if (fabs(got - want) > 5 * se + 1e-9)
                fail_msg("nee=%d sensor %d: %.6f vs Lambert %.6f (se %.2g)", nee, i, got, want, se);
        }
        lumx_trace_free(r);
    }
    lumx_scene_free(s);
}

static void test_direct_vs_lambert(void **state)
{
    (void)state;
    direct_vs_lambert(ROOM);
    /* a perfectly clear pane (trans, pure specular transmission 1) in front
     * of the window changes nothing: shadow rays pass it, bounce paths pass
     * it as a null event, and MIS still adds up */
    char text[2048];
    snprintf(text, sizeof text,
             "%svoid trans clear 0 0 7 1 1 1 0 0 1 1\n"
             "clear polygon pane 0 0 12 0 .5 0 4 .5 0 4 .5 2.5 0 .5 2.5\n",
             ROOM);
    direct_vs_lambert(text);
}

/* The same room rotated about z (a window at no axis orientation) gives the
 * same V within the combined errors, and the same seed gives the same bytes
 * for 1 and 2 threads. */
static void test_rotation_and_determinism(void **state)
{
    (void)state;
    const char *path = tmp_path("room.rad");
    write_file(path, ROOM, strlen(ROOM));
    char text[1024];
    snprintf(text, sizeof text, "!xform -rz 37 -t 1 2 0 %s\n", path);
    lumx_scene *a = load(ROOM), *b = load(text);
    double pa[] = {2, 1, 0.8, 0, 0, 1, 2, 4, 0.8, 0, 0, 1, 1, 5, 1.2, 0.5, -0.5, 0.3};
    for (int i = 0; i < 3; i++)
        v_norm(pa + 6 * i + 3);
    double pb[18];
    double c = cos(37 * M_PI / 180), sn = sin(37 * M_PI / 180);
    for (int i = 0; i < 3; i++) {
        const double *p = pa + 6 * i;
        double *q = pb + 6 * i;
        q[0] = c * p[0] - sn * p[1] + 1;
        q[1] = sn * p[0] + c * p[1] + 2;
        q[2] = p[2];
        q[3] = c * p[3] - sn * p[4];
        q[4] = sn * p[3] + c * p[4];
        q[5] = p[5];
    }
    lumx_window_spec w = {.patterns = "win"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.samples = 2048;
    lumx_opts o1, o2;
    lumx_opts_init(&o1);
    lumx_opts_init(&o2);
    o1.threads = 1;
    o2.threads = 2;
    lumx_trace_result *ra, *rb, *ra2;
    assert_ok(lumx_trace_sensors(&ra, a, pa, 3, &w, 1, &to, &o1));
    assert_ok(lumx_trace_sensors(&ra2, a, pa, 3, &w, 1, &to, &o2));
    to.seed = 2;
    assert_ok(lumx_trace_sensors(&rb, b, pb, 3, &w, 1, &to, &o2));
    const double *da = lumx_trace_data(ra, 0), *da2 = lumx_trace_data(ra2, 0);
    assert_memory_equal(da, da2, 3 * 145 * 3 * sizeof(double));
    lumx_trace_stats sa, sb;
    lumx_trace_get_stats(ra, 0, &sa);
    lumx_trace_get_stats(rb, 0, &sb);
    const lumx_header *hb = lumx_trace_header(rb, 0);
    /* normal +y rotated; 1e-11: xform prints %.12g, so the vertices (up to
     * 4.6) move by 5e-12, over edges of length 1 and 3 (measured 1e-12) */
    assert_near(hb->cols.normal[0], -sn, 0, 1e-11);
    assert_near(hb->cols.normal[1], c, 0, 1e-11);
    for (int i = 0; i < 3; i++) {
        double x = row_sum(ra, 0, (uint64_t)i), y = row_sum(rb, 0, (uint64_t)i);
        double se = hypot(sa.row_rel[i] * x, sb.row_rel[i] * y);
        /* independent seeds: the difference is pure noise, 5 s.e. bound */
        if (fabs(x - y) > 5 * se)
            fail_msg("sensor %d: %.5f unrotated vs %.5f rotated (se %.2g)", i, x, y, se);
        assert_true(se > 0);
    }
    /* per element: the Klems bins rotate with the window */
    double chi = 0;
    int n = 0;
    const double *db = lumx_trace_data(rb, 0);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 145; j++) {
            double v = sa.row_rms[i] * sa.row_rms[i] + sb.row_rms[i] * sb.row_rms[i];
            double d = da[(i * 145 + j) * 3 + 1] - db[(i * 145 + j) * 3 + 1];
            chi += d * d / v;
            n++;
        }
    /* chi^2 per element near 1 for pure noise (0.75..1.28 over 61 seeds); a
     * mismatch of bins would be orders of magnitude larger */
    assert_true(chi / n < 2);
    lumx_trace_free(ra);
    lumx_trace_free(ra2);
    lumx_trace_free(rb);
    lumx_scene_free(a);
    lumx_scene_free(b);
}

static void test_window_checks(void **state)
{
    (void)state;
    /* the window polygon given clockwise from the room: normal points out */
    lumx_scene *s = load("void plastic w 0 0 5 .5 .5 .5 0 0\n"
                         "void glow g 0 0 4 1 1 1 0\n"
                         "!genbox w room 4 6 2.5 -i\n"
                         "g polygon win 0 0 12 3.5 0 1  3.5 0 2  0.5 0 2  0.5 0 1\n");
    double p[] = {2, 2, 0.8, 0, 0, 1};
    lumx_window_spec w = {.patterns = "win"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.samples = 64;
    lumx_trace_result *r = NULL;
    assert_true(lumx_trace_sensors(&r, s, p, 1, &w, 1, &to, NULL) < 0);
    assert_non_null(strstr(lumx_errmsg(), "behind window group win"));
    lumx_window_spec w2 = {.patterns = "nothing*"};
    assert_true(lumx_trace_sensors(&r, s, p, 1, &w2, 1, &to, NULL) < 0);
    assert_non_null(strstr(lumx_errmsg(), "no polygon"));
    lumx_window_spec w3[2] = {{.patterns = "win"}, {.patterns = "w*"}};
    assert_true(lumx_trace_sensors(&r, s, p, 1, w3, 2, &to, NULL) < 0);
    assert_non_null(strstr(lumx_errmsg(), "window groups"));
    lumx_scene_free(s);
}

/* D in open space with a ground: rows whose rays all go up sum to exactly 1,
 * rows whose rays all go down to the ground reflectance, and the ground
 * patch (column 0) stays 0 with a modelled ground. */
static void test_daylight_sums(void **state)
{
    (void)state;
    lumx_scene *s = load("void plastic gm 0 0 5 .2 .2 .2 0 0\n"
                         "gm polygon ground 0 0 12 -1000 -1000 0 1000 -1000 0 1000 1000 0 -1000 1000 0\n"
                         "void glow sg 0 0 4 1 1 1 0\nsg source sky 0 0 4 0 0 1 180\n"
                         "void polygon win 0 0 12 0.5 0 1  0.5 0 2  3.5 0 2  3.5 0 1\n");
    lumx_window_spec w = {.patterns = "win"};
    lumx_trace_opts to;
    lumx_trace_opts_init(&to);
    to.samples = 256;
    to.mf = 1;
    lumx_trace_result *r;
    assert_ok(lumx_trace_daylight(&r, s, &w, 1, &to, NULL));
    const lumx_header *h = lumx_trace_header(r, 0);
    assert_int_equal(h->nrows, 145);
    assert_int_equal(h->ncols, 146);
    assert_int_equal(h->rows.kind, LUMX_AXIS_KLEMS);
    assert_int_equal(h->cols.kind, LUMX_AXIS_SKY);
    assert_near(h->rows.normal[1], 1, 0, 0); /* exact: the area vector is (0, 3, 0) */
    const lumx_klems_basis *kb = lumx_klems_std(LUMX_KLEMS_FULL);
    lumx_frame fr;
    double n[3] = {0, 1, 0}, up[3] = {0, 0, 1};
    assert_ok(lumx_frame_make(&fr, n, up));
    const double *d = lumx_trace_data(r, 0);
    int nup = 0, ndown = 0;
    for (int b = 0; b < 145; b++) {
        double t0, t1, pc, pw;
        lumx_klems_bin_range(kb, b, &t0, &t1, &pc, &pw);
        /* the ray goes along -dprop: its z is -sin(theta) sin(phi) */
        double zmin = 1, zmax = -1;
        for (int i = 0; i <= 8; i++)
            for (int j = 0; j <= 8; j++) {
                double th = t0 + (t1 - t0) * i / 8, ph = pc + pw * (j / 8.0 - 0.5);
                double z = -sin(th) * sin(ph);
                zmin = fmin(zmin, z);
                zmax = fmax(zmax, z);
            }
        assert_near(d[(b * 146) * 3 + 1], 0, 0, 0);
        double sum = row_sum(r, 0, (uint64_t)b);
        /* 256 sample weights a row: at most 256 roundings of 2^-53 (measured:
         * exact for 1, 6.9e-16 for 0.2, over 12 seeds) */
        if (zmin > 0.01) {
            assert_near(sum, 1, 256 * 0x1p-53, 0);
            nup++;
        } else if (zmax < -0.05) {
            /* rays that pass the edge of the 2 km ground are lost: at most
             * atan(2/1000) of elevation, none for these bins */
            assert_near(sum, 0.2, 256 * 0x1p-53, 0);
            ndown++;
        }
    }
    assert_true(nup > 40 && ndown > 40);
    lumx_trace_free(r);
    lumx_scene_free(s);
}

/* ---- closed forms with interreflection ------------------------------------------------- */

/* The furnace: a closed box of a diffusely transmitting material (plastic-
 * like "trans", colour c, transmission t, no specular part) inside a closed
 * box of windows (radiance 1 in every Klems bin of every group).  The field
 * outside the inner box is uniform, so its walls transmit td = c t of it and
 * reflect rd = c (1 - t) of the uniform field inside; that field is then
 * uniform too and satisfies L = td + rd L: every ray from inside, whatever
 * its origin and direction, sees L = td / (1 - rd).  Most of it comes from
 * paths of several bounces (rd^2 = 0.4 of it from 2 or more), so it checks
 * the weights of deep paths (Russian roulette), NEE through the walls with
 * MIS, and, with every pixel's ray the same, that the rows draw independent
 * random streams: the spread of the pixels must be their standard error. */
static const char *FURNACE =
    "void trans t 0 0 7 .9 .9 .9 0 0 .3 0\n"
    "!genbox t box 1 1 1\n"
    "void glow g 0 0 4 1 1 1 0\n"
    "g polygon wzm 0 0 12 -1 -1 -1  2 -1 -1  2 2 -1  -1 2 -1\n"
    "g polygon wzp 0 0 12 -1 -1 2  -1 2 2  2 2 2  2 -1 2\n"
    "g polygon wxm 0 0 12 -1 -1 -1  -1 2 -1  -1 2 2  -1 -1 2\n"
    "g polygon wxp 0 0 12 2 -1 -1  2 -1 2  2 2 2  2 2 -1\n"
    "g polygon wym 0 0 12 -1 -1 -1  -1 -1 2  2 -1 2  2 -1 -1\n"
    "g polygon wyp 0 0 12 -1 2 -1  2 2 -1  2 2 2  -1 2 2\n";

/* every pixel: from the inner box's centre, uniform on the sphere (u, v) */
static int furnace_ray(void *ud, uint32_t x, uint32_t y, double u, double v, double o[3],
                       double d[3])
{
    (void)ud;
    (void)x;
    (void)y;
    double z = 1 - 2 * u, r = sqrt(fmax(0, 1 - z * z)), ph = 2 * M_PI * v;
    o[0] = o[1] = o[2] = 0.5;
    d[0] = r * cos(ph);
    d[1] = r * sin(ph);
    d[2] = z;
    return 0;
}

static void test_furnace(void **state)
{
    (void)state;
    lumx_scene *s = load(FURNACE);
    const char *names[6] = {"wzm", "wzp", "wxm", "wxp", "wym", "wyp"};
    lumx_window_spec w[6];
    memset(w, 0, sizeof w);
    for (int g = 0; g < 6; g++)
        w[g].patterns = names[g];
    const double td = .9 * .3, rd = .9 * .7, L = td / (1 - rd);
    enum { W = 16, H = 16, P = W * H };
    for (int nee = 1; nee >= 0; nee--) {
        lumx_trace_opts to;
        lumx_trace_opts_init(&to);
        to.samples = 512;
        to.nee = nee;
        to.bounces = 200; /* rd^200: no truncation */
        lumx_trace_result *r;
        assert_ok(lumx_trace_pixels(&r, s, W, H, "-vta", furnace_ray, NULL, w, 6, &to, NULL));
        assert_int_equal(lumx_trace_ngroups(r), 6);
        double x[P] = {0}, mean = 0;
        for (int p = 0; p < P; p++) {
            for (size_t g = 0; g < 6; g++)
                x[p] += row_sum(r, g, (uint64_t)p);
            mean += x[p] / P;
        }
        double var = 0;
        for (int p = 0; p < P; p++)
            var += (x[p] - mean) * (x[p] - mean) / (P - 1);
        /* the pixels are independent estimates of L: their mean within 5
         * standard errors of it (the spread measured across the pixels),
         * that error small enough (1 %) to tell a bias of a few percent */
        double se = sqrt(var / P);
        print_message("furnace nee=%d: L %.5f, expected %.5f (se %.2g)\n", nee, mean, L, se);
        if (!(fabs(mean - L) <= 5 * se) || !(se > 0) || !(se < 0.01 * L))
            fail_msg("furnace nee=%d: L %.5f vs %.5f (se %.2g)", nee, mean, L, se);
        /* per group, the spread of the pixels (identical rays, so only their
         * random streams differ) against the tracer's own standard error
         * (from the spread of its 16 batches, averaged over the pixels): a
         * ratio near 1 when rows are independent, 0 when they share streams.
         * With 255 degrees of freedom it scatters by 0.09 (measured: 0.89 to
         * 1.14): 0.5..2 is more than 5 of those */
        for (size_t g = 0; g < 6; g++) {
            lumx_trace_stats st;
            lumx_trace_get_stats(r, g, &st);
            double m = 0, v = 0, se2 = 0;
            for (int p = 0; p < P; p++)
                m += row_sum(r, g, (uint64_t)p) / P;
            for (int p = 0; p < P; p++) {
                double y = row_sum(r, g, (uint64_t)p);
                v += (y - m) * (y - m) / (P - 1);
                se2 += st.row_rel[p] * y * st.row_rel[p] * y / P;
            }
            double ratio = v / se2;
            if (!(ratio > 0.5 && ratio < 2))
                fail_msg("group %s nee=%d: spread of identical pixels %.3g x their standard error^2",
                         names[g], nee, ratio);
        }
        lumx_trace_free(r);
    }
    lumx_scene_free(s);
}

/* D in open space over a ground of known reflectance: every bin whose rays
 * all go down returns what the ground sends up (and down, through it).
 *  - plastic, colour .5, specular .01 (below Radiance's 0.018, so no Fresnel
 *    estimate), smooth: the diffuse part is .5 (1 - .01), the mirror .01,
 *    and every sample carries their sum, so each row sums to .505 exactly;
 *  - trans, colour .5, specular .3 rough, transmission .4 all diffuse: the
 *    diffuse transmission is .5 x .4 (1 - .3) = .14, and it escapes
 *    downward into the ground patch (column 0), through a source below. */
static void test_daylight_materials(void **state)
{
    (void)state;
    const char *ground[2] = {"void plastic gm 0 0 5 .5 .5 .5 .01 0\n",
                             "void trans gm 0 0 7 .5 .5 .5 .3 .2 .4 0\n"};
    for (int kind = 0; kind < 2; kind++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "%sgm polygon ground 0 0 12 -1000 -1000 0 1000 -1000 0 1000 1000 0 -1000 1000 0\n"
                 "void glow sg 0 0 4 1 1 1 0\nsg source sky 0 0 4 0 0 1 180\n"
                 "sg source below 0 0 4 0 0 -1 180\n"
                 "void polygon win 0 0 12 0.5 0 1  0.5 0 2  3.5 0 2  3.5 0 1\n",
                 ground[kind]);
        lumx_scene *s = load(text);
        lumx_window_spec w = {.patterns = "win"};
        lumx_trace_opts to;
        lumx_trace_opts_init(&to);
        to.samples = 256;
        lumx_trace_result *r;
        assert_ok(lumx_trace_daylight(&r, s, &w, 1, &to, NULL));
        const lumx_klems_basis *kb = lumx_klems_std(LUMX_KLEMS_FULL);
        const double *d = lumx_trace_data(r, 0);
        double sum0 = 0, sq0 = 0;
        int ndown = 0;
        for (int b = 0; b < 145; b++) {
            double t0, t1, pc, pw, zmax = -1;
            lumx_klems_bin_range(kb, b, &t0, &t1, &pc, &pw);
            for (int i = 0; i <= 8; i++)
                for (int j = 0; j <= 8; j++)
                    zmax = fmax(zmax, -sin(t0 + (t1 - t0) * i / 8) * sin(pc + pw * (j / 8.0 - 0.5)));
            if (zmax >= -0.05) /* rays of other bins miss the 2 km ground, or some do */
                continue;
            ndown++;
            double g = d[(b * 146) * 3 + 1];
            if (kind == 0) {
                /* all of it goes up, each sample weighs .505: float rounding */
                assert_near(row_sum(r, 0, (uint64_t)b), .5 * (1 - .01) + .01, 1e-9, 0);
                assert_true(g == 0);
            }
            sum0 += g;
            sq0 += g * g;
        }
        assert_true(ndown > 40);
        if (kind == 1) {
            /* the bins are independent estimates of .14: within 5 standard
             * errors, from their spread (measured 6e-5; at most 0.01) */
            double m = sum0 / ndown, se = sqrt((sq0 / ndown - m * m) / (ndown - 1));
            print_message("diffuse transmission %.5f, expected .14 (se %.2g)\n", m, se);
            if (!(fabs(m - .14) <= 5 * se + 1e-9) || !(se < 0.01))
                fail_msg("transmitted %.5f vs .14 (se %.2g)", m, se);
        }
        lumx_trace_free(r);
        lumx_scene_free(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_basic),
        cmocka_unit_test(test_parse_errors),
        cmocka_unit_test(test_genbox),
        cmocka_unit_test(test_xform),
        cmocka_unit_test(test_bsdf_material),
        cmocka_unit_test(test_directive_and_points),
        cmocka_unit_test(test_geometry),
        cmocka_unit_test(test_direct_vs_lambert),
        cmocka_unit_test(test_rotation_and_determinism),
        cmocka_unit_test(test_window_checks),
        cmocka_unit_test(test_daylight_sums),
        cmocka_unit_test(test_furnace),
        cmocka_unit_test(test_daylight_materials),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    return rc;
}
