/*
 * refshaper.h -- the C99 core of refshaper: the paper's sigmoid generator (30)/(40) and the tracking generator
 * (docs/tracker.md), the same numbers as the Python package's numba kernels, bit for bit (docs/c.md).
 *
 * Built like flight code: no heap, no global state, no dependency but <math.h>, no variable-length array, no
 * recursion; every object is a fixed-size struct the caller owns (on the stack, static, in a module's members),
 * so the library is re-entrant: two objects never share anything. Every function that can fail returns 0
 * (RS_OK) or a negative error code (RS_E*, below) and then leaves the object exactly as it was: an invalid
 * argument is detected before anything is written (the caller's output arrays included).
 *
 * Units are SI (m, m/s, m/s^2, m/s^3, s). An "axis" is one independent coordinate (North, East, Up, yaw, ...);
 * arrays passed in or out hold one double per axis, n_axes of them, 1 <= n_axes <= RS_MAX_AXES.
 *
 * Streaming use, once per sample at the nominal period dt (a complete loop: c/examples/fixed_rate_loop.c):
 *
 *     rs_tracker tr;                                     (3.6 kB with RS_MAX_AXES = 4; no other memory is used)
 *     double v[3] = {8, 8, 3}, a[3] = {3, 3, 2}, j[3] = {4, 4, 4}, x[3], dx[3], ddx[3];
 *     if (rs_tracker_init(&tr, 3, v, a, j, 0.01, NULL) != RS_OK) ...;
 *     every 10 ms:  rc = rs_tracker_update(&tr, setpoint, x, dx, ddx);   (x, dx, ddx: the shaped reference)
 *
 * Sample times that jitter: rs_tracker_update_at(&tr, t, setpoint, ...) integrates the interval since the
 * previous sample's t (a stream is either timed from its first update on, or untimed). The generator's functions
 * (rs_generator_*) follow the same pattern.
 *
 * Worst case per update (docs/c.md, "Worst case"): the tracker makes n = ceil(interval / h) integration steps
 * (h <= accel_max / (12 jerk_max), n at most RS_MAX_SUBSTEPS), each with at most 44 evaluations of its safety test
 * per axis (the nominal jerk, the clipped one, the analytic clip, 40 bisection steps), plus one prediction per axis
 * (at most 19 replayed Kalman steps during its 20-sample start-up; then, with the bank, its 21 members and their
 * mixture, 22 exp); the generator makes ceil(interval / step) steps
 * of 1 (Euler) or 4 (RK4) evaluations of (30) per axis. A longer interval is refused (RS_ESTEP) before any work.
 */
#ifndef REFSHAPER_H
#define REFSHAPER_H

#include "rs_layout.h" /* generated from the Python kernels' layouts: state rows, parameter slots, constants */

#ifdef __cplusplus
extern "C" {
#endif

/** Largest number of axes of one object (the state is a fixed array of this many columns). */
#ifndef RS_MAX_AXES
#define RS_MAX_AXES 4
#endif

/* ------------------------------------------------------------------------------------------ error codes */
#define RS_OK 0
/** A NULL pointer, or an option outside its range (nan_policy, order, method, hold, step < 0, ...). */
#define RS_EINVAL (-1)
/** n_axes outside 1 .. RS_MAX_AXES, or a vertical axis that is not one of the axes. */
#define RS_EAXES (-2)
/** A limit or a gain that is not finite and > 0, or a dt, a noise level or an initial value that is not finite. */
#define RS_ELIMITS (-3)
/** A step the method cannot take: a tracker step longer than accel_max / (12 jerk_max) of the tightest axis, an
 *  interval needing more than RS_MAX_SUBSTEPS integration steps, a generator step beyond Euler's or RK4's stable
 *  step for the gains. */
#define RS_ESTEP (-4)
/** An initial state outside the set the tracker keeps invariant (braking from (v0, a0) breaks a velocity limit). */
#define RS_ESTATE (-5)
/** A non-finite sample under RS_NAN_RAISE, or a non-finite first sample (nothing to hold) under either policy. */
#define RS_ENAN (-6)
/** A sample time that is not finite, not later than the previous one by RS_MIN_INTERVAL .. RS_MAX_INTERVAL s, or a
 *  timed update on an untimed stream (or the reverse). */
#define RS_ETIME (-7)
/** The object was not initialised by its rs_*_init (or its memory was overwritten). */
#define RS_EINIT (-8)

/** One line saying what an error code means and what to do (a static string; never NULL). */
const char *rs_strerror(int code);

/* ------------------------------------------------------------------------------------------ options */
#define RS_NAN_RAISE 0 /**< a non-finite sample is refused (RS_ENAN), the default */
#define RS_NAN_HOLD 1  /**< a non-finite value takes its axis' last valid value */

#define RS_EULER 0  /**< explicit Euler (the paper's) */
#define RS_RK4 1    /**< classical Runge-Kutta 4 */
#define RS_LINEAR 0 /**< first-order hold of the input between samples (the default) */
#define RS_ZOH 1    /**< zero-order hold (the previous sample over the interval, Simulink's) */

/* ------------------------------------------------------------------------------------------ generator */
/** The paper's sigmoid generator (30)/(40), per axis dx1/dt = x2,
 *  dx2/dt = -m2 s(k2 e2) - m1 k1 (1 - s^2(k1 e1)) x2 / 2, e1 = x1 - chi, e2 = x2 + m1 s(k1 e1), s(x) = tanh(x / 2);
 *  outputs x1, x2 and dx2 at each sample. */
typedef struct rs_generator_options {
    int method;        /**< RS_EULER (default) or RS_RK4 */
    int hold;          /**< RS_LINEAR (default) or RS_ZOH */
    int nan_policy;    /**< RS_NAN_RAISE (default) or RS_NAN_HOLD */
    const double *x2_0; /**< initial x2 per axis, NULL: RS_GEN_DEFAULT_X2_0 (0.01, the paper's) on every axis */
} rs_generator_options;

/** Defaults of rs.Generator: Euler, linear hold, NaN refused, x2(0) = 0.01. */
#define RS_GENERATOR_OPTIONS_DEFAULT {RS_EULER, RS_LINEAR, RS_NAN_RAISE, 0}

typedef struct rs_generator {
    unsigned magic;       /* set by rs_generator_init */
    int n_axes;
    int nan_policy;
    int timed;            /* -1 before the first sample, 0 untimed, 1 timed */
    long n_seen;          /* samples taken */
    long held_count;      /* updates in which an axis was held (RS_NAN_HOLD) */
    int last_held;        /* whether the last update held an axis */
    int method;
    double dt;            /* nominal period */
    double t_last;        /* time of the last timed sample */
    double checked;       /* longest interval checked for stability and the sub-step budget */
    double h_stable;      /* largest stable step of the scheme for the gains */
    double p[RS_GEN_N_PARAMS];
    double st[RS_GEN_N_STATE * RS_MAX_AXES]; /* row r, axis j at st[r * RS_MAX_AXES + j] (the kernel's rows) */
} rs_generator;

/** Set the defaults of rs_generator_options into *opt (the same as RS_GENERATOR_OPTIONS_DEFAULT). */
int rs_generator_options_default(rs_generator_options *opt);

/** The generator of rs.Generator(rs.Gains(m1, k1, m2, k2), x1_0=x1_0, dt=dt, step=step): gains finite and > 0,
 *  nominal period dt > 0, largest integration step `step` (0: the default min(1e-4, dt) for Euler, min(1e-3, dt)
 *  for RK4), x1_0 the initial x1 per axis (by (28) the first reference sample). Errors: RS_EINVAL (NULL),
 *  RS_EAXES, RS_ELIMITS (gains, dt, x1_0 not finite / positive), RS_ESTEP (step unstable for the gains, or dt
 *  needing more than RS_MAX_SUBSTEPS steps). */
int rs_generator_init(rs_generator *g, int n_axes, double m1, double k1, double m2, double k2, double dt, double step,
                      const double *x1_0);
/** rs_generator_init with options (opt NULL: the defaults). */
int rs_generator_init_opt(rs_generator *g, int n_axes, double m1, double k1, double m2, double k2, double dt,
                          double step, const double *x1_0, const rs_generator_options *opt);
/** Take the next reference sample chi (n_axes values), dt after the previous one; write x1, x2, dx2 at it (each may
 *  be NULL: not written). The first update starts the generator at x1_0 and evaluates dx2 with chi there.
 *  Errors: RS_EINVAL, RS_EINIT, RS_ENAN, RS_ETIME (the stream was started timed). */
int rs_generator_update(rs_generator *g, const double *chi, double *x1, double *x2, double *dx2);
/** rs_generator_update at sample time t (s): integrates t - t_previous. Errors as rs_generator_update, RS_ETIME for a
 *  t that is not finite or not after the previous one by RS_MIN_INTERVAL .. RS_MAX_INTERVAL, RS_ESTEP for an
 *  interval whose integration step is unstable or that needs more than RS_MAX_SUBSTEPS steps. */
int rs_generator_update_at(rs_generator *g, double t, const double *chi, double *x1, double *x2, double *dx2);
/** Copy state row `row` (RS_GEN_X1 .. RS_GEN_N_STATE - 1) into out[0 .. n_axes - 1]. Errors: RS_EINVAL, RS_EINIT. */
int rs_generator_state_row(const rs_generator *g, int row, double *out);

/* ------------------------------------------------------------------------------------------ tracker */
#define RS_PREDICTOR_DEFAULT 0 /**< rs.Tracker's default: the bank, unless an order is given (then the fading one) */
#define RS_PREDICTOR_BANK 1    /**< the bank of steady Kalman filters mixed by likelihood (order 3) */
#define RS_PREDICTOR_FADING 2  /**< 0.2's fading-memory gains (order 4 by default, or 3) */
#define RS_PREDICTOR_ADAPTIVE 3 /**< Python only (predictor="adaptive", one adapted filter): refused, RS_EINVAL */

/** Options of the tracking generator, the keyword arguments of rs.Tracker. */
typedef struct rs_tracker_options {
    double noise_std;          /**< the samples' noise std (m, >= 0), or < 0: estimated online (default -1) */
    int order;                 /**< the predictor's order, 0: its default (the bank's 3, the fading one's 4), 3, 4 */
    int nan_policy;            /**< RS_NAN_RAISE (default) or RS_NAN_HOLD */
    double step;               /**< largest integration step (s), 0: the design rule min(dt, A / (12 J)) */
    double snap_intensity;     /**< the predictor's q, 0: the design rule (3e-3 J^3 / A, order 3: 1.875e-4 J A) */
    double bandwidth_ratio;    /**< the tracker's bandwidth at most this times the predictor's (default 1) */
    int vertical_axis;         /**< index of the up axis, -1: none (default) */
    double v_up_max;           /**< climb speed limit on the vertical axis, 0: v_max of that axis */
    double v_down_max;         /**< descent speed limit on the vertical axis, 0: v_max of that axis */
    double accel_vertical_max; /**< acceleration limit of the vertical axis, 0: accel_max of that axis */
    const double *v0;          /**< initial velocity per axis, NULL: rest */
    const double *a0;          /**< initial acceleration per axis, NULL: rest */
    int predictor;             /**< RS_PREDICTOR_DEFAULT, RS_PREDICTOR_BANK or RS_PREDICTOR_FADING */
    int follow;                /**< 0 (default): the law follows the estimate; the follower (Python's
                                    follow="estimate") is not ported: any other value is RS_EINVAL */
    int law;                   /**< 0 (default): the nested law; 1: the time-optimal velocity law (Python's
                                    law="time_optimal", bit for bit); any other value is RS_EINVAL */
} rs_tracker_options;

/** Defaults of rs.Tracker: noise estimated online, the bank predictor, NaN refused, the design rules, no vertical
 *  limits. */
#define RS_TRACKER_OPTIONS_DEFAULT {-1.0, 0, RS_NAN_RAISE, 0.0, 0.0, 1.0, -1, 0.0, 0.0, 0.0, 0, 0, RS_PREDICTOR_DEFAULT, 0, 0}

typedef struct rs_tracker {
    unsigned magic;
    int n_axes;
    int nan_policy;
    int timed;
    long n_seen;
    long held_count;
    int last_held;
    int has_x0;
    double dt;
    double t_last;
    double checked; /* longest interval checked against the sub-step budget */
    double p[RS_TRK_N_PARAMS];
    double st[RS_TRK_N_STATE * RS_MAX_AXES]; /* row r, axis j at st[r * RS_MAX_AXES + j] (the kernel's rows) */
} rs_tracker;

/** Set the defaults of rs_tracker_options into *opt (the same as RS_TRACKER_OPTIONS_DEFAULT). */
int rs_tracker_options_default(rs_tracker_options *opt);

/** The tracker of rs.Tracker(rs.Limits(v_max, accel_max, jerk_max), dt=dt, x0=x0): per-axis limits (finite, > 0),
 *  nominal period dt > 0, x0 the initial position per axis (NULL: the first sample). Errors: RS_EINVAL, RS_EAXES,
 *  RS_ELIMITS, RS_ESTEP (an explicit step too long for the bandwidth), RS_ESTATE (v0, a0 not admissible). */
int rs_tracker_init(rs_tracker *tr, int n_axes, const double *v_max, const double *accel_max, const double *jerk_max,
                    double dt, const double *x0);
/** rs_tracker_init with options (opt NULL: the defaults). */
int rs_tracker_init_opt(rs_tracker *tr, int n_axes, const double *v_max, const double *accel_max,
                        const double *jerk_max, double dt, const double *x0, const rs_tracker_options *opt);
/** Take the next setpoint (n_axes values), dt after the previous one; write the shaped position, velocity and
 *  acceleration (each may be NULL). Within the limits at every integration step, for any input (docs/tracker.md,
 *  section 2). Errors: RS_EINVAL, RS_EINIT, RS_ENAN, RS_ETIME (the stream was started timed). */
int rs_tracker_update(rs_tracker *tr, const double *sample, double *x, double *dx, double *ddx);
/** rs_tracker_update at sample time t (s); errors as rs_generator_update_at. */
int rs_tracker_update_at(rs_tracker *tr, double t, const double *sample, double *x, double *dx, double *ddx);
/** Copy state row `row` (RS_TRK_P .. RS_TRK_N_STATE - 1; RS_TRK_JERK is the jerk just applied, RS_TRK_NFILT ..
 *  RS_TRK_NRESET the counters) into out[0 .. n_axes - 1]. Errors: RS_EINVAL, RS_EINIT. */
int rs_tracker_state_row(const rs_tracker *tr, int row, double *out);
/** Copy the kernel's parameter vector (RS_TRK_N_PARAMS values, slots RS_TRK_PAR_HMAX ...) into out. */
int rs_tracker_params(const rs_tracker *tr, double *out);


#ifdef __cplusplus
}
#endif

#endif /* REFSHAPER_H */
