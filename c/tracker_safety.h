/*
 * tracker_safety.h -- the guarantee's small functions, inlined where the law calls them (with tracker_safety.c,
 * the C of the safety filter: v_stop, brake, step_ok, _nominal_ok of the Python kernel; docs/tracker.md section 2).
 */
#ifndef RS_TRACKER_SAFETY_H
#define RS_TRACKER_SAFETY_H

#include "tracker_kernel.h"

/** Where braking takes the velocity: v + sign(a) (a^2 / (2 J) + min(|a| hmax / 2, J hmax^2 / 8)) (v_stop). */
static inline double rs_v_stop(double v, double a, double jmax, double hmax)
{
    double aa = fabs(a);
    double d = 0.5 * aa * aa / jmax + rs_min(0.5 * aa * hmax, 0.125 * jmax * hmax * hmax);
    return a > 0.0 ? v + d : v - d;
}

/** The braking jerk -sign(a) min(J, |a| / h) (brake). */
static inline double rs_brake(double a, double jmax, double h)
{
    if (a > 0.0) {
        return -rs_min(jmax, a / h);
    }
    if (a < 0.0) {
        return rs_min(jmax, -a / h);
    }
    return 0.0;
}

/** Whether a step of jerk j from (v, a) ends in S with the velocity inside its limits within the step (step_ok). */
static inline int rs_step_ok(double v, double a, double j, double vlo, double vhi, double amax, double jmax, double h,
                             double hmax)
{
    double a1 = a + j * h, v1, margin, vs;
    if (fabs(a1) > amax) {
        return 0;
    }
    v1 = v + a * h + 0.5 * j * h * h;
    if (v1 < vlo || v1 > vhi) {
        return 0;
    }
    margin = 4.0 * RS_TRK_EPS * (fabs(vhi) + fabs(vlo)) * (fabs(a1) / (jmax * h) + 2.0);
    vs = rs_v_stop(v1, a1, jmax, hmax);
    if (vs < vlo + margin || vs > vhi - margin) {
        return 0;
    }
    if (a * a1 < 0.0) {
        double ve = v - 0.5 * a * a / j;
        if (ve < vlo || ve > vhi) {
            return 0;
        }
    }
    return 1;
}

/** step_ok with its rounding margin at the largest it takes for |a1| <= A, mmax (_nominal_ok). */
static inline int rs_nominal_ok(double v, double a, double j, double vlo, double vhi, double amax, double jmax,
                                double h, double hmax, double mmax)
{
    double a1 = a + j * h, v1, vs;
    if (fabs(a1) > amax) {
        return 0;
    }
    v1 = v + a * h + 0.5 * j * h * h;
    if (v1 < vlo || v1 > vhi) {
        return 0;
    }
    vs = rs_v_stop(v1, a1, jmax, hmax);
    if (vs < vlo + mmax || vs > vhi - mmax) {
        return 0;
    }
    if (a * a1 < 0.0) {
        double ve = v - 0.5 * a * a / j;
        if (ve < vlo || ve > vhi) {
            return 0;
        }
    }
    return 1;
}

#endif /* RS_TRACKER_SAFETY_H */
