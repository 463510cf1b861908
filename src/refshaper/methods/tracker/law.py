"""The tracker's nested law: the rules that set it from the limits.

Per axis, the nested sigmoid corrections ``v_cmd = v_hat - c1(e1)``, ``a_cmd = a_hat - c2(v - v_cmd)``,
``j = j_hat - J sigma(k3 (a - a_cmd))`` (kernel :mod:`._law_kernel`) have, in their linear zone, a triple pole at
``-omega``, except that while the band rule (:mod:`.band`) sets the bandwidth the acceleration loop is deadbeat on
the step, ``kappa3 = 1 / h`` (the rules' own bound ``h kappa3 <= STEP_BANDWIDTH``); each correction is capped by a braking curve at the authority the target leaves (``BRAKING_FRACTIONS``
of it, at least ``AUTH_FLOOR`` of the limit). ``docs/tracker.md``, section 3.
"""

from __future__ import annotations

from ._law_kernel import AUTH_FLOOR

__all__ = ["BANDWIDTH_PER_JERK_TIME", "STEP_BANDWIDTH", "BRAKING_FRACTIONS", "AUTH_FLOOR"]

#: The rules that set the tracker from the limits (``docs/tracker.md``, section 3).
BANDWIDTH_PER_JERK_TIME = 4.0   # tracker bandwidth omega = 4 J / A (at most 1 / (3 h))
STEP_BANDWIDTH = 1.0            # h kappa3 = 3 omega h <= 1
BRAKING_FRACTIONS = (0.5, 0.7)  # corrections undone braking at these fractions of the authority the target leaves
