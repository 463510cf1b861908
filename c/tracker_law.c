/*
 * tracker_law.c -- mirrors refshaper/methods/tracker/_law_kernel.py (_capped, _capped_jerk, _fill_cache, _cache,
 * integrate): v_cmd, a_cmd, the nominal jerk, the safety filter's verdict and the exact advance for a constant jerk
 * over each integration step (docs/tracker.md, section 3). The axes go stage by stage, as in the kernel. The law's
 * jerk feedforward JF: jerk_feedforward. The time-optimal velocity law (law="time_optimal"): fhan, velocity_jerk,
 * binds, acts (_velocity_law_kernel.py) and its hook in the three stages.
 */
#include "elementary.h"
#include "tracker_safety.h"

/** m sigma(k e) capped by sqrt(2 b |e|) (_capped). */
static inline double capped(double m, double k, double e, double b)
{
    double c = m * rs_tanh_exp(0.5 * k * e);
    double cap = sqrt(2.0 * b * fabs(e));
    return rs_min(rs_max(c, -cap), cap);
}

/** m sigma(k e) capped by sqrt(u^2 + 2 b |e|) - u (_capped_jerk). */
static inline double capped_jerk(double m, double k, double e, double b, double u)
{
    double c = m * rs_tanh_exp(0.5 * k * e);
    double cap = sqrt(u * u + 2.0 * b * fabs(e)) - u;
    return rs_min(rs_max(c, -cap), cap);
}

/** The law's jerk feedforward JF over the interval dt (jerk_feedforward): order 4 the predictor's
 * XJ, order 3 JS (the slope of XA over the interval low-passed at the law's bandwidth KW) times the room its noise
 * has next to the feedback's (with BAND; during the Kalman start-up its corrections' under its model). */
static inline void jerk_feedforward(double *st, int j, double dt, const double *p)
{
    double g, f = 1.0;
    if (PAR(ORDER) != 3.0) {
        ST(JF, j) = ST(XJ, j);
        return;
    }
    g = rs_min(1.0, ST(KW, j) * dt);
    ST(JS, j) += g * ((ST(XA, j) - ST(AHP, j)) / dt - ST(JS, j));
    ST(AHP, j) = ST(XA, j);
#ifdef RS_TRK_PAR_BAND
    if (PAR(BAND) > 0.0) { /* the feedforward's noise gets the room the feedback's leaves (the start-up's too) */
        double w = ST(KW, j), sa = sqrt(ST(DA2, j)), sv = sqrt(ST(DV2, j)), sr = sqrt(ST(DR2, j));
        double room = ST(JMAX, j) - w * (3.0 * sa + w * (3.0 * sv + w * sr));
        double sj = sa * sqrt(g / (2.0 - g)) / dt;
        if (sj > 0.0) {
            f = rs_min(1.0, rs_max(room, 0.0) / sj);
        }
    }
#endif
    ST(JF, j) = f * ST(JS, j);
}

#ifdef RS_TRK_PAR_LAW
/* The time-optimal velocity law (law="time_optimal"): mirrors _velocity_law_kernel.py (_fsg, fhan, velocity_jerk,
 * _binds, acts) and its hook in integrate (docs/tracker.md, section 3). */

static inline double sgn(double x)
{
    return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

/** (sign(x + d) - sign(x - d)) / 2: 1 inside |x| < d, 0 outside (_fsg, Han's switch). */
static inline double fsg(double x, double d)
{
    return 0.5 * (sgn(x + d) - sgn(x - d));
}

/** Han's discrete time-optimal synthesis (Han 2009, eq. (16); fhan). */
static inline double fhan(double x1, double x2, double r, double h)
{
    double d = r * h * h;
    double a0 = h * x2;
    double y = x1 + a0;
    double a1 = sqrt(d * (d + 8.0 * fabs(y)));
    double sy = sgn(y);
    double a2 = a0 + sy * (a1 - d) / 2.0;
    double fy = fsg(y, d);
    double a = (a0 + y - a2) * fy + a2;
    double fa = fsg(a, d);
    double sa = sgn(a);
    return -r * (a / d) * fa - r * sa * (1.0 - fa);
}

/** The nominal jerk of one step h: (v, a) to (v_t, 0) time-optimally within J and A (velocity_jerk). */
static inline double velocity_jerk(double vel, double acc, double vt, double amax, double jmax, double h)
{
    double u = fhan(vel - vt - 0.5 * h * acc, acc, jmax, h);
    u = rs_min(rs_max(u, (-amax - acc) / h), (amax - acc) / h);
    return rs_min(rs_max(u, -jmax), jmax);
}

/** Whether the band rule's root on the increments DR2, DV2, DA2 is below C_W0 (_binds; tracker_band.c's
 * one_term_bound and band_root). */
static inline int binds(const double *st, int j)
{
    double sa = sqrt(ST(DA2, j)), sv = sqrt(ST(DV2, j)), sr = sqrt(ST(DR2, j)), jm = ST(JMAX, j);
    double w = rs_trk_one_term_bound(sa, sv, sr, jm);
    return isfinite(w) && rs_trk_band_root(sa, sv, sr, jm, w) < ST(C_W0, j);
}

/** Whether the time-optimal law acts on axis j this interval (acts; TOACT its last verdict). */
static inline int acts(const double *st, int j, int band)
{
    if (!band) {
        return 0;
    }
    if (ST(FADE, j) <= 0.0 || ST(NBAND, j) < 2.0) {
        if (ST(NRESET, j) > 0.0) {
            return 0;
        }
        return ST(TOACT, j) > 0.0 || binds(st, j);
    }
    if (ST(FMTOP, j) > 0.0) {
        return 0;
    }
    return ST(TOACT, j) > 0.0 || (ST(BW, j) > 0.0 && ST(KW, j) < ST(C_W0, j));
}
#endif

static void fill_cache(double *st, int n_axes, double dt, const double *p)
{
    double hmax = PAR(HMAX), h, dtt;
    long n = (long)ceil(dt / hmax * (1.0 - 1e-12));
    int j;
    if (n < 1) {
        n = 1;
    }
    h = rs_min(dt / (double)n, hmax); /* no step beyond HMAX, not even by the 1e-12 planning tolerance */
    dtt = dt / PAR(TEWMA);
    for (j = 0; j < n_axes; ++j) {
        double vlo = ST(VLO, j), vhi = ST(VHI, j), amax = ST(AMAX, j), jmax = ST(JMAX, j);
        ST(C_DT, j) = dt;
        ST(C_N, j) = (double)n;
        ST(C_H, j) = h;
        ST(C_DTT, j) = dtt;
        ST(C_W0, j) = rs_min(PAR(COMEGA) * jmax / amax, PAR(HK) / (3.0 * h));
        ST(C_MM, j) = 4.0 * RS_TRK_EPS * (fabs(vhi) + fabs(vlo)) * (amax / (jmax * h) + 2.0);
        ST(M1, j) = rs_max(vhi, -vlo);
        ST(KW, j) = NAN;
    }
}

/** Make the cache rows valid for the interval dt (_cache). */
void rs_trk_cache(double *st, int n_axes, double dt, const double *p)
{
    if (n_axes > 0 && ST(C_DT, 0) != dt) {
        fill_cache(st, n_axes, dt, p);
    }
}

/** Advance every axis over the interval dt closed by the current estimate (integrate). */
void rs_trk_integrate(double *st, int n_axes, double dt, const double *p)
{
    double hmax, h, ce, pb1, pb2;
    long n, i;
    int j;
#ifdef RS_TRK_PAR_LAW
    int tol = PAR(LAW) > 0.0; /* law="time_optimal": where the band rule binds (acts) */
    double wr = 1.0 / PAR(TEWMA); /* its position rate: the noise statistics' own time (docs/tracker.md, section 3) */
#ifdef RS_TRK_PAR_BAND
    int band = PAR(BAND) > 0.0;
#else
    int band = 0;
#endif
#endif
    if (n_axes == 0) {
        return;
    }
    rs_trk_cache(st, n_axes, dt, p);
    hmax = PAR(HMAX);
    n = (long)ST(C_N, 0);
    h = ST(C_H, 0);
    ce = PAR(CE);
    pb1 = PAR(B1);
    pb2 = PAR(B2);
    for (j = 0; j < n_axes; ++j) { /* w = min(COMEGA J / A, HK / (3 h), CE omega_e) */
        double w = rs_min(ST(C_W0, j), ce * ST(WE, j));
        if (w != ST(KW, j)) {
            double m1 = ST(M1, j);
            ST(K1, j) = 2.0 * (w / 3.0) / m1;
            ST(K2, j) = 2.0 * w / ST(AMAX, j);
            ST(KW, j) = w;
        }
        /* K3 every interval: it depends on w and on whether the band rule sets w (BW cleared with w unchanged) */
#ifdef RS_TRK_PAR_BAND
        if (PAR(BAND) > 0.0 && ST(BW, j) > 0.0 && w < ST(C_W0, j)) { /* the band rule sets w: kappa3 h = HK */
            ST(K3, j) = 2.0 * (PAR(HK) / h) / ST(JMAX, j);
        } else {
            ST(K3, j) = 6.0 * w / ST(JMAX, j);
        }
#else
        ST(K3, j) = 6.0 * w / ST(JMAX, j);
#endif
        jerk_feedforward(st, j, dt, p); /* JF: XJ (order 4) or the filtered slope of XA (order 3) */
#ifdef RS_TRK_PAR_LAW
        if (tol) { /* where the time-optimal law acts this interval (acts) */
            ST(TOACT, j) = acts(st, j, band) ? 1.0 : 0.0;
        }
#endif
    }
    for (i = 0; i < n; ++i) {
        double tau = -dt + (double)i * h;
        for (j = 0; j < n_axes; ++j) { /* v_cmd = v_hat - c1(e1) */
            double vlo = ST(VLO, j), vhi = ST(VHI, j);
            double x0 = ST(XR, j), x1 = ST(XV, j), x2 = ST(XA, j), x3 = ST(JF, j);
            double r = x0 + tau * (x1 + tau * (0.5 * x2 + tau * x3 / 6.0));
            double vh = rs_min(rs_max(x1 + tau * (x2 + 0.5 * tau * x3), vlo), vhi);
            double amax = ST(AMAX, j), jmax = ST(JMAX, j);
            double b1 = pb1 * rs_max(amax - rs_min(fabs(x2 + tau * x3), amax), RS_TRK_AUTH_FLOOR * amax);
            double c1;
#ifdef RS_TRK_PAR_LAW
            if (tol && ST(TOACT, j) > 0.0) { /* the time-optimal law's target velocity: v^ less the position rate's */
                ST(VCMD, j) = rs_min(rs_max(vh - wr * (ST(P, j) - r), vlo), vhi);
                continue;
            }
#endif
            c1 = capped_jerk(ST(M1, j), ST(K1, j), ST(P, j) - r, b1, 0.5 * b1 * b1 / jmax);
            ST(VCMD, j) = rs_min(rs_max(vh - c1, vlo), vhi);
        }
        for (j = 0; j < n_axes; ++j) { /* a_cmd = a_hat - c2(v - v_cmd) */
            double amax = ST(AMAX, j);
            double ah = rs_min(rs_max(ST(XA, j) + tau * ST(JF, j), -amax), amax);
            double jmax = ST(JMAX, j);
            double taken, b2, c2;
#ifdef RS_TRK_PAR_LAW
            if (tol && ST(TOACT, j) > 0.0) { /* the time-optimal law: no acceleration command (its target's is 0) */
                ST(ACMD, j) = 0.0;
                continue;
            }
#endif
            taken = rs_min(fabs(ST(JF, j)), jmax); /* by the target */
            b2 = pb2 * rs_max(jmax - taken, RS_TRK_AUTH_FLOOR * jmax);
            c2 = capped(amax, ST(K2, j), ST(V, j) - ST(VCMD, j), b2);
            ST(ACMD, j) = rs_min(rs_max(ah - c2, -amax), amax);
        }
        for (j = 0; j < n_axes; ++j) { /* j = j_hat - J sigma(k3 (a - a_cmd)), the safety filter, the exact advance */
            double vlo = ST(VLO, j), vhi = ST(VHI, j), amax = ST(AMAX, j), jmax = ST(JMAX, j);
            double pos = ST(P, j), vel = ST(V, j), acc = ST(A, j);
            double jh = rs_min(rs_max(ST(JF, j), -jmax), jmax);
            double jn, jerk;
#ifdef RS_TRK_PAR_LAW
            if (tol && ST(TOACT, j) > 0.0) { /* (v, a) to (v_t, 0) time-optimally (Han's fhan, the acceleration bound) */
                jn = velocity_jerk(vel, acc, ST(VCMD, j), amax, jmax, h);
            } else
#endif
            {
                jn = rs_min(rs_max(jh - jmax * rs_tanh_exp(0.5 * ST(K3, j) * (acc - ST(ACMD, j))), -jmax), jmax);
            }
            if (isfinite(jn) && rs_nominal_ok(vel, acc, jn, vlo, vhi, amax, jmax, h, hmax, ST(C_MM, j))) {
                jerk = jn;
            } else {
                jerk = rs_trk_safe_jerk(vel, acc, jn, vlo, vhi, amax, jmax, h, hmax);
            }
            if (jerk != jn) {
                ST(NFILT, j) += 1.0;
            }
            ST(P, j) = pos + h * (vel + h * (0.5 * acc + h * jerk / 6.0));
            ST(V, j) = vel + h * (acc + 0.5 * h * jerk);
            ST(A, j) = acc + h * jerk;
            ST(JERK, j) = jerk;
        }
    }
}
