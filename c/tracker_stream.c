/*
 * tracker_stream.c -- the streaming face of the tracking generator: mirrors methods/tracker (design, the limits
 * per axis of refshaper.Limits.per_axis, admissible, initial_state, check_interval) and the streaming rules of
 * KernelStream, on the kernel of tracker.c. Every check comes before any write.
 */
#include "tracker_kernel.h"

/** The tracker's check of an interval (TrackingGenerator.check_interval): finite, > 0, within the sub-step budget. */
static int check_interval(double interval, double step)
{
    if (!(isfinite(interval) && interval > 0.0)) {
        return RS_ELIMITS;
    }
    return interval / step * (1.0 - 1e-12) <= (double)RS_MAX_SUBSTEPS ? RS_OK : RS_ESTEP;
}

static int positive_finite(double x) { return isfinite(x) && x > 0.0; }

/** A vertical limit: 0 (not given) or finite and > 0. */
static int optional_limit(double x) { return x == 0.0 || positive_finite(x); }

int rs_tracker_options_default(rs_tracker_options *opt)
{
    rs_tracker_options d = RS_TRACKER_OPTIONS_DEFAULT;
    if (!opt) {
        return RS_EINVAL;
    }
    *opt = d;
    return RS_OK;
}

int rs_tracker_init(rs_tracker *tr, int n_axes, const double *v_max, const double *accel_max, const double *jerk_max,
                    double dt, const double *x0)
{
    return rs_tracker_init_opt(tr, n_axes, v_max, accel_max, jerk_max, dt, x0, 0);
}

int rs_tracker_init_opt(rs_tracker *tr, int n_axes, const double *v_max, const double *accel_max,
                        const double *jerk_max, double dt, const double *x0, const rs_tracker_options *opt)
{
    rs_tracker_options o = RS_TRACKER_OPTIONS_DEFAULT;
    double v_lo[RS_MAX_AXES], v_hi[RS_MAX_AXES], acc[RS_MAX_AXES], jerk[RS_MAX_AXES];
    double a_over_j, j3_over_a, omega, h_ok, h, q, *st;
    int j, k, r, rc;
    if (!tr || !v_max || !accel_max || !jerk_max) {
        return RS_EINVAL;
    }
    if (opt) {
        o = *opt;
    }
    if (o.follow != 0) {
        return RS_EINVAL; /* the follower (follow="estimate", docs/tracker.md section 3) is Python only */
    }
    if (o.law != 0 && o.law != 1) {
        return RS_EINVAL; /* 0 the nested law, 1 the time-optimal velocity law (law="time_optimal", docs/tracker.md s. 3) */
    }
    /* the predictor and its order (predictor.check_predictor): the bank unless an order is given */
    if (o.predictor == RS_PREDICTOR_DEFAULT) {
        o.predictor = o.order == 0 ? (RS_TRK_DEFAULT_BANK ? RS_PREDICTOR_BANK : RS_PREDICTOR_FADING)
                                   : RS_PREDICTOR_FADING;
    }
    if (o.predictor == RS_PREDICTOR_BANK) {
#if RS_TRK_HAS_BANK
        if (o.order != 0 && o.order != RS_TRK_BANK_ORDER) {
            return RS_EINVAL;
        }
        o.order = RS_TRK_BANK_ORDER;
#else
        return RS_EINVAL; /* this build's Python kernel has no bank */
#endif
    } else if (o.predictor == RS_PREDICTOR_FADING) {
        o.order = o.order == 0 ? RS_TRK_PREDICTOR_ORDER : o.order;
    } else {
        return RS_EINVAL; /* RS_PREDICTOR_ADAPTIVE (predictor="adaptive") is Python only, as any other value */
    }
    if ((o.order != 3 && o.order != 4) || (o.nan_policy != RS_NAN_RAISE && o.nan_policy != RS_NAN_HOLD)
        || !(o.step >= 0.0 && o.step < INFINITY) || !(o.snap_intensity >= 0.0 && o.snap_intensity < INFINITY)
        || !positive_finite(o.bandwidth_ratio) || isnan(o.noise_std) || o.noise_std == INFINITY) {
        return RS_EINVAL;
    }
    if (n_axes < 1 || n_axes > RS_MAX_AXES || o.vertical_axis < -1 || o.vertical_axis >= n_axes) {
        return RS_EAXES;
    }
    for (j = 0; j < n_axes; ++j) {
        if (!positive_finite(v_max[j]) || !positive_finite(accel_max[j]) || !positive_finite(jerk_max[j])) {
            return RS_ELIMITS;
        }
    }
    if (!optional_limit(o.v_up_max) || !optional_limit(o.v_down_max) || !optional_limit(o.accel_vertical_max)
        || (o.vertical_axis < 0 && (o.v_up_max != 0.0 || o.v_down_max != 0.0 || o.accel_vertical_max != 0.0))) {
        return RS_ELIMITS;
    }
    if (!positive_finite(dt)) {
        return RS_ELIMITS;
    }
    for (j = 0; j < n_axes; ++j) {
        if ((x0 && !isfinite(x0[j])) || (o.v0 && !isfinite(o.v0[j])) || (o.a0 && !isfinite(o.a0[j]))) {
            return RS_ELIMITS;
        }
    }
    /* the limits per axis (Limits.per_axis) */
    for (j = 0; j < n_axes; ++j) {
        v_hi[j] = v_max[j];
        acc[j] = accel_max[j];
        jerk[j] = jerk_max[j];
        v_lo[j] = -v_hi[j];
    }
    k = o.vertical_axis;
    if (k >= 0) {
        v_hi[k] = o.v_up_max != 0.0 ? o.v_up_max : v_hi[k];
        v_lo[k] = -(o.v_down_max != 0.0 ? o.v_down_max : -v_lo[k]);
        acc[k] = o.accel_vertical_max != 0.0 ? o.accel_vertical_max : acc[k];
    }
    /* the design rules (tracker.design): the tightest axis sets the bandwidth and the step */
    k = 0;
    for (j = 1; j < n_axes; ++j) {
        if (acc[j] / jerk[j] < acc[k] / jerk[k]) {
            k = j;
        }
    }
    a_over_j = acc[k] / jerk[k];
    j3_over_a = pow(jerk[k], 3.0) / acc[k];
    omega = RS_TRK_BANDWIDTH_PER_JERK_TIME / a_over_j;
    h_ok = RS_TRK_STEP_BANDWIDTH / (3.0 * omega);
    if (o.step == 0.0) {
        h = rs_min(dt, h_ok);
    } else {
        h = o.step;
        if (h > h_ok * (1.0 + 1e-12)) {
            return RS_ESTEP;
        }
    }
    if (o.snap_intensity != 0.0) {
        q = o.snap_intensity;
    } else if (o.order == 4) {
        q = RS_TRK_SNAP_SCALE * j3_over_a;
    } else {
        q = RS_TRK_JERK_SCALE * j3_over_a * a_over_j * a_over_j;
    }
    rc = check_interval(dt, h); /* the stream's check of its nominal period */
    if (rc != RS_OK) {
        return rc;
    }
    /* the initial state (TrackingGenerator.initial_state, safety_filter.admissible): refused outside the invariant
     * set less the rounding margin the filter keeps its own states by (start_margin; 0 at rest) */
    for (j = 0; j < n_axes; ++j) {
        double v = o.v0 ? o.v0[j] : 0.0, a = o.a0 ? o.a0[j] : 0.0, vs, m;
        if (!(v_lo[j] <= v && v <= v_hi[j] && fabs(a) <= acc[j])) {
            return RS_ESTATE;
        }
        m = a == 0.0 ? 0.0 : 4.0 * RS_TRK_EPS * (fabs(v_hi[j]) + fabs(v_lo[j])) * (fabs(a) / (jerk[j] * h) + 2.0);
        vs = rs_trk_v_stop(v, a, jerk[j], h);
        if (!(v_lo[j] + m <= vs && vs <= v_hi[j] - m)) {
            return RS_ESTATE;
        }
    }
    /* accepted: build the object */
    tr->magic = RS_MAGIC_TRACKER;
    tr->n_axes = n_axes;
    tr->nan_policy = o.nan_policy;
    tr->timed = -1;
    tr->n_seen = 0;
    tr->held_count = 0;
    tr->last_held = 0;
    tr->has_x0 = x0 != 0;
    tr->dt = dt;
    tr->t_last = 0.0;
    tr->checked = dt;
    tr->p[RS_TRK_PAR_HMAX] = h;
    tr->p[RS_TRK_PAR_NOISE] = o.noise_std < 0.0 ? -1.0 : o.noise_std;
    tr->p[RS_TRK_PAR_Q] = q;
    tr->p[RS_TRK_PAR_GATE] = RS_TRK_GATE_SIGMAS;
    tr->p[RS_TRK_PAR_KACC] = RS_TRK_ACCEPT_AFTER;
    tr->p[RS_TRK_PAR_CCLIP] = RS_TRK_NOISE_CLIP;
    tr->p[RS_TRK_PAR_TEWMA] = RS_TRK_NOISE_TIME;
    tr->p[RS_TRK_PAR_NWARM] = RS_TRK_WARMUP_SAMPLES;
    tr->p[RS_TRK_PAR_BETA] = RS_TRK_BETA;
    tr->p[RS_TRK_PAR_SIGFLOOR] = RS_TRK_SIGMA_FLOOR;
    tr->p[RS_TRK_PAR_COMEGA] = RS_TRK_BANDWIDTH_PER_JERK_TIME;
    tr->p[RS_TRK_PAR_HK] = RS_TRK_STEP_BANDWIDTH;
    tr->p[RS_TRK_PAR_B1] = RS_TRK_BRAKING_FRACTION_1;
    tr->p[RS_TRK_PAR_B2] = RS_TRK_BRAKING_FRACTION_2;
    tr->p[RS_TRK_PAR_FF] = 1.0;
    tr->p[RS_TRK_PAR_CE] = o.bandwidth_ratio;
    tr->p[RS_TRK_PAR_ORDER] = (double)o.order;
#if RS_TRK_HAS_BANK
    tr->p[RS_TRK_PAR_BANK] = o.predictor == RS_PREDICTOR_BANK ? 1.0 : 0.0;
    tr->p[RS_TRK_PAR_IFORGET] = 1.0 / RS_TRK_FORGET_TIME;
    tr->p[RS_TRK_PAR_BWMAX] = 0.0;
    if (o.predictor == RS_PREDICTOR_BANK) { /* the fastest member at min(COMEGA J / A, 1 / dt) (bank.omega_max) */
        double w_max = rs_min(RS_TRK_BANDWIDTH_PER_JERK_TIME * (omega / RS_TRK_BANDWIDTH_PER_JERK_TIME), 1.0 / dt);
        rs_trk_bank_table(w_max, dt, tr->p + RS_TRK_PAR_BT);
        tr->p[RS_TRK_PAR_BWMAX] = w_max;
        rs_trk_bank_edge(w_max, dt, tr->p + RS_TRK_PAR_BT, tr->p + RS_TRK_PAR_EDGE);
    } else {
        for (r = 0; r < RS_TRK_NB * RS_TRK_NBC; ++r) {
            tr->p[RS_TRK_PAR_BT + r] = 0.0;
        }
        for (r = 0; r < 6; ++r) {
            tr->p[RS_TRK_PAR_EDGE + r] = 0.0;
        }
    }
#endif
#ifdef RS_TRK_PAR_LAG /* the declared lag (Python only): its slots stay 0, the causal tracker */
    {
        volatile double *pl = tr->p; /* volatile: the compiler must not turn the loop into libc's memset */
        for (r = RS_TRK_PAR_LAG; r < RS_TRK_PAR_BTL + RS_TRK_NB * RS_TRK_NBL; ++r) {
            pl[r] = 0.0;
        }
    }
#endif
#if defined(RS_TRK_PAR_BAND) && RS_TRK_HAS_BANK /* the law's bandwidth from the estimate's noise: the bank's */
    tr->p[RS_TRK_PAR_BAND] = o.predictor == RS_PREDICTOR_BANK ? 1.0 : 0.0;
#endif
#ifdef RS_TRK_PAR_FOLLOW
    tr->p[RS_TRK_PAR_FOLLOW] = 0.0; /* the law follows the estimate (the follower is Python only) */
#endif
#ifdef RS_TRK_PAR_LAW
    tr->p[RS_TRK_PAR_LAW] = (double)o.law; /* 0 the nested law, 1 the time-optimal velocity law */
#endif
#ifdef RS_TRK_PAR_BRDT
    tr->p[RS_TRK_PAR_BRDT] = 0.0; /* the members' nominal rows at every interval (the timed face is Python only) */
#endif
#ifdef RS_TRK_PAR_HNORM
    /* per-axis limits only: the C API has no horizontal norm and no angle axes (docs/c.md) */
    tr->p[RS_TRK_PAR_HNORM] = 0.0;
    tr->p[RS_TRK_PAR_WRAP] = 0.0;
#endif
    st = tr->st;
    {
        volatile double *sv = st; /* volatile: the compiler must not turn the loop into libc's memset */
        for (r = 0; r < RS_TRK_N_STATE; ++r) {
            for (j = 0; j < RS_MAX_AXES; ++j) {
                sv[r * RS_MAX_AXES + j] = 0.0;
            }
        }
    }
    for (j = 0; j < n_axes; ++j) {
        ST(P, j) = x0 ? x0[j] : 0.0; /* without x0: the first sample */
        ST(V, j) = o.v0 ? o.v0[j] : 0.0;
        ST(A, j) = o.a0 ? o.a0[j] : 0.0;
        ST(VLO, j) = v_lo[j];
        ST(VHI, j) = v_hi[j];
        ST(AMAX, j) = acc[j];
        ST(JMAX, j) = jerk[j];
    }
    return RS_OK;
}

static int update(rs_tracker *tr, int want_timed, double t, const double *sample, double *x, double *dx, double *ddx)
{
    double y[RS_MAX_AXES], interval, *st;
    int held_any, rc, j, n;
    if (!tr || !sample) {
        return RS_EINVAL;
    }
    if (tr->magic != RS_MAGIC_TRACKER || tr->n_axes < 1 || tr->n_axes > RS_MAX_AXES) {
        return RS_EINIT;
    }
    n = tr->n_axes;
    st = tr->st;
    rc = rs_sample_check(sample, n, tr->n_seen, tr->nan_policy, &ST(HELD, 0), y, &held_any);
    if (rc != RS_OK) {
        return rc;
    }
    rc = rs_interval_of(tr->timed, tr->n_seen, t, tr->t_last, tr->dt, want_timed, &interval);
    if (rc != RS_OK) {
        return rc;
    }
    if (tr->n_seen > 0 && interval > tr->checked) {
        rc = check_interval(interval, tr->p[RS_TRK_PAR_HMAX]);
        if (rc != RS_OK) {
            return rc;
        }
        tr->checked = interval;
    }
    /* accepted: from here on the state changes */
    if (tr->n_seen == 0) {
        if (!tr->has_x0) {
            for (j = 0; j < n; ++j) {
                ST(P, j) = y[j];
            }
        }
        rs_trk_init(st, n, y, tr->p);
        tr->timed = want_timed;
    } else {
        rs_trk_step(st, n, y, interval, tr->p);
    }
    if (want_timed) {
        tr->t_last = t;
    }
    tr->n_seen += 1;
    tr->last_held = held_any;
    tr->held_count += held_any;
    for (j = 0; j < n; ++j) {
        if (x) {
            x[j] = ST(P, j);
        }
        if (dx) {
            dx[j] = ST(V, j);
        }
        if (ddx) {
            ddx[j] = ST(A, j);
        }
    }
    return RS_OK;
}

int rs_tracker_update(rs_tracker *tr, const double *sample, double *x, double *dx, double *ddx)
{
    return update(tr, 0, 0.0, sample, x, dx, ddx);
}

int rs_tracker_update_at(rs_tracker *tr, double t, const double *sample, double *x, double *dx, double *ddx)
{
    return update(tr, 1, t, sample, x, dx, ddx);
}

int rs_tracker_state_row(const rs_tracker *tr, int row, double *out)
{
    int j;
    if (!tr || !out || row < 0 || row >= RS_TRK_N_STATE) {
        return RS_EINVAL;
    }
    if (tr->magic != RS_MAGIC_TRACKER || tr->n_axes < 1 || tr->n_axes > RS_MAX_AXES) {
        return RS_EINIT;
    }
    for (j = 0; j < tr->n_axes; ++j) {
        out[j] = RS_AT(tr->st, row, j);
    }
    return RS_OK;
}

int rs_tracker_params(const rs_tracker *tr, double *out)
{
    int i;
    if (!tr || !out) {
        return RS_EINVAL;
    }
    if (tr->magic != RS_MAGIC_TRACKER) {
        return RS_EINIT;
    }
    for (i = 0; i < RS_TRK_N_PARAMS; ++i) {
        out[i] = tr->p[i];
    }
    return RS_OK;
}
