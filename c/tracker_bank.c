/*
 * tracker_bank.c -- mirrors refshaper/methods/tracker/_bank_kernel.py (bank_start, bank_correct, kalman_std) and
 * _uncertainty_kernel.py (bank_prime): the predictor's bank of steady white-jerk Kalman filters, mixed by their
 * innovation likelihood with forgetting (docs/tracker.md, section 4). Member i's parameters are p[RS_TRK_PAR_BT + RS_TRK_NBC i + c] (tracker_bank_design.c).
 */
#include "tracker_kernel.h"

#if RS_TRK_HAS_BANK

/** Every member starts from the start-up filter's estimate XR .. XA, with equal likelihoods; the shadows'
 *  likelihoods of the start-up's samples kept, less the best one's, into PL0 at full weight (PG = 1) (bank_start). */
void rs_trk_bank_start(double *st, int j, const double *p)
{
    double s = 0.0, lm = -INFINITY, lo = 0.0, hir = 0.5 / ST(RNOISE, j);
    int i;
    for (i = 0; i < RS_TRK_NB; ++i) { /* the shadows' likelihoods, their noise part at the hand-over's R */
        RS_AT(st, RS_TRK_PL0 + i, j) = RS_AT(st, RS_TRK_BL + i, j) - hir * RS_AT(st, RS_TRK_PA + i, j);
        lm = rs_max(lm, RS_AT(st, RS_TRK_PL0 + i, j));
    }
    for (i = 0; i < RS_TRK_NB; ++i) {
        int b = RS_TRK_BX + 3 * i;
        RS_AT(st, b, j) = ST(XR, j);
        RS_AT(st, b + 1, j) = ST(XV, j);
        RS_AT(st, b + 2, j) = ST(XA, j);
        RS_AT(st, RS_TRK_PL0 + i, j) = RS_AT(st, RS_TRK_PL0 + i, j) - lm;
        lo = rs_min(lo, RS_AT(st, RS_TRK_PL0 + i, j));
        RS_AT(st, RS_TRK_BL + i, j) = 0.0;
        s += p[RS_TRK_PAR_BT + RS_TRK_NBC * i + 9];
    }
    ST(PG, j) = ST(PN, j) > 0.0 && -lo < INFINITY ? 1.0 : 0.0; /* (no shadow, or not finite: no priming) */
    ST(PN, j) = 0.0;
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

/** The start-up's shadow bank: each member's model as a Kalman filter beside the start-up filter, from its
 *  estimate and covariance (over R) at its first correction where the hand-over can come (ready) on, scoring the
 *  samples it corrects with (reject: they only predict); BL the log-determinant part of the likelihood, PA the
 *  forgotten sum of nu^2 / S, PN its state: stopped where its arithmetic leaves the finite numbers (bank_prime). */
void rs_trk_bank_prime(double *st, int j, double y, double dt, const double *p, double R, int reject, int ready)
{
    double gam, h, d2;
    int i;
    if (ST(NKF, j) == 1.0 && !reject) { /* a start-up begins */
        ST(PN, j) = 0.0;
    }
    if (ST(PN, j) == 0.0) {
        if (ready && !reject) {
            double ir = 1.0 / R;
            for (i = 0; i < RS_TRK_NB; ++i) {
                int b = RS_TRK_BX + 3 * i, c = RS_TRK_PP + 6 * i;
                RS_AT(st, b, j) = ST(XR, j);
                RS_AT(st, b + 1, j) = ST(XV, j);
                RS_AT(st, b + 2, j) = ST(XA, j);
                RS_AT(st, RS_TRK_BL + i, j) = 0.0;
                RS_AT(st, RS_TRK_PA + i, j) = 0.0;
                RS_AT(st, c, j) = RS_AT(st, RS_TRK_PK, j) * ir;
                RS_AT(st, c + 1, j) = RS_AT(st, RS_TRK_PK + 1, j) * ir;
                RS_AT(st, c + 2, j) = RS_AT(st, RS_TRK_PK + 2, j) * ir;
                RS_AT(st, c + 3, j) = RS_AT(st, RS_TRK_PK + 5, j) * ir;
                RS_AT(st, c + 4, j) = RS_AT(st, RS_TRK_PK + 6, j) * ir;
                RS_AT(st, c + 5, j) = RS_AT(st, RS_TRK_PK + 10, j) * ir;
            }
            ST(PN, j) = 1.0;
        }
        return;
    }
    if (ST(PN, j) < 0.0) {
        return;
    }
    gam = exp(-dt * PAR(IFORGET));
    h = 0.5 * dt;
    d2 = dt * dt;
    for (i = 0; i < RS_TRK_NB; ++i) {
        int b = RS_TRK_BX + 3 * i, c = RS_TRK_PP + 6 * i;
        double x0 = RS_AT(st, b, j), x1 = RS_AT(st, b + 1, j), x2 = RS_AT(st, b + 2, j);
        double p00 = RS_AT(st, c, j), p01 = RS_AT(st, c + 1, j), p02 = RS_AT(st, c + 2, j);
        double p11 = RS_AT(st, c + 3, j), p12 = RS_AT(st, c + 4, j), p22 = RS_AT(st, c + 5, j);
        double a0, a1, a2, b1, b2, w, bl, pa, z;
        x0 = x0 + dt * (x1 + h * x2);
        x1 = x1 + dt * x2;
        /* P <- F P F^T + Q over R: white jerk at q_i / R = omega_i^6 dt */
        a0 = p00 + dt * p01 + h * dt * p02;
        a1 = p01 + dt * p11 + h * dt * p12;
        a2 = p02 + dt * p12 + h * dt * p22;
        b1 = p11 + dt * p12;
        b2 = p12 + dt * p22;
        w = exp(6.0 * p[RS_TRK_PAR_BT + RS_TRK_NBC * i]) * dt;
        p00 = a0 + dt * a1 + h * dt * a2;
        p01 = a1 + dt * a2;
        p02 = a2;
        p11 = b1 + dt * b2;
        p12 = b2;
        p00 += w * d2 * d2 * dt / 20.0;
        p01 += w * d2 * d2 / 8.0;
        p02 += w * d2 * dt / 6.0;
        p11 += w * d2 * dt / 3.0;
        p12 += w * d2 / 2.0;
        p22 += w * dt;
        bl = RS_AT(st, RS_TRK_BL + i, j);
        pa = RS_AT(st, RS_TRK_PA + i, j);
        if (!reject) { /* (p00 >= 0 exactly; rounding may make it negative where P / R reaches 1e20) */
            double s = rs_max(p00, 0.0) + 1.0, k0 = p00 / s, k1 = p01 / s, k2 = p02 / s, nu = y - x0;
            x0 = x0 + k0 * nu;
            x1 = x1 + k1 * nu;
            x2 = x2 + k2 * nu;
            p00 = p00 - k0 * k0 * s;
            p01 = p01 - k0 * k1 * s;
            p02 = p02 - k0 * k2 * s;
            p11 = p11 - k1 * k1 * s;
            p12 = p12 - k1 * k2 * s;
            p22 = p22 - k2 * k2 * s;
            bl = gam * bl - 0.5 * log(s);
            pa = gam * pa + nu * nu / s;
        }
        z = x0 + x1 + x2 + p00 + p01 + p02 + p11 + p12 + p22 + bl + pa;
        if (!(z - z == 0.0)) { /* not finite: the shadow stops, no priming */
            ST(PN, j) = -1.0;
            return;
        }
        RS_AT(st, b, j) = x0;
        RS_AT(st, b + 1, j) = x1;
        RS_AT(st, b + 2, j) = x2;
        RS_AT(st, c, j) = p00;
        RS_AT(st, c + 1, j) = p01;
        RS_AT(st, c + 2, j) = p02;
        RS_AT(st, c + 3, j) = p11;
        RS_AT(st, c + 4, j) = p12;
        RS_AT(st, c + 5, j) = p22;
        RS_AT(st, RS_TRK_BL + i, j) = bl;
        RS_AT(st, RS_TRK_PA + i, j) = pa;
    }
}

/* the mixture's sums with one more member (add_member) */
static void add_member(double s[7], double w, double d0, double d1, double d2, double v0, double v1, double v2)
{
    s[0] += w;
    s[1] += w * d0;
    s[2] += w * d1;
    s[3] += w * d2;
    s[4] += w * (v0 + d0 * d0);
    s[5] += w * (v1 + d1 * d1);
    s[6] += w * (v2 + d2 * d2);
}

/* the priming ended: PG 0, PM and PS NaN (primed_max) */
static void end_priming(double *st, int j)
{
    int k;
    ST(PG, j) = 0.0;
    for (k = 0; k < 3; ++k) {
        RS_AT(st, RS_TRK_PM + k, j) = NAN;
        RS_AT(st, RS_TRK_PS + k, j) = NAN;
    }
}

/** The primed posterior's largest log-weight, max(l_i + g L0_i) with the noise member's l_f if awake; NaN, and the
 *  priming ended, where g no longer moves a weight by more than the double's epsilon (primed_max). */
static double primed_max(double *st, int j, double g, int awake)
{
    double lm = -INFINITY, lo = 0.0;
    int i;
    for (i = 0; i < RS_TRK_NB; ++i) {
        lm = rs_max(lm, RS_AT(st, RS_TRK_BL + i, j) + g * RS_AT(st, RS_TRK_PL0 + i, j));
        lo = rs_min(lo, RS_AT(st, RS_TRK_PL0 + i, j));
    }
    if (-g * lo < RS_TRK_PRIME_END) {
        end_priming(st, j);
        return NAN;
    }
    return awake ? rs_max(lm, ST(FML, j)) : lm;
}

/** Advance every member over dt and, unless the sample is rejected, correct it and its likelihood; the mixture's
 *  estimate into XR .. XA (XJ = 0), its std into XSD .. ASD, its innovation variance over R into SMIX, its
 *  bandwidth into WMIX (bank_correct). While the priming runs (PG > 0, _bank_primed), also the primed posterior:
 *  weights exp(l_i + g L0_i), the noise member's exp(l_f); its mean less the published estimate into PM, its std
 *  about it into PS, the published estimate's root-mean-square error under it into XSD .. ASD (write_primed); its
 *  largest log-weight taken in the members' loop, its sums in the mixture's, beside the bank's own. */
void rs_trk_bank_correct(double *st, int j, double y, double dt, const double *p, double R, int reject, double rho,
                         double lwf)
{
    int awake = rho == rho, primed = ST(PG, j) > 0.0;
    double g[3], sf = 0.0, pvar[3] = {0.0, 0.0, 0.0}, zf;
    double gam = exp(-dt * PAR(IFORGET)), idt = 1.0 / dt, idt2 = idt * idt, hir = 0.5 / R, lmax = -INFINITY;
    double gp = ST(PG, j), lp = -INFINITY, lo = 0.0, u[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double r0, r1, r2, ws, m0, m1, m2, q0, q1, q2, sm, lw, iw;
    int i;
    if (primed && !reject) { /* the start-up's likelihoods forgotten as the bank's */
        gp *= gam;
        ST(PG, j) = gp;
    }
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
            if (primed) { /* the primed largest log-weight and lowest PL0 (primed_max) */
                double l0 = RS_AT(st, RS_TRK_PL0 + i, j);
                lp = rs_max(lp, l + gp * l0);
                lo = rs_min(lo, l0);
            }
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
    if (primed) {
        if (reject) {
            lp = primed_max(st, j, gp, awake);
        } else if (-gp * lo < RS_TRK_PRIME_END) { /* the priming ends (primed_max) */
            end_priming(st, j);
            lp = NAN;
        } else if (awake) {
            lp = rs_max(lp, ST(FML, j));
        }
        primed = lp == lp;
    }
    r0 = RS_AT(st, RS_TRK_BX, j); /* a shift: the sums of squares stay accurate */
    r1 = RS_AT(st, RS_TRK_BX + 1, j);
    r2 = RS_AT(st, RS_TRK_BX + 2, j);
    ws = m0 = m1 = m2 = q0 = q1 = q2 = sm = lw = 0.0;
    for (i = 0; i < RS_TRK_NB; ++i) {
        double li = RS_AT(st, RS_TRK_BL + i, j), z = li - lmax, zp, w, d0, d1, d2, v0, v1, v2;
        int b = RS_TRK_BX + 3 * i, c = RS_TRK_PAR_BT + RS_TRK_NBC * i;
        zp = primed ? li + gp * RS_AT(st, RS_TRK_PL0 + i, j) - lp : -INFINITY;
        if (z < RS_TRK_WEIGHT_FLOOR && !(zp >= RS_TRK_WEIGHT_FLOOR)) {
            continue;
        }
        d0 = RS_AT(st, b, j) - r0;
        d1 = RS_AT(st, b + 1, j) - r1;
        d2 = RS_AT(st, b + 2, j) - r2;
        v0 = R * p[c + 6];
        v1 = R * p[c + 7];
        v2 = R * p[c + 8];
        if (z >= RS_TRK_WEIGHT_FLOOR) {
            w = exp(z);
            ws += w;
            m0 += w * d0;
            m1 += w * d1;
            m2 += w * d2;
            q0 += w * (v0 + d0 * d0);
            q1 += w * (v1 + d1 * d1);
            q2 += w * (v2 + d2 * d2);
            sm += w * p[c + 9];
            lw += w * p[c];
        }
        if (zp >= RS_TRK_WEIGHT_FLOOR) { /* the primed posterior's sums (add_member) */
            if (i == 0 && !awake) { /* the bank's edge */
                v0 = v0 + edge_bias2(st, j, p, R, 0);
                v1 = v1 + edge_bias2(st, j, p, R, 1);
                v2 = v2 + edge_bias2(st, j, p, R, 2);
            }
            add_member(u, exp(zp), d0, d1, d2, v0, v1, v2);
        }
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
    zf = ST(FML, j) - lp;
    if (primed && awake && zf >= RS_TRK_WEIGHT_FLOOR) {
        add_member(u, exp(zf), RS_AT(st, RS_TRK_FMX, j) - r0, RS_AT(st, RS_TRK_FMX + 1, j) - r1,
                   RS_AT(st, RS_TRK_FMX + 2, j) - r2, R * pvar[0], R * pvar[1] * idt2, R * pvar[2] * idt2 * idt2);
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
    if (primed) { /* write_primed */
        double m[3], v[3], d[3];
        int k;
        iw = 1.0 / u[0];
        m[0] = u[1] * iw;
        m[1] = u[2] * iw;
        m[2] = u[3] * iw;
        d[0] = (r0 + m[0]) - ST(XR, j); /* the offset from the published estimate */
        d[1] = (r1 + m[1]) - ST(XV, j);
        d[2] = (r2 + m[2]) - ST(XA, j);
        for (k = 0; k < 3; ++k) {
            v[k] = rs_max(u[4 + k] * iw - m[k] * m[k], 0.0);
            RS_AT(st, RS_TRK_PM + k, j) = d[k];
            RS_AT(st, RS_TRK_PS + k, j) = sqrt(v[k]);
            RS_AT(st, RS_TRK_XSD + k, j) = sqrt(v[k] + d[k] * d[k]);
        }
    }
}

/** The start-up Kalman filter's own standard deviations (kalman_std). */
void rs_trk_kalman_std(double *st, int j)
{
    int k;
    ST(XSD, j) = sqrt(rs_max(RS_AT(st, RS_TRK_PK, j), 0.0));
    ST(VSD, j) = sqrt(rs_max(RS_AT(st, RS_TRK_PK + 5, j), 0.0));
    ST(ASD, j) = sqrt(rs_max(RS_AT(st, RS_TRK_PK + 10, j), 0.0));
    for (k = 0; k < 3; ++k) { /* no primed posterior */
        RS_AT(st, RS_TRK_PM + k, j) = NAN;
        RS_AT(st, RS_TRK_PS + k, j) = NAN;
    }
}

#else
typedef int rs_no_bank; /* the Python kernel has no bank: nothing to compile (ISO C wants a declaration) */
#endif
