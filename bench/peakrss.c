/* SPDX-License-Identifier: MIT */
/* peakrss CMD ARGS...: run a command, then print its wall time and peak
 * resident set size to stderr as "peakrss: <seconds> s <MiB> MiB". */
#include <stdio.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc < 2)
        return 2;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pid = fork();
    if (pid == 0) {
        execvp(argv[1], argv + 1);
        _exit(127);
    }
    int st;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) < 0)
        return 1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double s = (double)(t1.tv_sec - t0.tv_sec) + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-9;
    fprintf(stderr, "peakrss: %.3f s %.1f MiB\n", s, (double)ru.ru_maxrss / 1024.0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}
