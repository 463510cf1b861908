"""Kernel of the tracker's published uncertainty: the output's standard deviation ``sqrt((o - e)^2 + s^2)`` per axis
and derivative (the output ``o``, the posterior's mean ``e`` and std ``s``: the predictor's estimate and its std, or
after a hand-over the primed posterior's, the estimate plus ``PM`` and ``PS``, where they are not NaN; derivation in :mod:`.uncertainty`
and ``docs/tracker.md`` section 4), over recorded rows (the batch faces) or from the state (``Tracker.std``). An
angle axis' position difference is taken the short way (:func:`._angles_kernel.nearest_turn`)."""

from __future__ import annotations

import math

from numba import njit

from ._angles_kernel import is_angle, nearest_turn
from ._tracker_layout import P, PM, PS, XR, XSD

__all__ = ["rows_std", "state_std"]


@njit(cache=True, inline="always", _nrt=False)
def _sd(o: float, e: float, s: float, angle: bool) -> float:
    """``sqrt((o - e)^2 + s^2)``, the difference the short way on an angle."""
    d = (nearest_turn(o, e) if angle else o) - e
    return math.sqrt(d * d + s * s)


@njit(cache=True, _nrt=False)
def rows_std(out, est, std, wrap_mask: int, res) -> None:
    """``res[i, k, j]`` = the sd of ``out[i, k, j]`` given ``est`` and ``std`` (all (3, n, n_axes), rows x, dx, ddx);
    ``wrap_mask``: the angle axes (bit ``j``), their row 0 the short way."""
    for k in range(out.shape[1]):
        for j in range(out.shape[2]):
            a = is_angle(j, wrap_mask)
            res[0, k, j] = _sd(out[0, k, j], est[0, k, j], std[0, k, j], a)
            for i in range(1, 3):
                res[i, k, j] = _sd(out[i, k, j], est[i, k, j], std[i, k, j], False)


@njit(cache=True, _nrt=False)
def state_std(st, wrap_mask: int, res) -> None:
    """``res`` (3, n_axes): the sd of the state's output ``P, V, A`` given the posterior: the estimate ``XR .. XA`` and
    its std ``XSD .. ASD``, or where the primed one runs (``PM`` not NaN) the estimate plus ``PM`` and ``PS`` (the
    streaming face's last update)."""
    for j in range(st.shape[1]):
        for k in range(3):
            e, s, d = st[XR + k, j], st[XSD + k, j], st[PM + k, j]
            if d == d:
                e, s = e + d, st[PS + k, j]
            res[k, j] = _sd(st[P + k, j], e, s, k == 0 and is_angle(j, wrap_mask))
