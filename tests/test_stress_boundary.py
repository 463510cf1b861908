"""The admission of a given initial state (docs/tracker.md, section 2, "Rounding"; docs/reliability.md, section 2).

The safety filter keeps its own states a rounding margin ``4 eps (|v_hi| + |v_lo|) (|a| / (J h) + 2)`` inside the
invariant set ``S``; a state given *on* the boundary of ``S`` with ``a != 0`` has none, and braking from it over
``|a| / (J h)`` steps drifted by rounding to ``1 + 1.7e-11`` of the velocity limit in the 10^6-run stress test. So a
given initial state is admitted only with that margin (at rest, where braking does not move the state, on a limit
too), refused in one line otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest

import refshaper as rs
from refshaper.methods.tracker._safety_filter_kernel import v_stop
from refshaper.methods.tracker.norm_filter import admissible_norm, start_margin_norm, stop_velocity_norm
from refshaper.methods.tracker.safety_filter import admissible, start_margin

LIM = rs.Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0)
H = rs.TrackingGenerator(LIM, dt=0.01).design.step


def _on_boundary(a, v_hi=5.0, j=4.0, h=H):
    """The largest ``v`` whose braking from ``(v, a)``, ``a > 0``, ends at or below ``v_hi`` (no margin)."""
    v = v_hi - float(v_stop(0.0, a, j, h))
    while float(v_stop(v, a, j, h)) > v_hi:
        v = np.nextafter(v, 0.0)
    return v


@pytest.mark.parametrize("a0", [1e-3, 0.5, 2.9])
def test_a_start_on_the_boundary_of_S_is_refused_in_one_line_and_one_margin_inside_admitted(a0):
    v = _on_boundary(a0)
    m = start_margin(a0, -5.0, 5.0, 4.0, H)
    assert 0.0 < m < 1e-11 * (a0 / (4.0 * H) + 2.0) and not admissible(v, a0, -5.0, 5.0, 3.0, 4.0, H)
    with pytest.raises(rs.BoundsError) as exc:
        rs.track(LIM, np.zeros(5), 0.01, v0=[v], a0=[a0])
    assert "\n" not in str(exc.value) and "rounding" in str(exc.value)
    inside = v - m
    while not admissible(inside, a0, -5.0, 5.0, 3.0, 4.0, H):  # a few ulps at most
        inside = np.nextafter(inside, 0.0)
    assert v - inside < 1.01 * m + 8 * np.spacing(5.0)
    res = rs.track(LIM, np.full(50, 100.0), 0.01, v0=[inside], a0=[a0])  # a target far ahead: it brakes at once
    assert np.max(res.dx) <= 5.0


def test_at_rest_a_start_on_a_velocity_limit_is_admitted():
    assert start_margin(0.0, -5.0, 5.0, 4.0, H) == 0.0
    assert admissible(5.0, 0.0, -5.0, 5.0, 3.0, 4.0, H) and admissible(-5.0, 0.0, -5.0, 5.0, 3.0, 4.0, H)
    res = rs.track(LIM, np.full(50, 100.0), 0.01, v0=[5.0])
    assert np.max(res.dx) == 5.0


def test_the_horizontal_norm_admits_its_boundary_with_its_margin_only():
    a = np.array([0.6, 0.8])
    na = 1.0
    d = float(stop_velocity_norm(np.zeros(2), a, 4.0, H)[0] / a[0])
    v = (5.0 - d) * a / na  # braking ends exactly on |b| = V (to rounding)
    m = start_margin_norm(na, 5.0, 4.0, H)
    assert not admissible_norm(v * (1 + 1e-15), a, 5.0, 3.0, 4.0, H)
    assert admissible_norm(v * (1 - 2 * m / 5.0), a, 5.0, 3.0, 4.0, H)
    assert admissible_norm([3.0, 4.0], [0.0, 0.0], 5.0, 3.0, 4.0, H)  # at rest on |v| = V
    lim = rs.Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0, horizontal_norm="euclid", vertical_axis=2)
    with pytest.raises(rs.BoundsError, match="rounding"):
        rs.track(lim, np.zeros((5, 3)), 0.01, v0=[*(v * (1 + 1e-15)), 0.0], a0=[*a, 0.0])
