/* SPDX-License-Identifier: MIT */
/*
 * trace_err A B: errors of matrix A against a converged matrix B (both
 * Radiance float matrices, as `lumx convert --to float` writes them).
 * Prints three numbers:
 *   global   sqrt(sum (a-b)^2 / sum b^2) over all values
 *   row      RMS over rows (with a non-zero B row) of the relative error of
 *            the row vector, |a_r - b_r| / |b_r|: every sensor or pixel
 *            counts the same, as a viewer of the image sees it
 *   rowsum   RMS over rows of the relative error of the row sums (green)
 * Used by bench_trace.sh only.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static float *load(const char *path, long *nr, long *nc, long *ncomp)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char line[4096];
    *nr = *nc = -1;
    *ncomp = 1;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '\n')
            break;
        sscanf(line, "NROWS=%ld", nr);
        sscanf(line, "NCOLS=%ld", nc);
        sscanf(line, "NCOMP=%ld", ncomp);
    }
    if (*nr <= 0 || *nc <= 0) {
        fclose(f);
        return NULL;
    }
    size_t n = (size_t)(*nr * *nc * *ncomp);
    float *d = malloc(n * sizeof *d);
    if (d && fread(d, sizeof *d, n, f) != n) {
        free(d);
        d = NULL;
    }
    fclose(f);
    return d;
}

int main(int argc, char **argv)
{
    long ra, ca, ka, rb, cb, kb;
    if (argc != 3)
        return 2;
    float *a = load(argv[1], &ra, &ca, &ka), *b = load(argv[2], &rb, &cb, &kb);
    if (!a || !b || ra != rb || ca != cb || ka != kb) {
        fprintf(stderr, "trace_err: cannot read or shapes differ\n");
        return 1;
    }
    double gd = 0, gb = 0, rsum = 0, ssum = 0;
    long nrow = 0;
    for (long r = 0; r < ra; r++) {
        double d2 = 0, b2 = 0, sa = 0, sb = 0;
        for (long i = r * ca * ka; i < (r + 1) * ca * ka; i++) {
            double d = (double)a[i] - b[i];
            d2 += d * d;
            b2 += (double)b[i] * b[i];
        }
        for (long c = 0; c < ca; c++) {
            sa += a[(r * ca + c) * ka + (ka > 1)];
            sb += b[(r * ca + c) * ka + (ka > 1)];
        }
        gd += d2;
        gb += b2;
        if (b2 > 0) {
            rsum += d2 / b2;
            ssum += (sa - sb) * (sa - sb) / (sb * sb);
            nrow++;
        }
    }
    printf("%.3g %.3g %.3g\n", sqrt(gd / gb), nrow ? sqrt(rsum / nrow) : 0,
           nrow ? sqrt(ssum / nrow) : 0);
    free(a);
    free(b);
    return 0;
}
