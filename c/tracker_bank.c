/*
 * tracker_bank.c -- mirrors refshaper/methods/tracker/_bank_kernel.py (bank_start, bank_correct, kalman_std): the
 * predictor's bank of steady white-jerk Kalman filters, mixed by their innovation likelihood with forgetting
 * (docs/tracker.md, section 4). Member i's parameters are p[RS_TRK_PAR_BT + RS_TRK_NBC i + c] (tracker_bank_design.c).
 */
#include "tracker_kernel.h"

#if RS_TRK_HAS_BANK

/** Every member starts from the start-up filter's estimate XR .. XA, with equal likelihoods (bank_start). */
void rs_trk_bank_start(double *st, int j, const double *p)
{
    double s = 0.0;
    int i;
    for (i = 0; i < RS_TRK_NB; ++i) {
        int b = RS_TRK_BX + 3 * i;
        RS_AT(st, b, j) = ST(XR, j);
        RS_AT(st, b + 1, j) = ST(XV, j);
        RS_AT(st, b + 2, j) = ST(XA, j);
        RS_AT(st, RS_TRK_BL + i, j) = 0.0;
        s += p[RS_TRK_PAR_BT + RS_TRK_NBC * i + 9];
    }
    ST(SMIX, j) = s / RS_TRK_NB;
}

/** Advance every member over dt and, unless the sample is rejected, correct it and its likelihood; the mixture's
 *  estimate into XR .. XA (XJ = 0), its std into XSD .. ASD, its innovation variance over R into SMIX, its
 *  bandwidth into WMIX (bank_correct). */
void rs_trk_bank_correct(double *st, int j, double y, double dt, const double *p, double R, int reject)
{
    double gam = exp(-dt * PAR(IFORGET)), idt = 1.0 / dt, idt2 = idt * idt, hir = 0.5 / R, lmax = -INFINITY;
    double r0, r1, r2, ws, m0, m1, m2, q0, q1, q2, sm, lw, iw;
    int i;
    for (i = 0; i < RS_TRK_NB; ++i) {
        int b = RS_TRK_BX + 3 * i, c = RS_TRK_PAR_BT + RS_TRK_NBC * i;
        double x0 = RS_AT(st, b, j), x1 = RS_AT(st, b + 1, j), x2 = RS_AT(st, b + 2, j);
        x0 = x0 + dt * (x1 + 0.5 * dt * x2);
        x1 = x1 + dt * x2;
        if (!reject) {
            double nu = y - x0;
            x0 += p[c + 1] * nu;
            x1 += p[c + 2] * idt * nu;
            x2 += p[c + 3] * idt2 * nu;
            RS_AT(st, RS_TRK_BL + i, j) = gam * RS_AT(st, RS_TRK_BL + i, j) - (hir * nu * nu * p[c + 4] + p[c + 5]);
        }
        RS_AT(st, b, j) = x0;
        RS_AT(st, b + 1, j) = x1;
        RS_AT(st, b + 2, j) = x2;
        lmax = rs_max(lmax, RS_AT(st, RS_TRK_BL + i, j));
    }
    r0 = RS_AT(st, RS_TRK_BX, j); /* a shift: the sums of squares stay accurate */
    r1 = RS_AT(st, RS_TRK_BX + 1, j);
    r2 = RS_AT(st, RS_TRK_BX + 2, j);
    ws = m0 = m1 = m2 = q0 = q1 = q2 = sm = lw = 0.0;
    for (i = 0; i < RS_TRK_NB; ++i) {
        double z = RS_AT(st, RS_TRK_BL + i, j) - lmax, w, d0, d1, d2;
        int b = RS_TRK_BX + 3 * i, c = RS_TRK_PAR_BT + RS_TRK_NBC * i;
        if (z < RS_TRK_WEIGHT_FLOOR) {
            continue;
        }
        w = exp(z);
        d0 = RS_AT(st, b, j) - r0;
        d1 = RS_AT(st, b + 1, j) - r1;
        d2 = RS_AT(st, b + 2, j) - r2;
        ws += w;
        m0 += w * d0;
        m1 += w * d1;
        m2 += w * d2;
        q0 += w * (R * p[c + 6] + d0 * d0);
        q1 += w * (R * p[c + 7] + d1 * d1);
        q2 += w * (R * p[c + 8] + d2 * d2);
        sm += w * p[c + 9];
        lw += w * p[c];
    }
    iw = 1.0 / ws;
    m0 = m0 * iw;
    m1 = m1 * iw;
    m2 = m2 * iw;
    ST(XR, j) = r0 + m0;
    ST(XV, j) = r1 + m1;
    ST(XA, j) = r2 + m2;
    ST(XJ, j) = 0.0;
    ST(XSD, j) = sqrt(rs_max(q0 * iw - m0 * m0, 0.0));
    ST(VSD, j) = sqrt(rs_max(q1 * iw - m1 * m1, 0.0));
    ST(ASD, j) = sqrt(rs_max(q2 * iw - m2 * m2, 0.0));
    ST(SMIX, j) = sm * iw;
    ST(WMIX, j) = exp(lw * iw);
}

/** The start-up Kalman filter's own standard deviations (kalman_std). */
void rs_trk_kalman_std(double *st, int j)
{
    ST(XSD, j) = sqrt(rs_max(RS_AT(st, RS_TRK_PK, j), 0.0));
    ST(VSD, j) = sqrt(rs_max(RS_AT(st, RS_TRK_PK + 5, j), 0.0));
    ST(ASD, j) = sqrt(rs_max(RS_AT(st, RS_TRK_PK + 10, j), 0.0));
}

#else
typedef int rs_no_bank; /* the Python kernel has no bank: nothing to compile (ISO C wants a declaration) */
#endif
