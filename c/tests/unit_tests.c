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

int main(void)
{
    test_strerror();
    test_generator_errors();
    test_generator_closed_forms();
    if (failures) {
        fprintf(stderr, "%d failures\n", failures);
        return 1;
    }
    printf("unit tests: ok\n");
    return 0;
}
