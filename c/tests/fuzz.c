/*
 * fuzz.c -- the fuzz corpus: random call sequences with adversarial arguments, run by `make -C c check` and under
 * AddressSanitizer + UndefinedBehaviorSanitizer by `make -C c sanitize`.
 *
 * Each line of the corpus file (tests/fuzz_corpus.txt) is "<object> <seed> <calls>": a deterministic stream of
 * calls (splitmix64 from the seed) mixing valid and invalid arguments: NaN, +-inf, huge and tiny values, zero and
 * negative limits, out-of-range axis counts and options, NULL pointers, times that repeat or go back, long gaps.
 * Checked after every call: the code is RS_OK or one of the RS_E* codes; a refused call leaves the object's bytes
 * and the output arrays untouched; an accepted one writes n_axes values and nothing past them, all finite; the
 * tracker's velocity, acceleration and jerk stay within its limits (to LIMIT_RTOL = 1e-9, docs/tracker.md).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "refshaper.h"

static unsigned long long rng_state;
static long failures, accepted, refused;

static unsigned long long next_u64(void)
{
    unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double uniform(void) { return (double)(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

static double loguniform(double lo, double hi) { return exp(log(lo) + (log(hi) - log(lo)) * uniform()); }

/* a value that is usually sensible and sometimes hostile */
static double hostile(double typical)
{
    double u = uniform();
    if (u < 0.02) {
        return NAN;
    }
    if (u < 0.03) {
        return INFINITY;
    }
    if (u < 0.04) {
        return -INFINITY;
    }
    if (u < 0.05) {
        return 0.0;
    }
    if (u < 0.06) {
        return -typical;
    }
    if (u < 0.07) {
        return 1e300 * (uniform() - 0.5);
    }
    if (u < 0.08) {
        return 1e-300 * uniform();
    }
    return typical;
}

static int known_code(int rc) { return rc <= 0 && rc >= RS_EINIT; }

#define FAIL(...)                                                                                                  \
    do {                                                                                                           \
        fprintf(stderr, __VA_ARGS__);                                                                              \
        ++failures;                                                                                                \
    } while (0)

#define CANARY 12345.678

static void fill(double *a, int n, double v)
{
    int i;
    for (i = 0; i < n; ++i) {
        a[i] = v;
    }
}

/* outputs: accepted -> n finite values then canaries; refused -> all canaries */
static void check_outputs(const char *what, int rc, double out[3][RS_MAX_AXES + 2], int n)
{
    int r, j;
    for (r = 0; r < 3; ++r) {
        for (j = 0; j < RS_MAX_AXES + 2; ++j) {
            int inside = rc == RS_OK && j < n;
            if (inside && !isfinite(out[r][j])) {
                FAIL("%s: output %d axis %d not finite: %g\n", what, r, j, out[r][j]);
            }
            if (!inside && out[r][j] != CANARY) {
                FAIL("%s: output %d axis %d written (rc %d, n %d)\n", what, r, j, rc, n);
            }
        }
    }
}

static void fuzz_generator(int calls)
{
    rs_generator g, before;
    rs_generator_options o = RS_GENERATOR_OPTIONS_DEFAULT;
    double x0[RS_MAX_AXES + 2], y[RS_MAX_AXES + 2], x20[RS_MAX_AXES + 2], out[3][RS_MAX_AXES + 2], t = 0.0;
    int c, j, n = 1, live = 0;
    memset(&g, 0, sizeof g);
    for (c = 0; c < calls; ++c) {
        double u = uniform();
        int rc;
        fill(&out[0][0], 3 * (RS_MAX_AXES + 2), CANARY);
        before = g;
        if (!live || u < 0.03) {
            int na = (int)(uniform() * (RS_MAX_AXES + 2)) - (uniform() < 0.05 ? 1 : 0);
            double dt = hostile(loguniform(1e-3, 3e-2)), step;
            step = uniform() < 0.5 ? 0.0 : hostile(loguniform(1e-4, 3e-2));
            for (j = 0; j < RS_MAX_AXES + 2; ++j) {
                x0[j] = hostile(100.0 * (uniform() - 0.5));
                x20[j] = hostile(0.1 * (uniform() - 0.5));
            }
            o.method = uniform() < 0.4 ? RS_RK4 : (uniform() < 0.02 ? 5 : RS_EULER);
            o.hold = uniform() < 0.3 ? RS_ZOH : RS_LINEAR;
            o.nan_policy = uniform() < 0.5 ? RS_NAN_HOLD : RS_NAN_RAISE;
            o.x2_0 = uniform() < 0.5 ? x20 : NULL;
            double m1 = hostile(loguniform(0.3, 30)), k1 = hostile(loguniform(0.3, 30));
            double m2 = hostile(loguniform(0.3, 30)), k2 = hostile(loguniform(0.3, 30));
            const double *x0p = uniform() < 0.02 ? NULL : x0;
            rc = rs_generator_init_opt(&g, na, m1, k1, m2, k2, dt, step, x0p, &o); /* arguments drawn in order */
            if (rc == RS_OK) {
                live = 1;
                n = na;
                t = 100.0 * uniform();
            }
        } else {
            int timed = g.timed == 1 || (g.timed == -1 && uniform() < 0.5);
            double scale = loguniform(1e-3, 1e3);
            for (j = 0; j < RS_MAX_AXES + 2; ++j) {
                y[j] = hostile(scale * (uniform() - 0.5));
            }
            if (uniform() < 0.01) {
                timed = !timed;
            }
            if (timed) {
                double d = uniform() < 0.02 ? -1.0 : (uniform() < 0.005 ? 3.0 : g.dt * (0.2 + 2.8 * uniform()));
                const double *yp = uniform() < 0.01 ? NULL : y;
                if (uniform() < 0.003) {
                    d = 2e4; /* a gap of 2e7 RK4 steps at 1e-3 s, 2e8 Euler steps: refused */
                }
                rc = rs_generator_update_at(&g, t + d, yp, out[0], out[1], out[2]);
                if (rc == RS_OK) {
                    t += d;
                }
            } else {
                const double *yp = uniform() < 0.01 ? NULL : y;
                rc = rs_generator_update(&g, yp, out[0], out[1], out[2]);
            }
            check_outputs("generator update", rc, out, n);
        }
        if (!known_code(rc)) {
            FAIL("generator: unknown code %d\n", rc);
        }
        if (rc != RS_OK) {
            ++refused;
            if (memcmp(&before, &g, sizeof g) != 0) {
                FAIL("generator: refused call %d (code %d) changed the object\n", c, rc);
            }
        } else {
            ++accepted;
        }
    }
}

static int within(double x, double lo, double hi)
{
    double tol = 1e-9 * (fabs(lo) > fabs(hi) ? fabs(lo) : fabs(hi));
    return x >= lo - tol && x <= hi + tol;
}

static void fuzz_tracker(int calls)
{
    rs_tracker tr, before;
    rs_tracker_options o = RS_TRACKER_OPTIONS_DEFAULT;
    double v[RS_MAX_AXES + 2], a[RS_MAX_AXES + 2], jm[RS_MAX_AXES + 2], x0[RS_MAX_AXES + 2], v0[RS_MAX_AXES + 2];
    double a0[RS_MAX_AXES + 2], y[RS_MAX_AXES + 2], out[3][RS_MAX_AXES + 2], t = 0.0;
    double vlo[RS_MAX_AXES], vhi[RS_MAX_AXES], am[RS_MAX_AXES], jj[RS_MAX_AXES], jerk[RS_MAX_AXES];
    int c, j, n = 1, live = 0;
    memset(&tr, 0, sizeof tr);
    for (c = 0; c < calls; ++c) {
        double u = uniform();
        int rc;
        fill(&out[0][0], 3 * (RS_MAX_AXES + 2), CANARY);
        before = tr;
        if (!live || u < 0.03) {
            int na = (int)(uniform() * (RS_MAX_AXES + 2)) - (uniform() < 0.05 ? 1 : 0);
            double dt = hostile(loguniform(1e-3, 3e-2));
            const double *x0p, *vp, *ap, *jp;
            for (j = 0; j < RS_MAX_AXES + 2; ++j) {
                v[j] = hostile(loguniform(0.3, 30.0));
                a[j] = hostile(loguniform(0.1, 30.0));
                jm[j] = hostile(loguniform(0.1, 300.0));
                x0[j] = hostile(100.0 * (uniform() - 0.5));
                v0[j] = hostile(0.5 * v[j] * (uniform() - 0.5));
                a0[j] = hostile(0.5 * a[j] * (uniform() - 0.5));
            }
            o.noise_std = uniform() < 0.7 ? -1.0 : hostile(uniform());
            o.order = uniform() < 0.4 ? 0 : (uniform() < 0.5 ? 3 : (uniform() < 0.02 ? 2 : 4));
            o.predictor = (int)(uniform() * 3.0) - (uniform() < 0.02 ? 1 : 0);
            o.nan_policy = uniform() < 0.5 ? RS_NAN_HOLD : RS_NAN_RAISE;
            o.step = uniform() < 0.8 ? 0.0 : hostile(loguniform(1e-4, 1e-1));
            o.snap_intensity = uniform() < 0.8 ? 0.0 : hostile(loguniform(1e-3, 1e3));
            o.bandwidth_ratio = uniform() < 0.8 ? 1.0 : hostile(loguniform(0.1, 10.0));
            o.vertical_axis = uniform() < 0.7 ? -1 : (int)(uniform() * 5.0) - 1;
            o.v_up_max = o.vertical_axis >= 0 && uniform() < 0.5 ? hostile(loguniform(0.3, 10.0)) : 0.0;
            o.v_down_max = o.vertical_axis >= 0 && uniform() < 0.5 ? hostile(loguniform(0.3, 10.0)) : 0.0;
            o.accel_vertical_max = o.vertical_axis >= 0 && uniform() < 0.3 ? hostile(loguniform(0.1, 10.0)) : 0.0;
            o.v0 = uniform() < 0.3 ? v0 : NULL;
            o.a0 = uniform() < 0.3 ? a0 : NULL;
            x0p = uniform() < 0.5 ? x0 : NULL;
            vp = uniform() < 0.01 ? NULL : v;
            ap = a;
            jp = jm;
            rc = rs_tracker_init_opt(&tr, na, vp, ap, jp, dt, x0p, &o);
            if (rc == RS_OK) {
                live = 1;
                n = na;
                t = 100.0 * uniform();
                rs_tracker_state_row(&tr, RS_TRK_VLO, vlo);
                rs_tracker_state_row(&tr, RS_TRK_VHI, vhi);
                rs_tracker_state_row(&tr, RS_TRK_AMAX, am);
                rs_tracker_state_row(&tr, RS_TRK_JMAX, jj);
            }
        } else {
            int timed = tr.timed == 1 || (tr.timed == -1 && uniform() < 0.5);
            double scale = loguniform(1e-3, 1e4);
            const double *yp;
            for (j = 0; j < RS_MAX_AXES + 2; ++j) {
                y[j] = uniform() < 0.05 ? 1e3 * scale : hostile(scale * (uniform() - 0.5));
            }
            if (uniform() < 0.01) {
                timed = !timed;
            }
            yp = uniform() < 0.01 ? NULL : y;
            if (timed) {
                double d = uniform() < 0.02 ? -1.0 : (uniform() < 0.005 ? 3.0 : tr.dt * (0.2 + 2.8 * uniform()));
                if (uniform() < 0.003) {
                    d = 1e7; /* beyond the sub-step budget at any step the design allows here */
                }
                rc = rs_tracker_update_at(&tr, t + d, yp, out[0], out[1], out[2]);
                if (rc == RS_OK) {
                    t += d;
                }
            } else {
                rc = rs_tracker_update(&tr, yp, out[0], out[1], out[2]);
            }
            check_outputs("tracker update", rc, out, n);
            if (rc == RS_OK) {
                rs_tracker_state_row(&tr, RS_TRK_JERK, jerk);
                for (j = 0; j < n; ++j) {
                    if (!within(out[1][j], vlo[j], vhi[j]) || !within(out[2][j], -am[j], am[j])
                        || !within(jerk[j], -jj[j], jj[j])) {
                        FAIL("tracker: limits broken on axis %d: v %g in [%g, %g], a %g <= %g, j %g <= %g\n", j,
                             out[1][j], vlo[j], vhi[j], out[2][j], am[j], jerk[j], jj[j]);
                    }
                }
            }
        }
        if (!known_code(rc)) {
            FAIL("tracker: unknown code %d\n", rc);
        }
        if (rc != RS_OK) {
            ++refused;
            if (memcmp(&before, &tr, sizeof tr) != 0) {
                FAIL("tracker: refused call %d (code %d) changed the object\n", c, rc);
            }
        } else {
            ++accepted;
        }
    }
}

int main(int argc, char **argv)
{
    FILE *f;
    char kind[32];
    unsigned long long seed;
    int calls, lines = 0;
    if (argc != 2 || !(f = fopen(argv[1], "r"))) {
        fprintf(stderr, "usage: fuzz <corpus file>\n");
        return 2;
    }
    for (;;) {
        int ch = fgetc(f);
        if (ch == EOF) {
            break;
        }
        if (ch == '#' || ch == '\n') {
            while (ch != '\n' && ch != EOF) {
                ch = fgetc(f);
            }
            continue;
        }
        ungetc(ch, f);
        if (fscanf(f, "%31s %llu %d", kind, &seed, &calls) != 3) {
            fprintf(stderr, "bad corpus line %d\n", lines + 1);
            return 2;
        }
        rng_state = seed;
        if (strcmp(kind, "generator") == 0) {
            fuzz_generator(calls);
        } else if (strcmp(kind, "tracker") == 0) {
            fuzz_tracker(calls);
        } else {
            fprintf(stderr, "unknown object %s\n", kind);
            return 2;
        }
        ++lines;
    }
    fclose(f);
    printf("fuzz: %d corpus lines, %ld calls accepted, %ld refused, %ld failures\n", lines, accepted, refused,
           failures);
    return failures ? 1 : 0;
}
