/*
 * generator_stream.c -- the streaming face of the sigmoid generator: mirrors refshaper.generator.Generator (its
 * options, defaults and refusals) on top of the kernel of generator.c. Every check comes before any write.
 */
#include "rs_internal.h"
#include "stepping.h"

/** |R(z)|^2 of the scheme's stability function at z = zr + i zi (refshaper.integrators.stability_function). */
static double stability_modulus2(double zr, double zi, int method)
{
    double rr, ri;
    if (method == RS_EULER) {
        rr = 1.0 + zr;
        ri = zi;
    } else { /* 1 + z (1 + z (1/2 + z (1/6 + z / 24))), by Horner */
        double cr = 1.0 / 6.0 + zr / 24.0, ci = zi / 24.0, tr;
        tr = 0.5 + (zr * cr - zi * ci);
        ci = zr * ci + zi * cr;
        cr = tr;
        tr = 1.0 + (zr * cr - zi * ci);
        ci = zr * ci + zi * cr;
        cr = tr;
        rr = 1.0 + (zr * cr - zi * ci);
        ri = zr * ci + zi * cr;
    }
    return rr * rr + ri * ri;
}

/** Largest step with |R(h lambda)| <= 1 for both eigenvalues of (30) linearised at the equilibrium
 *  (refshaper.integrators.max_stable_step on refshaper.generator.linearised_eigenvalues; the same bisection, the
 *  eigenvalues in closed form: the threshold agrees to rounding, not bit for bit). */
static double max_stable_step(double m1, double k1, double m2, double k2, int method)
{
    double a = 0.25 * m2 * k2 * m1 * k1, b = 0.5 * (m2 * k2 + m1 * k1), disc = b * b - 4.0 * a;
    double lr[2], li[2], hmax = INFINITY;
    int e, it;
    if (disc >= 0.0) {
        double s = sqrt(disc);
        lr[0] = 0.5 * (-b + s);
        lr[1] = 0.5 * (-b - s);
        li[0] = li[1] = 0.0;
    } else {
        lr[0] = lr[1] = -0.5 * b;
        li[0] = 0.5 * sqrt(-disc);
        li[1] = -li[0];
    }
    for (e = 0; e < 2; ++e) {
        double lo = 0.0, hi, mod = sqrt(lr[e] * lr[e] + li[e] * li[e]);
        if (lr[e] >= 0.0) {
            continue;
        }
        hi = 10.0 / mod;
        for (it = 0; it < 2000 && stability_modulus2(hi * lr[e], hi * li[e], method) <= 1.0; ++it) {
            hi *= 2.0;
        }
        for (it = 0; it < 100; ++it) {
            double mid = 0.5 * (lo + hi);
            if (stability_modulus2(mid * lr[e], mid * li[e], method) <= 1.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hmax = rs_min(hmax, lo);
    }
    return hmax;
}

/** The generator's check of an interval (_SigmoidCore.check_interval): the sub-step budget, then stability. */
static int check_interval(double interval, double step, double h_stable)
{
    double h = step;
    if (interval > 0.0) {
        double ratio = interval / step * (1.0 - 1e-12);
        if (!(ratio <= (double)RS_MAX_SUBSTEPS)) {
            return RS_ESTEP;
        }
        (void)rs_substeps(interval, step, &h);
    }
    return h > h_stable ? RS_ESTEP : RS_OK;
}

int rs_generator_options_default(rs_generator_options *opt)
{
    rs_generator_options d = RS_GENERATOR_OPTIONS_DEFAULT;
    if (!opt) {
        return RS_EINVAL;
    }
    *opt = d;
    return RS_OK;
}

int rs_generator_init(rs_generator *g, int n_axes, double m1, double k1, double m2, double k2, double dt, double step,
                      const double *x1_0)
{
    return rs_generator_init_opt(g, n_axes, m1, k1, m2, k2, dt, step, x1_0, 0);
}

int rs_generator_init_opt(rs_generator *g, int n_axes, double m1, double k1, double m2, double k2, double dt,
                          double step, const double *x1_0, const rs_generator_options *opt)
{
    rs_generator_options o = RS_GENERATOR_OPTIONS_DEFAULT;
    double h_stable, gains[4];
    int i, j, r, rc;
    if (!g || !x1_0) {
        return RS_EINVAL;
    }
    if (opt) {
        o = *opt;
    }
    if ((o.method != RS_EULER && o.method != RS_RK4) || (o.hold != RS_LINEAR && o.hold != RS_ZOH)
        || (o.nan_policy != RS_NAN_RAISE && o.nan_policy != RS_NAN_HOLD) || !(step >= 0.0 && step < INFINITY)) {
        return RS_EINVAL;
    }
    if (n_axes < 1 || n_axes > RS_MAX_AXES) {
        return RS_EAXES;
    }
    gains[0] = m1;
    gains[1] = k1;
    gains[2] = m2;
    gains[3] = k2;
    for (i = 0; i < 4; ++i) {
        if (!(isfinite(gains[i]) && gains[i] > 0.0)) {
            return RS_ELIMITS;
        }
    }
    if (!(isfinite(dt) && dt > 0.0)) {
        return RS_ELIMITS;
    }
    for (j = 0; j < n_axes; ++j) {
        if (!isfinite(x1_0[j]) || (o.x2_0 && !isfinite(o.x2_0[j]))) {
            return RS_ELIMITS;
        }
    }
    if (step == 0.0) {
        step = rs_min(o.method == RS_EULER ? RS_GEN_DEFAULT_STEP_EULER : RS_GEN_DEFAULT_STEP_RK4, dt);
    }
    h_stable = max_stable_step(m1, k1, m2, k2, o.method);
    rc = check_interval(dt, step, h_stable); /* the Generator's construction check of its nominal period */
    if (rc != RS_OK) {
        return rc;
    }
    /* accepted: build the object */
    g->magic = RS_MAGIC_GENERATOR;
    g->n_axes = n_axes;
    g->nan_policy = o.nan_policy;
    g->timed = -1;
    g->n_seen = 0;
    g->held_count = 0;
    g->last_held = 0;
    g->method = o.method;
    g->dt = dt;
    g->t_last = 0.0;
    g->checked = dt;
    g->h_stable = h_stable;
    g->p[RS_GEN_PAR_M1] = m1;
    g->p[RS_GEN_PAR_K1] = k1;
    g->p[RS_GEN_PAR_M2] = m2;
    g->p[RS_GEN_PAR_K2] = k2;
    g->p[RS_GEN_PAR_STEP] = step;
    g->p[RS_GEN_PAR_CODE] = (double)((o.method == RS_RK4 ? RS_STEP_RK4 : RS_STEP_EULER)
                                 + (o.hold == RS_ZOH ? RS_STEP_ZOH : RS_STEP_LINEAR));
    for (r = 0; r < RS_GEN_N_STATE; ++r) {
        for (j = 0; j < RS_MAX_AXES; ++j) {
            RS_AT(g->st, r, j) = NAN; /* DX2 and HELD are set by the first update */
        }
    }
    for (j = 0; j < n_axes; ++j) {
        RS_AT(g->st, RS_GEN_X1, j) = x1_0[j];
        RS_AT(g->st, RS_GEN_X2, j) = o.x2_0 ? o.x2_0[j] : RS_GEN_DEFAULT_X2_0;
    }
    return RS_OK;
}

static int update(rs_generator *g, int want_timed, double t, const double *chi, double *x1, double *x2, double *dx2)
{
    double y[RS_MAX_AXES], interval;
    int held_any, rc, j, n;
    if (!g || !chi) {
        return RS_EINVAL;
    }
    if (g->magic != RS_MAGIC_GENERATOR || g->n_axes < 1 || g->n_axes > RS_MAX_AXES) {
        return RS_EINIT;
    }
    n = g->n_axes;
    rc = rs_sample_check(chi, n, g->n_seen, g->nan_policy, &RS_AT(g->st, RS_GEN_HELD, 0), y, &held_any);
    if (rc != RS_OK) {
        return rc;
    }
    rc = rs_interval_of(g->timed, g->n_seen, t, g->t_last, g->dt, want_timed, &interval);
    if (rc != RS_OK) {
        return rc;
    }
    if (g->n_seen > 0 && interval > g->checked) {
        rc = check_interval(interval, g->p[RS_GEN_PAR_STEP], g->h_stable);
        if (rc != RS_OK) {
            return rc;
        }
        g->checked = interval;
    }
    /* accepted: from here on the state changes */
    rs_gen_step(g->st, n, y, g->n_seen == 0 ? 0.0 : interval, g->p);
    if (g->n_seen == 0) {
        g->timed = want_timed;
    }
    if (want_timed) {
        g->t_last = t;
    }
    g->n_seen += 1;
    g->last_held = held_any;
    g->held_count += held_any;
    for (j = 0; j < n; ++j) {
        if (x1) {
            x1[j] = RS_AT(g->st, RS_GEN_X1, j);
        }
        if (x2) {
            x2[j] = RS_AT(g->st, RS_GEN_X2, j);
        }
        if (dx2) {
            dx2[j] = RS_AT(g->st, RS_GEN_DX2, j);
        }
    }
    return RS_OK;
}

int rs_generator_update(rs_generator *g, const double *chi, double *x1, double *x2, double *dx2)
{
    return update(g, 0, 0.0, chi, x1, x2, dx2);
}

int rs_generator_update_at(rs_generator *g, double t, const double *chi, double *x1, double *x2, double *dx2)
{
    return update(g, 1, t, chi, x1, x2, dx2);
}

int rs_generator_state_row(const rs_generator *g, int row, double *out)
{
    int j;
    if (!g || !out || row < 0 || row >= RS_GEN_N_STATE) {
        return RS_EINVAL;
    }
    if (g->magic != RS_MAGIC_GENERATOR || g->n_axes < 1 || g->n_axes > RS_MAX_AXES) {
        return RS_EINIT;
    }
    for (j = 0; j < g->n_axes; ++j) {
        out[j] = RS_AT(g->st, row, j);
    }
    return RS_OK;
}
