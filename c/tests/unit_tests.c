/*
 * unit_tests.c -- the C core's own tests, run by `make -C c check` and, under AddressSanitizer and
 * UndefinedBehaviorSanitizer, by `make -C c sanitize` (tests/test_c_core.py runs both): every RS_E* path of every
 * function is reached with its code, and a refused call leaves the object's bytes as they were; closed forms
 * (a constant input is an equilibrium, a ramp is followed at its speed); many objects side by side share nothing.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "refshaper.h"

static int failures = 0;

#define CHECK(cond)                                                                                                \
    do {                                                                                                           \
        if (!(cond)) {                                                                                             \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);                               \
            ++failures;                                                                                            \
        }                                                                                                          \
    } while (0)

/* a refused call: the code, and the object's bytes unchanged */
#define REFUSED(obj, call, code)                                                                                   \
    do {                                                                                                           \
        unsigned char before_[sizeof(obj)];                                                                        \
        int rc_;                                                                                                   \
        memcpy(before_, &(obj), sizeof(obj));                                                                      \
        rc_ = (call);                                                                                              \
        if (rc_ != (code)) {                                                                                       \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d (%s)\n", __FILE__, __LINE__, #call, rc_, code,       \
                    #code);                                                                                        \
            ++failures;                                                                                            \
        }                                                                                                          \
        if (memcmp(before_, &(obj), sizeof(obj)) != 0) {                                                           \
            fprintf(stderr, "%s:%d: %s changed the object\n", __FILE__, __LINE__, #call);                          \
            ++failures;                                                                                            \
        }                                                                                                          \
    } while (0)

static void test_strerror(void)
{
    int c;
    for (c = 1; c >= -9; --c) {
        CHECK(rs_strerror(c) != NULL && rs_strerror(c)[0] != '\0');
    }
    CHECK(strcmp(rs_strerror(RS_OK), "success") == 0);
}

static void test_generator_errors(void)
{
    rs_generator g, fresh;
    rs_generator_options o;
    double x0[RS_MAX_AXES + 1] = {0.0, 1.0, 2.0, 3.0, 4.0}, y[RS_MAX_AXES + 1] = {0}, x1[RS_MAX_AXES + 1];
    double bad_x2[RS_MAX_AXES] = {0.0, NAN, 0.0, 0.0}, row[RS_MAX_AXES];
    memset(&g, 0xA5, sizeof g);
    /* init: NULL pointers, options out of range, axes, gains, dt, initial values, an unstable step */
    REFUSED(g, rs_generator_init(NULL, 2, 4, 4, 22, 10, 0.01, 0.0, x0), RS_EINVAL);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 0.01, 0.0, NULL), RS_EINVAL);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 0.01, -1e-4, x0), RS_EINVAL);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 0.01, NAN, x0), RS_EINVAL);
    CHECK(rs_generator_options_default(NULL) == RS_EINVAL);
    CHECK(rs_generator_options_default(&o) == RS_OK && o.method == RS_EULER && o.x2_0 == NULL);
    o.method = 7;
    REFUSED(g, rs_generator_init_opt(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0, &o), RS_EINVAL);
    rs_generator_options_default(&o);
    o.nan_policy = 2;
    REFUSED(g, rs_generator_init_opt(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0, &o), RS_EINVAL);
    rs_generator_options_default(&o);
    o.hold = -1;
    REFUSED(g, rs_generator_init_opt(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0, &o), RS_EINVAL);
    REFUSED(g, rs_generator_init(&g, 0, 4, 4, 22, 10, 0.01, 0.0, x0), RS_EAXES);
    REFUSED(g, rs_generator_init(&g, RS_MAX_AXES + 1, 4, 4, 22, 10, 0.01, 0.0, x0), RS_EAXES);
    REFUSED(g, rs_generator_init(&g, 2, 0.0, 4, 22, 10, 0.01, 0.0, x0), RS_ELIMITS);
    REFUSED(g, rs_generator_init(&g, 2, 4, INFINITY, 22, 10, 0.01, 0.0, x0), RS_ELIMITS);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, -22, 10, 0.01, 0.0, x0), RS_ELIMITS);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, NAN, 0.01, 0.0, x0), RS_ELIMITS);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 0.0, 0.0, x0), RS_ELIMITS);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, INFINITY, 0.0, x0), RS_ELIMITS);
    x0[1] = NAN;
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0), RS_ELIMITS);
    x0[1] = 1.0;
    rs_generator_options_default(&o);
    o.x2_0 = bad_x2;
    REFUSED(g, rs_generator_init_opt(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0, &o), RS_ELIMITS);
    /* the paper's gains (39): Euler is stable up to 2/110 s; 0.05 s is not */
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 0.05, 0.05, x0), RS_ESTEP);
    REFUSED(g, rs_generator_init(&g, 2, 4, 4, 22, 10, 1e4, 1e-4, x0), RS_ESTEP); /* 1e8 sub-steps per interval */
    /* update before init */
    REFUSED(g, rs_generator_update(&g, y, x1, NULL, NULL), RS_EINIT);
    REFUSED(g, rs_generator_state_row(&g, 0, row), RS_EINIT);

    CHECK(rs_generator_init(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0) == RS_OK);
    fresh = g;
    REFUSED(g, rs_generator_update(NULL, y, x1, NULL, NULL), RS_EINVAL);
    REFUSED(g, rs_generator_update(&g, NULL, x1, NULL, NULL), RS_EINVAL);
    REFUSED(g, rs_generator_state_row(&g, -1, row), RS_EINVAL);
    REFUSED(g, rs_generator_state_row(&g, RS_GEN_N_STATE, row), RS_EINVAL);
    y[0] = NAN;
    REFUSED(g, rs_generator_update(&g, y, x1, NULL, NULL), RS_ENAN); /* the first sample, under either policy */
    y[0] = 0.0;
    REFUSED(g, rs_generator_update_at(&g, NAN, y, x1, NULL, NULL), RS_ETIME);
    CHECK(rs_generator_update(&g, y, x1, NULL, NULL) == RS_OK); /* untimed from now on */
    CHECK(x1[0] == 0.0 && x1[1] == 1.0);
    REFUSED(g, rs_generator_update_at(&g, 1.0, y, x1, NULL, NULL), RS_ETIME);
    y[1] = INFINITY;
    REFUSED(g, rs_generator_update(&g, y, x1, NULL, NULL), RS_ENAN);
    y[1] = 1.0;

    g = fresh; /* a timed stream */
    CHECK(rs_generator_update_at(&g, 5.0, y, x1, NULL, NULL) == RS_OK);
    REFUSED(g, rs_generator_update(&g, y, x1, NULL, NULL), RS_ETIME);
    REFUSED(g, rs_generator_update_at(&g, 5.0, y, x1, NULL, NULL), RS_ETIME);
    REFUSED(g, rs_generator_update_at(&g, 4.0, y, x1, NULL, NULL), RS_ETIME);
    REFUSED(g, rs_generator_update_at(&g, 5.0 + 1e-10, y, x1, NULL, NULL), RS_ETIME);
    REFUSED(g, rs_generator_update_at(&g, 5.0 + 2e9, y, x1, NULL, NULL), RS_ETIME);
    REFUSED(g, rs_generator_update_at(&g, 5.0 + 2000.0, y, x1, NULL, NULL), RS_ESTEP); /* 2e7 Euler steps */
    REFUSED(g, rs_generator_update_at(&g, INFINITY, y, x1, NULL, NULL), RS_ETIME);
    CHECK(rs_generator_update_at(&g, 5.02, y, x1, NULL, NULL) == RS_OK);
    /* RK4 at step 0.03 (unstable for (39) beyond 2.785 / 110 = 0.0253 s): fine at dt = 0.01 (steps of 0.01), refused
     * for an interval of 0.03 (one step of 0.03), fine at 0.05 (two of 0.025) */
    rs_generator_options_default(&o);
    o.method = RS_RK4;
    CHECK(rs_generator_init_opt(&g, 1, 4, 4, 22, 10, 0.01, 0.03, x0, &o) == RS_OK);
    CHECK(rs_generator_update_at(&g, 0.0, y, x1, NULL, NULL) == RS_OK);
    REFUSED(g, rs_generator_update_at(&g, 0.03, y, x1, NULL, NULL), RS_ESTEP);
    CHECK(rs_generator_update_at(&g, 0.05, y, x1, NULL, NULL) == RS_OK);
}

static void test_generator_closed_forms(void)
{
    rs_generator g;
    rs_generator_options o = RS_GENERATOR_OPTIONS_DEFAULT;
    double x0[2] = {3.0, -1.0}, y[2], x1[2], x2[2], dx2[2], zero[2] = {0.0, 0.0};
    int k;
    /* at rest on a constant input: an equilibrium, exactly */
    o.x2_0 = zero;
    CHECK(rs_generator_init_opt(&g, 2, 4, 4, 22, 10, 0.01, 0.0, x0, &o) == RS_OK);
    for (k = 0; k < 100; ++k) {
        CHECK(rs_generator_update(&g, x0, x1, x2, dx2) == RS_OK);
    }
    CHECK(x1[0] == 3.0 && x1[1] == -1.0 && x2[0] == 0.0 && dx2[1] == 0.0);
    /* a 2 m/s ramp: the speed is recovered (generate's docstring example) */
    CHECK(rs_generator_init(&g, 1, 4, 4, 22, 10, 1e-3, 0.0, zero) == RS_OK);
    for (k = 0; k < 10000; ++k) {
        y[0] = 2.0 * (1e-3 * k);
        CHECK(rs_generator_update(&g, y, x1, x2, dx2) == RS_OK);
    }
    CHECK(fabs(x2[0] - 2.0) < 5e-4);
}

static void test_tracker_errors(void)
{
    rs_tracker tr, fresh;
    rs_tracker_options o;
    double v[RS_MAX_AXES + 1] = {8, 8, 3, 8, 8}, a[RS_MAX_AXES + 1] = {3, 3, 2, 3, 3};
    double j[RS_MAX_AXES + 1] = {4, 4, 4, 4, 4}, y[RS_MAX_AXES] = {0, 0, 0, 0}, x[RS_MAX_AXES], row[RS_MAX_AXES];
    double bad[RS_MAX_AXES] = {8, 0.0, 3, 8}, v0[RS_MAX_AXES] = {7.9, 0, 0, 0}, a0[RS_MAX_AXES] = {2.9, 0, 0, 0};
    double p[RS_TRK_N_PARAMS];
    memset(&tr, 0x5A, sizeof tr);
    REFUSED(tr, rs_tracker_init(NULL, 3, v, a, j, 0.01, NULL), RS_EINVAL);
    REFUSED(tr, rs_tracker_init(&tr, 3, NULL, a, j, 0.01, NULL), RS_EINVAL);
    REFUSED(tr, rs_tracker_init(&tr, 3, v, NULL, j, 0.01, NULL), RS_EINVAL);
    REFUSED(tr, rs_tracker_init(&tr, 3, v, a, NULL, 0.01, NULL), RS_EINVAL);
    CHECK(rs_tracker_options_default(NULL) == RS_EINVAL);
    CHECK(rs_tracker_options_default(&o) == RS_OK && o.order == 0 && o.noise_std < 0.0 && o.vertical_axis == -1
          && o.predictor == RS_PREDICTOR_DEFAULT);
    o.predictor = 7;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    o.predictor = RS_PREDICTOR_BANK;
    o.order = 4; /* the bank's filters are of order 3 (and a build without the bank refuses it at all) */
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    o.predictor = RS_PREDICTOR_FADING;
    o.order = 5;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    rs_tracker_options_default(&o);
    o.nan_policy = 9;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    rs_tracker_options_default(&o);
    o.noise_std = NAN;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    rs_tracker_options_default(&o);
    o.bandwidth_ratio = 0.0;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    rs_tracker_options_default(&o);
    o.step = -1.0;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    rs_tracker_options_default(&o);
    o.snap_intensity = INFINITY;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EINVAL);
    REFUSED(tr, rs_tracker_init(&tr, 0, v, a, j, 0.01, NULL), RS_EAXES);
    REFUSED(tr, rs_tracker_init(&tr, RS_MAX_AXES + 1, v, a, j, 0.01, NULL), RS_EAXES); /* too many axes */
    rs_tracker_options_default(&o);
    o.vertical_axis = 3;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_EAXES);
    REFUSED(tr, rs_tracker_init(&tr, 3, bad, a, j, 0.01, NULL), RS_ELIMITS); /* bad limits */
    REFUSED(tr, rs_tracker_init(&tr, 3, v, bad, j, 0.01, NULL), RS_ELIMITS);
    bad[1] = NAN;
    REFUSED(tr, rs_tracker_init(&tr, 3, v, a, bad, 0.01, NULL), RS_ELIMITS);
    bad[1] = INFINITY;
    REFUSED(tr, rs_tracker_init(&tr, 3, bad, a, j, 0.01, NULL), RS_ELIMITS);
    REFUSED(tr, rs_tracker_init(&tr, 3, v, a, j, 0.0, NULL), RS_ELIMITS);
    REFUSED(tr, rs_tracker_init(&tr, 3, v, a, j, NAN, NULL), RS_ELIMITS);
    REFUSED(tr, rs_tracker_init(&tr, 3, v, a, j, 0.01, bad), RS_ELIMITS); /* x0 not finite */
    rs_tracker_options_default(&o);
    o.v_up_max = 2.0; /* vertical limits without a vertical axis */
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_ELIMITS);
    o.vertical_axis = 2;
    o.v_down_max = -1.0;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_ELIMITS);
    rs_tracker_options_default(&o);
    o.step = 0.1; /* longer than A / (12 J) = 2 / 48 s */
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_ESTEP);
    REFUSED(tr, rs_tracker_init(&tr, 3, v, a, j, 1e6, NULL), RS_ESTEP); /* 2.4e7 steps per interval */
    rs_tracker_options_default(&o);
    o.v0 = v0;
    o.a0 = a0; /* v = 7.9, a = 2.9 overshoots 8 by 2.9^2 / 8 */
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_ESTATE);
    a0[0] = 3.5; /* beyond accel_max */
    v0[0] = 0.0;
    REFUSED(tr, rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o), RS_ESTATE);
    REFUSED(tr, rs_tracker_update(&tr, y, x, NULL, NULL), RS_EINIT);
    REFUSED(tr, rs_tracker_state_row(&tr, 0, row), RS_EINIT);
    REFUSED(tr, rs_tracker_params(&tr, p), RS_EINIT);

    CHECK(rs_tracker_init(&tr, 3, v, a, j, 0.01, NULL) == RS_OK);
    fresh = tr;
    REFUSED(tr, rs_tracker_update(NULL, y, x, NULL, NULL), RS_EINVAL);
    REFUSED(tr, rs_tracker_update(&tr, NULL, x, NULL, NULL), RS_EINVAL);
    REFUSED(tr, rs_tracker_state_row(&tr, RS_TRK_N_STATE, row), RS_EINVAL);
    REFUSED(tr, rs_tracker_params(&tr, NULL), RS_EINVAL);
    y[2] = NAN;
    REFUSED(tr, rs_tracker_update(&tr, y, x, NULL, NULL), RS_ENAN);
    y[2] = 0.0;
    CHECK(rs_tracker_update(&tr, y, x, NULL, NULL) == RS_OK);
    y[0] = -INFINITY; /* NaN samples under the raise policy */
    REFUSED(tr, rs_tracker_update(&tr, y, x, NULL, NULL), RS_ENAN);
    y[0] = 0.0;
    REFUSED(tr, rs_tracker_update_at(&tr, 1.0, y, x, NULL, NULL), RS_ETIME);
    tr = fresh;
    CHECK(rs_tracker_update_at(&tr, 0.0, y, x, NULL, NULL) == RS_OK);
    REFUSED(tr, rs_tracker_update(&tr, y, x, NULL, NULL), RS_ETIME);
    REFUSED(tr, rs_tracker_update_at(&tr, -0.01, y, x, NULL, NULL), RS_ETIME);
    REFUSED(tr, rs_tracker_update_at(&tr, NAN, y, x, NULL, NULL), RS_ETIME);
    REFUSED(tr, rs_tracker_update_at(&tr, 1e6, y, x, NULL, NULL), RS_ESTEP); /* a too-long step */
    CHECK(rs_tracker_update_at(&tr, 10.0, y, x, NULL, NULL) == RS_OK);     /* a gap of 10 s is integrated */
    /* the hold policy: a NaN axis keeps its last valid value */
    rs_tracker_options_default(&o);
    o.nan_policy = RS_NAN_HOLD;
    CHECK(rs_tracker_init_opt(&tr, 3, v, a, j, 0.01, NULL, &o) == RS_OK);
    y[1] = NAN;
    REFUSED(tr, rs_tracker_update(&tr, y, x, NULL, NULL), RS_ENAN); /* not the first sample */
    y[1] = 1.0;
    CHECK(rs_tracker_update(&tr, y, x, NULL, NULL) == RS_OK);
    y[1] = NAN;
    CHECK(rs_tracker_update(&tr, y, x, NULL, NULL) == RS_OK && tr.last_held == 1 && tr.held_count == 1);
    CHECK(rs_tracker_state_row(&tr, RS_TRK_HELD, row) == RS_OK && row[1] == 1.0);
}

static void test_tracker_closed_forms(void)
{
    rs_tracker tr, other;
    double v[2] = {5, 5}, a[2] = {3, 3}, j[2] = {4, 4}, y[2], x[2], dx[2], ddx[2], jr[2], ox[2];
    int k;
    /* tracker.py's example: a 2 m/s ramp is followed with no lag once settled, the jerk within its limit; a second
     * object fed another signal in between changes nothing (no shared state) */
    CHECK(rs_tracker_init(&tr, 2, v, a, j, 0.01, NULL) == RS_OK);
    CHECK(rs_tracker_init(&other, 2, v, a, j, 0.01, NULL) == RS_OK);
    for (k = 0; k < 3000; ++k) {
        y[0] = 2.0 * (0.01 * k);
        y[1] = -1.0;
        CHECK(rs_tracker_update(&tr, y, x, dx, ddx) == RS_OK);
        CHECK(rs_tracker_state_row(&tr, RS_TRK_JERK, jr) == RS_OK);
        CHECK(fabs(jr[0]) <= 4.0 && fabs(ddx[0]) <= 3.0 && fabs(dx[0]) <= 5.0);
        y[0] = 100.0 * sin(0.1 * k);
        CHECK(rs_tracker_update(&other, y, ox, NULL, NULL) == RS_OK);
    }
    CHECK(fabs(x[0] - 2.0 * (0.01 * 2999)) < 1e-6 && fabs(dx[0] - 2.0) < 1e-6 && x[1] == -1.0);
}

int main(void)
{
    test_strerror();
    test_generator_errors();
    test_generator_closed_forms();
    test_tracker_errors();
    test_tracker_closed_forms();
    if (failures) {
        fprintf(stderr, "%d failures\n", failures);
        return 1;
    }
    printf("unit tests: ok\n");
    return 0;
}
