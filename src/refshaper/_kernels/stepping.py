"""Sub-step planning and the input hold between samples, written once for every integrating kernel.

A sample interval ``dt`` is split into ``n`` equal steps no longer than the largest step ``step_max``
(:func:`substeps`). While an interval is integrated, the input moves from the previous sample ``held`` to
the new one ``sample`` either not at all (zero-order hold: ``held`` over the whole interval, Simulink's
semantics) or linearly (first-order hold). :func:`hold_points` gives the input at the start, middle and end
of sub-step ``i``: the points an explicit Euler or RK4 step evaluates it at.

Method codes (one integer): bit 0 the scheme (0 Euler, 1 RK4), bit 1 the hold (0 zero-order, 2 linear).
"""

from __future__ import annotations

import math

from numba import njit

EULER, RK4 = 0, 1
ZOH, LINEAR = 0, 2


@njit(cache=True, inline="always", _nrt=False)
def substeps(dt: float, step_max: float):
    """``(n, dt / n)`` with ``n`` the fewest equal steps no longer than ``step_max``; ``(0, 0.0)`` for ``dt <= 0``.

    The factor ``1 - 1e-12`` keeps an interval that is a whole number of steps up to rounding at that
    number (0.01 / 1e-4 gives 100 steps, not 101). :func:`refshaper.contract.integrators.substeps` is the same
    arithmetic in Python.
    """
    if not dt > 0.0:
        return 0, 0.0
    n = max(1, int(math.ceil(dt / step_max * (1.0 - 1e-12))))
    return n, dt / n


@njit(cache=True, inline="always", _nrt=False)
def hold_points(held: float, sample: float, i: int, n_sub: int, linear: bool):
    """Input at the start, middle and end of sub-step ``i`` of ``n_sub`` (all ``held`` under a zero-order hold)."""
    if not linear or n_sub == 0:
        return held, held, held
    dc = (sample - held) / n_sub
    c0 = held + i * dc
    return c0, c0 + 0.5 * dc, c0 + dc
