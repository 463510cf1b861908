"""Kernel of the bank's members at the measurement interval: the grid of steady white-jerk filters over ``omega h``.

A member at bandwidth ``omega_i`` corrected over the interval ``h`` runs the steady Kalman filter of its own model at
``h`` (white jerk of intensity ``q_i = omega_i^6 R h``, discretised at ``h``): in sample-scaled units it depends on
``x = omega_i h`` only. :func:`grid` solves it once per process on rows ``x_n = GRID_TOP 2^(-n/16)``; the compiled
kernels read it as the constant :data:`GRID`, interpolated linearly in ``log x`` (:func:`grid_position`,
:func:`member_gains`, :func:`member_variances`, :func:`edge_variances`; used by :func:`._bank_kernel.bank_correct`
where ``p[BRDT]`` is set: :mod:`.rate`). The method: ``docs/tracker.md``, section 4, "The members at the
measurement interval".
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ._tracker_layout import BRDT, BT, EDGE, NBC

#: The members at the measurement interval (``docs/tracker.md`` s.4, "The members at the measurement interval"): one
#: grid of steady white-jerk filters over ``x = omega h`` (a member's bandwidth times the interval), rows
#: ``x_n = GRID_TOP 2^(-n / 16)``, :data:`GRID_SIZE` of them (``x`` from 64 down to 2^-30); a member step
#: (:data:`.bank.BANK_RATIO` = 2^(1/2)) is :data:`GRID_PER_MEMBER` rows.
GRID_STEP = math.log(2.0) / 16.0
GRID_PER_MEMBER = 8
GRID_TOP = 64.0
GRID_SIZE = 36 * 16 + 1
GRID_COLUMNS = ("g0", "g1", "g2", "inv_s", "half_log_s", "px", "pv", "pa", "s", "e0", "e1", "e2")
#: Intervals within this relative distance of the nominal period keep the nominal members' rows (there the nominal
#: row is off by at most ``k RATE_TOLERANCE`` for a column that varies as ``x^k``, the interpolation's order).
RATE_TOLERANCE = 1e-4


_QJ = np.array([[1.0 / 20.0, 1.0 / 8.0, 1.0 / 6.0], [1.0 / 8.0, 1.0 / 3.0, 1.0 / 2.0], [1.0 / 6.0, 1.0 / 2.0, 1.0]])
_QE = np.array([[5, 4, 3], [4, 3, 2], [3, 2, 1]])


def _balanced_model(x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``F(x)`` and ``Q(x)`` of the white-jerk chain in time units of ``1 / omega`` (``R = 1``): the interval is
    ``x = omega h`` and the intensity ``q = omega^6 R h`` is ``x``, so ``Q_ij = x x^(5 - i - j) Q_j,ij``. Every
    entry of the steady covariance is then of the order of ``x`` (in the sample-scaled units of :func:`member` they
    span ``x .. x^5``), which keeps the iterations accurate down to ``x = 1e-9``."""
    n = x.size
    f = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    f[:, 0, 1] = f[:, 1, 2] = x
    f[:, 0, 2] = 0.5 * x * x
    return f, x[:, None, None] * _QJ * x[:, None, None] ** _QE


def _riccati_grid(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """The predicted covariance ``P-`` of the steady filter at each ``x = omega h`` (numpy, not bitwise with the
    design's :func:`.bank._riccati`), in the units of :func:`_balanced_model`: its doubling iteration."""
    f, q = _balanced_model(x)
    a = np.swapaxes(f, 1, 2).copy()  # F^T
    g = np.zeros_like(a)
    g[:, 0, 0] = 1.0
    p = q
    eye = np.eye(3)
    for _ in range(200):
        w = np.linalg.inv(eye + g @ p)
        aw = a @ w
        at = np.swapaxes(a, 1, 2)
        g_new = g + aw @ g @ at
        p_new = p + at @ p @ w @ a
        a = aw @ a
        g = 0.5 * (g_new + np.swapaxes(g_new, 1, 2))
        p_new = 0.5 * (p_new + np.swapaxes(p_new, 1, 2))
        done = np.abs(p_new - p).max(axis=(1, 2)) <= 1e-15 * np.abs(p_new).max(axis=(1, 2))
        p = p_new
        if done.all():
            break
    return p


def _edge_grid(x: NDArray[np.float64], l0: NDArray[np.float64], l1: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`.bank._edge_variance` for arrays of rows at once (numpy, in the units of :func:`_balanced_model`): the
    variance over ``R`` of ``x_0 - x_1`` (position, velocity, acceleration) of two filters with gains ``l0, l1``
    (shape ``(n, 3)``, those units) under the model at ``x``, by the doubling iteration of ``C = A C A^T + B Q B^T``."""
    n = x.size
    f, q = _balanced_model(x)
    ls = np.concatenate([l0, l1], axis=1)  # (n, 6)
    ik = np.concatenate([np.broadcast_to(np.eye(3), (n, 3, 3)), np.broadcast_to(np.eye(3), (n, 3, 3))], axis=1)
    ik[:, :, 0] -= ls  # [I - L_0 H; I - L_1 H]
    a = np.zeros((n, 6, 6))
    a[:, 0:3, 0:3] = ik[:, 0:3] @ f
    a[:, 3:6, 3:6] = ik[:, 3:6] @ f
    c = ik @ q @ np.swapaxes(ik, 1, 2) + ls[:, :, None] * ls[:, None, :]
    for _ in range(200):
        aca = a @ c @ np.swapaxes(a, 1, 2)
        c = c + aca
        a = a @ a
        if (np.abs(aca).max(axis=(1, 2)) <= 1e-17 * np.abs(c).max(axis=(1, 2))).all():
            break
    k = np.arange(3)
    return c[:, k, k] + c[:, 3 + k, 3 + k] - 2.0 * c[:, k, 3 + k]


@lru_cache(maxsize=1)
def grid() -> NDArray[np.float64]:
    """The members at the measurement interval: the steady white-jerk filter at ``x = omega h`` on the rows
    ``x_n = GRID_TOP 2^(-n / 16)``, ``0 <= n < GRID_SIZE``, columns :data:`GRID_COLUMNS` (``R = 1``, ``h = 1``:
    the scaled gains ``L_k h^k``, ``1 / S``, ``log(S) / 2``, the filtered variances over ``R`` of position,
    velocity ``h``, acceleration ``h^2``, ``S``, then the bank's edge at row ``n``: the variance over ``R`` of the
    difference of the filters at ``x_n`` and ``x_n / BANK_RATIO`` under the first one's model, scaled likewise).

    A member at bandwidth ``omega`` corrected over the interval ``h`` runs the row at ``x = omega h`` interpolated
    linearly in ``log x`` (:func:`member_gains`): its model, white jerk of intensity
    ``q = omega^6 R h`` (the Butterworth rule of s.4 at the samples' noise density ``R h``), discretised at ``h``
    (``F(h)``, ``Q(h) = q Q_j(h)``), has ``q h^5 / R = (omega h)^6``. Computed once per process, at import (numpy, about 0.05 s)."""
    n = GRID_SIZE + GRID_PER_MEMBER  # the edge's slower neighbours of the last rows
    xs = GRID_TOP * 2.0 ** (-np.arange(n) / 16.0)
    pm = _riccati_grid(xs)
    s = pm[:, 0, 0] + 1.0
    lb = pm[:, :, 0] / s[:, None]  # the gains in the units of _balanced_model
    sc = np.stack([np.ones(n), xs, xs * xs], axis=1)  # to the sample-scaled units: L_k h^k = (L_k / omega^k) x^k
    filt = np.stack([pm[:, k, k] - lb[:, k] ** 2 * s for k in range(3)], axis=1) * sc ** 2
    m, r = GRID_SIZE, GRID_PER_MEMBER
    gains = lb * sc
    neighbour = gains[r:r + m] / sc[:m]  # the slower neighbour's gains in the units of row n's bandwidth
    e = _edge_grid(xs[:m], lb[:m], neighbour) * sc[:m] ** 2
    out = np.column_stack([gains[:m], 1.0 / s[:m], 0.5 * np.log(s[:m]), filt[:m], s[:m], e])
    out.setflags(write=False)
    return out


#: The grid as a constant of the compiled kernels.
GRID = grid()
GRID_LAST = GRID_SIZE - 1
_LOG_TOP = math.log(GRID_TOP)
_INV_STEP = 1.0 / GRID_STEP


@njit(cache=True, inline="always", _nrt=False)
def grid_position(p, dt: float) -> float:
    """The fastest member's fractional row of :data:`GRID` at the interval ``dt``, ``(log GRID_TOP - log(omega_0
    dt)) / GRID_STEP`` (member ``i``'s is ``GRID_PER_MEMBER i`` more), or -1: the nominal rows ``p[BT ..]`` (the
    members are not run at the measurement interval, ``p[BRDT] = 0``, or ``dt`` is within :data:`.bank.RATE_TOLERANCE`
    of the nominal period)."""
    d = p[BRDT]
    if d > 0.0 and abs(dt - d) > RATE_TOLERANCE * d:
        return (_LOG_TOP - p[BT] - math.log(dt)) * _INV_STEP
    return -1.0


@njit(cache=True, inline="always", _nrt=False)
def _grid_at(pos: float, c: int) -> float:
    """Column ``c`` of :data:`GRID` at the fractional row ``pos``, linear between rows; held at the grid's ends."""
    if pos <= 0.0:
        return GRID[0, c]
    if pos >= GRID_LAST:
        return GRID[GRID_LAST, c]
    k = int(pos)
    a = GRID[k, c]
    return a + (pos - k) * (GRID[k + 1, c] - a)


@njit(cache=True, inline="always", _nrt=False)
def member_gains(p, i: int, pos: float):
    """Member ``i``'s scaled gains ``g0, g1, g2`` (``L_k h^k``), ``1 / S`` and ``log(S) / 2``: its nominal row, or
    (``pos >= 0``, :func:`grid_position`) the grid's at its row ``pos + GRID_PER_MEMBER i``."""
    if pos < 0.0:
        c = BT + NBC * i
        return p[c + 1], p[c + 2], p[c + 3], p[c + 4], p[c + 5]
    u = pos + GRID_PER_MEMBER * i
    return _grid_at(u, 0), _grid_at(u, 1), _grid_at(u, 2), _grid_at(u, 3), _grid_at(u, 4)


@njit(cache=True, inline="always", _nrt=False)
def member_variances(p, i: int, pos: float, idt2: float):
    """Member ``i``'s filtered variances over ``R`` (m^2, (m/s)^2, (m/s^2)^2) and ``S``: its nominal row, or the
    grid's (:func:`member_gains`), scaled by the interval (``idt2 = 1 / h^2``)."""
    if pos < 0.0:
        c = BT + NBC * i
        return p[c + 6], p[c + 7], p[c + 8], p[c + 9]
    u = pos + GRID_PER_MEMBER * i
    return _grid_at(u, 5), _grid_at(u, 6) * idt2, _grid_at(u, 7) * idt2 * idt2, _grid_at(u, 8)


@njit(cache=True, inline="always", _nrt=False)
def edge_variances(p, pos: float, idt2: float):
    """The bank's edge variances over ``R`` (:func:`.bank.edge`, ``p[EDGE .. EDGE + 2]``), or the grid's at the
    fastest member's row ``pos`` (:func:`member_gains`), scaled by the interval."""
    if pos < 0.0:
        return p[EDGE], p[EDGE + 1], p[EDGE + 2]
    return _grid_at(pos, 9), _grid_at(pos, 10) * idt2, _grid_at(pos, 11) * idt2 * idt2
