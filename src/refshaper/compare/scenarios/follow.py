"""The follow-leader scenarios: a leader heard at 4 Hz, fresh or 0.2 s late, followed at 100 Hz (issue 20).

A leader flies a circle (radius 20 m, 5 m/s) and sends its position at 4 Hz; each message arrives ``latency`` after
it was measured. Every method is fed what a 100 Hz control loop has on each tick: the last message heard (a held
staircase, :attr:`Scenario.signal`); a method that takes timestamped samples also gets each message's stamp
(:attr:`Scenario.stamps`, the tracker's ``measured_at``, ``docs/tracker.md`` section 5), the others the held values
alone. The truth is the leader's position, velocity and acceleration at the loop's time (what a follower must
be at); the limits v 8, a 3, j 4 per axis. Training twin: a circle of radius 25 m at 4 m/s, another phase.
"""

from __future__ import annotations

import math

import numpy as np

from ...limits import Limits
from .scenario import SAMPLE_PERIOD, Scenario, bounds_of

__all__ = ["follow", "FOLLOW_LIMITS", "MESSAGE_PERIOD"]

#: The follower's limits (per axis): v 8 m/s, a 3 m/s^2, j 4 m/s^3 (the benchmark of docs/tracker.md, section 5).
FOLLOW_LIMITS = Limits(8.0, 3.0, 4.0)
#: The leader's message period, s (4 Hz).
MESSAGE_PERIOD = 0.25


def _circle(t, radius: float, speed: float, phase: float):
    w = speed / radius
    c, s = np.cos(w * t + phase), np.sin(w * t + phase)
    x = radius * np.column_stack([c, s])
    dx = speed * np.column_stack([-s, c])
    ddx = -speed * w * np.column_stack([c, s])
    return x, dx, ddx


def follow(*, latency: float, duration: float = 40.0) -> Scenario:
    """The circle heard at 4 Hz, ``latency`` s late (``follow_circle``: 0, ``follow_circle_late``: 0.2 s)."""
    t = np.arange(0.0, duration + 0.5 * SAMPLE_PERIOD, SAMPLE_PERIOD)
    stamps = np.minimum(np.maximum(np.floor((t - latency) / MESSAGE_PERIOD + 1e-9), 0.0) * MESSAGE_PERIOD, t)
    name = "follow_circle" + ("_late" if latency > 0 else "")
    out = []
    for radius, speed, phase in ((25.0, 4.0, 1.0), (20.0, 5.0, 0.0)):
        x, dx, ddx = _circle(t, radius, speed, phase)
        held, _, _ = _circle(stamps, radius, speed, phase)
        out.append((x, dx, ddx, held))
    (xt, dxt, ddxt, st), (x, dx, ddx, s) = out
    common = dict(bounds=bounds_of(FOLLOW_LIMITS, 5.0), limits=FOLLOW_LIMITS, score_from=10.0, kind="clean",
                  stamps=stamps)
    late = f", {latency:g} s late" if latency > 0 else ", fresh"
    train = Scenario(f"{name}/train", "a 4 Hz leader on a 25 m circle at 4 m/s" + late, t, st, xt, dxt, ddxt,
                     **common)
    notes = (f"leader: 20 m circle at 5 m/s, messages every {MESSAGE_PERIOD} s arriving {latency:g} s after they were "
             "measured; every method gets the held last message at 100 Hz, the tracker also its stamp (measured_at)",
             f"scored after 10 s (the start from rest excluded); w = {5.0 / 20.0:g} rad/s, period {2 * math.pi / 0.25:.1f} s")
    return Scenario(name, "a 4 Hz leader on a 20 m circle at 5 m/s, followed at 100 Hz" + late, t, s, x, dx, ddx,
                    notes=notes, training=train, **common)
