"""Kernels of a point-mass multicopter: a thrust vector with tilt and thrust limits, linear drag, and a tracking
controller (position and velocity loops with the reference's velocity and acceleration fed forward).

Axes ``(L, H, Z)`` = (North, Up, East); ``H`` is up. Per unit mass:

    dp/dt = v,     dv/dt = f - g e_H - drag v,     df/dt = (f_cmd - f) / tau    (f = f_cmd when tau = 0)

``f`` is the specific thrust (m/s^2, along the body's thrust axis). The controller asks for the acceleration

    a_cmd = ddr + kv (dr + kp (r - p) - v)          (per axis: the velocity set point dr + kp (r - p))

and the thrust ``f_des = a_cmd + g e_H + drag v``, which the limits then shape the way PX4's position controller
does (vertical thrust first): the vertical component is clipped to ``[f_min, f_max]``, the horizontal one is
shortened to at most ``f_H tan(tilt_max)`` and to what ``f_max`` leaves, ``sqrt(f_max^2 - f_H^2)``.

State (``N_STATE`` = 9): ``P`` (3), ``V`` (3), ``F`` (3). Parameters ``p`` (``N_PARAMS``): ``G, TILT, FMIN, FMAX,
DRAG, TAU``, then ``KP`` (3) and ``KV`` (3). Record of a sample (``N_GROUPS`` groups of 3, the batch output is
``(N_GROUPS, n, 3)``): ``R_P, R_V, R_F`` (applied thrust), ``R_FDES`` (thrust asked before the limits),
``R_EFFORT`` = (tilt of ``f`` in rad, ``|f|`` in m/s^2, 1.0 where a limit cut the command).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

P, V, F = 0, 3, 6
N_STATE = 9
G, TILT, FMIN, FMAX, DRAG, TAU, KP, KV = 0, 1, 2, 3, 4, 5, 6, 9
N_PARAMS = 12
R_P, R_V, R_F, R_FDES, R_EFFORT = 0, 1, 2, 3, 4
N_GROUPS = 5
UP = 1


@njit(cache=True, inline="always", _nrt=False)
def thrust_command(s, r, dr, ddr, p, fdes, fcmd) -> bool:
    """The controller's thrust ``fdes`` (3) and the limited one ``fcmd`` (3); True when a limit cut it."""
    g = p[G]
    for j in range(3):
        a = ddr[j] + p[KV + j] * (dr[j] + p[KP + j] * (r[j] - s[P + j]) - s[V + j])
        fdes[j] = a + p[DRAG] * s[V + j]
    fdes[UP] += g
    fz = min(max(fdes[UP], p[FMIN]), p[FMAX])
    h2 = fdes[0] * fdes[0] + fdes[2] * fdes[2]
    hmax = min(fz * math.tan(p[TILT]), math.sqrt(max(p[FMAX] * p[FMAX] - fz * fz, 0.0)))
    scale = 1.0
    if h2 > hmax * hmax:
        scale = hmax / math.sqrt(h2)
    fcmd[0] = fdes[0] * scale
    fcmd[UP] = fz
    fcmd[2] = fdes[2] * scale
    return scale < 1.0 or fz != fdes[UP]


@njit(cache=True, inline="always", _nrt=False)
def derivs(s, r, dr, ddr, p, d, fdes, fcmd) -> bool:
    """Right side ``d`` (9) of the model under the controller at state ``s`` and reference ``(r, dr, ddr)``."""
    cut = thrust_command(s, r, dr, ddr, p, fdes, fcmd)
    for j in range(3):
        d[P + j] = s[V + j]
        f = fcmd[j] if p[TAU] <= 0.0 else s[F + j]
        d[V + j] = f - p[DRAG] * s[V + j]
        d[F + j] = 0.0 if p[TAU] <= 0.0 else (fcmd[j] - s[F + j]) / p[TAU]
    d[V + UP] -= p[G]
    return cut


@njit(cache=True, inline="always", _nrt=False)
def _reference_at(ref, k: int, w: float, r, dr, ddr) -> None:
    """The reference between samples ``k - 1`` and ``k``, linear in time, at the fraction ``w`` of the interval."""
    for j in range(3):
        r[j] = ref[0, k - 1, j] + (ref[0, k, j] - ref[0, k - 1, j]) * w
        dr[j] = ref[1, k - 1, j] + (ref[1, k, j] - ref[1, k - 1, j]) * w
        ddr[j] = ref[2, k - 1, j] + (ref[2, k, j] - ref[2, k - 1, j]) * w


@njit(cache=True, nogil=True)
def run(s, ref, p, n_sub: int, h: float, rk4: bool, out) -> int:
    """Fly the reference ``ref`` (3, n, 3) = ``(x, dx, ddx)`` per sample (linear between samples) from state ``s``,
    ``n_sub`` Euler or RK4 steps of ``h`` per sample; ``out`` (N_GROUPS, n, 3) gets the record of every sample.
    Returns the samples recorded (fewer when the state stopped being finite)."""
    n = ref.shape[1]
    d = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    k3 = np.empty(N_STATE)
    k4 = np.empty(N_STATE)
    tmp = np.empty(N_STATE)
    rr = np.empty((3, 3))
    fdes = np.empty(3)
    fcmd = np.empty(3)
    for k in range(n):
        if k > 0:
            for i in range(n_sub):
                _reference_at(ref, k, i / n_sub, rr[0], rr[1], rr[2])
                derivs(s, rr[0], rr[1], rr[2], p, d, fdes, fcmd)
                if not rk4:
                    for q in range(N_STATE):
                        s[q] += h * d[q]
                else:
                    _reference_at(ref, k, (i + 0.5) / n_sub, rr[0], rr[1], rr[2])
                    for q in range(N_STATE):
                        tmp[q] = s[q] + 0.5 * h * d[q]
                    derivs(tmp, rr[0], rr[1], rr[2], p, k2, fdes, fcmd)
                    for q in range(N_STATE):
                        tmp[q] = s[q] + 0.5 * h * k2[q]
                    derivs(tmp, rr[0], rr[1], rr[2], p, k3, fdes, fcmd)
                    _reference_at(ref, k, (i + 1.0) / n_sub, rr[0], rr[1], rr[2])
                    for q in range(N_STATE):
                        tmp[q] = s[q] + h * k3[q]
                    derivs(tmp, rr[0], rr[1], rr[2], p, k4, fdes, fcmd)
                    for q in range(N_STATE):
                        s[q] += h / 6.0 * (d[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
                for q in range(N_STATE):
                    if not math.isfinite(s[q]):
                        return k
        for j in range(3):
            rr[0, j] = ref[0, k, j]
            rr[1, j] = ref[1, k, j]
            rr[2, j] = ref[2, k, j]
        cut = thrust_command(s, rr[0], rr[1], rr[2], p, fdes, fcmd)
        f0, f1, f2 = s[F], s[F + 1], s[F + 2]
        if p[TAU] <= 0.0:
            f0, f1, f2 = fcmd[0], fcmd[1], fcmd[2]
        mag = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        for j in range(3):
            out[R_P, k, j] = s[P + j]
            out[R_V, k, j] = s[V + j]
            out[R_FDES, k, j] = fdes[j]
        out[R_F, k, 0] = f0
        out[R_F, k, 1] = f1
        out[R_F, k, 2] = f2
        out[R_EFFORT, k, 0] = math.acos(min(max(f1 / mag, -1.0), 1.0)) if mag > 0.0 else 0.0
        out[R_EFFORT, k, 1] = mag
        out[R_EFFORT, k, 2] = 1.0 if cut else 0.0
    return n
