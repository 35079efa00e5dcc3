/* SPDX-License-Identifier: MIT */
/* Pictures: RGBE encoding and decoding against Radiance's rules, the
 * run-length writer against a naive decoder and the packet rules, HDR and
 * EXR round trips, image sets as matrices and back, contact sheets, PNG,
 * view rays as a matrix, and bad input. */
#include <sys/stat.h>

#include "../../formats/fmt_rad.h"
#include "../../src/common/lumx_internal.h"
#include <openexr.h>

#include "lumx/lumx_image.h"
#include "testutil.h"

static lumx_image *make_image(uint32_t w, uint32_t h, uint64_t seed, int runs)
{
    lumx_image *im;
    assert_ok(lumx_image_new(&im, w, h, 3, NULL));
    for (size_t i = 0; i < (size_t)w * h * 3; i++) {
        /* runs: blocks of equal pixels, so the RLE writer has runs to find */
        uint64_t s = runs ? seed + i / (3 * (1 + (i / 3) % 7)) : seed + i;
        double u = (double)(test_rand(&s) >> 11) / 9007199254740992.0;
        im->data[i] = (float)(u * 100 * pow(10, -3 * u));
    }
    return im;
}

static void test_rgbe_rules(void **state)
{
    (void)state;
    uint8_t b[4];
    float c[3];
    /* formats/radiance.md §2.2: 1.0 = 0.5 * 2^1: mantissa 128, exponent 129 */
    float one[3] = {1, 0.5f, 0.25f};
    assert_ok(lumx_rgbe_encode(one, b));
    assert_int_equal(b[0], 128);
    assert_int_equal(b[1], 64);
    assert_int_equal(b[2], 32);
    assert_int_equal(b[3], 129);
    /* decoding adds 0.5 even to a zero mantissa */
    uint8_t p[4] = {200, 0, 0, 129};
    lumx_rgbe_decode(p, c);
    assert_near(c[0], 200.5 / 128, 0, 0);
    assert_near(c[1], 0.5 / 128, 0, 0);
    /* truncation: 0.999 * 256 / 2^0 ... a value just below a mantissa step */
    float t[3] = {(float)(129.99 / 256), 0, 0};
    assert_ok(lumx_rgbe_encode(t, b));
    assert_int_equal(b[0], 129);
    assert_int_equal(b[3], 128);
    /* tiny and negative values */
    float tiny[3] = {1e-33f, -5, 0};
    assert_ok(lumx_rgbe_encode(tiny, b));
    assert_true(b[0] == 0 && b[3] == 0);
    float neg[3] = {-1, 2, 0};
    assert_ok(lumx_rgbe_encode(neg, b));
    assert_int_equal(b[0], 0);
    assert_int_equal(b[1], 128);
    float big[3] = {3e38f, 0, 0};
    assert_fails(lumx_rgbe_encode(big, b), LUMX_ERANGE);
    float nan3[3] = {NAN, 0, 0};
    assert_fails(lumx_rgbe_encode(nan3, b), LUMX_ERANGE);
    /* every exponent and mantissa: decode(encode(decode(x))) == decode(x),
     * and the decoded value lies in [m, m+1) * 2^(E-136) */
    for (int e = 100; e < 160; e++)
        for (int m = 128; m < 256; m++) {
            uint8_t q[4] = {(uint8_t)m, (uint8_t)(m / 2), 7, (uint8_t)e}, r[4];
            lumx_rgbe_decode(q, c);
            assert_ok(lumx_rgbe_encode(c, r));
            assert_memory_equal(q, r, 4);
        }
}

/* Decode one RLE scanline with the rules of §2.3 (independent of the
 * library's reader). */
static size_t naive_decode(const uint8_t *in, size_t n, uint32_t w, uint8_t *px)
{
    if (w < 17 || w > 0x7fff) {
        memcpy(px, in, 4 * (size_t)w);
        return 4 * (size_t)w;
    }
    assert_true(n >= 4 && in[0] == 2 && in[1] == 2 && ((in[2] << 8) | in[3]) == (int)w);
    size_t at = 4;
    for (int c = 0; c < 4; c++) {
        uint32_t i = 0;
        while (i < w) {
            uint8_t code = in[at++];
            if (code > 128) {
                /* runs the writer emits are 2..127 long */
                assert_true(code - 128 >= 2 && code - 128 <= 127);
                for (int k = 0; k < code - 128; k++)
                    px[4 * (i++) + (size_t)c] = in[at];
                at++;
            } else {
                assert_true(code >= 1);
                for (int k = 0; k < code; k++)
                    px[4 * (i++) + (size_t)c] = in[at++];
            }
            assert_true(i <= w);
        }
    }
    return at;
}

static void test_rle_writer(void **state)
{
    (void)state;
    uint64_t seed = 3;
    static const uint32_t widths[] = {1, 16, 17, 18, 127, 128, 129, 300, 1000};
    for (size_t wi = 0; wi < sizeof widths / sizeof *widths; wi++) {
        uint32_t w = widths[wi];
        uint8_t *px = malloc(4 * (size_t)w), *back = malloc(4 * (size_t)w);
        uint8_t *enc = malloc(lumx_hdr_scanline_bound(w));
        for (int pass = 0; pass < 20; pass++) {
            for (uint32_t i = 0; i < w; i++) {
                uint64_t r = test_rand(&seed);
                /* a mix of long runs, short runs and noise */
                int mode = pass % 4;
                for (int c = 0; c < 4; c++)
                    px[4 * i + (size_t)c] =
                        mode == 0 ? (uint8_t)r
                        : mode == 1 ? (uint8_t)((i / (1 + (r % 5 == 0) * 3)) & 3)
                        : mode == 2 ? (uint8_t)(i / 200)
                                    : (uint8_t)((r >> (8 * c)) % 3);
            }
            size_t n = lumx_hdr_encode_scanline(px, w, enc);
            assert_true(n <= lumx_hdr_scanline_bound(w));
            assert_int_equal(naive_decode(enc, n, w, back), n);
            assert_memory_equal(px, back, 4 * (size_t)w);
            /* and our reader agrees (flat scanlines of arbitrary bytes may
             * hold (1,1,1,n), an old-style repeat: only for RLE widths) */
            if (w < 17)
                continue;
            lumx_stream *s;
            assert_ok(lumx_stream_open_mem(&s, enc, n, "scan"));
            assert_ok(lumx_hdr_read_scanline(s, back, w, "scan", 0));
            assert_memory_equal(px, back, 4 * (size_t)w);
            lumx_stream_close(s);
        }
        /* a constant scanline: runs of 127 then the rest, per plane */
        memset(px, 9, 4 * (size_t)w);
        size_t n = lumx_hdr_encode_scanline(px, w, enc);
        /* per plane: w/127 runs of 127, then the rest as one run, short
         * run or 1-byte literal: 2 bytes each */
        if (w >= 17)
            assert_int_equal(n, 4 + 4 * (2 * (w / 127) + (w % 127 ? 2 : 0)));
        free(px);
        free(back);
        free(enc);
    }
}

/* §2.3's packet choices on hand-made planes. */
static void test_rle_packets(void **state)
{
    (void)state;
    /* 20 pixels, plane 0: 5 x A, 2 x B, 13 x C -> run(5,A) short(2,B) run(13,C);
     * planes 1-3 constant. */
    uint8_t px[80], enc[200];
    for (int i = 0; i < 20; i++) {
        px[4 * i] = i < 5 ? 'A' : i < 7 ? 'B' : 'C';
        px[4 * i + 1] = px[4 * i + 2] = px[4 * i + 3] = 1;
    }
    size_t n = lumx_hdr_encode_scanline(px, 20, enc);
    static const uint8_t want0[] = {2, 2, 0, 20, 128 + 5, 'A', 128 + 2, 'B', 128 + 13, 'C'};
    assert_memory_equal(enc, want0, sizeof want0);
    assert_int_equal(n, sizeof want0 + 3 * 2);
    /* a literal stretch then a run: A B C D E then 15 x F -> lit(5) run(15) */
    for (int i = 0; i < 20; i++)
        px[4 * i] = i < 5 ? (uint8_t)('A' + i) : 'F';
    n = lumx_hdr_encode_scanline(px, 20, enc);
    static const uint8_t want1[] = {2, 2, 0, 20, 5, 'A', 'B', 'C', 'D', 'E', 128 + 15, 'F'};
    assert_memory_equal(enc, want1, sizeof want1);
    /* a short run is a packet only when it is the whole gap before a run
     * (or the end): A A A then 17 different bytes is one literal of 20 */
    for (int i = 0; i < 20; i++)
        px[4 * i] = i < 3 ? 'A' : (uint8_t)('B' + i);
    n = lumx_hdr_encode_scanline(px, 20, enc);
    static const uint8_t want2[] = {2, 2, 0, 20, 20, 'A', 'A', 'A', 'B' + 3};
    assert_memory_equal(enc, want2, sizeof want2);
    /* A A A then a run of 4: short run packet, then the run */
    for (int i = 0; i < 20; i++)
        px[4 * i] = i < 3 ? 'A' : i < 7 ? 'B' : (uint8_t)('C' + i);
    n = lumx_hdr_encode_scanline(px, 20, enc);
    static const uint8_t want3[] = {2, 2, 0, 20, 128 + 3, 'A', 128 + 4, 'B', 13, 'C' + 7};
    assert_memory_equal(enc, want3, sizeof want3);
}

static lumx_image *roundtrip_hdr(const lumx_image *im, const lumx_image_wopts *wo, size_t *len)
{
    const char *p = tmp_path("rt.hdr");
    lumx_stream *s;
    assert_ok(lumx_stream_open_write(&s, p, 0));
    assert_ok(lumx_hdr_write(s, im, wo));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    struct stat sb;
    stat(p, &sb);
    if (len)
        *len = (size_t)sb.st_size;
    lumx_image *back;
    assert_ok(lumx_image_read(&back, p, NULL));
    return back;
}

static void test_hdr_roundtrip(void **state)
{
    (void)state;
    for (int runs = 0; runs < 2; runs++)
        for (int flat = 0; flat < 2; flat++) {
            lumx_image *im = make_image(37, 11, 5, runs);
            assert_ok(lumx_image_set_view(im, "-vtv -vp 1 2 3 -vd 0 1 0 -vh 60 -vv 40"));
            im->units = LUMX_UNITS_RADIANCE;
            im->pixaspect = 1.5;
            lumx_image_wopts wo = {.flat = flat};
            size_t len;
            lumx_image *back = roundtrip_hdr(im, &wo, &len);
            assert_int_equal(back->width, 37);
            assert_int_equal(back->height, 11);
            assert_int_equal(back->units, LUMX_UNITS_RADIANCE);
            assert_near(back->pixaspect, 1.5, 0, 0); /* exact: 1.5 prints exactly */
            assert_non_null(back->view);
            assert_non_null(strstr(back->view, "-vh 60"));
            for (size_t i = 0; i < (size_t)37 * 11 * 3; i += 3) {
                /* RGBE: 8-bit mantissa of the largest component, truncation
                 * then +0.5 on decoding: |error| <= 0.5/128 of the max */
                double mx = fmax(im->data[i], fmax(im->data[i + 1], im->data[i + 2]));
                for (int k = 0; k < 3; k++)
                    assert_near(back->data[i + k], im->data[i + k], 0, mx / 256 + 1e-30);
                /* decode(encode(x)) is a fixed point after one trip */
                uint8_t a[4], b[4];
                assert_ok(lumx_rgbe_encode(back->data + i, a));
                float tmp[3];
                lumx_rgbe_decode(a, tmp);
                assert_ok(lumx_rgbe_encode(tmp, b));
                assert_memory_equal(a, b, 4);
            }
            if (flat)
                assert_true(len > 37 * 11 * 4);
            lumx_image_free(back);
            lumx_image_free(im);
        }
    /* XYZ pictures keep their format; exposure is divided out on reading */
    lumx_image *im = make_image(20, 3, 9, 0);
    im->comps = LUMX_COMPS_XYZ;
    lumx_image_wopts wo = {.exposure = 4};
    lumx_image *back = roundtrip_hdr(im, &wo, NULL);
    assert_int_equal(back->comps, LUMX_COMPS_XYZ);
    for (size_t i = 0; i < 60 * 3; i++) {
        /* the error bound is set by the largest component of the pixel */
        size_t p0 = i - i % 3;
        double mx = fmax(im->data[p0], fmax(im->data[p0 + 1], im->data[p0 + 2]));
        assert_near(back->data[i], im->data[i], 0, mx / 256 + 1e-30);
    }
    lumx_image_free(back);
    lumx_image_free(im);
}

/* A picture read as a matrix (lumx_open: convert, matmul of pictures)
 * decodes each byte as Radiance does, (m + 0.5) 2^(E-136), exactly as the
 * picture reader: bytes written by hand, values known (§2.2).  A round trip
 * cannot tell: re-encoding truncates m + 0.5 back to m. */
static void test_rgbe_matrix_decode(void **state)
{
    (void)state;
    static const char head[] = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 3\n";
    /* three pixels, flat (fewer than 8 per scanline: no run-length) */
    static const uint8_t px[12] = {200, 100, 0, 129, 128, 255, 1, 136, 7, 9, 11, 0};
    const float want[9] = {200.5f / 128, 100.5f / 128, 0.5f / 128, 128.5f, 255.5f, 1.5f, 0, 0, 0};
    const char *p = tmp_path("hand.hdr");
    uint8_t buf[sizeof head - 1 + sizeof px];
    memcpy(buf, head, sizeof head - 1);
    memcpy(buf + sizeof head - 1, px, sizeof px);
    write_file(p, buf, sizeof buf);
    lumx_source *s;
    assert_ok(lumx_open(&s, p, 0, NULL));
    assert_int_equal(lumx_source_header(s)->nrows, 1);
    assert_int_equal(lumx_source_header(s)->ncols, 3);
    float *d;
    lumx_opts o;
    lumx_opts_init(&o);
    assert_ok(lumx_source_slurp(s, LUMX_F32, &o, (void **)&d));
    lumx_source_free(s);
    lumx_image *im;
    assert_ok(lumx_image_read(&im, p, NULL));
    for (int i = 0; i < 9; i++) {
        /* the values are exact in float32: no tolerance */
        if (d[i] != want[i])
            fail_msg("value %d: %.9g, expected %.9g", i, d[i], want[i]);
        assert_true(im->data[i] == want[i]);
    }
    free(d);
    lumx_image_free(im);
}

/* The reference picture Radiance's dctimestep made: read it, re-encode it
 * with our writer, and the pixels (and, for run-length scanlines, the bytes)
 * must come back the same. */
static void test_reference_picture(void **state)
{
    (void)state;
    const char *sh = getenv("SHARED");
    char path[1024];
    snprintf(path, sizeof path, "%s/reference/room1/results/dec21_15h.hdr", sh ? sh : "");
    if (!sh || access(path, R_OK) != 0) {
        fprintf(stderr, "SKIPPED test_reference_picture: %s is not there\n", path);
        skip();
    }
    lumx_image *im;
    assert_ok(lumx_image_read(&im, path, NULL));
    assert_int_equal(im->width, 256);
    assert_int_equal(im->height, 256);
    /* its header names dctimestep */
    int found = 0;
    for (size_t i = 0; i < im->meta.n; i++)
        if (strstr(im->meta.v[i].val, "dctimestep"))
            found = 1;
    assert_true(found);
    /* the decoded values are (m + .5) 2^(E-136): re-encoding gives the same bytes */
    size_t len;
    lumx_image *back = roundtrip_hdr(im, NULL, &len);
    assert_memory_equal(im->data, back->data, (size_t)256 * 256 * 3 * sizeof(float));
    /* both files have the same pixel bytes: compare the data after the
     * resolution line */
    size_t la, lb;
    uint8_t *a = slurp_file(path, &la), *b = slurp_file(tmp_path("rt.hdr"), &lb);
    const uint8_t *da = (uint8_t *)strstr((char *)a, "\n-Y");
    const uint8_t *db = (uint8_t *)strstr((char *)b, "\n-Y");
    assert_non_null(da);
    assert_non_null(db);
    da = (const uint8_t *)memchr(da + 1, '\n', 40) + 1;
    db = (const uint8_t *)memchr(db + 1, '\n', 40) + 1;
    assert_int_equal(la - (size_t)(da - a), lb - (size_t)(db - b));
    assert_memory_equal(da, db, la - (size_t)(da - a));
    free(a);
    free(b);
    lumx_image_free(back);
    lumx_image_free(im);
}

static void exr_roundtrip(const lumx_image *im, const lumx_image_wopts *wo, double rtol)
{
    const char *p = tmp_path("rt.exr");
    lumx_stream *s;
    assert_ok(lumx_stream_open_write(&s, p, 0));
    assert_ok(lumx_exr_write(s, im, wo, NULL));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    lumx_image *back;
    assert_ok(lumx_image_read(&back, p, NULL));
    assert_int_equal(back->width, im->width);
    assert_int_equal(back->height, im->height);
    uint32_t k = wo->luminance ? 1 : im->ncomp;
    assert_int_equal(back->ncomp, k);
    for (size_t i = 0; i < (size_t)im->width * im->height; i++)
        for (uint32_t c = 0; c < k; c++) {
            double want = wo->luminance ? 0.265105820 * im->data[3 * i] +
                                              0.670105820 * im->data[3 * i + 1] +
                                              0.064788360 * im->data[3 * i + 2]
                                        : im->data[i * im->ncomp + c];
            double got = back->data[i * k + c];
            /* half: 11 significant bits (rel 2^-11) down to 2^-14, then
             * subnormal steps of 2^-24; lossy codecs get their own bound */
            assert_near(got, want, rtol, rtol < 1e-6 ? 0 : 6e-8);
        }
    if (im->view)
        assert_string_equal(back->view, im->view);
    assert_int_equal(back->units, im->units);
    lumx_image_free(back);
}

static void test_exr(void **state)
{
    (void)state;
    lumx_image *im = make_image(67, 45, 11, 1);
    assert_ok(lumx_image_set_view(im, "-vta -vp 0 0 1 -vd 0 1 0 -vh 180 -vv 180"));
    im->units = LUMX_UNITS_LUMINANCE;
    static const lumx_exr_compression lossless[] = {LUMX_EXR_NONE, LUMX_EXR_RLE, LUMX_EXR_ZIPS,
                                                    LUMX_EXR_ZIP, LUMX_EXR_PIZ};
    for (size_t i = 0; i < sizeof lossless / sizeof *lossless; i++)
        for (int fl = 0; fl < 2; fl++)
            for (uint32_t tile = 0; tile <= 16; tile += 16) {
                lumx_image_wopts wo = {.compression = lossless[i], .exr_float = fl, .tile = tile};
                exr_roundtrip(im, &wo, fl ? 0 : 1.0 / 2048);
            }
    /* pxr24 keeps 24-bit floats, 16 significant bits: rounding 2^-16 (measured
     * 0.95 of it), 2^-15 allowed; DWA is lossy (quantised DCT): a loose bound */
    lumx_image_wopts pxr = {.compression = LUMX_EXR_PXR24, .exr_float = 1};
    exr_roundtrip(im, &pxr, 1.0 / 32768);
    lumx_image_wopts y = {.compression = LUMX_EXR_ZIP, .luminance = 1, .exr_float = 1};
    /* Y is computed in double and rounded to float once: 2^-24 (these grey
     * pixels measure 2e-16: their weights sum to 1) */
    exr_roundtrip(im, &y, 0x1p-24);
    int maj, min, pat;
    exr_get_library_version(&maj, &min, &pat, NULL);
    for (int dw = LUMX_EXR_DWAA; dw <= LUMX_EXR_DWAB; dw++) {
        lumx_image_wopts wo = {.compression = (lumx_exr_compression)dw};
        const char *p = tmp_path("dwa.exr");
        lumx_stream *s;
        assert_ok(lumx_stream_open_write(&s, p, 0));
        if (maj == 3 && min < 2) {
            /* OpenEXRCore 3.1 cannot encode DWA: a clear refusal */
            assert_fails(lumx_exr_write(s, im, &wo, NULL), LUMX_ENOTSUP);
            assert_non_null(strstr(lumx_errmsg(), "DWA"));
            lumx_stream_close(s);
            continue;
        }
        assert_ok(lumx_exr_write(s, im, &wo, NULL));
        assert_ok(lumx_stream_commit(s));
        lumx_stream_close(s);
        lumx_image *back;
        assert_ok(lumx_image_read(&back, p, NULL));
        double num = 0, den = 0;
        for (size_t k = 0; k < (size_t)67 * 45 * 3; k++) {
            num += pow(back->data[k] - im->data[k], 2);
            den += pow(im->data[k], 2);
        }
        /* DWA at the default quality on noise: a few percent rms */
        assert_true(sqrt(num / den) < 0.1);
        lumx_image_free(back);
    }
    /* half clamps beyond 65504 instead of overflowing */
    im->data[0] = 1e6f;
    lumx_image_wopts h = {.compression = LUMX_EXR_ZIP};
    const char *p = tmp_path("clamp.exr");
    lumx_stream *s;
    assert_ok(lumx_stream_open_write(&s, p, 0));
    assert_ok(lumx_exr_write(s, im, &h, NULL));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    lumx_image *back;
    assert_ok(lumx_image_read(&back, p, NULL));
    assert_near(back->data[0], 65504, 0, 0);
    lumx_image_free(back);
    lumx_image_free(im);
}

static void test_exr_multipart(void **state)
{
    (void)state;
    lumx_image *ims[3];
    for (int i = 0; i < 3; i++)
        ims[i] = make_image(20, 10, (uint64_t)i * 100, 0);
    const char *p = tmp_path("parts.exr");
    lumx_stream *s;
    lumx_image_wopts wo = {.compression = LUMX_EXR_ZIP, .exr_float = 1};
    assert_ok(lumx_stream_open_write(&s, p, 0));
    assert_ok(lumx_exr_write_parts(s, (const lumx_image *const *)ims, 3, NULL, &wo, NULL));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    for (int i = 0; i < 3; i++) {
        lumx_stream *r;
        assert_ok(lumx_stream_open_read(&r, p, 0));
        lumx_image *back;
        int np;
        assert_ok(lumx_exr_read_part(&back, r, i, &np, NULL));
        lumx_stream_close(r);
        assert_int_equal(np, 3);
        assert_memory_equal(back->data, ims[i]->data, 20 * 10 * 3 * sizeof(float));
        lumx_image_free(back);
    }
    for (int i = 0; i < 3; i++)
        lumx_image_free(ims[i]);
}

static void write_hdr(const char *p, const lumx_image *im)
{
    lumx_stream *s;
    assert_ok(lumx_stream_open_write(&s, p, 0));
    assert_ok(lumx_hdr_write(s, im, NULL));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
}

/* Pictures -> matrix -> pictures, through a pattern, with a mixed set of
 * HDR and EXR inputs. */
static void test_sets(void **state)
{
    (void)state;
    const uint32_t W = 23, H = 9, N = 5;
    lumx_image *ims[5];
    char pat[600];
    snprintf(pat, sizeof pat, "%s", tmp_path("win_%03d.hdr"));
    for (uint32_t i = 0; i < N; i++) {
        ims[i] = make_image(W, H, 1000 + i, i % 2);
        if (i == 0)
            assert_ok(lumx_image_set_view(ims[0], "-vtv -vp 1 1 1 -vd 0 1 0 -vh 50 -vv 20"));
        char name[700];
        assert_ok(lumx_pattern_format(pat, i, name, sizeof name));
        write_hdr(name, ims[i]);
        /* keep what the files hold (RGBE-rounded) to compare against */
        lumx_image *back;
        assert_ok(lumx_image_read(&back, name, NULL));
        lumx_image_free(ims[i]);
        ims[i] = back;
    }
    char **paths;
    size_t n;
    assert_ok(lumx_pattern_expand(pat, 0, &paths, &n));
    assert_int_equal(n, N);
    lumx_opts o;
    lumx_opts_init(&o);
    o.tile_rows = 2 * W; /* several row blocks */
    lumx_source *src;
    assert_ok(lumx_images_source_new(&src, (const char *const *)paths, n, &o));
    lumx_paths_free(paths, n);
    assert_int_equal(lumx_source_header(src)->nrows, W * H);
    assert_int_equal(lumx_source_header(src)->ncols, N);
    assert_int_equal(lumx_source_header(src)->rows.kind, LUMX_AXIS_PIXEL);
    assert_non_null(strstr(lumx_source_header(src)->rows.view, "-vh 50"));
    float *m;
    assert_ok(lumx_source_slurp(src, LUMX_F32, &o, (void **)&m));
    for (uint32_t p = 0; p < W * H; p++)
        for (uint32_t i = 0; i < N; i++)
            for (int k = 0; k < 3; k++)
                assert_true(m[((size_t)p * N + i) * 3 + (size_t)k] == ims[i]->data[(size_t)p * 3 + (size_t)k]);
    lumx_source_free(src);

    /* and back: the matrix as frames, selected columns */
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = W * H;
    h.ncols = N;
    h.ncomp = 3;
    h.dtype = LUMX_F32;
    h.rows.kind = LUMX_AXIS_PIXEL;
    h.rows.width = W;
    h.rows.height = H;
    lumx_header_default_tiles(&h, 0);
    lumx_source *ms;
    assert_ok(lumx_mem_source_new(&ms, &h, m, 1, "matrix"));
    lumx_header_free(&h);
    lumx_range sel[2] = {{1, 2}, {4, 1}};
    char opat[600];
    snprintf(opat, sizeof opat, "%s", tmp_path("out_%02d.exr"));
    lumx_frames_opts fo = {.pattern = opat, .sel = sel, .nsel = 2};
    fo.w.exr_float = 1;
    fo.w.compression = LUMX_EXR_ZIP;
    uint64_t nw;
    assert_ok(lumx_frames_write(ms, &fo, &o, &nw));
    assert_int_equal(nw, 3);
    static const int want[] = {1, 2, 4};
    for (int j = 0; j < 3; j++) {
        char name[700];
        assert_ok(lumx_pattern_format(opat, (uint64_t)want[j], name, sizeof name));
        lumx_image *back;
        assert_ok(lumx_image_read(&back, name, NULL));
        assert_memory_equal(back->data, ims[want[j]]->data, (size_t)W * H * 3 * sizeof(float));
        lumx_image_free(back);
    }
    char none[700];
    assert_ok(lumx_pattern_format(opat, 0, none, sizeof none));
    assert_int_not_equal(access(none, F_OK), 0);

    /* contact sheet: 3 columns, 2 across, shrink 1, gap 1 */
    uint64_t cols[3] = {0, 3, 4};
    lumx_image *sheet;
    assert_ok(lumx_sheet_make(&sheet, NULL, ms, cols, 3, 0, 0, 2, 1, 1, &o));
    assert_int_equal(sheet->width, 2 * W + 1);
    assert_int_equal(sheet->height, 2 * H + 1);
    /* the third picture sits bottom-left */
    assert_true(sheet->data[((size_t)(H + 1) * sheet->width) * 3] == ims[4]->data[0]);
    assert_true(sheet->data[(size_t)(W + 1) * 3] == ims[3]->data[0]);
    assert_true(sheet->data[(size_t)W * 3] == 0); /* the gap */
    lumx_image_free(sheet);
    /* shrink 2: box averages */
    assert_ok(lumx_sheet_make(&sheet, NULL, ms, cols, 1, 0, 0, 0, 2, 0, &o));
    assert_int_equal(sheet->width, W / 2);
    double avg = (ims[0]->data[0] + ims[0]->data[3] + ims[0]->data[W * 3] + ims[0]->data[W * 3 + 3]) / 4;
    assert_near(sheet->data[0], avg, 0x1p-24, 0); /* one float rounding of the mean */
    lumx_image_free(sheet);
    lumx_source_free(ms);

    /* a picture of another size in the set is an error naming it */
    lumx_image *odd = make_image(W + 1, H, 1, 0);
    char name[700];
    assert_ok(lumx_pattern_format(pat, N, name, sizeof name));
    write_hdr(name, odd);
    lumx_image_free(odd);
    assert_ok(lumx_pattern_expand(pat, 0, &paths, &n));
    assert_int_equal(n, N + 1);
    assert_fails(lumx_images_source_new(&src, (const char *const *)paths, n, &o), LUMX_EDIM);
    assert_non_null(strstr(lumx_errmsg(), "win_005.hdr"));
    lumx_paths_free(paths, n);
    /* patterns matching nothing, or with a bad conversion */
    assert_fails(lumx_pattern_expand(tmp_path("nothing_%d.hdr"), 0, &paths, &n), LUMX_EIO);
    assert_non_null(strstr(lumx_errmsg(), "matches no file"));
    assert_fails(lumx_pattern_expand(pat, 9, &paths, &n), LUMX_EIO);
    assert_fails(lumx_pattern_check("a_%s.hdr"), LUMX_EARG);
    assert_fails(lumx_pattern_check("a_%d_%d.hdr"), LUMX_EARG);
    assert_fails(lumx_pattern_check("a.hdr"), LUMX_EARG);
    char buf[64];
    assert_ok(lumx_pattern_format("f_%04d_100%%.exr", 42, buf, sizeof buf));
    assert_string_equal(buf, "f_0042_100%.exr");
    for (uint32_t i = 0; i < N; i++)
        lumx_image_free(ims[i]);
}

static void test_png(void **state)
{
    (void)state;
    lumx_image *im = make_image(40, 30, 2, 0);
    im->units = LUMX_UNITS_ILLUMINANCE;
    for (int fc = 0; fc < 2; fc++) {
        lumx_png_opts po = {.falsecolor = fc, .decades = fc ? 3 : 0};
        uint8_t *rgb;
        uint32_t w, h;
        assert_ok(lumx_png_render(im, &po, &rgb, &w, &h, NULL));
        assert_true(w >= 40 && h >= 30);
        if (fc)
            assert_true(w > 40); /* the legend */
        free(rgb);
        /* the files (PNG, SVG, PDF) are tests/unit/test_plot's */
    }
    /* false colour is monotone: brighter pixels land in higher bands */
    lumx_image *ramp;
    assert_ok(lumx_image_new(&ramp, 8, 1, 1, NULL));
    for (int i = 0; i < 8; i++)
        ramp->data[i] = (float)(i + 0.5) * 100;
    lumx_png_opts po = {.falsecolor = 1, .scale = 800, .ndiv = 8, .legend = -1};
    uint8_t *rgb;
    uint32_t w, h;
    assert_ok(lumx_png_render(ramp, &po, &rgb, &w, &h, NULL));
    assert_int_equal(w, 8);
    for (int i = 1; i < 8; i++)
        assert_memory_not_equal(rgb + 3 * (i - 1), rgb + 3 * i, 3);
    free(rgb);
    lumx_image_free(ramp);
    lumx_image_free(im);
}

static void test_rays_source(void **state)
{
    (void)state;
    lumx_view v;
    lumx_view_init(&v);
    assert_ok(lumx_view_parse(&v, "-vta -vh 300 -vv 300 -vd 0 1 0", 1, NULL));
    assert_ok(lumx_view_setup(&v));
    lumx_source *s;
    assert_ok(lumx_rays_source_new(&s, &v, 9, 7, LUMX_F64));
    assert_int_equal(lumx_source_header(s)->nrows, 63);
    assert_int_equal(lumx_source_header(s)->ncols, 2);
    double *d;
    assert_ok(lumx_source_slurp(s, LUMX_F64, NULL, (void **)&d));
    for (uint64_t p = 0; p < 63; p++) {
        double o[3], dir[3];
        int has = lumx_view_pixel_ray(&v, 9, 7, p, o, dir);
        assert_memory_equal(d + p * 6, o, sizeof o);
        assert_memory_equal(d + p * 6 + 3, dir, sizeof dir);
        if (!has)
            assert_true(d[p * 6 + 3] == 0 && d[p * 6 + 4] == 0 && d[p * 6 + 5] == 0);
    }
    /* corners of a 300 degree fisheye have no ray */
    assert_true(d[3] == 0 && d[4] == 0 && d[5] == 0);
    free(d);
    lumx_source_free(s);
}

static void test_bad_pictures(void **state)
{
    (void)state;
    lumx_image *im = make_image(40, 8, 4, 1);
    const char *p = tmp_path("good.hdr");
    write_hdr(p, im);
    size_t len;
    uint8_t *d = slurp_file(p, &len);
    /* truncated in the pixels */
    const char *t = tmp_path("trunc.hdr");
    write_file(t, d, len - 20);
    lumx_image *back;
    assert_fails(lumx_image_read(&back, t, NULL), LUMX_ETRUNC);
    assert_non_null(strstr(lumx_errmsg(), "trunc.hdr"));
    /* a corrupt run-length marker */
    const uint8_t *dat = (uint8_t *)strstr((char *)d, "\n-Y");
    dat = (const uint8_t *)memchr(dat + 1, '\n', 40) + 1;
    size_t off = (size_t)(dat - d);
    d[off + 3] ^= 0x10; /* scanline length no longer 40 */
    const char *c = tmp_path("corrupt.hdr");
    write_file(c, d, len);
    assert_fails(lumx_image_read(&back, c, NULL), LUMX_EFORMAT);
    assert_non_null(strstr(lumx_errmsg(), "corrupt.hdr"));
    free(d);
    /* an EXR cut short */
    const char *e = tmp_path("good.exr");
    lumx_stream *s;
    lumx_image_wopts wo = {.compression = LUMX_EXR_ZIP};
    assert_ok(lumx_stream_open_write(&s, e, 0));
    assert_ok(lumx_exr_write(s, im, &wo, NULL));
    assert_ok(lumx_stream_commit(s));
    lumx_stream_close(s);
    d = slurp_file(e, &len);
    for (size_t cut = 8; cut < len; cut += len / 7) {
        const char *te = tmp_path("trunc.exr");
        write_file(te, d, cut);
        assert_true(lumx_image_read(&back, te, NULL) < 0);
        assert_non_null(strstr(lumx_errmsg(), "trunc.exr"));
    }
    free(d);
    /* not a picture */
    const char *np = tmp_path("matrix.mtx");
    write_file(np, "#?RADIANCE\nFORMAT=ascii\n\n1 2 3\n", 31);
    assert_fails(lumx_image_read(&back, np, NULL), LUMX_EFORMAT);
    lumx_image_free(im);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rgbe_rules),        cmocka_unit_test(test_rle_writer),
        cmocka_unit_test(test_rgbe_matrix_decode),
        cmocka_unit_test(test_rle_packets),       cmocka_unit_test(test_hdr_roundtrip),
        cmocka_unit_test(test_reference_picture), cmocka_unit_test(test_exr),
        cmocka_unit_test(test_exr_multipart),     cmocka_unit_test(test_sets),
        cmocka_unit_test(test_png),               cmocka_unit_test(test_rays_source),
        cmocka_unit_test(test_bad_pictures),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tmp_cleanup();
    lumx_plot_shutdown(); /* for valgrind: cairo's and fontconfig's caches */
    return rc;
}
