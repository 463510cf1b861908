"""Closed-loop simulation: filters (44)/(46), generator (30)/(40)/(45), control law (37)/(47), UAV (1) or (6).

Everything is integrated together with one fixed-step explicit scheme (the paper: Euler, 1e-4 s, in
Simulink), the reference samples being held between sample times. The plant is either the full
nonlinear model (1) in ``(L, H, Z, V, theta, Psi)`` (``plant="full"``, the default) or its canonical form
(6) in ``(y1, y2)`` (``plant="canonical"``); with the control law (37) both give the same outputs up to
the integration error (the tests show it).

State vector (18): ``x1, x2`` (generator), ``tau1`` (pre-filter), ``tau2`` (post-filter), then the plant:
``(L, H, Z, V, theta, Psi)`` or ``(y1, y2)``. Leaving the flight mode (``V <= 0``, ``|theta| >= pi/2``, or
a non-finite state) stops the run and is reported (:class:`refshaper.errors.FlightModeError`), never
propagated as NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ._validation import positive_finite, signal_2d, vector
from .constants import GRAVITY
from .controller import PAPER_C1, PAPER_C2, _control
from .errors import FlightModeError, InputError
from .filters import FilterConstant
from .gains import Gains
from .generator import DEFAULT_X2_0, _accel, kernel_code, linearised_eigenvalues
from .integrators import check_stable, default_step, substeps
from .plant import _flight_state, _rhs, canonical_velocity, flight_state

__all__ = ["simulate", "ClosedLoopResult", "PLANTS"]

PLANTS = {"full": 0, "canonical": 1}
_N = 18
# column layout of the recorded outputs
_COLS = {"x1": 0, "x2": 3, "dx2": 6, "tau1": 9, "tau2": 12, "y1": 15, "y2": 18, "u": 21, "flight": 24}
_NCOL = 27


@njit(cache=True, _nrt=False)  # no reference counting: see _loop
def _derivs(s, chi, cfg, c1, c2, plant: int, d, rec, work) -> None:
    """Right side of the whole loop at state ``s`` with reference ``chi`` held; ``rec`` gets the outputs (27).

    ``work`` is scratch space of shape (6, 3): rows 0-2 the matrix B, then y2, ddr, u.
    """
    m1, k1, m2, k2, T1, T2, g = cfg[0], cfg[1], cfg[2], cfg[3], cfg[4], cfg[5], cfg[6]
    # generator (input: pre-filter state, or the reference itself)
    for j in range(3):
        r = s[6 + j] if T1 > 0.0 else chi[j]
        a = _accel(s[j], s[3 + j], r, m1, k1, m2, k2)
        d[j] = s[3 + j]
        d[3 + j] = a
        d[6 + j] = (chi[j] - s[6 + j]) / T1 if T1 > 0.0 else 0.0
        d[9 + j] = (a - s[9 + j]) / T2 if T2 > 0.0 else 0.0
        rec[6 + j] = a
    # plant outputs and attitude
    if plant == 0:
        V, theta, psi = s[15], s[16], s[17]
    else:
        y2_0, y2_1, y2_2 = s[15], s[16], s[17]
        V, theta, psi = _flight_state(y2_0, y2_1, y2_2)
    # Evaluated once here, where they dominate _b and _rhs below (inlined, same arguments): the compiler
    # then shares one sin/cos pair per angle instead of evaluating them in each.
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    if plant == 0:
        y2_0 = V * ct * cp
        y2_1 = V * st
        y2_2 = -V * ct * sp
    y1 = s[12:15]
    B = work[0:3]
    y2 = work[3]
    ddr = work[4]
    u = work[5]
    y2[0] = y2_0
    y2[1] = y2_1
    y2[2] = y2_2
    for j in range(3):
        ddr[j] = s[9 + j] if T2 > 0.0 else rec[6 + j]
    _control(y1, y2, theta, psi, s[0:3], s[3:6], ddr, c1, c2, g, B, u)
    if plant == 0:
        _rhs(V, theta, psi, u[0], u[1], u[2], g, d[12:18])
    else:
        for j in range(3):
            d[12 + j] = y2[j]
        # dy2/dt = a g + B g u  (6)
        for i in range(3):
            d[15 + i] = g * (B[i, 0] * u[0] + B[i, 1] * u[1] + B[i, 2] * u[2])
        d[16] -= g
    for j in range(3):
        rec[j] = s[j]
        rec[3 + j] = s[3 + j]
        rec[9 + j] = s[6 + j]
        rec[12 + j] = s[9 + j]
        rec[15 + j] = s[12 + j]
        rec[21 + j] = u[j]
    rec[18] = y2_0
    rec[19] = y2_1
    rec[20] = y2_2
    rec[24] = V
    rec[25] = theta
    rec[26] = psi


@njit(cache=True, inline="always", _nrt=False)
def _in_flight(s, plant: int) -> bool:
    for i in range(s.shape[0]):
        if not math.isfinite(s[i]):
            return False
    if plant == 0:
        return s[15] > 0.0 and abs(s[16]) < 0.5 * math.pi
    v2 = s[15] * s[15] + s[16] * s[16] + s[17] * s[17]
    return v2 > 0.0 and s[15] * s[15] + s[17] * s[17] > 0.0


@njit(cache=True, _nrt=False)
def _update(s, held, sample, cfg, c1, c2, n_sub: int, h: float, method: int, plant: int, rec, stages, scratch,
            work, ref) -> bool:
    """Integrate the loop over ``n_sub`` steps from ``held`` to ``sample``, then record outputs at ``sample``.

    Returns False on leaving the flight mode. ``method``: bit 0 the scheme (0 Euler, 1 RK4), bit 1 the
    input hold (0: ``held`` over the whole interval; 2: linear from ``held`` to ``sample``); ``ref`` (3, 3) is
    scratch for the reference at the start, middle and end of a step.

    Scratch space is the caller's (no allocation per sample): ``stages`` (5, 18), ``scratch`` (27,),
    ``work`` (6, 3). ``stages[0]`` carries the derivative at ``(s, held)`` between calls: the record at the
    end of one call evaluates the loop at the new state with the new sample, which is exactly the first
    stage of the next call's first step, so it is reused (bitwise the same numbers, one ``_derivs`` per
    Euler step instead of two). The first call must have ``n_sub = 0``.
    """
    d = stages[0]
    linear = (method & 2) != 0 and n_sub > 0
    c0, cm, ce = ref[0], ref[1], ref[2]
    for j in range(3):
        c0[j] = held[j]
        cm[j] = held[j]
        ce[j] = held[j]
    if method & 1 == 0:
        for step in range(n_sub):
            if linear:
                for j in range(3):
                    c0[j] = held[j] + (sample[j] - held[j]) * step / n_sub
            if step > 0:
                _derivs(s, c0, cfg, c1, c2, plant, d, scratch, work)
            for i in range(_N):
                s[i] += h * d[i]
            if not _in_flight(s, plant):
                return False
    else:
        k1 = d
        k2 = stages[1]
        k3 = stages[2]
        k4 = stages[3]
        tmp = stages[4]
        for step in range(n_sub):
            if linear:
                for j in range(3):
                    dc = (sample[j] - held[j]) / n_sub
                    c0[j] = held[j] + dc * step
                    cm[j] = c0[j] + 0.5 * dc
                    ce[j] = c0[j] + dc
            if step > 0:
                _derivs(s, c0, cfg, c1, c2, plant, k1, scratch, work)
            for i in range(_N):
                tmp[i] = s[i] + 0.5 * h * k1[i]
            _derivs(tmp, cm, cfg, c1, c2, plant, k2, scratch, work)
            for i in range(_N):
                tmp[i] = s[i] + 0.5 * h * k2[i]
            _derivs(tmp, cm, cfg, c1, c2, plant, k3, scratch, work)
            for i in range(_N):
                tmp[i] = s[i] + h * k3[i]
            _derivs(tmp, ce, cfg, c1, c2, plant, k4, scratch, work)
            for i in range(_N):
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if not _in_flight(s, plant):
                return False
    _derivs(s, sample, cfg, c1, c2, plant, d, rec, work)
    for j in range(3):
        held[j] = sample[j]
    return True


@njit(cache=True, nogil=True)  # nogil: refshaper.batch.simulate_many runs several simulate calls in threads
def _run(s, chi, cfg, c1, c2, n_sub: int, h: float, method: int, plant: int, out) -> int:
    """Batch loop; returns the number of samples recorded (less than ``len(chi)`` if flight was left).

    ``out`` has shape (9, n, 3): ``out[g, k]`` are columns ``3g .. 3g + 2`` of the record of sample ``k``
    (see ``_COLS``), so each recorded quantity is a C-contiguous (n, 3) block.
    """
    held = chi[0].copy()
    stages = np.empty((5, _N))
    scratch = np.empty((2, _NCOL))  # row 0: records of intermediate stages (discarded), row 1: the sample's
    work = np.empty((6, 3))
    ref = np.empty((3, 3))
    return _loop(s, held, chi, cfg, c1, c2, n_sub, h, method, plant, out, stages, scratch, work, ref)


@njit(cache=True, nogil=True, _nrt=False)
def _loop(s, held, chi, cfg, c1, c2, n_sub: int, h: float, method: int, plant: int, out, stages, scratch, work,
          ref) -> int:
    """The time loop of :func:`_run`, on arrays it allocated.

    ``_loop``, ``_update`` and ``_derivs`` are compiled without numba's reference counting (``_nrt=False``:
    they only read and write arrays their caller owns and allocate nothing). With it, every call of
    ``_update`` and ``_derivs`` paid an atomic increment and decrement per array argument, which the
    profile showed as ~40 % of the closed loop's time (the numbers are bitwise the same).
    """
    rec = scratch[1]
    for k in range(chi.shape[0]):
        ok = _update(s, held, chi[k], cfg, c1, c2, 0 if k == 0 else n_sub, h, method, plant, rec, stages, scratch[0],
                     work, ref)
        if not ok:
            return k
        for g in range(out.shape[0]):  # out (9, n, 3): each recorded quantity contiguous, no copy afterwards
            for j in range(3):
                out[g, k, j] = rec[3 * g + j]
    return chi.shape[0]


@dataclass(frozen=True)
class ClosedLoopResult:
    """Time series of a closed-loop run, arrays of shape (n_samples, 3), row k at ``t[k]``.

    ``chi`` is the reference the loop received (noisy where noise was added), ``chi_true`` the useful
    signal when given. ``dx2`` is the generator's second derivative, ``tau2`` the post-filtered one used by
    (47) when a post-filter is on, ``u`` the control (2), ``flight`` the columns ``(V, theta, Psi)``.
    """

    t: np.ndarray
    chi: np.ndarray
    chi_true: np.ndarray | None
    x1: np.ndarray
    x2: np.ndarray
    dx2: np.ndarray
    tau1: np.ndarray
    tau2: np.ndarray
    y1: np.ndarray
    y2: np.ndarray
    u: np.ndarray
    flight: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def e1(self) -> np.ndarray:
        """``e1 = x1 - chi_true`` (the useful signal, as Table 2 uses it), or against ``chi`` if none was given."""
        return self.x1 - (self.chi if self.chi_true is None else self.chi_true)

    @property
    def zeta1(self) -> np.ndarray:
        """Plant tracking error against the generator, ``zeta1 = y1 - x1`` (Table 2)."""
        return self.y1 - self.x1


def simulate(
    chi,
    dt: float,
    gains: Gains,
    *,
    chi_true=None,
    c1=PAPER_C1,
    c2=PAPER_C2,
    prefilter: FilterConstant | None = None,
    postfilter: FilterConstant | None = None,
    tau1_0=None,
    tau2_0=0.0,
    x1_0=None,
    x2_0=None,
    plant_state0=None,
    plant: str = "full",
    method: str = "euler",
    step: float | None = None,
    hold: str = "linear",
    on_exit: str = "raise",
) -> ClosedLoopResult:
    """Simulate the closed loop of Sections 3.2-3.3 over a reference sampled every ``dt``.

    Parameters
    ----------
    chi : array_like, shape (n_samples, 3)
        Reference received by the loop (``chi_bar`` of (40) when noisy), sampled every ``dt``.
    dt : float
        Sample period of ``chi``, s.
    gains : Gains
        Generator gains.
    chi_true : array_like, optional
        The useful signal, only stored for the error ``e1`` (Table 2).
    c1, c2 : array_like, shape (3,)
        Diagonals of C1, C2 (default: the paper's).
    prefilter : FilterConstant, optional
        Filter (44) on the reference before the generator (Experiments 2, 4, 5).
    postfilter : FilterConstant, optional
        Filter (46) on ``dx2`` before the control law, which becomes (47) (Experiments 3, 4).
    tau1_0, tau2_0 : array_like, optional
        Initial filter states. The paper uses ``tau1(0) = tau2(0) = 0``; the default ``tau1_0`` is the
        first reference sample (no start-up jump of 100 m in altitude), pass ``0.0`` for the paper's.
    x1_0, x2_0 : array_like, optional
        Generator initial state (28): default ``chi[0]`` (or ``tau1_0`` with a pre-filter) and 0.01 per axis.
    plant_state0 : array_like, optional
        ``(L, H, Z, V, theta, Psi)`` at t = 0. The paper does not state it; the default puts the plant on
        the generator's initial state: ``y1(0) = x1(0)``, ``y2(0) = x2(0)`` through (7).
    plant : {"full", "canonical"}
        Integrate model (1) or the canonical form (6).
    method : {"euler", "rk4"}
    hold : {"linear", "zoh"}
        The reference between samples: linear from one sample to the next (default), or the previous
        sample held (the paper's Simulink semantics). Identical for Euler with one step per sample.
    step : float, optional
        Largest integration step (default 1e-4 s for Euler, 1e-3 s for RK4, at most ``dt``).
    on_exit : {"raise", "truncate"}
        On leaving the flight mode, raise :class:`FlightModeError` or return the run up to that sample.
    """
    if not isinstance(gains, Gains):
        raise InputError(f"gains must be a refshaper.Gains, got {type(gains).__name__}")
    if plant not in PLANTS:
        raise InputError(f"unknown plant {plant!r}: choose one of {sorted(PLANTS)}")
    if on_exit not in ("raise", "truncate"):
        raise InputError(f"on_exit must be 'raise' or 'truncate', got {on_exit!r}")
    for name, f in (("prefilter", prefilter), ("postfilter", postfilter)):
        if f is not None and not isinstance(f, FilterConstant):
            raise InputError(f"{name} must be a refshaper.filters.FilterConstant or None")
    dt = positive_finite("dt", dt)
    chi = signal_2d("chi", chi, n_axes=3)
    n = chi.shape[0]
    truth = None if chi_true is None else signal_2d("chi_true", chi_true, n_axes=3)
    if truth is not None and truth.shape[0] != n:
        raise InputError(f"chi_true has {truth.shape[0]} samples, chi has {n}")
    c1 = vector("c1", c1, 3)
    c2 = vector("c2", c2, 3)
    if np.any(c1 <= 0) or np.any(c2 <= 0):
        raise InputError("c1 and c2 must be > 0 on every axis")
    code = kernel_code(method, hold)
    step = min(default_step(method), dt) if step is None else positive_finite("step", step)
    n_sub, h = substeps(dt, step)
    T1 = 0.0 if prefilter is None else prefilter.time_constant
    T2 = 0.0 if postfilter is None else postfilter.time_constant
    eig = list(linearised_eigenvalues(gains))
    for cc1, cc2 in zip(c1, c2):
        eig += list(np.roots([1.0, cc2, cc1]))
    eig += [-1.0 / T for T in (T1, T2) if T > 0]
    check_stable(h, np.array(eig), method, what="the closed loop (generator, filters, C1, C2)")

    s = np.zeros(_N)
    tau1 = chi[0].copy() if tau1_0 is None else vector("tau1_0", tau1_0, 3)
    r0 = tau1 if prefilter is not None else chi[0]
    s[0:3] = r0 if x1_0 is None else vector("x1_0", x1_0, 3)
    s[3:6] = vector("x2_0", DEFAULT_X2_0 if x2_0 is None else x2_0, 3)
    s[6:9] = tau1
    s[9:12] = vector("tau2_0", tau2_0, 3)
    if plant_state0 is None:
        V, theta, psi = flight_state(s[3:6])
        ps = np.array([*s[0:3], V, theta, psi])
    else:
        ps = vector("plant_state0", plant_state0, 6)
        if plant == "full" and not (ps[3] > 0 and abs(ps[4]) < math.pi / 2):
            raise FlightModeError(f"plant_state0 is outside the flight mode (V = {ps[3]:g}, theta = {ps[4]:g}): "
                                  "model (1) needs V > 0 and |theta| < pi/2 (the canonical form (6) accepts V = 0)")
    if plant == "full":
        s[12:18] = ps
    else:
        s[12:15] = ps[0:3]
        s[15:18] = canonical_velocity(ps[3], ps[4], ps[5])
    cfg = np.array([gains.m1, gains.k1, gains.m2, gains.k2, T1, T2, GRAVITY])
    out = np.empty((_NCOL // 3, n, 3))
    m = _run(s, chi, cfg, c1, c2, n_sub, h, code, PLANTS[plant], out)
    info = {"method": method, "step": h, "hold": hold, "plant": plant, "gains": gains, "c1": c1.tolist(), "c2": c2.tolist(),
            "prefilter_time_constant": T1 or None, "postfilter_time_constant": T2 or None,
            "completed": m == n, "exit_time": None if m == n else float(m * dt)}
    if m < n:
        msg = (f"the UAV left the flight mode (V <= 0 or |theta| >= pi/2) between t = {(m - 1) * dt:.4g} s and "
               f"{m * dt:.4g} s: the reference asks for more than the plant can do, slow it or soften the gains")
        if on_exit == "raise":
            raise FlightModeError(msg)
        info["exit_message"] = msg
    col = lambda name: out[_COLS[name] // 3, :m]  # noqa: E731  (C-contiguous blocks, no copy)
    t = dt * np.arange(m)
    return ClosedLoopResult(t=t, chi=chi[:m], chi_true=None if truth is None else truth[:m], x1=col("x1"),
                            x2=col("x2"), dx2=col("dx2"), tau1=col("tau1"), tau2=col("tau2"), y1=col("y1"),
                            y2=col("y2"), u=col("u"), flight=col("flight"), info=info)
