/*
 * benchmarks/ik_loop.c: the batch IK kernel timed from C alone (no Python, no
 * allocation per call): N random poses by the generated FK, then the generated
 * all-branch IK over them REPEATS times; prints the best ns per pose.
 * Built and run by benchmarks/bench_arm.py against generated/wg_arm.c.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "wg_arm.h"

int main(int argc, char **argv)
{
    const size_t n = argc > 1 ? (size_t)strtoul(argv[1], NULL, 10) : 100000;
    const int repeats = argc > 2 ? atoi(argv[2]) : 15;
    double *q = malloc(n * 6 * sizeof *q), *T = malloc(n * 16 * sizeof *T);
    double *qs = malloc(n * 48 * sizeof *qs);
    int *status = malloc(n * 8 * sizeof *status);
    if (!q || !T || !qs || !status) return 1;
    srand(1);
    for (size_t i = 0; i < n * 6; ++i) q[i] = (rand() / (double)RAND_MAX - 0.5) * 6.283185307179586;
    weldgen_arm_fk_batch(n, q, T);
    weldgen_arm_ik_batch(n, T, 1e-9, 1e-12, qs, status); /* warm-up, first touch */
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        weldgen_arm_ik_batch(n, T, 1e-9, 1e-12, qs, status);
        clock_gettime(CLOCK_MONOTONIC, &b);
        const double ns = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / (double)n;
        if (ns < best) best = ns;
    }
    printf("%.1f\n", best);
    free(q); free(T); free(qs); free(status);
    return 0;
}
