/*
 * stepping.h -- mirrors refshaper/_kernels/stepping.py: sub-step planning and the input hold between samples.
 */
#ifndef RS_STEPPING_H
#define RS_STEPPING_H

#include <math.h>

/** (n, dt / n) with n the fewest equal steps no longer than step_max; (0, 0.0) for dt <= 0 (stepping.substeps).
 *  The caller has checked n <= RS_MAX_SUBSTEPS. */
static inline long rs_substeps(double dt, double step_max, double *h)
{
    long n;
    if (!(dt > 0.0)) {
        *h = 0.0;
        return 0;
    }
    n = (long)ceil(dt / step_max * (1.0 - 1e-12));
    if (n < 1) {
        n = 1;
    }
    *h = dt / (double)n;
    return n;
}

/** Input at the start, middle and end of sub-step i of n_sub (stepping.hold_points). */
static inline void rs_hold_points(double held, double sample, long i, long n_sub, int linear, double *c0, double *cm,
                                  double *ce)
{
    double dc;
    if (!linear || n_sub == 0) {
        *c0 = held;
        *cm = held;
        *ce = held;
        return;
    }
    dc = (sample - held) / (double)n_sub;
    *c0 = held + (double)i * dc;
    *cm = *c0 + 0.5 * dc;
    *ce = *c0 + dc;
}

#endif /* RS_STEPPING_H */
