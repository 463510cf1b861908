"""Kernel of the follower (issue 19 item 2, ``follow="estimate"``; the rule :mod:`.follower`, ``docs/tracker.md``
section 3): the reference the nested law follows is the estimate made a trajectory.

The bank's estimate ``(x^, v^, a^)`` is not a trajectory: each sample corrects its position by a jump that its own
velocity does not explain, and the law (a triple pole at ``-w``) turns those position jumps into velocity. The
follower hands the law a reference whose position is continuous over the intervals and whose velocity is the
estimate's, the position jumps absorbed into an offset ``d`` from the estimate that decays at the rate ``w_r``::

    r(tau) = x_f + tau (v_f + tau (a^ / 2 + tau j^ / 6)),   r(-dt) = the reference at the end of the last interval,
    v_f = v^ - w_r d,   d = x_f - x^,

(``tau`` in ``[-dt, 0]``, the law's own back-extrapolation). Solved for the interval (implicit in ``w_r``, stable
for any): ``d_k = (d_{k-1} - u_k) / (1 + w_r dt)`` with ``u_k`` the estimate's jump, ``x^_k`` minus the estimate
of ``t_k`` extrapolated back to ``t_{k-1}`` against ``x^_{k-1}``.

The gain: the jumps of a Kalman estimate are its gain times the innovations, white. The offset, a first-order
low-pass of them, has the variance ``s_u^2 rho^2 / (1 - rho^2)``, ``rho = 1 / (1 + w_r dt)``, ``s_u^2`` their mean
square (an EWMA over the noise estimate's time ``TEWMA``). ``w_r`` is the slowest rate whose offset stays within the
estimate's own position uncertainty, variance ``XSD^2``::

    w_r dt = sqrt(1 + s_u^2 / XSD^2) - 1,   and at most w / 3,

``w / 3`` the law's own position pole (``kappa1``, section 3): an offset corrected faster than the law's position loop
is a correction the law does not follow, only noise in the velocity it is fed (where the jumps are not white, the
lagged estimates of 100-200 ms, the first rule alone asks up to 80-600 rad/s). The law's bandwidth is the band
rule's on the reference's own increments (:func:`follow_band`).

The law, its bandwidth, its limits' curves and the safety filter are unchanged: the follower changes only the
reference (the guarantee of section 2 holds for any reference). Before the bank runs (and after a re-acquisition)
the reference is the estimate itself (``d = 0``, ``FN = 0``). Rows: :mod:`._tracker_layout`.
"""

from __future__ import annotations

import math

from numba import njit

from ._band_kernel import band_root, one_term_bound
from ._tracker_layout import (C_DTT, DA2, FA, FADE, FDR2, FDV2, FJ2, FN, FR, KW, FV, FXR, FXV, JF, JMAX, WE, XA,
                              XR, XSD, XV)


@njit(cache=True, _nrt=False)
def position_gain(s2: float, xsd: float, dt: float) -> float:
    """The offset's decay rate ``w_r`` (rad/s): the offset ``d_k = (d_{k-1} - u_k) / (1 + w_r dt)`` of white jumps
    ``u`` of mean square ``s2`` has the variance ``s2 rho^2 / (1 - rho^2)``, ``rho = 1 / (1 + w_r dt)``; it equals
    ``xsd^2`` at ``w_r dt = sqrt(1 + s2 / xsd^2) - 1`` (``inf``, the reference is the estimate: no jumps, or no
    uncertainty)."""
    if not (xsd > 0.0 and s2 > 0.0):
        return math.inf
    q = s2 / (xsd * xsd)
    return q / (math.sqrt(1.0 + q) + 1.0) / dt  # sqrt(1 + q) - 1 without the cancellation


@njit(cache=True, _nrt=False)
def follow_reference(st, dt: float, p) -> None:
    """Every axis: write the follower's reference of the interval ``dt`` into ``XR, XV`` (the estimate's kept in
    ``FXR, FXV`` for :func:`follow_restore`, ``FXR`` the last estimate's until then); ``JF`` and the law's bandwidth
    ``KW`` are this interval's."""
    for j in range(st.shape[1]):
        x, v, a, jf = st[XR, j], st[XV, j], st[XA, j], st[JF, j]
        xb = x + dt * (-v + dt * (0.5 * a - dt * jf / 6.0))  # the estimate's polynomial at -dt
        m = st[FN, j] + 1.0
        if st[FADE, j] <= 0.0 or m == 1.0:  # the reference is the estimate (before the bank runs, re-acquired)
            st[FN, j] = 0.0 if st[FADE, j] <= 0.0 else 1.0
            st[FJ2, j] = 0.0
            st[FR, j] = x
        else:
            u = xb - st[FXR, j]  # the jump: this estimate at t_{k-1} against the last one
            g = max(st[C_DTT, j], 1.0 / (m - 1.0))
            st[FJ2, j] += g * (u * u - st[FJ2, j])
            st[FN, j] = m
            wr = min(position_gain(st[FJ2, j], st[XSD, j], dt), st[KW, j] / 3.0)  # at most the law's own kappa1
            d = (st[FR, j] - xb) / (1.0 + wr * dt)
            vf = v - wr * d
            dr = x + d - (st[FR, j] + dt * (st[FV, j] + 0.5 * dt * st[FA, j]))  # the reference's own increments
            dv = vf - (st[FV, j] + dt * st[FA, j])
            st[FDR2, j] += g * (dr * dr - st[FDR2, j])
            st[FDV2, j] += g * (dv * dv - st[FDV2, j])
            st[FR, j] = x + d
            st[XR, j] = x + d
            st[XV, j] = vf
        st[FV, j], st[FA, j] = st[XV, j], a
        st[FXR, j], st[FXV, j] = x, v


@njit(cache=True, _nrt=False)
def follow_band(st) -> None:
    """Every axis whose reference has run an interval: the law's bandwidth bound ``WE`` from the reference's own
    increments (the band rule's cubic ``3 w s_a + 3 w^2 s_v + w^3 s_r = J``, :mod:`._band_kernel`, with the
    reference's ``s_r, s_v`` and the estimate's ``s_a``, the reference's acceleration being the estimate's)."""
    for j in range(st.shape[1]):
        if st[FADE, j] <= 0.0 or st[FN, j] < 2.0:
            continue
        sr, sv, sa = math.sqrt(st[FDR2, j]), math.sqrt(st[FDV2, j]), math.sqrt(st[DA2, j])
        jm = st[JMAX, j]
        w = one_term_bound(sa, sv, sr, jm)
        if not math.isfinite(w):
            continue
        st[WE, j] = band_root(sa, sv, sr, jm, w)  # Newton from above: monotone (increasing, convex left side)


@njit(cache=True, _nrt=False)
def follow_restore(st) -> None:
    """Every axis: the estimate back into ``XR, XV`` after the law's interval."""
    for j in range(st.shape[1]):
        st[XR, j], st[XV, j] = st[FXR, j], st[FXV, j]
