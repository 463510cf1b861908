"""The plan of a mission, its time parametrisation: the reference ``chi(t)`` a shaper smooths.

Two ways, one result type (:class:`TimedPath`):

* **the polyline** (``limits=None``): each leg at constant speed, each hold a pause; ``chi`` is continuous and
  piecewise linear like the paper's polyline (38). This is the reference of refshaper 0.1 and of the comparison.
* **the plan within the limits** (``limits`` given; what :func:`refshaper.missions.smooth_mission` flies). The path
  is a chain of primitives: straight legs, turn arcs, loiter circles (helices for NAV_LOITER_TO_ALT) and holds.

  - At a waypoint the vehicle passes (no hold), the corner is **cut inside its acceptance radius** ``R`` by the
    arc tangent to both legs at the distance ``R`` from the waypoint (at most half of either leg), flown at most at
    PX4's corner speed ``sqrt(a_turn R tan(alpha / 2))`` (``a_turn`` = ``MPC_XY_TRAJ_P * MPC_ACC_HOR``, ``alpha``
    the angle between the legs): that speed is exactly the one that keeps the lateral acceleration on this arc
    (radius ``R tan(alpha / 2)``) at ``a_turn``. The path passes the waypoint at ``R (1 - sin(alpha/2)) /
    cos(alpha/2)`` (0.41 R for a right angle).
  - A loiter circle is entered and left at rest (where its line meets it); with no corner rule (``corner_accel``
    0) corners are flown at the leg speed, as the polyline flies them.
  - Along the path, a jerk-limited speed profile per primitive (an S-curve: at most three phases to change speed,
    one to cruise, three to change again), starting and ending at rest, stopping for each hold, keeping every
    velocity, acceleration and jerk component within the per-axis limits (the vertical ones on the vertical axis:
    vertical legs are flown at the climb or descent limit). On an arc, the centripetal acceleration and its jerk
    ``v^3 / r^2`` use at most :data:`ARC_ACCEL_SHARE` of the limits, the speed change the rest. The speed changes
    are jerk-limited; the path's curvature steps where an arc meets a line (the acceleration steps by at most
    ``a_turn``): smoothing that is the shaper's job.

The reference speed bound ``X2`` of (17) is the largest per-axis speed component of ``chi``.

One concept a module: :mod:`.timed_path` (the result), :mod:`.primitives` (the path and its caps), :mod:`.corners`,
:mod:`.scurve` (the speed profile) and :mod:`.parametrise` (:func:`time_parametrise`, the entry).
"""


from __future__ import annotations

from .parametrise import MAX_DURATION_S, time_parametrise
from .primitives import ARC_ACCEL_SHARE, PLAN_SHARE
from .scurve import MAX_PHASES
from .timed_path import OrbitFlight, TimedPath

__all__ = ["TimedPath", "OrbitFlight", "time_parametrise", "MAX_PHASES", "MAX_DURATION_S", "ARC_ACCEL_SHARE",
           "PLAN_SHARE"]
