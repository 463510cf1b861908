"""The tracker's law and safety filter against their twin written from docs/tracker.md (``naive_law_twin.py``).

The kernel runs with the caller's feedforward (the target and its derivatives given, so that no predictor is
involved) and one integration step per sample; from the kernel's state at each sample the twin computes the next
step from the document's equations, and the two must agree: the jerk and the state, step by step (no drift can hide
a difference), on targets that keep the safety filter busy (steps, ramps beyond the speed limit, a vertical axis
with its own climb and descent) and on one the law follows freely.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper import Limits, TrackingGenerator
from refshaper.methods.tracker import _tracker_kernel as K
from refshaper.methods.tracker import _tracker_layout as L

import naive_law_twin as twin

DT = 0.01


def _targets(kind, t):
    if kind == "step":
        r = np.where(t > 0.5, 10.0, 0.0) - np.where(t > 6.0, 25.0, 0.0)
        return r, np.zeros_like(t), np.zeros_like(t)
    if kind == "fast_ramp":  # three times the speed limit, then back
        v = np.where(t < 4.0, 15.0, -15.0)
        return np.cumsum(v) * DT, v, np.zeros_like(t)
    if kind == "sinusoid":  # within the limits: the law alone
        return 2.0 * np.sin(0.8 * t), 1.6 * np.cos(0.8 * t), -1.28 * np.sin(0.8 * t)
    raise ValueError(kind)


@pytest.mark.parametrize("kind, limits", [
    ("step", Limits(5.0, 3.0, 4.0)),
    ("fast_ramp", Limits(5.0, 3.0, 4.0)),
    ("sinusoid", Limits(5.0, 3.0, 4.0)),
    ("step", Limits(5.0, 3.0, 4.0, v_up_max=2.0, v_down_max=1.0, accel_vertical_max=1.5, vertical_axis=0)),
    ("fast_ramp", Limits(5.0, 3.0, 4.0, v_up_max=2.0, v_down_max=1.0, accel_vertical_max=1.5, vertical_axis=0)),
])
def test_kernel_steps_are_the_documented_law_and_filter(kind, limits):
    t = DT * np.arange(1000)
    r, v, a = _targets(kind, t)
    # the fading predictor of order 4: the jerk feedforward is the caller's (0 here), as the twin's law reads it; the
    # order-3 predictors (the bank, the default) feed the filtered slope of the acceleration forward instead, which
    # tests/naive_tracker.py's twin covers (docs/tracker.md, section 3)
    est = TrackingGenerator(limits, dt=DT, noise_std=0.0, predictor="fading")
    hmax = est.design.step
    assert hmax == DT  # one integration step per sample: the kernel's state at each sample is the step's start
    p = est.params()
    p[L.FF] = 0.0
    state = est.initial_state(np.array([r[0]]))
    out = np.empty((3, t.size, 1))
    jerk = np.empty((t.size, 1))
    K.run_feedforward(state, np.full(t.size, DT), r[:, None], v[:, None], a[:, None], p, out, jerk)
    lim = tuple(float(x[0]) for x in limits.per_axis(1))
    n = max(1, math.ceil(DT / hmax * (1 - 1e-12)))
    h = min(DT / n, hmax)  # docs/reliability.md: the sub-steps of an interval, never longer than the largest step
    assert n == 1
    worst_v = 0.0
    filtered = nearer = 0
    for k in range(1, t.size):
        start = (out[0, k - 1, 0], out[1, k - 1, 0], out[2, k - 1, 0])
        target = (r[k], v[k], a[k], 0.0)
        jn = twin.nominal_jerk(start, target, -DT, lim, h)
        j, _ = twin.step(start, target, -DT, lim, h, hmax)
        jk = jerk[k, 0]
        filtered += j != jn
        assert twin.feasible(start[1], start[2], jk, lim, h, hmax), k  # the kernel's step ends in S, as documented
        if abs(j - jk) > 1e-7 * lim[3]:
            # The one documented exception to "the feasible jerk nearest j_n" (docs/tracker.md, section 2): the
            # kernel's analytic clip bounds the last braking step's overshoot by J h^2 / 8 where b(v, a) has
            # min(|u| h / 2, J h^2 / 8), so where the nearest step ends with |u| < J h / 4 it may brake more:
            # its end acceleration then lies between the nearest one's and 0.
            u_twin, u_kernel = start[2] + j * h, start[2] + jk * h
            same_side = u_kernel * u_twin >= 0.0 or abs(u_kernel) <= 1e-12 * lim[2]  # 0 up to a rounding residue
            assert abs(u_twin) < lim[3] * h / 4 and same_side and abs(u_kernel) <= abs(u_twin), k
            nearer += 1
        end = twin.advance(start, jk, h)  # the exact advance, from the document's formula
        worst_v = max(worst_v, abs(end[1] - out[1, k, 0]) / lim[1], abs(end[2] - out[2, k, 0]) / lim[2])
        assert abs(end[0] - out[0, k, 0]) <= 1e-12 * (1.0 + abs(end[0]))
    assert worst_v <= 1e-13, worst_v
    assert nearer <= 0.01 * t.size, nearer  # the exception is rare (measured: at most a few steps in 1000)
    if kind != "sinusoid":  # the filter was at work (the twin's own count)
        assert filtered > 20, filtered
    else:
        assert filtered == 0 and int(state[L.NFILT, 0]) == 0
