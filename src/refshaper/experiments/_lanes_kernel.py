"""Kernel of the Monte Carlo lanes: many closed-loop runs advanced together, one run per lane.

The closed loop is :mod:`refshaper.vehicles._closed_loop_kernel`'s for one class of experiments: Euler with one step per sample (so the input hold
does not matter), the canonical plant (6), the law (37), the generator (30)/(45) fed by the pre-filter (44) or by
the noisy reference itself, no post-filter, Gaussian noise drawn in the kernel from :mod:`refshaper._kernels.philox` by
``(seed, step, axis)``. The operations are :func:`refshaper.vehicles._closed_loop_kernel.derivs`'s and :func:`refshaper.vehicles._closed_loop_kernel.update`'s, in the same order.

**Layout.** A block is ``L = 32`` runs. Everything a block needs sits in one flat float64 buffer of
``BUF_ROWS * L`` values, row ``r`` of lane ``l`` at ``S[r * L + l]`` (the lane contiguous): 15 rows of state, 4 rows
of the last defined flight-path angles of ``x2``, 18 rows of rate history, 21 rows of accumulators, then the
normals of the current chunk of ``KC`` steps. The innermost loops run over the lanes: straight-line code LLVM
vectorises (4 lanes per instruction with 256-bit vectors, 8 with 512).

**Per step k.** Once per ``KC`` steps one lane loop draws the chunk's ``3 KC / 2`` Box-Muller pairs (normal
``3 k + j`` is half ``(3 k + j) & 1`` of pair ``(3 k + j) >> 1``, :mod:`refshaper._kernels.philox`). Then one lane loop records
sample ``k`` (generator, law, implied overload, every accumulator) and takes the Euler step to ``k + 1``.

**Accumulated in the same pass** (rows ``ACC ..``, names ``ACC_NAMES``): the Table 2 sums (shifted by the window's
first value) and maxima of ``|e11|``, ``zeta11``, ``|u1|`` on index windows computed by the caller from the same
sample times; the l-inf peaks of ``x2``, ``dx2``, ``w``, ``u`` and of the rates of ``dx2``, ``w``, ``u`` as
``numpy.gradient`` takes them on ``t = dt k`` (the coefficients of :func:`refshaper._kernels.peaks.linf_peak`); the flight-mode flag
(``y21^2 + y23^2 > 0`` at every sample, which NaN fails too, and a finite end state: under ``s += h d`` a non-finite
state never becomes finite again).

**Two variants of one source.** The module-level functions are the *fast* variant the sweep runs: tanh through
:func:`refshaper._kernels.vector_math.tanh_vexp`, the cosines and sines of theta and Psi formed algebraically from the velocity
(``cos theta = h / V``, ``sin theta = v2 / V``, ``cos Psi = v1 / h``, ``sin Psi = -v3 / h``, ``h`` the horizontal
speed: no trig at all), numba fastmath without ``nnan``/``ninf``. :func:`exact_variant` compiles the same source
with libm ``tanh``, ``asin``/``atan2``/``cos``/``sin`` and strict IEEE arithmetic (not cached): its time series are
bitwise those of :func:`refshaper.vehicles._closed_loop_kernel.run` on the same noise, which makes it the test oracle. ``docs/lanes.md`` gives the
measured differences.

Why it is written the way it is (each measured; without any of them the lane loop stays scalar, ~3x slower):
``error_model="numpy"`` (no zero-division branch at each ``/``); no ``q == 0/1/2`` select chains; the arguments
``noalias`` (:class:`NoAliasCompiler`) and a flat buffer with the compile-time row stride ``L`` (a 2-D view has
run-time strides and LLVM cannot prove the rows disjoint); ``_nrt=False`` (no reference counting in the loop); the
small helpers not ``cache=True`` (LLVM inlines only what it compiles in the same process) and the big ones inlined
at numba IR level, once each.
"""

from __future__ import annotations

import functools
import math
import types as _pytypes
from typing import Any

import numpy as np
from numba import njit
from numba.core.compiler import CompilerBase, DefaultPassBuilder

from .._kernels import philox as _philox
from .._kernels import vector_math as _vm
from .._kernels.vector_math import FASTMATH, tanh_libm, tanh_vexp


def _copy(fn, g: dict, name: str, **opts):
    """A new dispatcher of ``fn``'s Python source with globals ``g`` under the name ``name`` (numba's symbol names
    derive from the qualified name, so the copy shares no compiled code with the original)."""
    py = fn.py_func
    f = _pytypes.FunctionType(py.__code__, g, name, py.__defaults__, py.__closure__)
    f.__qualname__ = name
    return njit(error_model="numpy", **opts)(f)


def _private_noise():
    """This module's own copy of the Philox normal pair and of the log and sincos it calls.

    Compiling a fastmath kernel in a process changes, in their last bits, functions compiled after it that share
    compiled helpers with it (measured: the Philox normals of ``philox.fill_normals`` and through them every
    per-run result, and numba's disk cache kept the changed code). So the fast kernel shares none: it calls
    copies that nothing else calls."""
    vm = {"vlog": _copy(_vm.vlog, vars(_vm), "vlog_lanes"),
          "vsincos2pi": _copy(_vm.vsincos2pi, vars(_vm), "vsincos2pi_lanes")}
    g = dict(vars(_philox))
    g.update(vm)
    for name in ("_round", "philox4x32_10", "u01", "normal_pair"):
        g[name] = _copy(getattr(_philox, name), g, name + "_lanes", inline="always")
    return g["normal_pair"]


normal_pair = _private_noise()

#: Lanes per block (runs advanced together) and steps of noise drawn at a time.
L = 32
KC = 32
# rows of a block's buffer
X1, X2, TAU, Y1, Y2 = 0, 3, 6, 9, 12  # state, 3 rows each
N_STATE = 15
XANG = 15  # cos theta, sin theta, cos Psi, sin Psi of x2 at its last defined sample (implied_overload's rule)
QM1, QM2 = 19, 28  # dx2, w, u (3 rows each) at the previous record and the one before (rates)
ACC = 37
ACC_NAMES = ("e_sum", "e_sum2", "e_shift", "e_max",
             "z_sum", "z_sum2", "z_shift", "z_max", "z_max_abs",
             "u_sum", "u_sum2", "u_shift", "u_max",
             "x2_max", "dx2_max", "w_max", "u_abs_max", "jerk_max", "w_rate_max", "u_rate_max", "ok")
N_ACC = len(ACC_NAMES)
(E_SUM, E_SUM2, E_SHIFT, E_MAX, Z_SUM, Z_SUM2, Z_SHIFT, Z_MAX, Z_MAX_ABS, U_SUM, U_SUM2, U_SHIFT, U_MAX,
 X2_MAX, DX2_MAX, W_MAX, UABS_MAX, J_MAX, WR_MAX, UR_MAX, OK) = range(ACC, ACC + N_ACC)
N_ROWS = ACC + N_ACC
ZB = N_ROWS  # rows ZB .. ZB + 3 KC - 1: the normals of the current chunk
BUF_ROWS = N_ROWS + 3 * KC
#: Parameter vector ``par``: gains as the generator uses them, pre-filter, gravity, step, law, sample period.
P_M1, P_CH1, P_M2, P_CH2, P_CACC, P_T1, P_G, P_H, P_PRE, P_C1, P_C2, P_DT = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 15
N_PAR = 16
#: Index windows ``ilim``: [start, stop) of e11's mean/std and max windows, then zeta11's (u1 shares zeta11's).
N_ILIM = 8

_FLAGS = dict(error_model="numpy", fastmath=FASTMATH)
#: the fast variant's switches (the exact variant's globals replace them)
ALGEBRAIC = True
tanh_f = tanh_vexp

_small = njit(**_FLAGS)  # left to LLVM's inliner; not cached (see vector_math)
_inline = njit(inline="always", cache=True, **_FLAGS)  # too big for LLVM's inliner: inlined by numba, once


@_small
def angles_of(v0, v1, v2):
    """(cos theta, sin theta, cos Psi, sin Psi, horizontal speed^2) of a velocity, by (7)."""
    hh2 = v0 * v0 + v2 * v2
    V = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if ALGEBRAIC:
        hh = math.sqrt(hh2)
        return hh / V, v1 / V, v0 / hh, -v2 / hh, hh2
    theta = math.asin(max(-1.0, min(1.0, v1 / V))) if V > 0.0 else 0.0
    psi = math.atan2(-v2, v0)
    return math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi), hh2


@_small
def rate(q0, q1, q2, ca, cb, cc, den):
    """|numpy.gradient| at the middle sample from v[k+1] = q0, v[k] = q1, v[k-1] = q2 (linf_peak's order)."""
    return abs((ca * q0 + cb * q1 - cc * q2) / den)


@_inline
def draw_pair(S, l, p, pp, keys0, keys1, lane):
    """Box-Muller pair ``p`` of lane ``l`` into rows ``ZB + 2 pp``, ``ZB + 2 pp + 1``."""
    a, c = normal_pair(keys0[lane], keys1[lane], np.uint64(p))
    S[(ZB + 2 * pp) * L + l] = a
    S[(ZB + 2 * pp + 1) * L + l] = c


@_inline
def accumulate(S, l, e, zt, ua, win, rc, x2_0, x2_1, x2_2, a0, a1, a2, u0, u1, u2, w0, w1, w2, hh2):
    """Table 2 sums and maxima and check_run's worst values at one record of lane ``l``."""
    fe, fem, fz, fzm, e_first, z_first = win
    S[E_SHIFT * L + l] = e if e_first else S[E_SHIFT * L + l]
    de = e - S[E_SHIFT * L + l]
    S[E_SUM * L + l] += fe * de
    S[E_SUM2 * L + l] += fe * (de * de)
    S[E_MAX * L + l] = max(S[E_MAX * L + l], fem * e)
    S[Z_SHIFT * L + l] = zt if z_first else S[Z_SHIFT * L + l]
    S[U_SHIFT * L + l] = ua if z_first else S[U_SHIFT * L + l]
    dz = zt - S[Z_SHIFT * L + l]
    du = ua - S[U_SHIFT * L + l]
    S[Z_SUM * L + l] += fz * dz
    S[Z_SUM2 * L + l] += fz * (dz * dz)
    S[U_SUM * L + l] += fz * du
    S[U_SUM2 * L + l] += fz * (du * du)
    S[Z_MAX * L + l] = max(S[Z_MAX * L + l], zt if fzm > 0.0 else -np.inf)
    S[Z_MAX_ABS * L + l] = max(S[Z_MAX_ABS * L + l], fzm * abs(zt))
    S[U_MAX * L + l] = max(S[U_MAX * L + l], fzm * ua)
    S[X2_MAX * L + l] = max(S[X2_MAX * L + l], max(abs(x2_0), max(abs(x2_1), abs(x2_2))))
    S[DX2_MAX * L + l] = max(S[DX2_MAX * L + l], max(abs(a0), max(abs(a1), abs(a2))))
    S[W_MAX * L + l] = max(S[W_MAX * L + l], max(abs(w0), max(abs(w1), abs(w2))))
    S[UABS_MAX * L + l] = max(S[UABS_MAX * L + l], max(abs(u0), max(abs(u1), abs(u2))))
    ca, cb, cc, den, has_rate = rc
    if has_rate:  # the gradient at the previous record (one-sided at record 0: ca = 1, cb = -1, cc = 0)
        jr = max(rate(a0, S[QM1 * L + l], S[QM2 * L + l], ca, cb, cc, den),
                 max(rate(a1, S[(QM1 + 1) * L + l], S[(QM2 + 1) * L + l], ca, cb, cc, den),
                     rate(a2, S[(QM1 + 2) * L + l], S[(QM2 + 2) * L + l], ca, cb, cc, den)))
        wr = max(rate(w0, S[(QM1 + 3) * L + l], S[(QM2 + 3) * L + l], ca, cb, cc, den),
                 max(rate(w1, S[(QM1 + 4) * L + l], S[(QM2 + 4) * L + l], ca, cb, cc, den),
                     rate(w2, S[(QM1 + 5) * L + l], S[(QM2 + 5) * L + l], ca, cb, cc, den)))
        ur = max(rate(u0, S[(QM1 + 6) * L + l], S[(QM2 + 6) * L + l], ca, cb, cc, den),
                 max(rate(u1, S[(QM1 + 7) * L + l], S[(QM2 + 7) * L + l], ca, cb, cc, den),
                     rate(u2, S[(QM1 + 8) * L + l], S[(QM2 + 8) * L + l], ca, cb, cc, den)))
        S[J_MAX * L + l] = max(S[J_MAX * L + l], jr)
        S[WR_MAX * L + l] = max(S[WR_MAX * L + l], wr)
        S[UR_MAX * L + l] = max(S[UR_MAX * L + l], ur)
    for i in range(9):
        S[(QM2 + i) * L + l] = S[(QM1 + i) * L + l]
    S[QM1 * L + l], S[(QM1 + 1) * L + l], S[(QM1 + 2) * L + l] = a0, a1, a2
    S[(QM1 + 3) * L + l], S[(QM1 + 4) * L + l], S[(QM1 + 5) * L + l] = w0, w1, w2
    S[(QM1 + 6) * L + l], S[(QM1 + 7) * L + l], S[(QM1 + 8) * L + l] = u0, u1, u2
    S[OK * L + l] = S[OK * L + l] if hh2 > 0.0 else 0.0  # the flight mode of (6)


@_inline
def record_and_step(S, l, par, cin, sd, step, rc, win, zr):
    """Record the current sample of lane ``l`` (outputs, accumulators) and, if ``step``, the Euler step to the
    next; the normals of this step are rows ``zr .. zr + 2``, ``cin`` the useful reference at this sample."""
    m1, ch1, m2, ch2, cacc = par[P_M1], par[P_CH1], par[P_M2], par[P_CH2], par[P_CACC]
    T1, g, h, pre = par[P_T1], par[P_G], par[P_H], par[P_PRE] > 0.0
    # the reference the loop receives: chi + noise (held_gaussian_noise: draw * std)
    r_0 = cin[0] + S[zr * L + l] * sd
    r_1 = cin[1] + S[(zr + 1) * L + l] * sd
    r_2 = cin[2] + S[(zr + 2) * L + l] * sd
    x1_0, x1_1, x1_2 = S[X1 * L + l], S[(X1 + 1) * L + l], S[(X1 + 2) * L + l]
    x2_0, x2_1, x2_2 = S[X2 * L + l], S[(X2 + 1) * L + l], S[(X2 + 2) * L + l]
    t_0, t_1, t_2 = S[TAU * L + l], S[(TAU + 1) * L + l], S[(TAU + 2) * L + l]
    # generator (30)/(45) on the pre-filter's state, or on the received reference (sigmoid_generator.accel)
    s1 = tanh_f(ch1 * (x1_0 - (t_0 if pre else r_0)))
    a0 = -m2 * tanh_f(ch2 * (x2_0 + m1 * s1)) - cacc * (1.0 - s1 * s1) * x2_0
    s1 = tanh_f(ch1 * (x1_1 - (t_1 if pre else r_1)))
    a1 = -m2 * tanh_f(ch2 * (x2_1 + m1 * s1)) - cacc * (1.0 - s1 * s1) * x2_1
    s1 = tanh_f(ch1 * (x1_2 - (t_2 if pre else r_2)))
    a2 = -m2 * tanh_f(ch2 * (x2_2 + m1 * s1)) - cacc * (1.0 - s1 * s1) * x2_2
    # law (37) on the plant (6) (_controller_kernel.control, _plant_kernel.b_matrix)
    y1_0, y1_1, y1_2 = S[Y1 * L + l], S[(Y1 + 1) * L + l], S[(Y1 + 2) * L + l]
    y2_0, y2_1, y2_2 = S[Y2 * L + l], S[(Y2 + 1) * L + l], S[(Y2 + 2) * L + l]
    ct, st, cp, sp, hh2 = angles_of(y2_0, y2_1, y2_2)
    B00, B01, B02 = ct * cp, -st * cp, sp
    B10, B11, B12 = st, ct, 0.0
    B20, B21, B22 = -ct * sp, st * sp, cp
    v0 = par[P_C1] * (y1_0 - x1_0) + par[P_C2] * (y2_0 - x2_0) - a0
    v1 = par[P_C1 + 1] * (y1_1 - x1_1) + par[P_C2 + 1] * (y2_1 - x2_1) - g - a1
    v2 = par[P_C1 + 2] * (y1_2 - x1_2) + par[P_C2 + 2] * (y2_2 - x2_2) - a2
    u0 = -(B00 * v0 + B10 * v1 + B20 * v2) / g
    u1 = -(B01 * v0 + B11 * v1 + B21 * v2) / g
    u2 = -(B02 * v0 + B12 * v1 + B22 * v2) / g
    # implied overload w = B^T(x2) (dx2 - a g) / g (constraints.implied_overload): the angles of the last sample
    # where x2 has a horizontal part
    nct, nst, ncp, nsp, _ = angles_of(x2_0, x2_1, x2_2)
    defined = (x2_0 != 0.0) | (x2_2 != 0.0)
    xct = nct if defined else S[XANG * L + l]
    xst = nst if defined else S[(XANG + 1) * L + l]
    xcp = ncp if defined else S[(XANG + 2) * L + l]
    xsp = nsp if defined else S[(XANG + 3) * L + l]
    S[XANG * L + l], S[(XANG + 1) * L + l], S[(XANG + 2) * L + l], S[(XANG + 3) * L + l] = xct, xst, xcp, xsp
    q0, q1, q2 = a0 / g, (a1 + g) / g, a2 / g
    w0 = xct * xcp * q0 + xst * q1 - xct * xsp * q2
    w1 = -xst * xcp * q0 + xct * q1 + xst * xsp * q2
    w2 = xsp * q0 + xcp * q2
    accumulate(S, l, abs(x1_0 - cin[0]), y1_0 - x1_0, abs(u0), win, rc, x2_0, x2_1, x2_2, a0, a1, a2, u0, u1, u2,
               w0, w1, w2, hh2)
    if not step:
        return
    # Euler step (loop.update): s += h d, d evaluated above at (s, the received sample)
    S[X1 * L + l], S[(X1 + 1) * L + l], S[(X1 + 2) * L + l] = x1_0 + h * x2_0, x1_1 + h * x2_1, x1_2 + h * x2_2
    S[X2 * L + l], S[(X2 + 1) * L + l], S[(X2 + 2) * L + l] = x2_0 + h * a0, x2_1 + h * a1, x2_2 + h * a2
    S[TAU * L + l] = t_0 + h * ((r_0 - t_0) / T1)
    S[(TAU + 1) * L + l] = t_1 + h * ((r_1 - t_1) / T1)
    S[(TAU + 2) * L + l] = t_2 + h * ((r_2 - t_2) / T1)
    S[Y1 * L + l], S[(Y1 + 1) * L + l], S[(Y1 + 2) * L + l] = y1_0 + h * y2_0, y1_1 + h * y2_1, y1_2 + h * y2_2
    S[Y2 * L + l] = y2_0 + h * (g * (B00 * u0 + B01 * u1 + B02 * u2))
    S[(Y2 + 1) * L + l] = y2_1 + h * (g * (B10 * u0 + B11 * u1 + B12 * u2) - g)
    S[(Y2 + 2) * L + l] = y2_2 + h * (g * (B20 * u0 + B21 * u1 + B22 * u2))


class NoAliasCompiler(CompilerBase):
    """numba's nopython pipeline with its ``noalias`` flag on: the array arguments get LLVM's ``noalias``. Valid
    for :func:`block`: the driver passes distinct arrays, and only ``buf`` and ``out`` are written."""

    def define_pipelines(self):
        self.state.flags.noalias = True
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]


@njit(nogil=True, cache=True, pipeline_class=NoAliasCompiler, _nrt=False, **_FLAGS)
def block(b, buf, chi, sdk, par, ilim, x0, keys0, keys1, out):
    """Advance block ``b`` (lanes ``b L .. b L + L - 1`` of ``keys0/1`` and ``out``) through the whole run.

    ``buf`` (BUF_ROWS L,) scratch; ``chi`` (n, 3) the useful reference; ``sdk`` (n,) the noise's standard deviation
    at each sample; ``par`` (N_PAR,); ``ilim`` (N_ILIM,) int64 windows; ``x0`` (15,) the initial state (rows
    ``X1 .. Y2``); ``keys0/1`` the lanes' Philox keys (uint64); ``out`` (N_ACC, n_lanes) gets the accumulators.
    """
    S = buf
    n = chi.shape[0]
    dt = par[P_DT]
    ke0, ke1, kem0, kem1, kz0, kz1, kzm0, kzm1 = (ilim[0], ilim[1], ilim[2], ilim[3], ilim[4], ilim[5], ilim[6],
                                                  ilim[7])
    for l in range(L):
        for i in range(N_ROWS):
            S[i * L + l] = 0.0
        for i in range(N_STATE):
            S[i * L + l] = x0[i]
        S[XANG * L + l] = 1.0  # theta = Psi = 0 before the first defined sample
        S[(XANG + 2) * L + l] = 1.0
        S[Z_MAX * L + l] = -np.inf
        S[OK * L + l] = 1.0
    lane0 = b * L
    for k in range(n):
        if k % KC == 0:  # the normals of steps k .. k + KC - 1: pairs 3k/2 .. 3k/2 + 3KC/2 - 1
            for pp in range(3 * KC // 2):
                for l in range(L):
                    draw_pair(S, l, 3 * k // 2 + pp, pp, keys0, keys1, lane0 + l)
        cin = (chi[k, 0], chi[k, 1], chi[k, 2])
        win = (1.0 if ke0 <= k < ke1 else 0.0, 1.0 if kem0 <= k < kem1 else 0.0,
               1.0 if kz0 <= k < kz1 else 0.0, 1.0 if kzm0 <= k < kzm1 else 0.0, k == ke0, k == kz0)
        # numpy.gradient's coefficients at record k - 1, on the sample times t = dt * arange(n)
        tk, tk1, tk2 = dt * k, dt * (k - 1), dt * (k - 2)
        if k == 1:
            rc = (1.0, -1.0, 0.0, tk - tk1, True)
        elif k >= 2:
            hs, hd = tk1 - tk2, tk - tk1
            rc = (hs * hs, hd * hd - hs * hs, hd * hd, hs * hd * (hd + hs), True)
        else:
            rc = (0.0, 0.0, 0.0, 1.0, False)
        sd = sdk[k]
        zr = ZB + 3 * (k % KC)
        for l in range(L):
            record_and_step(S, l, par, cin, sd, k < n - 1, rc, win, zr)
    # the rates at the last sample: one-sided
    den = dt * (n - 1) - dt * (n - 2)
    for l in range(L):
        jr = 0.0
        wr = 0.0
        ur = 0.0
        for j in range(3):
            jr = max(jr, rate(S[(QM1 + j) * L + l], S[(QM2 + j) * L + l], 0.0, 1.0, -1.0, 0.0, den))
            wr = max(wr, rate(S[(QM1 + 3 + j) * L + l], S[(QM2 + 3 + j) * L + l], 0.0, 1.0, -1.0, 0.0, den))
            ur = max(ur, rate(S[(QM1 + 6 + j) * L + l], S[(QM2 + 6 + j) * L + l], 0.0, 1.0, -1.0, 0.0, den))
        S[J_MAX * L + l] = max(S[J_MAX * L + l], jr)
        S[WR_MAX * L + l] = max(S[WR_MAX * L + l], wr)
        S[UR_MAX * L + l] = max(S[UR_MAX * L + l], ur)
        fin = True
        for i in range(N_STATE):
            fin = fin and math.isfinite(S[i * L + l])
        S[OK * L + l] = S[OK * L + l] if fin else 0.0
        for i in range(N_ACC):
            out[i, lane0 + l] = S[(ACC + i) * L + l]


@njit(nogil=True, cache=True, **_FLAGS)
def run_blocks(b0, b1, chi, sdk, par, ilim, x0, keys0, keys1, out):
    """Blocks ``b0 .. b1 - 1`` (one thread's share; the GIL released)."""
    buf = np.empty(BUF_ROWS * L)
    for b in range(b0, b1):
        block(b, buf, chi, sdk, par, ilim, x0, keys0, keys1, out)


# the functions of one variant, in dependency order, with their decorators' options
_CHAIN: tuple[tuple[str, dict[str, Any]], ...] = (
    ("angles_of", dict()), ("rate", dict()), ("draw_pair", dict(inline="always")),
    ("accumulate", dict(inline="always")), ("record_and_step", dict(inline="always")),
    ("block", dict(nogil=True, pipeline_class=NoAliasCompiler, _nrt=False)), ("run_blocks", dict(nogil=True)))


@functools.cache
def exact_variant():
    """The same source compiled with libm ``tanh``, the trig angles and strict IEEE arithmetic: its
    ``run_blocks``. Not cached on disk (a copy of the functions with other globals); compiled on first call."""
    g = dict(globals())
    g.update(ALGEBRAIC=False, tanh_f=tanh_libm, normal_pair=_philox.normal_pair)
    for name, opts in _CHAIN:
        g[name] = _copy(globals()[name], g, name + "_exact", **opts)
    return g["run_blocks"]
