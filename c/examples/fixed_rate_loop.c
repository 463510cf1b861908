/*
 * fixed_rate_loop.c -- the loop a flight engineer copies: read setpoints, shape them, write the reference.
 *
 * Every period dt the loop takes the latest setpoint (here: the next line of stdin, "x y z" in metres; "nan" in a
 * field when a source drops out), passes it through the tracking generator and writes the shaped reference
 * "x y z vx vy vz ax ay az" to stdout, within the vehicle's velocity, acceleration and jerk limits whatever the
 * setpoints do. With --realtime it sleeps until each period's deadline (clock_nanosleep on CLOCK_MONOTONIC,
 * absolute time, so the period does not drift); without, it runs as fast as the input comes (for tests and replay).
 *
 *     make -C c fixed_rate_loop
 *     printf '0 0 0\n1 0 0\n' | c/fixed_rate_loop [--realtime] [dt v_max accel_max jerk_max]
 *
 * Everything the library needs lives in `tr` (3.6 kB, here on the stack): no allocation, no global state.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "refshaper.h"

#define N_AXES 3

/* the next setpoint from stdin; 0 at the end of the input */
static int read_setpoint(double sp[N_AXES])
{
    char line[256], *p, *end;
    int j;
    if (!fgets(line, sizeof line, stdin)) {
        return 0;
    }
    p = line;
    for (j = 0; j < N_AXES; ++j) {
        sp[j] = strtod(p, &end); /* "nan" parses as NaN: the tracker holds that axis' last valid value */
        if (end == p) {
            sp[j] = strtod("nan", NULL); /* a missing field: NaN, held like a dropout */
        }
        p = end;
    }
    return 1;
}

int main(int argc, char **argv)
{
    rs_tracker tr;
    rs_tracker_options opt = RS_TRACKER_OPTIONS_DEFAULT;
    double dt = 0.01, v[N_AXES] = {8.0, 8.0, 3.0}, a[N_AXES] = {3.0, 3.0, 2.0}, j[N_AXES] = {4.0, 4.0, 4.0};
    double sp[N_AXES], x[N_AXES], dx[N_AXES], ddx[N_AXES];
    struct timespec next;
    int realtime = 0, arg = 1, rc, k;
    long tick = 0;
    if (argc > 1 && strcmp(argv[1], "--realtime") == 0) {
        realtime = 1;
        arg = 2;
    }
    if (argc - arg == 4) {
        dt = atof(argv[arg]);
        for (k = 0; k < N_AXES; ++k) {
            v[k] = atof(argv[arg + 1]);
            a[k] = atof(argv[arg + 2]);
            j[k] = atof(argv[arg + 3]);
        }
    }
    opt.nan_policy = RS_NAN_HOLD; /* a dropped setpoint holds the last valid one instead of stopping the loop */
    rc = rs_tracker_init_opt(&tr, N_AXES, v, a, j, dt, NULL, &opt);
    if (rc != RS_OK) {
        fprintf(stderr, "fixed_rate_loop: %s\n", rs_strerror(rc));
        return 2;
    }
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (read_setpoint(sp)) {
        rc = rs_tracker_update(&tr, sp, x, dx, ddx);
        if (rc != RS_OK) { /* only a first setpoint that is not finite gets here: report it, keep the loop alive */
            fprintf(stderr, "fixed_rate_loop: tick %ld: %s\n", tick, rs_strerror(rc));
        } else {
            printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", x[0], x[1], x[2], dx[0], dx[1], dx[2],
                   ddx[0], ddx[1], ddx[2]);
        }
        ++tick;
        if (realtime) { /* sleep to the next deadline: absolute time, so no drift */
            long ns = next.tv_nsec + (long)(dt * 1e9);
            next.tv_sec += ns / 1000000000L;
            next.tv_nsec = ns % 1000000000L;
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
        }
    }
    return 0;
}
