/*
 * generator.c -- mirrors refshaper/_kernels/sigmoid_generator.py line for line: the sigmoid generator (30)/(40).
 *
 * One axis is dx1/dt = x2, dx2/dt = accel(x1, x2, chi); state rows RS_GEN_X1, RS_GEN_X2, RS_GEN_DX2 (accel at the
 * last sample, which doubles as the first stage of the next step), RS_GEN_HELD (the last sample); parameters
 * RS_GEN_PAR_M1 .. RS_GEN_PAR_K2 (the gains), RS_GEN_PAR_STEP (the largest step), RS_GEN_PAR_CODE (scheme + hold,
 * stepping.h).
 */
#include "rs_internal.h"
#include "stepping.h"

/** Right side of the second block of (30)/(40): -m2 s(k2 e2) - 0.5 m1 k1 (1 - s^2(k1 e1)) x2, s(x) = tanh(x / 2). */
static double accel(double x1, double x2, double chi, double m1, double k1, double m2, double k2)
{
    double s1 = tanh(0.5 * k1 * (x1 - chi));
    double s2 = tanh(0.5 * k2 * (x2 + m1 * s1));
    return -m2 * s2 - 0.5 * m1 * k1 * (1.0 - s1 * s1) * x2;
}

/** One explicit step of length h from (x1, x2); a1 = accel at the start (the first stage). */
static void explicit_step(double *x1, double *x2, double a1, double chi_mid, double chi_end, double m1, double k1,
                          double m2, double k2, double h, int rk4)
{
    double v2, a2, v3, a3, v4, a4, y1 = *x1, y2 = *x2;
    if (!rk4) {
        *x1 = y1 + h * y2;
        *x2 = y2 + h * a1;
        return;
    }
    v2 = y2 + 0.5 * h * a1;
    a2 = accel(y1 + 0.5 * h * y2, v2, chi_mid, m1, k1, m2, k2);
    v3 = y2 + 0.5 * h * a2;
    a3 = accel(y1 + 0.5 * h * v2, v3, chi_mid, m1, k1, m2, k2);
    v4 = y2 + h * a3;
    a4 = accel(y1 + h * v3, v4, chi_end, m1, k1, m2, k2);
    *x1 = y1 + h / 6.0 * (y2 + 2.0 * v2 + 2.0 * v3 + v4);
    *x2 = y2 + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

/** Integrate every axis over n_sub steps of h from the held sample to y, then evaluate DX2 (_advance). */
static void advance(double *st, int n_axes, const double *y, long n_sub, double h, double m1, double k1, double m2,
                    double k2, int rk4, int linear)
{
    int j;
    long i;
    for (j = 0; j < n_axes; ++j) {
        double x1 = RS_AT(st, RS_GEN_X1, j);
        double x2 = RS_AT(st, RS_GEN_X2, j);
        double a = RS_AT(st, RS_GEN_DX2, j);
        double c = RS_AT(st, RS_GEN_HELD, j);
        for (i = 0; i < n_sub; ++i) {
            double c0, cm, ce;
            rs_hold_points(c, y[j], i, n_sub, linear, &c0, &cm, &ce);
            if (i > 0) {
                a = accel(x1, x2, c0, m1, k1, m2, k2);
            }
            explicit_step(&x1, &x2, a, cm, ce, m1, k1, m2, k2, h, rk4);
        }
        RS_AT(st, RS_GEN_X1, j) = x1;
        RS_AT(st, RS_GEN_X2, j) = x2;
        RS_AT(st, RS_GEN_DX2, j) = accel(x1, x2, y[j], m1, k1, m2, k2);
        RS_AT(st, RS_GEN_HELD, j) = y[j];
    }
}

/** The kernel's step: every axis over dt from the held sample to y (dt = 0: the kernel's init, DX2 evaluated). */
void rs_gen_step(double *st, int n_axes, const double *y, double dt, const double *p)
{
    int code = (int)p[RS_GEN_PAR_CODE];
    double h;
    long n_sub = rs_substeps(dt, p[RS_GEN_PAR_STEP], &h);
    advance(st, n_axes, y, n_sub, h, p[RS_GEN_PAR_M1], p[RS_GEN_PAR_K1], p[RS_GEN_PAR_M2], p[RS_GEN_PAR_K2],
            (code & 1) != 0, (code & 2) != 0);
}
