"""Kernel of the paper's closed loop: filters (44)/(46), generator (30)/(45), law (37)/(47), UAV (1) or (6).

The blocks' kernels are composed here and inlined by the compiler into one right side :func:`derivs` of the
whole loop, integrated with one explicit scheme (Euler or RK4) and the input hold of :mod:`.stepping`.

State vector (``N_STATE`` = 18), named offsets of 3-vectors: ``X1``, ``X2`` (generator), ``TAU1``
(pre-filter), ``TAU2`` (post-filter), ``Y1`` (plant position), ``PLANT`` (``(V, theta, Psi)`` of model (1),
or ``y2`` of the canonical form (6)).

Record of a sample (``N_REC`` = 27 = 9 groups of 3): ``R_X1, R_X2, R_DX2, R_TAU1, R_TAU2, R_Y1, R_Y2, R_U,
R_FLIGHT`` (the last is ``(V, theta, Psi)``); the batch output is ``(N_GROUPS, n, 3)`` so that each quantity is
one C-contiguous ``(n, 3)`` block.

Configuration ``cfg``: ``C_M1, C_K1, C_M2, C_K2`` (gains), ``C_T1, C_T2`` (filter time constants, 0 = no
filter), ``C_G`` (gravity).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..methods.generator._generator_kernel import accel
from .._kernels.stepping import hold_points
from ._controller_kernel import control
from ._plant_kernel import flight_state, rhs

X1, X2, TAU1, TAU2, Y1, PLANT = 0, 3, 6, 9, 12, 15
N_STATE = 18
R_X1, R_X2, R_DX2, R_TAU1, R_TAU2, R_Y1, R_Y2, R_U, R_FLIGHT = 0, 3, 6, 9, 12, 15, 18, 21, 24
N_REC = 27
N_GROUPS = N_REC // 3
C_M1, C_K1, C_M2, C_K2, C_T1, C_T2, C_G = 0, 1, 2, 3, 4, 5, 6
FULL, CANONICAL = 0, 1
#: Scratch rows of ``work`` (6, 3): the matrix B (rows 0-2), then y2, ddr, u.
W_B, W_Y2, W_DDR, W_U = 0, 3, 4, 5


@njit(cache=True, _nrt=False)
def derivs(s, chi, cfg, c1, c2, plant: int, d, rec, work) -> None:
    """Right side ``d`` of the whole loop at state ``s`` with reference ``chi`` held; ``rec`` gets the outputs."""
    m1, k1, m2, k2, T1, T2, g = cfg[C_M1], cfg[C_K1], cfg[C_M2], cfg[C_K2], cfg[C_T1], cfg[C_T2], cfg[C_G]
    for j in range(3):  # generator (input: the pre-filter's state, or the reference itself) and filters
        r = s[TAU1 + j] if T1 > 0.0 else chi[j]
        a = accel(s[X1 + j], s[X2 + j], r, m1, k1, m2, k2)
        d[X1 + j] = s[X2 + j]
        d[X2 + j] = a
        d[TAU1 + j] = (chi[j] - s[TAU1 + j]) / T1 if T1 > 0.0 else 0.0
        d[TAU2 + j] = (a - s[TAU2 + j]) / T2 if T2 > 0.0 else 0.0
        rec[R_DX2 + j] = a
    ddr = work[W_DDR]
    for j in range(3):
        ddr[j] = s[TAU2 + j] if T2 > 0.0 else rec[R_DX2 + j]
    plant_derivs(s[Y1:Y1 + 6], s[X1:X1 + 3], s[X2:X2 + 3], ddr, c1, c2, g, plant, d[Y1:Y1 + 6], rec, work)
    for j in range(3):
        rec[R_X1 + j] = s[X1 + j]
        rec[R_X2 + j] = s[X2 + j]
        rec[R_TAU1 + j] = s[TAU1 + j]
        rec[R_TAU2 + j] = s[TAU2 + j]


@njit(cache=True, inline="always", _nrt=False)
def plant_derivs(sp, r, dr, ddr, c1, c2, g: float, plant: int, d, rec, work) -> None:
    """The law (37) and the plant: right side ``d`` (6) of the plant state ``sp`` = ``(y1, V, theta, Psi)`` of (1) or
    ``(y1, y2)`` of (6), tracking the reference ``(r, dr, ddr)``; ``rec`` gets ``y1, y2, u`` and ``(V, theta, Psi)``."""
    if plant == FULL:
        V, theta, psi = sp[3], sp[4], sp[5]
    else:
        y2_0, y2_1, y2_2 = sp[3], sp[4], sp[5]
        V, theta, psi = flight_state(y2_0, y2_1, y2_2)
    # Evaluated once here, where they dominate b_matrix and rhs below (inlined, same arguments): the compiler
    # then shares one sin/cos pair per angle instead of evaluating them in each.
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp_ = math.cos(psi), math.sin(psi)
    if plant == FULL:
        y2_0 = V * ct * cp
        y2_1 = V * st
        y2_2 = -V * ct * sp_
    y1 = sp[0:3]
    B = work[W_B:W_B + 3]
    y2 = work[W_Y2]
    u = work[W_U]
    y2[0] = y2_0
    y2[1] = y2_1
    y2[2] = y2_2
    control(y1, y2, theta, psi, r, dr, ddr, c1, c2, g, B, u)
    if plant == FULL:
        rhs(V, theta, psi, u[0], u[1], u[2], g, d)
    else:
        for j in range(3):
            d[j] = y2[j]
        for i in range(3):  # dy2/dt = a g + B g u  (6)
            d[3 + i] = g * (B[i, 0] * u[0] + B[i, 1] * u[1] + B[i, 2] * u[2])
        d[4] -= g
    for j in range(3):
        rec[R_Y1 + j] = sp[j]
        rec[R_U + j] = u[j]
    rec[R_Y2] = y2_0
    rec[R_Y2 + 1] = y2_1
    rec[R_Y2 + 2] = y2_2
    rec[R_FLIGHT] = V
    rec[R_FLIGHT + 1] = theta
    rec[R_FLIGHT + 2] = psi


@njit(cache=True, inline="always", _nrt=False)
def in_flight(s, plant: int) -> bool:
    """The flight mode: ``V > 0``, ``|theta| < pi/2`` (some horizontal speed on (6)), every state finite."""
    for i in range(s.shape[0]):
        if not math.isfinite(s[i]):
            return False
    if plant == FULL:
        return s[PLANT] > 0.0 and abs(s[PLANT + 1]) < 0.5 * math.pi
    v2 = s[PLANT] * s[PLANT] + s[PLANT + 1] * s[PLANT + 1] + s[PLANT + 2] * s[PLANT + 2]
    return v2 > 0.0 and s[PLANT] * s[PLANT] + s[PLANT + 2] * s[PLANT + 2] > 0.0


@njit(cache=True, _nrt=False)
def update(s, held, sample, cfg, c1, c2, n_sub: int, h: float, method: int, plant: int, rec, stages, scratch,
           work, ref) -> bool:
    """Integrate the loop over ``n_sub`` steps from ``held`` to ``sample``, then record outputs at ``sample``.

    Returns False on leaving the flight mode. ``method`` is a code of :mod:`.stepping`; ``ref`` (3, 3) is
    scratch for the reference at the start, middle and end of a step (:func:`.stepping.hold_points`).
    Scratch space is the caller's (no allocation per sample): ``stages`` (5, 18), ``scratch`` (27,),
    ``work`` (6, 3). ``stages[0]`` carries the derivative at ``(s, held)`` between calls: the record at the
    end of one call evaluates the loop at the new state with the new sample, exactly the first stage of the
    next call's first step, so it is reused. The first call must have ``n_sub = 0``.
    """
    d = stages[0]
    linear = (method & 2) != 0
    c0, cm, ce = ref[0], ref[1], ref[2]
    for j in range(3):
        c0[j] = held[j]
        cm[j] = held[j]
        ce[j] = held[j]
    rk4 = (method & 1) != 0
    k2 = stages[1]
    k3 = stages[2]
    k4 = stages[3]
    tmp = stages[4]
    for i_step in range(n_sub):
        if linear:
            for j in range(3):
                c0[j], cm[j], ce[j] = hold_points(held[j], sample[j], i_step, n_sub, True)
        if i_step > 0:
            derivs(s, c0, cfg, c1, c2, plant, d, scratch, work)
        if not rk4:
            for i in range(N_STATE):
                s[i] += h * d[i]
        else:
            for i in range(N_STATE):
                tmp[i] = s[i] + 0.5 * h * d[i]
            derivs(tmp, cm, cfg, c1, c2, plant, k2, scratch, work)
            for i in range(N_STATE):
                tmp[i] = s[i] + 0.5 * h * k2[i]
            derivs(tmp, cm, cfg, c1, c2, plant, k3, scratch, work)
            for i in range(N_STATE):
                tmp[i] = s[i] + h * k3[i]
            derivs(tmp, ce, cfg, c1, c2, plant, k4, scratch, work)
            for i in range(N_STATE):
                s[i] += h / 6.0 * (d[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not in_flight(s, plant):
            return False
    derivs(s, sample, cfg, c1, c2, plant, d, rec, work)
    for j in range(3):
        held[j] = sample[j]
    return True


@njit(cache=True, nogil=True)  # nogil: refshaper.closed_loop.simulate_many runs several simulations in threads
def run(s, chi, cfg, c1, c2, n_sub: int, h: float, method: int, plant: int, out) -> int:
    """Batch loop; returns the number of samples recorded (less than ``len(chi)`` if flight was left).

    ``out`` has shape (N_GROUPS, n, 3): ``out[g, k]`` are record columns ``3g .. 3g + 2`` of sample ``k``.
    """
    held = chi[0].copy()
    stages = np.empty((5, N_STATE))
    scratch = np.empty((2, N_REC))  # row 0: records of intermediate stages (discarded), row 1: the sample's
    work = np.empty((6, 3))
    ref = np.empty((3, 3))
    return _loop(s, held, chi, cfg, c1, c2, n_sub, h, method, plant, out, stages, scratch, work, ref)


@njit(cache=True, nogil=True, _nrt=False)
def _loop(s, held, chi, cfg, c1, c2, n_sub: int, h: float, method: int, plant: int, out, stages, scratch, work,
          ref) -> int:
    """The time loop of :func:`run`, on arrays it allocated.

    ``_loop``, ``update`` and ``derivs`` are compiled without numba's reference counting (``_nrt=False``:
    they only read and write arrays their caller owns and allocate nothing). With it, every call paid an
    atomic increment and decrement per array argument, ~40 % of the closed loop's time.
    """
    rec = scratch[1]
    for k in range(chi.shape[0]):
        ok = update(s, held, chi[k], cfg, c1, c2, 0 if k == 0 else n_sub, h, method, plant, rec, stages, scratch[0],
                    work, ref)
        if not ok:
            return k
        for g in range(out.shape[0]):
            for j in range(3):
                out[g, k, j] = rec[3 * g + j]
    return chi.shape[0]


# ------------------------------------------------------------------------------------------------------------
# the plant and the law on a given reference (any method's x, dx, ddx)
# ------------------------------------------------------------------------------------------------------------
#: Plant state of the reference loop: ``y1`` (3) then ``(V, theta, Psi)`` of (1) or ``y2`` of (6).
N_PLANT = 6


@njit(cache=True, _nrt=False)
def _reference_at(ref, k: int, i: int, n_sub: int, frac: float, r, dr, ddr) -> None:
    """The reference between samples ``k - 1`` and ``k``, linear in time, at sub-step ``i + frac`` of ``n_sub``."""
    w = (i + frac) / n_sub
    for j in range(3):
        r[j] = ref[0, k - 1, j] + (ref[0, k, j] - ref[0, k - 1, j]) * w
        dr[j] = ref[1, k - 1, j] + (ref[1, k, j] - ref[1, k - 1, j]) * w
        ddr[j] = ref[2, k - 1, j] + (ref[2, k, j] - ref[2, k - 1, j]) * w


@njit(cache=True, nogil=True)
def run_reference(sp, ref, c1, c2, g: float, n_sub: int, h: float, method: int, plant: int, out) -> int:
    """The plant and the law (37) over a reference ``ref`` (3, n, 3) = ``(x, dx, ddx)`` per sample, linear between
    samples; Euler or RK4 (bit 0 of ``method``) at ``n_sub`` steps of ``h`` per sample. ``out`` (N_GROUPS, n, 3) as
    :func:`run` (``R_X1, R_X2, R_DX2`` the reference, ``R_TAU1, R_TAU2`` zero). Returns the samples recorded (fewer
    when the plant left the flight mode)."""
    n = ref.shape[1]
    d = np.empty(N_PLANT)
    k2 = np.empty(N_PLANT)
    k3 = np.empty(N_PLANT)
    k4 = np.empty(N_PLANT)
    tmp = np.empty(N_PLANT)
    scratch = np.empty(N_REC)
    rec = np.empty(N_REC)
    work = np.empty((6, 3))
    rr = np.empty((3, 3))
    rk4 = (method & 1) != 0
    for k in range(n):
        if k > 0:
            for i in range(n_sub):
                _reference_at(ref, k, i, n_sub, 0.0, rr[0], rr[1], rr[2])
                plant_derivs(sp, rr[0], rr[1], rr[2], c1, c2, g, plant, d, scratch, work)
                if not rk4:
                    for q in range(N_PLANT):
                        sp[q] += h * d[q]
                else:
                    _reference_at(ref, k, i, n_sub, 0.5, rr[0], rr[1], rr[2])
                    for q in range(N_PLANT):
                        tmp[q] = sp[q] + 0.5 * h * d[q]
                    plant_derivs(tmp, rr[0], rr[1], rr[2], c1, c2, g, plant, k2, scratch, work)
                    for q in range(N_PLANT):
                        tmp[q] = sp[q] + 0.5 * h * k2[q]
                    plant_derivs(tmp, rr[0], rr[1], rr[2], c1, c2, g, plant, k3, scratch, work)
                    _reference_at(ref, k, i, n_sub, 1.0, rr[0], rr[1], rr[2])
                    for q in range(N_PLANT):
                        tmp[q] = sp[q] + h * k3[q]
                    plant_derivs(tmp, rr[0], rr[1], rr[2], c1, c2, g, plant, k4, scratch, work)
                    for q in range(N_PLANT):
                        sp[q] += h / 6.0 * (d[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
                ok = True
                for q in range(N_PLANT):
                    if not math.isfinite(sp[q]):
                        ok = False
                if plant == FULL:
                    ok = ok and sp[3] > 0.0 and abs(sp[4]) < 0.5 * math.pi
                else:
                    ok = ok and sp[3] * sp[3] + sp[5] * sp[5] > 0.0
                if not ok:
                    return k
        for j in range(3):
            rr[0, j] = ref[0, k, j]
            rr[1, j] = ref[1, k, j]
            rr[2, j] = ref[2, k, j]
        plant_derivs(sp, rr[0], rr[1], rr[2], c1, c2, g, plant, d, rec, work)
        for j in range(3):
            rec[R_X1 + j] = rr[0, j]
            rec[R_X2 + j] = rr[1, j]
            rec[R_DX2 + j] = rr[2, j]
            rec[R_TAU1 + j] = 0.0
            rec[R_TAU2 + j] = 0.0
        for gidx in range(out.shape[0]):
            for j in range(3):
                out[gidx, k, j] = rec[3 * gidx + j]
    return n
