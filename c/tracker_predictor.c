/*
 * tracker_predictor.c -- mirrors refshaper/methods/tracker/_predictor_kernel.py (_root8, fading_gains, fading_gains3,
 * innovation_ratio, innovation_ratio3, _predict, _kf_prior, _kf_predict, _kf_predict3, _kf_correct, _replay, _noise,
 * _correct, estimate): the observer of the target on the chain of integrators, its Kalman start-up, the noise
 * estimate from third differences and the innovation gate (docs/tracker.md, section 4).
 */
#include "tracker_kernel.h"

/* the start-up buffer holds the warm-up samples */
typedef char rs_warmup_fits_the_buffer[(RS_TRK_WARMUP_SAMPLES <= RS_TRK_NBUF) ? 1 : -1];

static double root8(double x) { return sqrt(sqrt(sqrt(x))); }

/* omega_e: the steady Kalman bandwidth of the chain, (q / (R dt))^(1 / (2 order)) (noise_bandwidth) */
static double noise_bandwidth(double R, double dt, double q, int order)
{
    if (R > 0.0 && dt > 0.0) {
        return order == 4 ? root8(q / (R * dt)) : pow(q / (R * dt), 1.0 / 6.0);
    }
    return INFINITY;
}

/** WE, computed now if rs_trk_noise deferred it (the bank with the band rule running: NaN; _omega_e). */
double rs_trk_omega_e(double *st, int j, double dt, const double *p)
{
    double we = ST(WE, j);
    if (we != we) {
        we = noise_bandwidth(ST(RNOISE, j), dt, PAR(Q), PAR(ORDER) == 3.0 ? 3 : 4);
        ST(WE, j) = we;
    }
    return we;
}

static void fading_gains(double rho, double g[4])
{
    double s = 1.0 - rho, r2 = rho * rho;
    g[0] = 1.0 - r2 * r2;
    g[1] = s * s * ((11.0 * rho + 14.0) * rho + 11.0) / 6.0;
    g[2] = 2.0 * s * s * s * (1.0 + rho);
    g[3] = s * s * s * s;
}

static void fading_gains3(double rho, double g[3])
{
    double s = 1.0 - rho;
    g[0] = 1.0 - rho * rho * rho;
    g[1] = 1.5 * s * s * (1.0 + rho);
    g[2] = s * s * s;
}

static double innovation_ratio3(double rho)
{
    double r1 = 1.0 + rho, r2 = r1 * r1;
    return 2.0 * ((rho + 5.0) * rho + 10.0) / (r1 * r2 * r2);
}

static double innovation_ratio(double rho)
{
    double r1 = 1.0 + rho, r2 = r1 * r1;
    return 2.0 * (((rho + 7.0) * rho + 21.0) * rho + 35.0) / (r1 * r2 * r2 * r2);
}

static void predict(double *st, int j, double dt)
{
    double x0 = ST(XR, j), x1 = ST(XV, j), x2 = ST(XA, j), x3 = ST(XJ, j);
    ST(XR, j) = x0 + dt * (x1 + dt * (0.5 * x2 + dt * x3 / 6.0));
    ST(XV, j) = x1 + dt * (x2 + 0.5 * dt * x3);
    ST(XA, j) = x2 + dt * x3;
}

#define PK(i, j) RS_AT(st, RS_TRK_PK + (i), j)

static void kf_prior(double *st, int j, double pos_var, int order)
{
    double vm = rs_max(ST(VHI, j), -ST(VLO, j));
    double d0 = pos_var, d1 = vm * vm, d2 = ST(AMAX, j) * ST(AMAX, j);
    double d3 = order == 4 ? ST(JMAX, j) * ST(JMAX, j) : 0.0;
    int i;
    for (i = 0; i < 16; ++i) {
        PK(i, j) = 0.0;
    }
    PK(0, j) = d0;
    PK(5, j) = d1;
    PK(10, j) = d2;
    PK(15, j) = d3;
}

static void kf_predict(double *st, int j, double dt, double q)
{
    static const double fact[4] = {6.0, 2.0, 1.0, 1.0};
    double f01 = dt, f02 = 0.5 * dt * dt, f03 = dt * dt * dt / 6.0, f12 = dt, f13 = 0.5 * dt * dt, f23 = dt;
    int r, c;
    for (c = 0; c < 4; ++c) { /* M = F P */
        double p0 = PK(c, j), p1 = PK(4 + c, j), p2 = PK(8 + c, j), p3 = PK(12 + c, j);
        PK(c, j) = p0 + f01 * p1 + f02 * p2 + f03 * p3;
        PK(4 + c, j) = p1 + f12 * p2 + f13 * p3;
        PK(8 + c, j) = p2 + f23 * p3;
    }
    for (r = 0; r < 4; ++r) { /* P = M F^T + Q */
        double m0 = PK(4 * r, j), m1 = PK(4 * r + 1, j), m2 = PK(4 * r + 2, j), m3 = PK(4 * r + 3, j);
        PK(4 * r, j) = m0 + f01 * m1 + f02 * m2 + f03 * m3;
        PK(4 * r + 1, j) = m1 + f12 * m2 + f13 * m3;
        PK(4 * r + 2, j) = m2 + f23 * m3;
    }
    for (r = 0; r < 4; ++r) {
        for (c = 0; c < 4; ++c) {
            PK(4 * r + c, j) += q * rs_powi(dt, 7 - r - c) / (fact[r] * fact[c] * (double)(7 - r - c));
        }
    }
    for (r = 0; r < 4; ++r) { /* keep it symmetric */
        for (c = r + 1; c < 4; ++c) {
            double m = 0.5 * (PK(4 * r + c, j) + PK(4 * c + r, j));
            PK(4 * r + c, j) = m;
            PK(4 * c + r, j) = m;
        }
    }
}

static void kf_predict3(double *st, int j, double dt, double q)
{
    static const double fact[3] = {2.0, 1.0, 1.0};
    double f01 = dt, f02 = 0.5 * dt * dt, f12 = dt;
    int r, c;
    for (c = 0; c < 3; ++c) { /* M = F P */
        double p0 = PK(c, j), p1 = PK(4 + c, j), p2 = PK(8 + c, j);
        PK(c, j) = p0 + f01 * p1 + f02 * p2;
        PK(4 + c, j) = p1 + f12 * p2;
    }
    for (r = 0; r < 3; ++r) { /* P = M F^T + Q */
        double m0 = PK(4 * r, j), m1 = PK(4 * r + 1, j), m2 = PK(4 * r + 2, j);
        PK(4 * r, j) = m0 + f01 * m1 + f02 * m2;
        PK(4 * r + 1, j) = m1 + f12 * m2;
    }
    for (r = 0; r < 3; ++r) {
        for (c = 0; c < 3; ++c) {
            PK(4 * r + c, j) += q * rs_powi(dt, 5 - r - c) / (fact[r] * fact[c] * (double)(5 - r - c));
        }
    }
    for (r = 0; r < 3; ++r) { /* keep it symmetric */
        for (c = r + 1; c < 3; ++c) {
            double m = 0.5 * (PK(4 * r + c, j) + PK(4 * c + r, j));
            PK(4 * r + c, j) = m;
            PK(4 * c + r, j) = m;
        }
    }
}

/** Kalman correction with innovation nu; returns the position gain (_kf_correct). */
static double kf_correct(double *st, int j, double nu, double R)
{
    double s = PK(0, j) + R, kk[4];
    int r, c;
    kk[0] = PK(0, j) / s;
    kk[1] = PK(4, j) / s;
    kk[2] = PK(8, j) / s;
    kk[3] = PK(12, j) / s;
    for (r = 0; r < 4; ++r) {
        for (c = 0; c < 4; ++c) {
            PK(4 * r + c, j) -= kk[r] * kk[c] * s;
        }
    }
    ST(XR, j) += kk[0] * nu;
    ST(XV, j) += kk[1] * nu;
    ST(XA, j) += kk[2] * nu;
    ST(XJ, j) += kk[3] * nu;
    return kk[0];
}

#ifdef RS_TRK_PAR_BAND
/** The bank's start-up (BAND): the mean squares (P-_i0)^2 / S of the start-up filter's coming corrections under its
 * own model into DR2, DV2, DA2, on the predicted covariance (startup_increments). */
static inline void startup_increments(double *st, int j, double R)
{
    double s = PK(0, j) + R;
    ST(DR2, j) = PK(0, j) * PK(0, j) / s;
    ST(DV2, j) = PK(4, j) * PK(4, j) / s;
    ST(DA2, j) = PK(8, j) * PK(8, j) / s;
}
#endif

/** Start-up: restart the Kalman filter from the first buffered sample and run it over the buffer (_replay). */
static void replay(double *st, int j, int n, double R, double q, int order, int band)
{
    int i;
    ST(XR, j) = ST(BUF, j);
    ST(XV, j) = ST(V0, j);
    ST(XA, j) = 0.0;
    ST(XJ, j) = 0.0;
    kf_prior(st, j, R, order);
    for (i = 1; i <= n; ++i) {
        double d = RS_AT(st, RS_TRK_BUFI + i, j);
        predict(st, j, d);
        if (order == 4) {
            kf_predict(st, j, d, q);
        } else {
            kf_predict3(st, j, d, q);
        }
#ifdef RS_TRK_PAR_BAND
        if (i == n && band) {
            startup_increments(st, j, R);
        }
#else
        (void)band;
#endif
        (void)kf_correct(st, j, RS_AT(st, RS_TRK_BUF + i, j) - ST(XR, j), R);
    }
}

/** The fading predictor of order 3, not the bank (feasible_jerk): a feasible target's jerk is neither noise nor an
 * outlier. */
static inline int feasible_jerk(const double *p)
{
#if RS_TRK_HAS_BANK
    return PAR(ORDER) == 3.0 && PAR(BANK) == 0.0;
#else
    return PAR(ORDER) == 3.0;
#endif
}

#if RS_TRK_HAS_BANK
/** The bank's gate: where the noise member is the most likely member, a sample whose third difference is within
 * J dt^3 + gate sqrt(20 R_f) is no outlier; D3 NaN: no verdict (clean_feasible). */
static inline int clean_feasible(const double *st, int j, double dt, double gate)
{
    double jd = ST(JMAX, j) * dt * dt * dt;
    return ST(FMTOP, j) > 0.0 && fabs(ST(D3, j)) <= jd + gate * sqrt(20.0 * ST(RF, j));
}
#endif

/** The largest innovation the order-3 fading observer shows on a target whose jerk stays within J:
 * J dt^3 / (1 - rho)^3, rho = exp(-omega_e dt) (feasible_innovation). */
static inline double feasible_innovation(double jmax, double dt, double we)
{
    double s = 1.0 - exp(-we * dt);
    return jmax * dt * dt * dt / (s * s * s);
}

/** The noise estimate, R, omega_e and the start-up; whether the sample goes on to rs_trk_correct (_noise). */
int rs_trk_noise(double *st, int j, double y, double dt, const double *p)
{
    int n = (int)ST(NSEEN, j), auto_noise = PAR(NOISE) < 0.0, order = PAR(ORDER) == 3.0 ? 3 : 4, nw;
    double q = PAR(Q), sig, R, y1 = ST(Y1, j), y2 = ST(Y2, j), i1 = ST(I1, j);
    int even = n >= 3 && fabs(dt - ST(I1, j)) <= 1e-6 * dt && fabs(dt - ST(I2, j)) <= 1e-6 * dt;
#if RS_TRK_HAS_BANK
    if (PAR(BANK) > 0.0) { /* the bank's gate reads it (clean_feasible) */
        ST(D3, j) = even ? y - 3.0 * ST(Y1, j) + 3.0 * ST(Y2, j) - ST(Y3, j) : NAN;
    }
#endif
    if (auto_noise) {
        if (even) {
            double d3 = y - 3.0 * ST(Y1, j) + 3.0 * ST(Y2, j) - ST(Y3, j);
            double z, m = ST(ND3, j) + 1.0, s2 = ST(S2, j), dtt, gain;
            if (feasible_jerk(p)) { /* the part a jerk within J makes is the target's, not noise */
                d3 = fabs(d3) - ST(JMAX, j) * dt * dt * dt;
                if (d3 < 0.0) {
                    d3 = 0.0;
                }
            }
            z = d3 * d3 / 20.0;
            if (m > 4.0) {
                z = rs_min(z, PAR(CCLIP) * PAR(CCLIP) * s2);
            }
            dtt = ST(C_DTT, j);
            gain = m * dtt > 1.0 + 1e-9 ? dtt : rs_max(dtt, 1.0 / m);
            ST(S2, j) = s2 + gain * (z - s2);
#if RS_TRK_HAS_BANK
            if (PAR(BANK) > 0.0) { /* the noise member's: the part beyond what a jerk within J makes */
                d3 = fabs(d3) - ST(JMAX, j) * dt * dt * dt;
                if (d3 < 0.0) {
                    d3 = 0.0;
                }
                z = d3 * d3 / 20.0;
                s2 = ST(S2F, j);
                if (m > 4.0) {
                    z = rs_min(z, PAR(CCLIP) * PAR(CCLIP) * s2);
                }
                ST(S2F, j) = s2 + gain * (z - s2);
            }
#endif
            ST(ND3, j) = m;
        }
        sig = ST(ND3, j) > 0.0 ? sqrt(ST(S2, j) / PAR(BETA)) : 0.0;
#if RS_TRK_HAS_BANK
        if (PAR(BANK) > 0.0) {
            double sf = ST(ND3, j) > 0.0 ? sqrt(ST(S2F, j) / PAR(BETA)) : 0.0;
            sf = rs_max(sf, PAR(SIGFLOOR) * (1.0 + fabs(y)));
            ST(RF, j) = sf * sf;
        }
#endif
    } else {
        sig = PAR(NOISE);
    }
    sig = rs_max(sig, PAR(SIGFLOOR) * (1.0 + fabs(y)));
    R = sig * sig;
#if RS_TRK_HAS_BANK
    if (!auto_noise && PAR(BANK) > 0.0) {
        ST(RF, j) = R;
    }
#endif
    ST(Y3, j) = y2;
    ST(Y2, j) = y1;
    ST(Y1, j) = y;
    ST(I2, j) = i1;
    ST(I1, j) = dt;
    /* omega_e, unless the bank runs with the band rule: its bound replaces it (NaN: deferred, rs_trk_omega_e) */
#ifdef RS_TRK_PAR_BAND
    ST(WE, j) = PAR(BAND) > 0.0 && ST(FADE, j) > 0.0 ? NAN : noise_bandwidth(R, dt, q, order);
#else
    ST(WE, j) = noise_bandwidth(R, dt, q, order);
#endif
    ST(RNOISE, j) = R;
    ST(NSEEN, j) = (double)n + 1.0;
    if (n == 0) { /* the first sample: the level, the velocity prior of the initial state */
        ST(XR, j) = y;
        ST(XV, j) = ST(V0, j);
        ST(XA, j) = 0.0;
        ST(XJ, j) = 0.0;
        kf_prior(st, j, R, order);
#if RS_TRK_HAS_BANK
        rs_trk_kalman_std(st, j);
#endif
        ST(BUF, j) = y;
        return 0;
    }
    nw = (int)PAR(NWARM);
    if (auto_noise && n < nw) { /* start-up: replay the buffered samples with the current noise estimate */
        RS_AT(st, RS_TRK_BUF + n, j) = y;
        RS_AT(st, RS_TRK_BUFI + n, j) = dt;
        if (ST(ND3, j) < 3.0) { /* too few third differences to tell noise from motion: follow the level only */
            ST(XR, j) = y;
            return 0;
        }
#ifdef RS_TRK_PAR_BAND
        replay(st, j, n, R, q, order, PAR(BAND) > 0.0);
#else
        replay(st, j, n, R, q, order, 0);
#endif
#if RS_TRK_HAS_BANK
        rs_trk_kalman_std(st, j);
#endif
        return 0;
    }
    return 1;
}

/** Predict, gate, correct (after rs_trk_noise said yes; _correct). */
void rs_trk_correct(double *st, int j, double y, double dt, const double *p)
{
    int auto_noise = PAR(NOISE) < 0.0, order = PAR(ORDER) == 3.0 ? 3 : 4, nw = (int)PAR(NWARM), fade, bank;
    double q = PAR(Q), R = ST(RNOISE, j), rho, scale2, nu, gate, rho_n = NAN, lw_n = NAN;
    predict(st, j, dt);
    fade = ST(FADE, j) > 0.0;
#if RS_TRK_HAS_BANK
    bank = PAR(BANK) > 0.0;
#else
    bank = 0;
#endif
    /* the fading gains' eigenvalue (the bank in fade reads none: its omega_e may be deferred) */
    rho = fade && bank ? NAN : exp(-rs_trk_omega_e(st, j, dt, p) * dt);
#if RS_TRK_HAS_BANK
    if (fade && bank) { /* the noise member is awake where omega_e exceeds the fastest member: q / (R dt) > w_max^6 */
        double w2 = PAR(BWMAX) * PAR(BWMAX), rf = ST(RF, j);
        if (rf * dt * (w2 * w2 * w2) < q) {
            double wf = pow(q / (rf * dt), 1.0 / 6.0); /* its bandwidth (q / (R_f dt))^(1/6) */
            rho_n = exp(-wf * dt);
            lw_n = log(rs_min(wf, 1.0 / dt));
        }
    }
#endif
    if (fade) {
        double ratio;
#if RS_TRK_HAS_BANK
        ratio = bank ? ST(SMIX, j) : (order == 4 ? innovation_ratio(rho) : innovation_ratio3(rho));
#else
        ratio = order == 4 ? innovation_ratio(rho) : innovation_ratio3(rho);
#endif
        scale2 = rs_max(ratio * R, ST(SNU, j));
    } else {
        if (order == 4) {
            kf_predict(st, j, dt, q);
        } else {
            kf_predict3(st, j, dt, q);
        }
        scale2 = PK(0, j) + R;
    }
    nu = y - ST(XR, j);
    gate = PAR(GATE);
    if (gate > 0.0) {
        if (fade) { /* robust EWMA of nu^2: the model mismatch on top of the noise */
            double c = PAR(CCLIP);
            ST(SNU, j) += ST(C_DTT, j) * (rs_min(nu * nu, c * c * scale2) - ST(SNU, j));
        }
        double mj = feasible_jerk(p) ? feasible_innovation(ST(JMAX, j), dt, rs_trk_omega_e(st, j, dt, p)) : 0.0;
        int out = mj == 0.0 ? nu * nu > gate * gate * scale2 : fabs(nu) > gate * sqrt(scale2) + mj;
#if RS_TRK_HAS_BANK
        out = out && !(bank && fade && clean_feasible(st, j, dt, gate));
#endif
        if (out) {
            ST(REJ, j) += 1.0;
            if (ST(REJ, j) <= PAR(KACC)) { /* an outlier: keep the prediction */
                ST(NREJ, j) += 1.0;
#if RS_TRK_HAS_BANK
                if (bank && fade) { /* every member keeps its prediction */
                    rs_trk_bank_correct(st, j, y, dt, p, R, 1, rho_n, lw_n);
                } else if (!fade) {
                    rs_trk_kalman_std(st, j); /* the predicted covariance's */
                    if (bank) { /* the start-up's shadow bank only predicts (rs_trk_bank_prime) */
                        rs_trk_bank_prime(st, j, y, dt, p, R, 1, 0);
                    }
                }
#endif
                return;
            }
            ST(NRESET, j) += 1.0; /* the second rejection in a row: a real step, re-acquire */
            ST(REJ, j) = 0.0;
            kf_prior(st, j, nu * nu, order);
            ST(FADE, j) = 0.0;
            ST(NKF, j) = 0.0;
            fade = 0;
            rho = exp(-rs_trk_omega_e(st, j, dt, p) * dt); /* the Kalman start-up's switch reads it */
        } else {
            ST(REJ, j) = 0.0;
        }
    }
    if (fade && bank) {
#if RS_TRK_HAS_BANK
        rs_trk_bank_correct(st, j, y, dt, p, R, 0, rho_n, lw_n);
#endif
    } else if (fade) {
        if (order == 4) {
            double g[4];
            fading_gains(rho, g);
            ST(XR, j) += g[0] * nu;
            ST(XV, j) += g[1] * nu / dt;
            ST(XA, j) += g[2] * nu / (dt * dt);
            ST(XJ, j) += g[3] * nu / (dt * dt * dt);
        } else {
            double g[3];
            fading_gains3(rho, g);
            ST(XR, j) += g[0] * nu;
            ST(XV, j) += g[1] * nu / dt;
            ST(XA, j) += g[2] * nu / (dt * dt);
        }
    } else {
        double k0, g0;
#ifdef RS_TRK_PAR_BAND
        if (PAR(BAND) > 0.0) {
            startup_increments(st, j, R);
        }
#endif
        k0 = kf_correct(st, j, nu, R);
#if RS_TRK_HAS_BANK
        rs_trk_kalman_std(st, j);
#endif
        ST(NKF, j) += 1.0;
#if RS_TRK_HAS_BANK
        if (bank) { /* the start-up's shadow bank scores the sample (rs_trk_bank_prime) */
            rs_trk_bank_prime(st, j, y, dt, p, R, 0, !auto_noise || ST(ND3, j) >= (double)nw);
        }
#endif
        g0 = order == 4 ? 1.0 - rs_powi(rho, 4) : 1.0 - rs_powi(rho, 3);
        if (k0 <= g0 && ST(NKF, j) >= (double)order && (!auto_noise || ST(ND3, j) >= (double)nw)) {
            ST(FADE, j) = 1.0; /* the Kalman gain has fallen to the fading one: switch */
            ST(SNU, j) = (order == 4 ? innovation_ratio(rho) : innovation_ratio3(rho)) * R;
#if RS_TRK_HAS_BANK
            if (bank) { /* the bank takes over from the start-up filter's estimate */
                rs_trk_bank_start(st, j, p);
                ST(WMIX, j) = ST(WE, j); /* computed (not deferred): FADE was 0 at rs_trk_noise or re-acquired */
                ST(SNU, j) = ST(SMIX, j) * R;
            }
#endif
        }
    }
}

/** One finite sample y at dt after the previous one: noise estimate, predict, gate, correct (estimate). */
void rs_trk_estimate(double *st, int j, double y, double dt, const double *p)
{
    if (rs_trk_noise(st, j, y, dt, p)) {
        rs_trk_correct(st, j, y, dt, p);
    }
}
