/* SPDX-License-Identifier: MIT */
/*
 * Drawn previews (src/image/image_plot.c): round scales, layouts that keep
 * every item on the canvas and every label clear of the others, pictures
 * whose pixels are the bands of their values.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../../src/common/lumx_internal.h"
#include "../../src/image/plot_internal.h"
#include "lumx/lumx_image.h"
#include "testutil.h"

/* Every item lies on the canvas (strokes of 1 px reach half a pixel out of
 * their box, and text ink is antialiased over at most one more pixel: 1.5 px
 * of slack); every text has ink (a font was found); no two texts touch, and
 * no text lies on a picture, a band of the bar, a cap or a plan's cell
 * other than the one it names. */
static void check_fig(const plot_fig *f)
{
    const double slack = 1.5;
    assert_true(f->W >= 1 && f->H >= 1);
    for (size_t i = 0; i < f->n; i++) {
        const plot_item *p = &f->it[i];
        plot_box b = p->box;
        if (b.w < 0) {
            b.x += b.w;
            b.w = -b.w;
        }
        if (b.h < 0) {
            b.y += b.h;
            b.h = -b.h;
        }
        if (b.x < -slack || b.y < -slack || b.x + b.w > f->W + slack ||
            b.y + b.h > f->H + slack)
            fail_msg("item %zu (kind %d role %d \"%s\") at %g,%g %gx%g is off the %gx%g canvas", i,
                     p->kind, p->role, p->text, b.x, b.y, b.w, b.h, f->W, f->H);
        if (p->kind != PLOT_TEXT)
            continue;
        if (!(b.w > 0 && b.h > 0))
            fail_msg("text \"%s\" has no ink (no font?)", p->text);
        for (size_t j = 0; j < f->n; j++) {
            const plot_item *q = &f->it[j];
            if (j == i || !(q->kind == PLOT_TEXT || q->kind == PLOT_IMAGE || q->kind == PLOT_CAP ||
                            q->role == PLOT_ROLE_BAND ||
                            (q->role == PLOT_ROLE_CELL && p->role != PLOT_ROLE_VALUE)))
                continue;
            const plot_box *c = &q->box;
            if (b.x < c->x + c->w && c->x < b.x + b.w && b.y < c->y + c->h && c->y < b.y + b.h)
                fail_msg("text \"%s\" (%g,%g %gx%g) overlaps item %zu (kind %d \"%s\" %g,%g %gx%g)",
                         p->text, b.x, b.y, b.w, b.h, j, q->kind, q->text, c->x, c->y, c->w, c->h);
        }
        if (p->role == PLOT_ROLE_VALUE) {
            /* a value lies inside a cell */
            int inside = 0;
            for (size_t j = 0; j < f->n && !inside; j++) {
                const plot_box *c = &f->it[j].box;
                inside = f->it[j].role == PLOT_ROLE_CELL && b.x >= c->x && b.y >= c->y &&
                         b.x + b.w <= c->x + c->w && b.y + b.h <= c->y + c->h;
            }
            if (!inside)
                fail_msg("value \"%s\" is not inside a cell", p->text);
        }
    }
}

static size_t count_role(const plot_fig *f, plot_role r)
{
    size_t n = 0;
    for (size_t i = 0; i < f->n; i++)
        n += f->it[i].role == r;
    return n;
}

static const plot_item *find_role(const plot_fig *f, plot_role r, size_t k)
{
    for (size_t i = 0; i < f->n; i++)
        if (f->it[i].role == r && k-- == 0)
            return &f->it[i];
    return NULL;
}

static void test_scale(void **state)
{
    (void)state;
    plot_scale sc;
    /* linear: band widths of 1, 2, 2.5 or 5 times a power of ten */
    static const struct {
        double top;
        int n;
        const char *second, *last;
    } lin[] = {{2000, 10, "200", "2000"},  {5000, 10, "500", "5000"}, {1000, 10, "100", "1000"},
               {10000, 10, "1000", "10000"}, {0.5, 10, "0.05", "0.50"}, {2e6, 10, "2.0e5", "2.0e6"}, {250, 10, "25", "250"}};
    for (size_t k = 0; k < sizeof lin / sizeof *lin; k++) {
        assert_ok(plot_scale_make(&sc, lin[k].top, 0, 0));
        assert_int_equal(sc.n, lin[k].n);
        assert_string_equal(sc.text[1], lin[k].second);
        assert_string_equal(sc.text[sc.n], lin[k].last);
        assert_true(sc.edge[sc.n] == lin[k].top && sc.edge[0] == 0);
    }
    /* one format for every label: fixed decimals, no exponent beside digits */
    assert_ok(plot_scale_make(&sc, 10000, 0, 8));
    assert_string_equal(sc.text[7], "8750");
    assert_string_equal(sc.text[8], "10000");
    /* log: the 1-2-5 sequence over the decades */
    assert_ok(plot_scale_make(&sc, 2000, 2, 0));
    assert_int_equal(sc.n, 6);
    static const char *const l125[] = {"20", "50", "100", "200", "500", "1000", "2000"};
    for (int i = 0; i <= 6; i++)
        assert_string_equal(sc.text[i], l125[i]);
    /* log with a step count: equal steps, two significant digits of the smallest */
    assert_ok(plot_scale_make(&sc, 2000, 2, 8));
    assert_int_equal(sc.n, 8);
    assert_string_equal(sc.text[0], "20");
    assert_string_equal(sc.text[1], "36");
    assert_string_equal(sc.text[8], "2000");
    /* bands: the last edge not above, the top in the last band, above it over */
    assert_ok(plot_scale_make(&sc, 800, 0, 8));
    assert_int_equal(plot_scale_band(&sc, 0), 0);
    assert_int_equal(plot_scale_band(&sc, 99.9), 0);
    assert_int_equal(plot_scale_band(&sc, 100), 1);
    assert_int_equal(plot_scale_band(&sc, 800), 7);
    assert_int_equal(plot_scale_band(&sc, 800.5), 8);
    assert_int_equal(plot_scale_band(&sc, -5), 0);
    assert_int_equal(plot_scale_band(&sc, NAN), -1);
    assert_fails(plot_scale_make(&sc, 0, 0, 0), LUMX_EARG);
    assert_fails(plot_scale_make(&sc, INFINITY, 0, 0), LUMX_EARG);
}

static lumx_image *ramp_image(uint32_t w, uint32_t h, double top, uint64_t seed)
{
    lumx_image *im;
    assert_ok(lumx_image_new(&im, w, h, 1, NULL));
    im->units = LUMX_UNITS_ILLUMINANCE;
    uint64_t s = seed;
    for (size_t i = 0; i < (size_t)w * h; i++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        /* 0 .. 1.2 top: some pixels over the scale */
        im->data[i] = (float)((double)(s >> 11) / 9007199254740992.0 * 1.2 * top);
    }
    return im;
}

static uint32_t colour24(const plot_scale *sc, int band)
{
    double c[3];
    plot_scale_colour(sc, band, c);
    return (uint32_t)lrint(c[0] * 255) << 16 | (uint32_t)lrint(c[1] * 255) << 8 |
           (uint32_t)lrint(c[2] * 255);
}

/* cairo turns a colour given as doubles into 16 bits and then 8: one unit
 * either way from our rounding */
static int near24(uint32_t a, uint32_t b)
{
    for (int s = 0; s < 24; s += 8) {
        int d = (int)(a >> s & 255) - (int)(b >> s & 255);
        if (d < -1 || d > 1)
            return 0;
    }
    return 1;
}

static uint32_t px(const uint8_t *rgb, uint32_t W, double x, double y)
{
    const uint8_t *p = rgb + 3 * ((size_t)floor(y) * W + (size_t)floor(x));
    return (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
}

/* The picture's pixels on the canvas are the colours of their values'
 * bands, exactly (nearest-neighbour zoom at whole-pixel offsets), sampled at
 * the middle of each zoomed pixel; and the bar's bands are those colours. */
static void check_pixels(plot_fig *f, const plot_scale *sc, const lumx_image *im, double mult)
{
    uint8_t *rgb;
    uint32_t W, H;
    assert_ok(plot_fig_rgb(f, &rgb, &W, &H, NULL));
    assert_int_equal(W, (uint32_t)f->W);
    const plot_item *pic = find_role(f, PLOT_ROLE_PICTURE, 0);
    assert_non_null(pic);
    size_t bad = 0, over = 0;
    for (uint32_t y = 0; y < im->height; y++)
        for (uint32_t x = 0; x < im->width; x++) {
            double v = im->data[(size_t)y * im->width + x] * mult;
            int b = plot_scale_band(sc, v);
            over += b == sc->n;
            bad += px(rgb, W, pic->box.x + (x + 0.5) * pic->zx, pic->box.y + (y + 0.5) * pic->zy) !=
                   colour24(sc, b);
        }
    if (bad)
        fail_msg("%zu of %u pixels are not their band's colour", bad, im->width * im->height);
    if (im->width * im->height >= 100)
        assert_true(over > 0); /* the test picture has values over the top */
    for (size_t k = 0; k < count_role(f, PLOT_ROLE_BAND); k++) {
        const plot_item *b = find_role(f, PLOT_ROLE_BAND, k);
        assert_true(near24(px(rgb, W, b->box.x + b->box.w / 2, b->box.y + b->box.h / 2),
                           colour24(sc, (int)b->value)));
    }
    free(rgb);
}

static void test_picture_layout(void **state)
{
    (void)state;
    static const uint32_t sizes[][2] = {{1, 1},     {32, 21},  {160, 107}, {400, 300},
                                        {2000, 30}, {30, 2000}, {1200, 900}};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++)
        for (int lg = 0; lg < 2; lg++) {
            uint32_t w = sizes[k][0], h = sizes[k][1];
            lumx_image *im = ramp_image(w, h, 2000, k + 1);
            lumx_png_opts po = {.falsecolor = 1, .scale = 2000, .decades = lg ? 3 : 0,
                                .title = lg ? "Luminance at 15:00" : NULL};
            plot_fig f;
            plot_scale sc;
            assert_ok(plot_fig_init(&f));
            assert_ok(plot_picture_fig(&f, im, &po, &sc, NULL));
            check_fig(&f);
            const plot_item *pic = find_role(&f, PLOT_ROLE_PICTURE, 0);
            /* a small picture is shown larger, by a whole factor, up to
             * 1600 pixels across */
            assert_true(pic->zx == pic->zy && pic->zx == floor(pic->zx) && pic->zx >= 1);
            if (h < 240 && w * ceil(240.0 / h) <= 1600)
                assert_true(pic->box.h >= 240);
            assert_true(pic->box.w == w * pic->zx);
            /* the units, the top, the bottom and a label in between */
            assert_int_equal(count_role(&f, PLOT_ROLE_UNITS), 1);
            assert_true(count_role(&f, PLOT_ROLE_BARLABEL) >= 3);
            assert_string_equal(find_role(&f, PLOT_ROLE_BARLABEL, 0)->text, sc.text[sc.n]);
            assert_int_equal(count_role(&f, PLOT_ROLE_BAND), sc.n);
            /* the legend lies beside the picture */
            for (size_t i = 0; i < f.n; i++)
                if (f.it[i].role == PLOT_ROLE_BARLABEL || f.it[i].role == PLOT_ROLE_BAND)
                    assert_true(f.it[i].box.x >= pic->box.x + pic->box.w);
            if (w * h <= 160 * 107)
                check_pixels(&f, &sc, im, 1);
            plot_fig_free(&f);
            lumx_image_free(im);
        }
    /* 64 bands on a bar 240 pixels high: labels for some, none touching */
    {
        lumx_image *im = ramp_image(32, 21, 1000, 7);
        lumx_png_opts po = {.falsecolor = 1, .scale = 1000, .ndiv = 64};
        plot_fig f;
        plot_scale sc;
        assert_ok(plot_fig_init(&f));
        assert_ok(plot_picture_fig(&f, im, &po, &sc, NULL));
        check_fig(&f);
        size_t nl = count_role(&f, PLOT_ROLE_BARLABEL);
        assert_true(nl >= 5 && nl < 65);
        plot_fig_free(&f);
        lumx_image_free(im);
    }
    /* without a legend, the picture alone, pixel for pixel */
    lumx_image *im = ramp_image(8, 3, 800, 9);
    lumx_png_opts po = {.falsecolor = 1, .scale = 800, .legend = -1};
    plot_fig f;
    plot_scale sc;
    assert_ok(plot_fig_init(&f));
    assert_ok(plot_picture_fig(&f, im, &po, &sc, NULL));
    assert_true(f.W == 8 && f.H == 3 && f.n == 1);
    check_pixels(&f, &sc, im, 1);
    plot_fig_free(&f);
    lumx_image_free(im);
}

static void test_sheet_layout(void **state)
{
    (void)state;
    /* 5 pictures of 20 x 12, 3 across, 2 apart: a 64 x 26 image */
    lumx_image *im = ramp_image(64, 26, 1000, 3);
    const char *labels[5] = {"21 Dec 09:30", "21 Dec 10:30",
                             "a label far too long to stand under a picture this narrow, even in a small font", "x",
                             "21 Dec 13:30"};
    lumx_png_panels pn = {5, 3, 20, 12, 2, labels};
    lumx_png_opts po = {.falsecolor = 1, .scale = 1000, .panels = &pn};
    plot_fig f;
    plot_scale sc;
    assert_ok(plot_fig_init(&f));
    assert_ok(plot_picture_fig(&f, im, &po, &sc, NULL));
    check_fig(&f);
    assert_int_equal(count_role(&f, PLOT_ROLE_PICTURE), 5);
    assert_int_equal(count_role(&f, PLOT_ROLE_PANEL), 5);
    assert_int_equal(count_role(&f, PLOT_ROLE_UNITS), 1); /* one legend */
    for (size_t i = 0; i < 5; i++) {
        const plot_item *p = find_role(&f, PLOT_ROLE_PICTURE, i), *t = find_role(&f, PLOT_ROLE_PANEL, i);
        /* under its picture, centred on it, no wider than about it */
        assert_true(t->box.y >= p->box.y + p->box.h);
        assert_true(t->box.y < p->box.y + p->box.h + 2 * t->size);
        assert_true(fabs(t->box.x + t->box.w / 2 - (p->box.x + p->box.w / 2)) < 0.5 * p->box.w);
        assert_true(t->box.w <= p->box.w * 1.2);
        /* each shows its own picture of the sheet */
        assert_true(p->sx == (double)(i % 3) * 22 && p->sy == (double)(i / 3) * 14);
    }
    assert_non_null(strstr(find_role(&f, PLOT_ROLE_PANEL, 2)->text, "\xe2\x80\xa6"));
    plot_fig_free(&f);
    /* a title that is not UTF-8 (Latin-1 "Lichtst\xe4rke") is drawn, with '?' */
    lumx_png_opts pt = {.falsecolor = 1, .title = "Lichtst\xe4rke"};
    assert_ok(plot_fig_init(&f));
    assert_ok(plot_picture_fig(&f, im, &pt, &sc, NULL));
    check_fig(&f);
    assert_string_equal(find_role(&f, PLOT_ROLE_TITLE, 0)->text, "Lichtst?rke");
    plot_fig_free(&f);
    lumx_image_free(im);
}

static void test_heatmap_layout(void **state)
{
    (void)state;
    uint32_t days = 365, per_day = 24;
    double *cell = calloc((size_t)days * per_day, sizeof *cell);
    assert_non_null(cell);
    for (uint32_t k = 0; k < per_day; k++)
        for (uint32_t d = 0; d < days; d++)
            cell[(size_t)k * days + d] =
                k >= 7 && k < 18 ? 9000 * sin(M_PI * (k - 6.5) / 11.5) * (0.6 + 0.5 * cos(d / 58.1))
                                 : 0;
    cell[5] = NAN;
    lumx_png_opts po = {.label = "lux", .title = "Mean illuminance"};
    plot_fig f;
    plot_scale sc;
    assert_ok(plot_fig_init(&f));
    assert_ok(plot_heatmap_fig(&f, cell, days, per_day, 2026, &po, &sc, NULL));
    check_fig(&f);
    assert_int_equal(count_role(&f, PLOT_ROLE_AXIS), 12 + 5); /* months, 0:00..24:00 */
    assert_string_equal(find_role(&f, PLOT_ROLE_AXIS, 0)->text, "0:00");
    assert_string_equal(find_role(&f, PLOT_ROLE_AXIS, 5)->text, "Jan");
    assert_string_equal(find_role(&f, PLOT_ROLE_AXIS, 16)->text, "Dec");
    /* months left to right, each label inside its month's span */
    const plot_item *pic = find_role(&f, PLOT_ROLE_PICTURE, 0);
    for (int m = 0; m < 12; m++) {
        const plot_item *t = find_role(&f, PLOT_ROLE_AXIS, 5 + (size_t)m);
        double d0 = lumx_time_of(2026, m + 1, 1, 0) / 1440, d1 = m < 11 ? lumx_time_of(2026, m + 2, 1, 0) / 1440 : 365;
        assert_true(t->box.x >= pic->box.x + d0 * pic->zx && t->box.x + t->box.w <= pic->box.x + d1 * pic->zx);
    }
    /* the cells: day d across, step k up from the bottom */
    uint8_t *rgb;
    uint32_t W, H;
    assert_ok(plot_fig_rgb(&f, &rgb, &W, &H, NULL));
    size_t bad = 0;
    for (uint32_t k = 0; k < per_day; k++)
        for (uint32_t d = 0; d < days; d++)
            bad += px(rgb, W, pic->box.x + (d + 0.5) * pic->zx,
                      pic->box.y + (per_day - 1 - k + 0.5) * pic->zy) !=
                   colour24(&sc, plot_scale_band(&sc, cell[(size_t)k * days + d]));
    assert_int_equal(bad, 0);
    /* the automatic top: a round value above the 99th percentile (9000 x 1.1) */
    assert_true(sc.edge[sc.n] == 10000);
    free(rgb);
    plot_fig_free(&f);
    free(cell);
}

static void test_plan_layout(void **state)
{
    (void)state;
    /* 3 x 5 sensors 1 m apart, and a lone sensor half a cell off */
    double xy[32], v[16];
    for (int i = 0; i < 15; i++) {
        xy[2 * i] = 1 + i % 3;
        xy[2 * i + 1] = 1 + i / 3;
        v[i] = 100 - 6.5 * i;
    }
    for (int cells = 15; cells <= 16; cells++) {
        xy[30] = 4.5;
        xy[31] = 1.5;
        v[15] = 40;
        lumx_png_opts po = {.scale = 100, .ndiv = 10, .label = "%", .title = "DA300"};
        plot_fig f;
        plot_scale sc;
        assert_ok(plot_fig_init(&f));
        assert_ok(plot_plan_fig(&f, xy, v, (size_t)cells, &po, &sc));
        check_fig(&f);
        assert_int_equal(count_role(&f, PLOT_ROLE_CELL), cells);
        assert_int_equal(count_role(&f, PLOT_ROLE_VALUE), cells);
        assert_int_equal(count_role(&f, PLOT_ROLE_OVER), 0); /* no value above 100 % */
        /* x to the right, y up: sensor 1 right of sensor 0, sensor 3 above it */
        const plot_item *c0 = find_role(&f, PLOT_ROLE_CELL, 0), *c1 = find_role(&f, PLOT_ROLE_CELL, 1),
                        *c3 = find_role(&f, PLOT_ROLE_CELL, 3);
        assert_true(c1->box.x > c0->box.x && c1->box.y == c0->box.y);
        assert_true(c3->box.y < c0->box.y && c3->box.x == c0->box.x);
        /* to a thousandth of the scale, one format for all */
        assert_string_equal(find_role(&f, PLOT_ROLE_VALUE, 1)->text, "93.5");
        assert_string_equal(find_role(&f, PLOT_ROLE_VALUE, 0)->text, "100.0");
        uint8_t *rgb;
        uint32_t W, H;
        assert_ok(plot_fig_rgb(&f, &rgb, &W, &H, NULL));
        for (int i = 0; i < cells; i++) {
            const plot_item *c = find_role(&f, PLOT_ROLE_CELL, (size_t)i);
            /* a corner of the cell, clear of its printed value */
            assert_true(near24(px(rgb, W, c->box.x + 2, c->box.y + 2),
                               colour24(&sc, plot_scale_band(&sc, v[i]))));
        }
        free(rgb);
        plot_fig_free(&f);
    }
}

/* SVG and PDF come out as such, and a PNG is the figure's size. */
static void test_formats(void **state)
{
    (void)state;
    lumx_image *im = ramp_image(32, 21, 1000, 5);
    static const struct {
        lumx_image_format f;
        const char *magic;
    } fm[] = {{LUMX_IMG_PNG, "\x89PNG"}, {LUMX_IMG_SVG, "<?xml"}, {LUMX_IMG_PDF, "%PDF-"}};
    for (size_t k = 0; k < 3; k++) {
        lumx_png_opts po = {.falsecolor = 1, .format = fm[k].f};
        const char *p = tmp_path("fig.out");
        lumx_stream *s;
        assert_ok(lumx_stream_open_write(&s, p, 0));
        assert_ok(lumx_png_write(s, im, &po, NULL));
        assert_ok(lumx_stream_commit(s));
        lumx_stream_close(s);
        size_t len;
        uint8_t *d = slurp_file(p, &len);
        assert_true(len > 200);
        assert_memory_equal(d, fm[k].magic, strlen(fm[k].magic));
        if (fm[k].f == LUMX_IMG_PNG) {
            uint8_t *rgb;
            uint32_t w, h;
            assert_ok(lumx_png_render(im, &po, &rgb, &w, &h, NULL));
            assert_int_equal((d[16] << 24 | d[17] << 16 | d[18] << 8 | d[19]), (int)w);
            assert_int_equal((d[20] << 24 | d[21] << 16 | d[22] << 8 | d[23]), (int)h);
            free(rgb);
        }
        free(d);
    }
    lumx_image_free(im);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scale),         cmocka_unit_test(test_picture_layout),
        cmocka_unit_test(test_sheet_layout),  cmocka_unit_test(test_heatmap_layout),
        cmocka_unit_test(test_plan_layout),   cmocka_unit_test(test_formats),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    lumx_plot_shutdown(); /* for valgrind: cairo's and fontconfig's caches */
    return rc;
}
