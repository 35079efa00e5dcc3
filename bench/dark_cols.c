/* SPDX-License-Identifier: MIT */
/* dark_cols IN OUT: copy a 3-component Radiance float matrix (its header as
 * is), every second column (time step) zeroed: a sky matrix whose nights
 * are every other hour, for the benchmark of skipped work. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc != 3)
        return 2;
    FILE *in = fopen(argv[1], "rb"), *out = fopen(argv[2], "wb");
    if (!in || !out)
        return 1;
    char line[8192];
    long cols = 0;
    while (fgets(line, sizeof line, in)) {
        fputs(line, out);
        if (!strncmp(line, "NCOLS=", 6))
            cols = atol(line + 6);
        if (line[0] == '\n')
            break;
    }
    float *row = cols > 0 ? malloc((size_t)cols * 12) : NULL;
    if (!row)
        return 1;
    while (fread(row, 12, (size_t)cols, in) == (size_t)cols) {
        for (long j = 1; j < cols; j += 2)
            memset(row + 3 * j, 0, 12);
        if (fwrite(row, 12, (size_t)cols, out) != (size_t)cols)
            return 1;
    }
    free(row);
    return fclose(out) != 0 || ferror(in);
}
