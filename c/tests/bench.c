/*
 * bench.c -- the timing program of benchmarks/c_core_bench.py: every update of a 3-axis tracker (or generator)
 * over a recorded signal, each timed with clock_gettime(CLOCK_MONOTONIC); prints the distribution in ns.
 *
 *     bench tracker   <signal.f64> <n> <dt> <v> <a> <j> [outputs.f64]
 *     bench generator <signal.f64> <n> <dt> <m1> <k1> <m2> <k2> <step> [outputs.f64]
 *
 * signal.f64: n x 3 doubles (native byte order). outputs.f64, when given: n x 9 doubles (x, dx, ddx per sample), for
 * the benchmark's check that the timed run computed the numba kernel's numbers. Printed: the mean wall ns per update,
 * the process CPU ns per update over the loop (timing calls included), p50, p99, p99.9, max, the clock's cost.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "refshaper.h"

static long ns_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long)ts.tv_sec * 1000000000L + ts.tv_nsec;
}

static long cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (long)ts.tv_sec * 1000000000L + ts.tv_nsec;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    int tracker = argc > 1 && strcmp(argv[1], "tracker") == 0;
    int need = tracker ? 8 : 10;
    long n, k, t0, t1, total = 0, overhead = 1L << 40, cpu0, cpu;
    double *signal, *out = NULL, dt, x[3], dx[3], ddx[3];
    long *ns;
    FILE *f;
    rs_tracker tr;
    rs_generator g;
    int rc;
    if (argc < need) {
        fprintf(stderr, "usage: see the comment at the top of bench.c\n");
        return 2;
    }
    n = atol(argv[3]);
    dt = atof(argv[4]);
    signal = malloc((size_t)n * 3 * sizeof(double)); /* the benchmark's arrays; the library allocates nothing */
    ns = malloc((size_t)n * sizeof(long));
    if (argc > need) {
        out = malloc((size_t)n * 9 * sizeof(double));
    }
    if (!signal || !ns || (argc > need && !out) || !(f = fopen(argv[2], "rb"))
        || fread(signal, sizeof(double), (size_t)n * 3, f) != (size_t)n * 3) {
        fprintf(stderr, "cannot read %ld samples of 3 axes from %s\n", n, argv[2]);
        return 2;
    }
    fclose(f);
    if (tracker) {
        double v[3], a[3], j[3];
        v[0] = v[1] = v[2] = atof(argv[5]);
        a[0] = a[1] = a[2] = atof(argv[6]);
        j[0] = j[1] = j[2] = atof(argv[7]);
        rc = rs_tracker_init(&tr, 3, v, a, j, dt, NULL);
    } else {
        rc = rs_generator_init(&g, 3, atof(argv[5]), atof(argv[6]), atof(argv[7]), atof(argv[8]), dt, atof(argv[9]),
                               signal);
    }
    if (rc != RS_OK) {
        fprintf(stderr, "init: %s\n", rs_strerror(rc));
        return 1;
    }
    for (k = 0; k < 1000; ++k) { /* the clock's own cost, subtracted from nothing, reported */
        t0 = ns_now();
        t1 = ns_now();
        if (t1 - t0 < overhead) {
            overhead = t1 - t0;
        }
    }
    cpu0 = cpu_now();
    for (k = 0; k < n; ++k) {
        const double *s = signal + 3 * k;
        t0 = ns_now();
        rc = tracker ? rs_tracker_update(&tr, s, x, dx, ddx) : rs_generator_update(&g, s, x, dx, ddx);
        t1 = ns_now();
        if (rc != RS_OK) {
            fprintf(stderr, "update %ld: %s\n", k, rs_strerror(rc));
            return 1;
        }
        ns[k] = t1 - t0;
        total += ns[k];
        if (out) {
            memcpy(out + 9 * k, x, sizeof x);
            memcpy(out + 9 * k + 3, dx, sizeof dx);
            memcpy(out + 9 * k + 6, ddx, sizeof ddx);
        }
    }
    cpu = cpu_now() - cpu0;
    if (out) {
        if (!(f = fopen(argv[need], "wb")) || fwrite(out, sizeof(double), (size_t)n * 9, f) != (size_t)n * 9) {
            fprintf(stderr, "cannot write %s\n", argv[need]);
            return 2;
        }
        fclose(f);
    }
    qsort(ns, (size_t)n, sizeof(long), cmp_long);
    printf("n %ld mean %.1f cpu %.1f p50 %ld p99 %ld p999 %ld max %ld clock %ld\n", n, (double)total / (double)n,
           (double)cpu / (double)n, ns[n / 2], ns[(long)(0.99 * (double)n)], ns[(long)(0.999 * (double)n)], ns[n - 1],
           overhead);
    free(signal);
    free(ns);
    free(out);
    return 0;
}
