"""The declared lag: the bank's fixed-lag smoother, design-time half (``docs/tracker.md``, section 4).

With ``lag > 0`` the law follows the estimate of the target at ``t_k - lag`` instead of ``t_k``, from the samples up
to ``t_k``: the fixed-lag smoother of each steady member of the bank (:mod:`.bank`), mixed with the bank's weights
at ``t_k``. For a steady Kalman filter of the model ``x_{k+1} = F x_k + w_k``, ``y_k = H x_k + v_k`` with predicted
covariance ``P-``, innovation variance ``S`` and gain ``K = P- H^T / S``, the predicted error evolves as
``e_{k+1} = A e_k + (noise)``, ``A = F (I - K H)``, so that the innovation ``nu_{m+d}`` is correlated with the
error of ``x_m`` by ``P- (A^T)^d H^T``; the smoothed estimate is (Anderson and Moore, *Optimal Filtering*, 1979,
ch. 7, the fixed-lag smoother by state augmentation, in steady state; Simon, *Optimal State Estimation*, 2006,
section 9.3)::

    x_{m|k} = x_{m|m} + sum_{d=1}^{L} G_d nu_{m+d},      G_d = P- (A^T)^d H^T / S,      m = k - L,
    P_{m|k} = P- - sum_{d=0}^{L} G_d G_d^T S.

The kernel (:mod:`._lag_kernel`) does not keep ``x_{m|m}``: since ``x_{k|k} = F^L x_{m|m} + sum_d F^{L-d} K
nu_{m+d}`` and ``F`` is invertible, ``x_{m|k} = F^{-L} x_{k|k} + sum_d (G_d - F^{-d} K) nu_{m+d}``, two sums it
evaluates by Horner's rule over a ring of the last ``L`` innovations; the one ring is the mixture's innovation (the
members' differ by their spread; a stated approximation), so the memory is ``NLAG`` values per axis. This module
gives each member's columns of the kernel's lag table: ``P-`` (scaled, ``R = 1``, ``dt = 1``) and the lagged
variances ``diag(F(f) P_{m|k} F(f)^T)`` (in m^2, (m/s)^2, (m/s^2)^2 over ``R``), ``f`` the fraction of a period
from ``t_{k-L}`` to ``t_k - lag``.

**Lag in samples.** ``L = ceil(lag / dt - 1e-9)`` innovations at the nominal period ``dt``, at most
:data:`MAX_LAG_SAMPLES` (the ring the state holds); the estimate of ``t_{k-L}`` is carried forward by
``F((L dt - lag))`` to ``t_k - lag``, i.e. ``x(t_k - lag) = F(-lag) x_{k|k} + F(f dt) sum_d B_d nu_{m+d}``. With
irregular intervals the backward prediction ``F(-lag)`` is over the true time and the corrections use the gains of
the nominal period (as the bank's own corrections do): the row of sample ``k`` is always the estimate of
``t_k - lag``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ...errors import InputError
from . import bank
from ._tracker_layout import NB, NBL, NLAG

__all__ = ["MAX_LAG_SAMPLES", "LAG_COLUMNS", "lag_samples", "check_lag", "member_lag", "table"]

MAX_LAG_SAMPLES = NLAG  #: the most innovations the smoother holds (the state's ring, per axis)
#: The columns of a member's row in the kernel's lag table (``p[BTL + NBL i + c]``).
LAG_COLUMNS = ("p00", "p01", "p02", "p11", "p12", "p22", "lx", "lv", "la")
assert len(LAG_COLUMNS) == NBL


def lag_samples(lag: float, dt: float) -> tuple[int, float]:
    """``(L, f)``: the innovations ``L = ceil(lag / dt - 1e-9)`` and the fraction ``f = L - lag / dt`` in ``[0, 1)``."""
    if lag <= 0.0:
        return 0, 0.0
    n = int(math.ceil(lag / dt - 1e-9))
    return n, max(n - lag / dt, 0.0)


def check_lag(lag, dt: float) -> float:
    """The declared lag in seconds, finite, ``>= 0`` and within :data:`MAX_LAG_SAMPLES` periods ``dt`` (else a
    one-line :class:`InputError` naming the limit)."""
    if isinstance(lag, bool) or not isinstance(lag, (int, float, np.integer, np.floating)):
        raise InputError(f"lag must be a number of seconds >= 0, got {lag!r}")
    lag = float(lag)
    if not (math.isfinite(lag) and lag >= 0.0):
        raise InputError(f"lag must be a finite number of seconds >= 0, got {lag!r}")
    n, _ = lag_samples(lag, dt)
    if n > MAX_LAG_SAMPLES:
        raise InputError(f"lag {lag:g} s is {n} samples at dt {dt:g} s: the smoother holds at most "
                         f"{MAX_LAG_SAMPLES} ({MAX_LAG_SAMPLES * dt:g} s at this dt); use lag <= "
                         f"{MAX_LAG_SAMPLES * dt:g} s")
    return lag


def _f(tau: float) -> NDArray[np.float64]:
    return np.array([[1.0, tau, 0.5 * tau * tau], [0.0, 1.0, tau], [0.0, 0.0, 1.0]])


def member_lag(omega_dt: float, n: int, frac: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One member's ``P-`` (scaled, ``R = 1``, ``dt = 1``) and the diagonal of ``F(f) P_{m|k} F(f)^T`` for ``L = n``
    (module docstring): the lagged variances of position, velocity times ``dt``, acceleration times ``dt^2``."""
    pm = np.array(bank._riccati(float(omega_dt) ** 6))
    s = pm[0, 0] + 1.0
    k = pm[:, 0] / s
    a = _f(1.0) @ (np.eye(3) - np.outer(k, [1.0, 0.0, 0.0]))
    u = np.array([1.0, 0.0, 0.0]) / s  # (A^T)^d H^T / S
    psm = pm - np.outer(k, k) * s       # d = 0: the filtered covariance
    for _ in range(n):
        u = a.T @ u
        g = pm @ u
        psm = psm - np.outer(g, g) * s
    ff = _f(frac)
    return pm, np.diag(ff @ psm @ ff.T).copy()


@lru_cache(maxsize=64)
def _rows(w_max_dt: float, n: int, frac: float) -> tuple[tuple[float, ...], ...]:
    rows = []
    for i in range(NB):
        pm, var = member_lag(w_max_dt / bank.BANK_RATIO ** i, n, frac)
        rows.append((pm[0, 0], pm[0, 1], pm[0, 2], pm[1, 1], pm[1, 2], pm[2, 2], var[0], var[1], var[2]))
    return tuple(rows)


def table(w_max: float, dt: float, lag: float) -> NDArray[np.float64]:
    """The members' lag columns (:data:`LAG_COLUMNS`), shape ``(NB, NBL)``: ``P-`` scaled, the lagged variances over
    ``R`` in m^2, (m/s)^2, (m/s^2)^2; zeros without a lag."""
    n, frac = lag_samples(lag, dt)
    if n == 0:
        return np.zeros((NB, NBL))
    t = np.array(_rows(float(w_max * dt), n, float(frac)))
    t[:, 7] /= dt * dt
    t[:, 8] /= dt ** 4
    return t
