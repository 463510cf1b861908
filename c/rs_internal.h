/*
 * rs_internal.h -- what the C sources share and the public header does not show: the numba semantics of the
 * Python builtins the kernels use, so that a line of a kernel ports to a line of C with the same rounding.
 *
 *   min(a, b), max(a, b)  numba (like CPython) keeps the first argument unless the second compares smaller
 *                         (larger): rs_min / rs_max, never fmin / fmax (they differ on NaN and on -0.0 vs 0.0).
 *   x ** n  (n an int)    numba multiplies by repeated squaring, never calls pow: rs_powi.
 *   x ** y  (y a float)   libm's pow, as here.
 *   math.exp, math.tanh, math.sqrt, math.ceil, abs, math.copysign, math.isfinite
 *                         libm's exp, tanh, sqrt, ceil, fabs, copysign, isfinite (numba calls the same libm).
 *
 * The sources are compiled with -ffp-contract=off: a * b + c is rounded twice, as numba's LLVM IR says.
 */
#ifndef RS_INTERNAL_H
#define RS_INTERNAL_H

#include <math.h>

#include "refshaper.h"

#define RS_MAGIC_GENERATOR 0x52534731u /* "RSG1" */
#define RS_MAGIC_TRACKER 0x52535431u   /* "RST1" */

/** Element (row, axis) of a state stored row-major with RS_MAX_AXES columns. */
#define RS_AT(st, row, j) ((st)[(row) * RS_MAX_AXES + (j)])

static inline double rs_min(double a, double b) { return (b < a) ? b : a; }
static inline double rs_max(double a, double b) { return (b > a) ? b : a; }

/** numba's float ** int (its int_power: exponent by squaring; n >= 0 here). */
static inline double rs_powi(double a, int n)
{
    double r = 1.0;
    while (n != 0) {
        if (n & 1) {
            r *= a;
        }
        n >>= 1;
        a *= a;
    }
    return r;
}

/** Whether every one of the n values is finite. */
static inline int rs_all_finite(const double *y, int n)
{
    int j;
    for (j = 0; j < n; ++j) {
        if (!isfinite(y[j])) {
            return 0;
        }
    }
    return 1;
}

/* the streaming rules shared by every object (stream_rules.c) */
int rs_interval_of(int timed, long n_seen, double t, double t_last, double dt, int want_timed, double *interval);
int rs_sample_check(const double *sample, int n_axes, long n_seen, int nan_policy, const double *held,
                    double *filled, int *held_any);

/* the sigmoid generator's kernel (generator.c, mirrors refshaper/_kernels/sigmoid_generator.py) */
void rs_gen_step(double *st, int n_axes, const double *y, double dt, const double *p);

/* the tracking generator's kernel (tracker_*.c, mirror refshaper/methods/tracker/_*_kernel.py) */
void rs_trk_init(double *st, int n_axes, const double *y, const double *p);
void rs_trk_step(double *st, int n_axes, const double *y, double dt, const double *p);
double rs_trk_v_stop(double v, double a, double jmax, double hmax);

#endif /* RS_INTERNAL_H */
