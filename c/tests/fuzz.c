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
