"""Kernel of the tracker's published uncertainty: the output's standard deviation ``sqrt((o - e)^2 + s^2)`` per axis
and derivative (the output ``o``, the posterior's mean ``e`` and std ``s``: the predictor's estimate and its std, or
after a hand-over the primed posterior's, the estimate plus ``PM`` and ``PS``, where they are not NaN; derivation in :mod:`.uncertainty`
and ``docs/tracker.md`` section 4), over recorded rows (the batch faces) or from the state (``Tracker.std``). An
angle axis' position difference is taken the short way (:func:`._angles_kernel.nearest_turn`). And the start-up's
shadow bank (:func:`bank_prime`), whose likelihoods prime that posterior after the bank's hand-over
(:func:`._bank_kernel.bank_start` keeps them in ``PL0``, :func:`._bank_kernel.bank_correct` weighs them)."""

from __future__ import annotations

import math

from numba import njit

from ._angles_kernel import is_angle, nearest_turn
from ._tracker_layout import BL, BT, BX, IFORGET, NB, NBC, NKF, P, PA, PK, PM, PN, PP, PS, XA, XR, XSD, XV

__all__ = ["bank_prime", "rows_std", "state_std"]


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


@njit(cache=True, _nrt=False)
def bank_prime(st, j: int, y: float, dt: float, p, R: float, reject: bool, ready: bool) -> None:
    """The start-up's shadow bank (docs/tracker.md s.4, "The uncertainty published", the hand-over): each member's
    model as a Kalman filter beside the start-up filter, from its estimate and covariance (over ``R``) at its first
    correction where the hand-over can come (``ready``: the noise estimate has its samples) on, scoring the samples
    it corrects with (``reject``: they only predict). ``BL`` holds the likelihood's log-determinant part,
    ``PA`` the forgotten sum of ``nu^2 / S`` (scored at the hand-over's ``R``), ``PP`` the covariances, ``PN`` the
    state (:data:`._tracker_layout.PN`). Only the likelihoods outlive the start-up: :func:`bank_start` restarts the
    members from the start-up's estimate with equal ones (the estimate the law follows is unchanged) and keeps
    these for the published sd (:func:`primed_mixture`)."""
    if st[NKF, j] == 1.0 and not reject:  # a start-up begins
        st[PN, j] = 0.0
    if st[PN, j] == 0.0:
        if ready and not reject:
            ir = 1.0 / R
            for i in range(NB):
                b = BX + 3 * i
                st[b, j], st[b + 1, j], st[b + 2, j] = st[XR, j], st[XV, j], st[XA, j]
                st[BL + i, j] = 0.0
                st[PA + i, j] = 0.0
                c = PP + 6 * i
                st[c, j], st[c + 1, j], st[c + 2, j] = st[PK, j] * ir, st[PK + 1, j] * ir, st[PK + 2, j] * ir
                st[c + 3, j], st[c + 4, j], st[c + 5, j] = st[PK + 5, j] * ir, st[PK + 6, j] * ir, st[PK + 10, j] * ir
            st[PN, j] = 1.0
        return
    if st[PN, j] < 0.0:
        return
    gam = math.exp(-dt * p[IFORGET])
    h = 0.5 * dt
    d2 = dt * dt
    for i in range(NB):
        b = BX + 3 * i
        c = PP + 6 * i
        x0, x1, x2 = st[b, j], st[b + 1, j], st[b + 2, j]
        x0 = x0 + dt * (x1 + h * x2)
        x1 = x1 + dt * x2
        # P <- F P F^T + Q over R: white jerk at q_i / R = omega_i^6 dt (bank.member's model at the actual interval)
        p00, p01, p02, p11, p12, p22 = st[c, j], st[c + 1, j], st[c + 2, j], st[c + 3, j], st[c + 4, j], st[c + 5, j]
        a0, a1, a2 = p00 + dt * p01 + h * dt * p02, p01 + dt * p11 + h * dt * p12, p02 + dt * p12 + h * dt * p22
        b1, b2 = p11 + dt * p12, p12 + dt * p22
        w = math.exp(6.0 * p[BT + NBC * i]) * dt
        p00, p01, p02 = a0 + dt * a1 + h * dt * a2, a1 + dt * a2, a2
        p11, p12 = b1 + dt * b2, b2
        p00 += w * d2 * d2 * dt / 20.0
        p01 += w * d2 * d2 / 8.0
        p02 += w * d2 * dt / 6.0
        p11 += w * d2 * dt / 3.0
        p12 += w * d2 / 2.0
        p22 += w * dt
        bl, pa = st[BL + i, j], st[PA + i, j]
        if not reject:  # (p00 >= 0 exactly; where P / R reaches 1e20, R at its floor, rounding may make it negative)
            s = max(p00, 0.0) + 1.0
            k0, k1, k2 = p00 / s, p01 / s, p02 / s
            nu = y - x0
            x0, x1, x2 = x0 + k0 * nu, x1 + k1 * nu, x2 + k2 * nu
            p00, p01, p02 = p00 - k0 * k0 * s, p01 - k0 * k1 * s, p02 - k0 * k2 * s
            p11, p12, p22 = p11 - k1 * k1 * s, p12 - k1 * k2 * s, p22 - k2 * k2 * s
            bl = gam * bl - 0.5 * math.log(s)
            pa = gam * pa + nu * nu / s
        z = x0 + x1 + x2 + p00 + p01 + p02 + p11 + p12 + p22 + bl + pa
        if not z - z == 0.0:  # not finite (P / R beyond what doubles resolve): the shadow stops, no priming
            st[PN, j] = -1.0
            return
        st[b, j], st[b + 1, j], st[b + 2, j] = x0, x1, x2
        st[c, j], st[c + 1, j], st[c + 2, j], st[c + 3, j], st[c + 4, j], st[c + 5, j] = p00, p01, p02, p11, p12, p22
        st[BL + i, j], st[PA + i, j] = bl, pa
