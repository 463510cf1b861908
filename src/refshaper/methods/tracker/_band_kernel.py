"""Kernel of the law's bandwidth from the estimate's own noise (issue 19 item 2; the rule :mod:`.band`,
``docs/tracker.md`` section 4).

The nested law answers a jump ``(dr, dv, da)`` of the estimate it follows (the chain's state unchanged) with a jump
of its jerk demand ``dj = kappa3 (da + kappa2 (dv + kappa1 dr)) = 3 w (da + w dv + w^2 dr / 3)`` (linear zone,
``kappa = (w/3, w, 3w)``, section 3). With the bank running, the increments of the estimate that its own dynamics do
not explain, ``d = x^_k - F(dt) x^_{k-1}`` (the corrections: noise, for the most part), are averaged (their mean
squares over the noise estimate's time ``TEWMA``, ``1/m`` while warming up), and the bandwidth is the largest
``w`` whose RMS jerk demand from them is within the jerk limit::

    3 w s_a + 3 w^2 s_v + w^3 s_r = J,     s = the RMS increments,

(read as a budget on the acceleration change the law's outer loops answer an increment with,
``dA = da + w dv + w^2 dr / 3``: ``RMS(dA) = J / (3 w)``; the acceleration loop itself then runs at
``kappa3 = 1 / h`` while this bound sets ``w``, :mod:`._law_kernel`, ``docs/tracker.md`` section 3;
the left side is increasing and convex in ``w``: Newton's iteration converges monotonically from above, and from
below its first step lands above the root; it starts from the last bound ``BW``, else from the smallest one-term
bound, which is above the root, and stops when a step is below ``1e-12 w``). It replaces the noise bound ``omega_e`` of the predictor in ``WE`` (the law's
``w = min(COMEGA J / A, HK / (3 h), CE WE)``) after the predictor has run (``_noise`` sets ``WE`` again before the
next correction uses it). A clean estimate has no increments: no bound, the law of before. Nor is there a bound
while the bank's noise member is its most likely member (``FMTOP``, the gate's verdict that the record is clean at the
fastest member's scale, :func:`._predictor_kernel.clean_feasible`): the increments are then the target's own motion
and the bank's hand-overs, not noise, and the bound's premise fails (``BW`` is cleared, so the next bound starts
from the one-term bound again).
"""

from __future__ import annotations

import math

from numba import njit

from ._predictor_kernel import _omega_e
from ._tracker_layout import (BW, C_DTT, DA2, DR2, DV2, EA, ER, EV, FADE, FMTOP, JMAX, NBAND, WE, XA, XR, XV)


@njit(cache=True, inline="always", _nrt=False)
def one_term_bound(sa: float, sv: float, sr: float, jm: float) -> float:
    """The smallest of the cubic's one-term roots ``J / (3 s_a)``, ``sqrt(J / (3 s_v))``, ``(J / s_r)^(1/3)``: above
    the root of ``3 w s_a + 3 w^2 s_v + w^3 s_r = J`` (``inf`` when every RMS increment is zero)."""
    w = math.inf
    if sa > 0.0:
        w = jm / (3.0 * sa)
    if sv > 0.0:
        w = min(w, math.sqrt(jm / (3.0 * sv)))
    if sr > 0.0:
        w = min(w, (jm / sr) ** (1.0 / 3.0))
    return w


@njit(cache=True, inline="always", _nrt=False)
def band_root(sa: float, sv: float, sr: float, jm: float, w: float) -> float:
    """The root of ``3 w s_a + 3 w^2 s_v + w^3 s_r = J`` by Newton's iteration from ``w`` (from above monotone, from
    below one step above; quadratic near the root), stopped when a step is below ``1e-12 w``."""
    for _ in range(60):
        f = w * (3.0 * sa + w * (3.0 * sv + w * sr)) - jm
        dw = f / (3.0 * sa + w * (6.0 * sv + 3.0 * w * sr))
        w -= dw
        if abs(dw) <= 1e-12 * w:
            break
    return w


@njit(cache=True, _nrt=False)
def band(st, j: int, dt: float, p) -> None:
    """Axis ``j`` after its estimate is final for this sample: update the RMS increments and write the bound (where
    none is written, the predictor's ``omega_e``, if :func:`._predictor_kernel._noise` deferred it)."""
    r, v, a = st[XR, j], st[XV, j], st[XA, j]
    if st[FADE, j] <= 0.0:
        st[NBAND, j] = 0.0
        st[BW, j] = 0.0
    else:
        m = st[NBAND, j] + 1.0
        if m > 1.0:  # the previous sample's estimate was the bank's too
            dr = r - (st[ER, j] + dt * (st[EV, j] + 0.5 * dt * st[EA, j]))
            dv = v - (st[EV, j] + dt * st[EA, j])
            da = a - st[EA, j]
            g = max(st[C_DTT, j], 1.0 / (m - 1.0))
            st[DR2, j] += g * (dr * dr - st[DR2, j])
            st[DV2, j] += g * (dv * dv - st[DV2, j])
            st[DA2, j] += g * (da * da - st[DA2, j])
            sr, sv, sa = math.sqrt(st[DR2, j]), math.sqrt(st[DV2, j]), math.sqrt(st[DA2, j])
            jm = st[JMAX, j]
            w = st[BW, j]  # the last bound: the root moves little from one sample to the next
            if not w > 0.0:  # none yet: the smallest one-term bound, above the root
                w = one_term_bound(sa, sv, sr, jm)
            if st[FMTOP, j] > 0.0:  # the noise member is the most likely: the record is clean, no noise to bound
                st[BW, j] = 0.0
            elif math.isfinite(w) and (sa > 0.0 or sv > 0.0 or sr > 0.0):
                w = band_root(sa, sv, sr, jm, w)
                st[WE, j] = w
                st[BW, j] = w
        st[NBAND, j] = m
    st[ER, j], st[EV, j], st[EA, j] = r, v, a
    _omega_e(st, j, dt, p)  # no bound written: the law reads omega_e
