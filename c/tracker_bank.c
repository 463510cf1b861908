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
    RS_AT(st, RS_TRK_ED2, j) = 0.0;
    RS_AT(st, RS_TRK_ED2 + 1, j) = 0.0;
    RS_AT(st, RS_TRK_ED2 + 2, j) = 0.0;
    RS_AT(st, RS_TRK_FMX, j) = ST(XR, j); /* the noise member too, awake */
    RS_AT(st, RS_TRK_FMX + 1, j) = ST(XV, j);
    RS_AT(st, RS_TRK_FMX + 2, j) = ST(XA, j);
    ST(FML, j) = 0.0;
    ST(FMR, j) = 0.0;
    ST(FMTOP, j) = 1.0;
}

/* the order-3 fading observer's closed forms (_bank_kernel: fading_gains3, innovation_ratio3, filtered_variances3) */
static void fading3(double rho, double g[3], double *sf, double pv[3])
{
    double s = 1.0 - rho, r1 = 1.0 + rho, r2 = r1 * r1, r5 = r2 * r2 * r1, s3 = s * s * s;
    g[0] = 1.0 - rho * rho * rho;
    g[1] = 1.5 * s * s * (1.0 + rho);
    g[2] = s * s * s;
    *sf = 2.0 * ((rho + 5.0) * rho + 10.0) / (r1 * r2 * r2);
    pv[0] = s * ((((19.0 * rho + 24.0) * rho + 16.0) * rho + 6.0) * rho + 1.0) / r5;
    pv[1] = s3 * ((49.0 * rho + 50.0) * rho + 13.0) / (2.0 * r5);
    pv[2] = 6.0 * s3 * s * s / r5;
}

/** The bank's edge: the fastest member's squared lag in derivative k, max(<d_k^2> - R E_k, 0) / (r^(3 - k) - 1)^2
 *  (edge_bias2). */
static double edge_bias2(const double *st, int j, const double *p, double R, int k)
{
    return rs_max(RS_AT(st, RS_TRK_ED2 + k, j) - R * p[RS_TRK_PAR_EDGE + k], 0.0) * p[RS_TRK_PAR_EDGE + 3 + k];
}

/** Advance every member over dt and, unless the sample is rejected, correct it and its likelihood; the mixture's
 *  estimate into XR .. XA (XJ = 0), its std into XSD .. ASD, its innovation variance over R into SMIX, its
 *  bandwidth into WMIX (bank_correct). */
void rs_trk_bank_correct(double *st, int j, double y, double dt, const double *p, double R, int reject, double rho,
                         double lwf)
{
    int awake = rho == rho;
    double g[3], sf = 0.0, pvar[3], zf;
    double gam = exp(-dt * PAR(IFORGET)), idt = 1.0 / dt, idt2 = idt * idt, hir = 0.5 / R, lmax = -INFINITY;
    double r0, r1, r2, ws, m0, m1, m2, q0, q1, q2, sm, lw, iw;
    int i;
    /* the members: two loops (rejected or not) so that neither branches per member, as bank_correct */
    if (reject) { /* every member keeps its prediction and its likelihood */
        for (i = 0; i < RS_TRK_NB; ++i) {
            int b = RS_TRK_BX + 3 * i;
            double x0 = RS_AT(st, b, j), x1 = RS_AT(st, b + 1, j), x2 = RS_AT(st, b + 2, j);
            RS_AT(st, b, j) = x0 + dt * (x1 + 0.5 * dt * x2);
            RS_AT(st, b + 1, j) = x1 + dt * x2;
            lmax = rs_max(lmax, RS_AT(st, RS_TRK_BL + i, j));
        }
    } else {
        for (i = 0; i < RS_TRK_NB; ++i) {
            int b = RS_TRK_BX + 3 * i, c = RS_TRK_PAR_BT + RS_TRK_NBC * i;
            double x0 = RS_AT(st, b, j), x1 = RS_AT(st, b + 1, j), x2 = RS_AT(st, b + 2, j), nu, l;
            x0 = x0 + dt * (x1 + 0.5 * dt * x2);
            x1 = x1 + dt * x2;
            nu = y - x0;
            RS_AT(st, b, j) = x0 + p[c + 1] * nu;
            RS_AT(st, b + 1, j) = x1 + p[c + 2] * idt * nu;
            RS_AT(st, b + 2, j) = x2 + p[c + 3] * idt2 * nu;
            l = gam * RS_AT(st, RS_TRK_BL + i, j) - (hir * nu * nu * p[c + 4] + p[c + 5]);
            RS_AT(st, RS_TRK_BL + i, j) = l;
            lmax = rs_max(lmax, l);
        }
    }
    if (!reject) { /* the bank's edge: the mean square of the two fastest members' difference (edge_bias2) */
        int k;
        for (k = 0; k < 3; ++k) {
            double d = RS_AT(st, RS_TRK_BX + k, j) - RS_AT(st, RS_TRK_BX + 3 + k, j);
            RS_AT(st, RS_TRK_ED2 + k, j) += (1.0 - gam) * (d * d - RS_AT(st, RS_TRK_ED2 + k, j));
        }
    }
    if (awake) { /* the noise member: the fading order-3 observer at omega_e (docs/tracker.md, section 4) */
        double x0, x1, x2;
        if (ST(FMR, j) == ST(FMR, j)) {
            x0 = RS_AT(st, RS_TRK_FMX, j);
            x1 = RS_AT(st, RS_TRK_FMX + 1, j);
            x2 = RS_AT(st, RS_TRK_FMX + 2, j);
            x0 = x0 + dt * (x1 + 0.5 * dt * x2);
            x1 = x1 + dt * x2;
        } else { /* waking: from the mixture's prediction, as likely as the best member */
            x0 = ST(XR, j);
            x1 = ST(XV, j);
            x2 = ST(XA, j);
            ST(FML, j) = lmax;
        }
        fading3(rho, g, &sf, pvar);
        if (!reject) {
            double nu = y - x0;
            x0 += g[0] * nu;
            x1 += g[1] * idt * nu;
            x2 += g[2] * idt2 * nu;
            ST(FML, j) = gam * ST(FML, j) - (hir * nu * nu / sf + 0.5 * log(sf));
        }
        RS_AT(st, RS_TRK_FMX, j) = x0;
        RS_AT(st, RS_TRK_FMX + 1, j) = x1;
        RS_AT(st, RS_TRK_FMX + 2, j) = x2;
        ST(FMTOP, j) = ST(FML, j) >= lmax ? 1.0 : 0.0;
        lmax = rs_max(lmax, ST(FML, j));
    } else {
        ST(FMTOP, j) = 0.0;
    }
    ST(FMR, j) = rho;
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
    zf = ST(FML, j) - lmax;
    if (awake && zf >= RS_TRK_WEIGHT_FLOOR) {
        double w = exp(zf), d0 = RS_AT(st, RS_TRK_FMX, j) - r0, d1 = RS_AT(st, RS_TRK_FMX + 1, j) - r1;
        double d2 = RS_AT(st, RS_TRK_FMX + 2, j) - r2;
        ws += w;
        m0 += w * d0;
        m1 += w * d1;
        m2 += w * d2;
        q0 += w * (R * pvar[0] + d0 * d0);
        q1 += w * (R * pvar[1] * idt2 + d1 * d1);
        q2 += w * (R * pvar[2] * idt2 * idt2 + d2 * d2);
        sm += w * sf;
        lw += w * lwf;
    }
    zf = RS_AT(st, RS_TRK_BL, j) - lmax;
    if (!awake && zf >= RS_TRK_WEIGHT_FLOOR) { /* the bank's edge: the fastest member's lag, which no member can see */
        double w = exp(zf);
        q0 += w * edge_bias2(st, j, p, R, 0);
        q1 += w * edge_bias2(st, j, p, R, 1);
        q2 += w * edge_bias2(st, j, p, R, 2);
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
