/*
 * tracker_bank_design.c -- mirrors refshaper/methods/tracker/bank.py (the design-time half of the bank: each
 * member's steady Kalman gains, innovation variance and error variances, from the discrete algebraic Riccati
 * equation by the structure-preserving doubling algorithm, Chu, Fan, Lin, Linear Algebra Appl. 396, 2005).
 * The 3 x 3 products and the inverse are written out (the inverse by cofactors); every operation's order is the
 * one bank.py's scalar twin states.
 */
#include "tracker_kernel.h"

#if RS_TRK_HAS_BANK

typedef struct {
    double m[3][3];
} mat3;

static mat3 mm(const mat3 *a, const mat3 *b)
{
    mat3 c;
    int i, k;
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            c.m[i][k] = a->m[i][0] * b->m[0][k] + a->m[i][1] * b->m[1][k] + a->m[i][2] * b->m[2][k];
        }
    }
    return c;
}

static mat3 tr3(const mat3 *a)
{
    mat3 c;
    int i, k;
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            c.m[i][k] = a->m[k][i];
        }
    }
    return c;
}

static mat3 inv3(const mat3 *a)
{
    const double(*m)[3] = a->m;
    double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1], c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0], c10 = m[0][2] * m[2][1] - m[0][1] * m[2][2];
    double c11 = m[0][0] * m[2][2] - m[0][2] * m[2][0], c12 = m[0][1] * m[2][0] - m[0][0] * m[2][1];
    double c20 = m[0][1] * m[1][2] - m[0][2] * m[1][1], c21 = m[0][2] * m[1][0] - m[0][0] * m[1][2];
    double c22 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    mat3 r;
    r.m[0][0] = c00 / det;
    r.m[0][1] = c10 / det;
    r.m[0][2] = c20 / det;
    r.m[1][0] = c01 / det;
    r.m[1][1] = c11 / det;
    r.m[1][2] = c21 / det;
    r.m[2][0] = c02 / det;
    r.m[2][1] = c12 / det;
    r.m[2][2] = c22 / det;
    return r;
}

/** The steady predicted covariance (R = 1, dt = 1) of the white-jerk chain driven by intensity q (bank._riccati). */
static mat3 riccati(double q)
{
    static const double qj[3][3] = {{1.0 / 20.0, 1.0 / 8.0, 1.0 / 6.0}, {1.0 / 8.0, 1.0 / 3.0, 1.0 / 2.0},
                                    {1.0 / 6.0, 1.0 / 2.0, 1.0}};
    mat3 a = {{{1.0, 0.0, 0.0}, {1.0, 1.0, 0.0}, {0.5, 1.0, 1.0}}}; /* F^T */
    mat3 g = {{{1.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}}, x;
    int it, i, k;
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            x.m[i][k] = q * qj[i][k];
        }
    }
    for (it = 0; it < 100; ++it) {
        mat3 gx = mm(&g, &x), ipgx, w, aw, a_new, awg, at, agat, atx, atxw, xwa, g_new, x_new, xs;
        double diff = 0.0, big = 0.0;
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                ipgx.m[i][k] = (i == k ? 1.0 : 0.0) + gx.m[i][k];
            }
        }
        w = inv3(&ipgx);
        aw = mm(&a, &w);
        a_new = mm(&aw, &a);
        awg = mm(&aw, &g);
        at = tr3(&a);
        agat = mm(&awg, &at);
        atx = mm(&at, &x);
        atxw = mm(&atx, &w);
        xwa = mm(&atxw, &a);
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                g_new.m[i][k] = g.m[i][k] + agat.m[i][k];
                x_new.m[i][k] = x.m[i][k] + xwa.m[i][k];
            }
        }
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                g.m[i][k] = 0.5 * (g_new.m[i][k] + g_new.m[k][i]);
            }
        }
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                xs.m[i][k] = 0.5 * (x_new.m[i][k] + x_new.m[k][i]);
                diff = rs_max(diff, fabs(xs.m[i][k] - x.m[i][k]));
                big = rs_max(big, fabs(xs.m[i][k]));
            }
        }
        x = xs;
        a = a_new;
        if (diff <= 1e-15 * big) {
            break;
        }
    }
    return x;
}

/** The members' rows at the nominal period dt into table[RS_TRK_NB * RS_TRK_NBC] (bank.table). */
void rs_trk_bank_table(double w_max, double dt, double *table)
{
    double w_max_dt = w_max * dt, ldt = log(dt), dt2 = dt * dt, dt4 = pow(dt, 4.0);
    int i;
    for (i = 0; i < RS_TRK_NB; ++i) {
        double wdt = w_max_dt / pow(RS_TRK_BANK_RATIO, (double)i);
        mat3 pm = riccati(pow(wdt, 6.0));
        double s = pm.m[0][0] + 1.0, g0 = pm.m[0][0] / s, g1 = pm.m[1][0] / s, g2 = pm.m[2][0] / s;
        double *row = table + RS_TRK_NBC * i;
        row[0] = log(wdt);
        row[1] = g0;
        row[2] = g1;
        row[3] = g2;
        row[4] = 1.0 / s;
        row[5] = 0.5 * log(s);
        row[6] = pm.m[0][0] - g0 * g0 * s;
        row[7] = pm.m[1][1] - g1 * g1 * s;
        row[8] = pm.m[2][2] - g2 * g2 * s;
        row[9] = s;
    }
    for (i = 0; i < RS_TRK_NB; ++i) {
        table[RS_TRK_NBC * i] -= ldt;
        table[RS_TRK_NBC * i + 7] /= dt2;
        table[RS_TRK_NBC * i + 8] /= dt4;
    }
}

/** The variance over R of x_0 - x_1 (position, velocity dt, acceleration dt^2) of two steady members with scaled
 *  gains g[0], g[1] when the first one's model is true (white jerk at w0dt^6, R = 1, dt = 1): the covariance of the
 *  joint errors, C = A C A^T + B Q B^T, by the doubling iteration C <- C + A C A^T, A <- A A (bank._edge_variance,
 *  operation for operation). */
static void edge_variance(double w0dt, double g[2][3], double out[3])
{
    static const double qj[3][3] = {{1.0 / 20.0, 1.0 / 8.0, 1.0 / 6.0}, {1.0 / 8.0, 1.0 / 3.0, 1.0 / 2.0},
                                    {1.0 / 6.0, 1.0 / 2.0, 1.0}};
    static const double f[3][3] = {{1.0, 1.0, 0.5}, {0.0, 1.0, 1.0}, {0.0, 0.0, 1.0}};
    double q = pow(w0dt, 6.0), a[6][6], x[6][6], ax[6][6], a2[6][6], ik[2][3][3];
    int m, r, c, k, n, it;
    for (r = 0; r < 6; ++r) {
        for (c = 0; c < 6; ++c) {
            a[r][c] = 0.0;
        }
    }
    for (m = 0; m < 2; ++m) {
        for (r = 0; r < 3; ++r) {
            for (c = 0; c < 3; ++c) {
                ik[m][r][c] = (r == c ? 1.0 : 0.0) - (c == 0 ? g[m][r] : 0.0);
            }
        }
        for (r = 0; r < 3; ++r) {
            for (c = 0; c < 3; ++c) {
                double acc = 0.0;
                for (k = 0; k < 3; ++k) {
                    acc += ik[m][r][k] * f[k][c];
                }
                a[3 * m + r][3 * m + c] = acc;
            }
        }
    }
    for (r = 0; r < 6; ++r) { /* B Q B^T: the white jerk through I - L_i H, the noise through -L_i */
        for (c = 0; c < 6; ++c) {
            int mr = r / 3, rr = r % 3, mc = c / 3, rc = c % 3;
            double acc = 0.0;
            for (k = 0; k < 3; ++k) {
                for (n = 0; n < 3; ++n) {
                    acc += ik[mr][rr][k] * qj[k][n] * ik[mc][rc][n];
                }
            }
            x[r][c] = q * acc + g[mr][rr] * g[mc][rc];
        }
    }
    for (it = 0; it < 100; ++it) {
        double diff = 0.0, big = 0.0;
        for (r = 0; r < 6; ++r) {
            for (c = 0; c < 6; ++c) {
                double acc = 0.0;
                for (k = 0; k < 6; ++k) {
                    acc += a[r][k] * x[k][c];
                }
                ax[r][c] = acc;
            }
        }
        for (r = 0; r < 6; ++r) {
            for (c = 0; c < 6; ++c) {
                double acc = 0.0;
                for (k = 0; k < 6; ++k) {
                    acc += ax[r][k] * a[c][k];
                }
                x[r][c] += acc;
                diff = rs_max(diff, fabs(acc));
                big = rs_max(big, fabs(x[r][c]));
            }
        }
        for (r = 0; r < 6; ++r) {
            for (c = 0; c < 6; ++c) {
                double acc = 0.0;
                for (k = 0; k < 6; ++k) {
                    acc += a[r][k] * a[k][c];
                }
                a2[r][c] = acc;
            }
        }
        for (r = 0; r < 6; ++r) {
            for (c = 0; c < 6; ++c) {
                a[r][c] = a2[r][c];
            }
        }
        if (diff <= 1e-17 * big) {
            break;
        }
    }
    for (k = 0; k < 3; ++k) {
        out[k] = x[k][k] + x[3 + k][3 + k] - 2.0 * x[k][3 + k];
    }
}

/** The bank's edge (bank.edge): the variance over R of its two fastest members' difference under the fastest one's
 *  model (x, dx, ddx), then the squared factors 1 / (r^(3 - k) - 1)^2; table: the members' rows (rs_trk_bank_table). */
void rs_trk_bank_edge(double w_max, double dt, const double *table, double *edge)
{
    double g[2][3], v[3];
    int m, k;
    for (m = 0; m < 2; ++m) {
        for (k = 0; k < 3; ++k) {
            g[m][k] = table[RS_TRK_NBC * m + 1 + k];
        }
    }
    edge_variance(w_max * dt, g, v);
    for (k = 0; k < 3; ++k) {
        double fac = 1.0 / (pow(RS_TRK_BANK_RATIO, (double)(3 - k)) - 1.0);
        edge[k] = v[k];
        edge[3 + k] = fac * fac;
    }
    edge[1] /= dt * dt;
    edge[2] /= pow(dt, 4.0);
}

#else
typedef int rs_no_bank; /* the Python kernel has no bank: nothing to compile (ISO C wants a declaration) */
#endif
