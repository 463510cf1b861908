/*
 * tracker_safety.c -- mirrors refshaper/methods/tracker/_safety_filter_kernel.py (safe_jerk, _clip_or_bisect,
 * _bisect; the small functions are in tracker_safety.h): the jerk closest to the nominal one whose step stays in the
 * invariant set S (docs/tracker.md, section 2).
 */
#include "tracker_safety.h"

/** The feasible end of a bisection on the segment from j_nom (infeasible) to the braking jerk js (_bisect). */
static double bisect(double v, double a, double j_nom, double js, double vlo, double vhi, double amax, double jmax,
                     double h, double hmax)
{
    double lo = 0.0, hi = 1.0;
    int it;
    for (it = 0; it < 40; ++it) {
        double mid = 0.5 * (lo + hi);
        if (rs_step_ok(v, a, (1.0 - mid) * j_nom + mid * js, vlo, vhi, amax, jmax, h, hmax)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    return hi == 1.0 ? js : (1.0 - hi) * j_nom + hi * js;
}

/** safe_jerk where the (clipped) nominal jerk fails: the analytic clip, else the bisection (_clip_or_bisect). */
static double clip_or_bisect(double v, double a, double j_nom, double vlo, double vhi, double amax, double jmax,
                             double h, double hmax)
{
    double js = rs_brake(a, jmax, h);
    double c = 0.125 * jmax * hmax * hmax + 4.0 * RS_TRK_EPS * (fabs(vhi) + fabs(vlo)) * (amax / (jmax * h) + 3.0);
    double u_hi = rs_min(rs_min(amax, a + jmax * h), 2.0 * (vhi - v) / h - a);
    double u_lo = rs_max(rs_max(-amax, a - jmax * h), 2.0 * (vlo - v) / h - a);
    double d_hi = 0.25 * h * h - 2.0 * (v + 0.5 * a * h + c - vhi) / jmax;
    double d_lo;
    u_hi = rs_min(u_hi, d_hi >= 0.0 ? rs_max(jmax * (-0.5 * h + sqrt(d_hi)), 0.0) : 0.0);
    d_lo = 0.25 * h * h - 2.0 * (vlo + c - v - 0.5 * a * h) / jmax;
    u_lo = rs_max(u_lo, d_lo >= 0.0 ? -rs_max(jmax * (-0.5 * h + sqrt(d_lo)), 0.0) : 0.0);
    if (u_lo <= u_hi) {
        double u = rs_min(rs_max(a + j_nom * h, u_lo), u_hi);
        double j = rs_min(rs_max((u - a) / h, -jmax), jmax);
        if (rs_step_ok(v, a, j, vlo, vhi, amax, jmax, h, hmax)) {
            return j;
        }
    }
    return bisect(v, a, j_nom, js, vlo, vhi, amax, jmax, h, hmax);
}

double rs_trk_safe_jerk(double v, double a, double j_nom, double vlo, double vhi, double amax, double jmax, double h,
                        double hmax)
{
    if (!isfinite(j_nom)) {
        return rs_brake(a, jmax, h);
    }
    j_nom = rs_min(rs_max(j_nom, -jmax), jmax);
    if (rs_step_ok(v, a, j_nom, vlo, vhi, amax, jmax, h, hmax)) {
        return j_nom;
    }
    return clip_or_bisect(v, a, j_nom, vlo, vhi, amax, jmax, h, hmax);
}

double rs_trk_v_stop(double v, double a, double jmax, double hmax) { return rs_v_stop(v, a, jmax, hmax); }
