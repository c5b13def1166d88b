/*
 * benchmarks/ik_loop.c: a batch IK kernel timed from C alone (no Python, no allocation
 * per call): N random joint vectors, their poses by the generated FK, then the
 * generated all-branch IK over them REPEATS times; prints the best ns per pose.
 *
 *   ik_loop N REPEATS                 the WV15's arm_ik (generated/wg_arm.c)
 *   ik_loop N REPEATS a1 a2 b c1 c2 c3 c4 sign1..sign6 offset1..offset6
 *                                     opw_ik (generated/wg_opw.c) for that arm (mm, rad)
 *   ik_loop N REPEATS track [...]     the same arm's on-track IK instead (arm_ik_on_track,
 *                                     opw_ik_on_track: the planner's per-sample IK, two
 *                                     branches), the base at a random track position
 *
 * Built and run by benchmarks/bench_arm.py against generated/wg_arm.c and wg_opw.c.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "wg_arm.h"
#include "wg_opw.h"

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e9 + t.tv_nsec;
}

int main(int argc, char **argv)
{
    const size_t n = argc > 1 ? (size_t)strtoul(argv[1], NULL, 10) : 100000;
    const int repeats = argc > 2 ? atoi(argv[2]) : 15;
    const int on_track = argc > 3 && strcmp(argv[3], "track") == 0;
    if (on_track) { /* drop the word: the arm's numbers follow as without it */
        for (int k = 3; k + 1 < argc; ++k) argv[k] = argv[k + 1];
        --argc;
    }
    const int is_opw = argc == 3 + 19;
    if (argc > 3 && !is_opw) {
        fprintf(stderr, "usage: ik_loop N REPEATS [track] [a1 a2 b c1 c2 c3 c4 signs[6] offsets[6]]\n");
        return 2;
    }
    double opw[7], joint_map[12];
    for (int k = 0; is_opw && k < 19; ++k) {
        const double v = strtod(argv[3 + k], NULL);
        if (k < 7) opw[k] = v; else joint_map[k - 7] = v;
    }
    double *q = malloc(n * 6 * sizeof *q), *T = malloc(n * 16 * sizeof *T);
    double *qs = malloc(n * 48 * sizeof *qs);
    int *status = malloc(n * 8 * sizeof *status);
    double *d = malloc(n * sizeof *d), *H = malloc(n * sizeof *H), *rho = malloc(n * sizeof *rho);
    if (!q || !T || !qs || !status || !d || !H || !rho) return 1;
    /* the track: base rotation identity, origin 0, axis y; the pose moved with the base */
    const double R_o[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0, 0, 0}, u[3] = {0, 1, 0};
    srand(1);
    for (size_t i = 0; i < n * 6; ++i) q[i] = (rand() / (double)RAND_MAX - 0.5) * 6.283185307179586;
    if (is_opw) weldgen_opw_fk_batch(n, q, opw, joint_map, T);
    else weldgen_arm_fk_batch(n, q, T);
    for (size_t i = 0; on_track && i < n; ++i) {
        d[i] = (rand() / (double)RAND_MAX - 0.5) * 4000.0;
        T[16 * i + 7] += d[i]; /* O_T_6 = O_T_B(d) B_T_6 with O_T_B(d) = Trans(d u) */
    }
    double best = 1e300;
    for (int r = 0; r <= repeats; ++r) { /* r = 0: warm-up, first touch */
        const double a = now_ns();
        if (on_track && is_opw)
            weldgen_opw_ik_on_track_batch(n, T, d, R_o, o, u, opw, joint_map, 1e-9, 1e-12, qs,
                                          status, H, rho);
        else if (on_track)
            weldgen_arm_ik_on_track_batch(n, T, d, R_o, o, u, 1e-9, 1e-12, qs, status, H, rho);
        else if (is_opw) weldgen_opw_ik_batch(n, T, opw, joint_map, 1e-9, 1e-12, qs, status);
        else weldgen_arm_ik_batch(n, T, 1e-9, 1e-12, qs, status);
        const double ns = (now_ns() - a) / (double)n;
        if (r > 0 && ns < best) best = ns;
    }
    printf("%.1f\n", best);
    free(q); free(T); free(qs); free(status); free(d); free(H); free(rho);
    return 0;
}
