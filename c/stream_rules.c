/*
 * stream_rules.c -- the streaming rules every object follows (refshaper.estimator.KernelStream, docs/c.md):
 * the interval an update integrates (refshaper.integrators.elapsed) and the NaN policy of a sample
 * (refshaper.estimator.check_finite / fill_nonfinite). Both only read: the caller mutates once they said yes.
 */
#include "rs_internal.h"

/** The interval of this update into *interval (0 for the first sample). want_timed: the caller passed a time t.
 *  RS_ETIME: t not finite, timed and untimed updates mixed, or t not after t_last by RS_MIN_INTERVAL ..
 *  RS_MAX_INTERVAL. */
int rs_interval_of(int timed, long n_seen, double t, double t_last, double dt, int want_timed, double *interval)
{
    double d;
    *interval = 0.0;
    if (want_timed && !isfinite(t)) {
        return RS_ETIME;
    }
    if (n_seen == 0) {
        return RS_OK;
    }
    if (!want_timed) {
        if (timed) {
            return RS_ETIME;
        }
        *interval = dt;
        return RS_OK;
    }
    if (!timed) {
        return RS_ETIME;
    }
    d = t - t_last;
    if (!(isfinite(d) && d > 0.0)) {
        return RS_ETIME;
    }
    if (!(RS_MIN_INTERVAL <= d && d <= RS_MAX_INTERVAL)) {
        return RS_ETIME;
    }
    *interval = d;
    return RS_OK;
}

/** Copy the sample into filled[], each non-finite value replaced by held[] under RS_NAN_HOLD (*held_any set).
 *  RS_ENAN: a non-finite value in the first sample, or under RS_NAN_RAISE. */
int rs_sample_check(const double *sample, int n_axes, long n_seen, int nan_policy, const double *held,
                    double *filled, int *held_any)
{
    int j;
    *held_any = 0;
    for (j = 0; j < n_axes; ++j) {
        if (!isfinite(sample[j])) {
            if (n_seen == 0 || nan_policy != RS_NAN_HOLD) {
                return RS_ENAN;
            }
            *held_any = 1;
        }
    }
    for (j = 0; j < n_axes; ++j) {
        filled[j] = isfinite(sample[j]) ? sample[j] : held[j];
    }
    return RS_OK;
}

const char *rs_strerror(int code)
{
    switch (code) {
    case RS_OK:
        return "success";
    case RS_EINVAL:
        return "invalid argument: a NULL pointer or an option outside its range (see refshaper.h)";
    case RS_EAXES:
        return "n_axes must be 1 .. RS_MAX_AXES (and a vertical axis one of them): rebuild with a larger RS_MAX_AXES "
               "or split the axes";
    case RS_ELIMITS:
        return "a limit, gain, dt or initial value is not finite (or not > 0): give the vehicle's values in SI units";
    case RS_ESTEP:
        return "the integration step cannot be taken: a smaller step (tracker: at most accel_max / (12 jerk_max)), "
               "or a shorter interval (at most RS_MAX_SUBSTEPS steps)";
    case RS_ESTATE:
        return "the initial state cannot be kept within the limits: start with a smaller |a0| or a v0 further from "
               "the limit";
    case RS_ENAN:
        return "the sample is not finite: use RS_NAN_HOLD to hold the last valid value (the first sample must be "
               "finite)";
    case RS_ETIME:
        return "bad sample time: t must be finite and 1e-9 .. 1e9 s after the previous one, on every update of a "
               "timed stream and on none of an untimed one";
    case RS_EINIT:
        return "the object was not initialised: call its rs_*_init first";
    default:
        return "unknown refshaper error code";
    }
}
