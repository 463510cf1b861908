"""Closed-form steady states of the generator (30), from the error system (24).

For a ramp ``chi(t) = chi0 + v t`` (constant speed ``v``), (24) has the equilibrium ``x2 = v`` with

    m1 sigma(k1 e1) = e2 - v,
    m2 sigma(k2 e2) = -0.5 m1 k1 (1 - sigma^2(k1 e1)) v,

whose solution is the steady-state tracking error ``e1`` the generator keeps behind a ramp (it lags:
``e1`` has the opposite sign of ``v``). It exists when ``|v| < m1``, the speed the generator can reach.
"""

from __future__ import annotations

import math

from ..._validation import finite
from ...errors import InputError
from .gains import Gains

__all__ = ["ramp_tracking_error"]


def ramp_tracking_error(gains: Gains, speed: float) -> tuple[float, float]:
    """Steady-state ``(e1, e2)`` of (24) for a ramp of speed ``speed`` (one axis).

    Examples
    --------
    >>> from refshaper import PAPER_GAINS_39, PAPER_GAINS_43
    >>> round(ramp_tracking_error(PAPER_GAINS_39, 2.0)[0], 4)
    -0.2944
    >>> round(ramp_tracking_error(PAPER_GAINS_43, 2.0)[0], 4)
    -0.7871
    """
    from scipy.optimize import brentq  # heavy: imported on first use, not with refshaper

    v = finite("speed", speed)
    m1, k1, m2, k2 = gains.m1, gains.k1, gains.m2, gains.k2
    if v == 0.0:
        return 0.0, 0.0

    def residual(e1: float) -> float:
        s1 = math.tanh(0.5 * k1 * e1)
        e2 = v + m1 * s1
        return m2 * math.tanh(0.5 * k2 * e2) + 0.5 * m1 * k1 * (1.0 - s1 * s1) * v

    # the residual keeps the sign of v from e1 = 0 down to the point where e2 = 0, and takes the opposite sign
    # where sigma(k1 e1) saturates (e2 -> v - m1 sign(v)): the root lies in between; it exists only for |v| < m1
    if abs(v) >= m1:
        raise InputError(f"a ramp of speed {v:g} is faster than the generator's speed amplitude m1 = {m1:g}: no steady state")
    e1_near = -2.0 / k1 * math.atanh(v / m1)
    e1_far = -math.copysign(40.0 / k1, v)
    e1 = brentq(residual, min(e1_near, e1_far), max(e1_near, e1_far), xtol=1e-15, maxiter=200)
    return e1, v + m1 * math.tanh(0.5 * k1 * e1)
