"""Kernel of the law's jerk feedforward ``JF`` (``docs/tracker.md``, section 3; issue 25 part 2).

The order-4 predictor estimates the target's jerk: ``JF = XJ``. The order-3 predictors (the fading one and the
bank) estimate none; without a jerk feedforward the law's feedback must make all of a demanding target's jerk, and
``J sigma(k3 e)`` reaches ``J`` only as its argument grows without bound (the limit cycle at 100 % of the jerk
limit). Their jerk feedforward is the slope of the acceleration estimate the law follows, over the law's interval,
low-passed at the law's own bandwidth ``w`` (``KW``): ``JF <- JF + min(1, w dt) ((XA - AHP) / dt - JF)``,
``AHP <- XA``. Rows: :mod:`._tracker_layout`.
"""

from __future__ import annotations

from numba import njit

from ._tracker_layout import KW, ORDER, XA, XJ, AHP, JF


@njit(cache=True, inline="always", _nrt=False)
def jerk_feedforward(st, j: int, dt: float, p) -> None:
    """Write the law's jerk feedforward of axis ``j`` for the interval ``dt`` into ``JF`` (module docstring)."""
    if p[ORDER] != 3.0:
        st[JF, j] = st[XJ, j]
        return
    g = min(1.0, st[KW, j] * dt)
    st[JF, j] += g * ((st[XA, j] - st[AHP, j]) / dt - st[JF, j])
    st[AHP, j] = st[XA, j]

