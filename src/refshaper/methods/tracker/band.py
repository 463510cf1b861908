"""The law's bandwidth from the bank's estimate's own noise: the rule (the kernel is :mod:`._band_kernel`).

With the bank running, the nested law (section 3 of ``docs/tracker.md``) is made no faster than the estimate's
noise allows: the RMS jerk demand ``3 w s_a + 3 w^2 s_v + w^3 s_r`` that the estimate's increments ``s`` (RMS of
the position, velocity and acceleration corrections, :mod:`._band_kernel`) ask of a law of bandwidth ``w`` in its
linear zone is at most the jerk limit. :func:`bound` is that rule in closed form (the kernel solves it by Newton's
iteration); ``docs/tracker.md``, section 4. The kernel sets no bound while the bank's noise member is its most likely
member (the record is clean at its scale: the increments are not noise), and while a bound sets the bandwidth the
law's acceleration loop is deadbeat on the step (``docs/tracker.md``, section 3).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["bound"]


def bound(s_r: float, s_v: float, s_a: float, jerk_max: float) -> float:
    """The largest ``w >= 0`` with ``3 w s_a + 3 w^2 s_v + w^3 s_r <= jerk_max`` (``inf`` when every ``s`` is 0): the
    positive real root of the cubic, by :func:`numpy.roots`."""
    if s_r <= 0.0 and s_v <= 0.0 and s_a <= 0.0:
        return math.inf
    roots = np.roots([s_r, 3.0 * s_v, 3.0 * s_a, -jerk_max])
    return float(min(r.real for r in roots if abs(r.imag) <= 1e-9 * abs(r) and r.real > 0.0))
