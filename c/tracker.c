/*
 * tracker.c -- mirrors refshaper/methods/tracker/_tracker_kernel.py (step, init): one sample, predicted and tracked
 * (the declared lag, Python only, is not here: docs/c.md).
 */
#include "tracker_kernel.h"

/** One sample y at dt after the previous: every axis' noise estimate, then every correction, then the law (step). */
void rs_trk_step(double *st, int n_axes, const double *y, double dt, const double *p)
{
    int j, ff;
    rs_trk_cache(st, n_axes, dt, p);
    ff = PAR(FF) > 0.0;
    for (j = 0; j < n_axes; ++j) {
        double yj = isfinite(y[j]) ? y[j] : ST(HELD, j);
        ST(HELD, j) = yj;
        if (ff) {
            ST(GO, j) = rs_trk_noise(st, j, yj, dt, p) ? 1.0 : 0.0;
        }
    }
    if (ff) {
        for (j = 0; j < n_axes; ++j) {
            if (ST(GO, j) > 0.0) {
                rs_trk_correct(st, j, ST(HELD, j), dt, p);
            }
        }
    }
#ifdef RS_TRK_PAR_BAND
    if (ff && PAR(BAND) > 0.0) { /* the law's bandwidth from the estimate's noise (tracker_band.c) */
        for (j = 0; j < n_axes; ++j) {
            rs_trk_band(st, j, dt);
            rs_trk_omega_e(st, j, dt, p); /* no bound written: the law reads omega_e (band's last line) */
        }
    }
#endif
    rs_trk_integrate(st, n_axes, dt, p);
}

/** Start at the first sample: P, V, A, the limits rows and JERK are presets; the estimator starts (init). */
void rs_trk_init(double *st, int n_axes, const double *y, const double *p)
{
    int j, i;
    for (j = 0; j < n_axes; ++j) {
        double yj = isfinite(y[j]) ? y[j] : ST(P, j);
        ST(HELD, j) = yj;
        for (i = RS_TRK_XR; i < RS_TRK_N_STATE; ++i) {
            RS_AT(st, i, j) = 0.0;
        }
        ST(WE, j) = INFINITY;
        ST(V0, j) = ST(V, j);
        ST(C_DT, j) = NAN;
        if (PAR(FF) > 0.0) {
            rs_trk_estimate(st, j, yj, 0.0, p);
        } else {
            ST(XR, j) = yj;
        }
    }
}
