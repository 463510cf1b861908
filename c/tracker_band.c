/*
 * tracker_band.c -- mirrors refshaper/methods/tracker/_band_kernel.py (band): the law's bandwidth from the bank's
 * estimate's own noise, the largest w whose RMS jerk demand 3 w s_a + 3 w^2 s_v + w^3 s_r from the estimate's
 * increments is the jerk limit (docs/tracker.md, section 4); none while the noise member is the most likely (FMTOP).
 * one_term_bound and band_root are shared with the time-optimal law's verdict (tracker_law.c).
 */
#include <math.h>

#include "tracker_kernel.h"

#ifdef RS_TRK_PAR_BAND

/** The smallest of the cubic's one-term roots J / (3 s_a), sqrt(J / (3 s_v)), (J / s_r)^(1/3): above the root of
 * 3 w s_a + 3 w^2 s_v + w^3 s_r = J (INFINITY when every RMS increment is zero; one_term_bound). */
double rs_trk_one_term_bound(double sa, double sv, double sr, double jm)
{
    double w = INFINITY;
    if (sa > 0.0) {
        w = jm / (3.0 * sa);
    }
    if (sv > 0.0) {
        w = rs_min(w, sqrt(jm / (3.0 * sv)));
    }
    if (sr > 0.0) {
        w = rs_min(w, pow(jm / sr, 1.0 / 3.0));
    }
    return w;
}

/** The root of 3 w s_a + 3 w^2 s_v + w^3 s_r = J by Newton's iteration from w (from above monotone, from below one
 * step above), stopped when a step is below 1e-12 w (band_root). */
double rs_trk_band_root(double sa, double sv, double sr, double jm, double w)
{
    int it;
    for (it = 0; it < 60; ++it) {
        double f = w * (3.0 * sa + w * (3.0 * sv + w * sr)) - jm;
        double dw = f / (3.0 * sa + w * (6.0 * sv + 3.0 * w * sr));
        w -= dw;
        if (fabs(dw) <= 1e-12 * w) {
            break;
        }
    }
    return w;
}

/** Axis j after its estimate is final for this sample: the RMS increments and the bound in WE (band). */
void rs_trk_band(double *st, int j, double dt)
{
    double r = ST(XR, j), v = ST(XV, j), a = ST(XA, j);
    if (ST(FADE, j) <= 0.0) {
        ST(NBAND, j) = 0.0;
        ST(BW, j) = 0.0;
    } else {
        double m = ST(NBAND, j) + 1.0;
        if (m > 1.0) { /* the previous sample's estimate was the bank's too */
            double dr = r - (ST(ER, j) + dt * (ST(EV, j) + 0.5 * dt * ST(EA, j)));
            double dv = v - (ST(EV, j) + dt * ST(EA, j));
            double da = a - ST(EA, j);
            double g = rs_max(ST(C_DTT, j), 1.0 / (m - 1.0));
            double sr, sv, sa, jm, w;
            ST(DR2, j) = ST(DR2, j) + g * (dr * dr - ST(DR2, j));
            ST(DV2, j) = ST(DV2, j) + g * (dv * dv - ST(DV2, j));
            ST(DA2, j) = ST(DA2, j) + g * (da * da - ST(DA2, j));
            sr = sqrt(ST(DR2, j));
            sv = sqrt(ST(DV2, j));
            sa = sqrt(ST(DA2, j));
            jm = ST(JMAX, j);
            w = ST(BW, j); /* the last bound: the root moves little from one sample to the next */
            if (!(w > 0.0)) { /* none yet: the smallest one-term bound, above the root */
                w = rs_trk_one_term_bound(sa, sv, sr, jm);
            }
            if (ST(FMTOP, j) > 0.0) { /* the noise member is the most likely: the record is clean, no bound */
                ST(BW, j) = 0.0;
            } else if (isfinite(w) && (sa > 0.0 || sv > 0.0 || sr > 0.0)) {
                w = rs_trk_band_root(sa, sv, sr, jm, w);
                ST(WE, j) = w;
                ST(BW, j) = w;
            }
        }
        ST(NBAND, j) = m;
    }
    ST(ER, j) = r;
    ST(EV, j) = v;
    ST(EA, j) = a;
}

#endif
