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
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike

from . import _closed_loop_kernel as _kernel
from .._validation import positive_finite, signal_2d, vector
from ..constants import GRAVITY
from .controller import PAPER_C1, PAPER_C2
from ..output.dataframes import axis_columns, frame
from ..errors import FlightModeError, InputError
from ..methods.lowpass.filters import FilterConstant
from ..methods.generator.gains import Gains
from ..methods.generator.generator import DEFAULT_X2_0, kernel_code, linearised_eigenvalues
from ..contract.channels import signals_3d
from ..contract.integrators import check_stable, default_step, method_code, substeps
from .plant import canonical_velocity, flight_state

__all__ = ["simulate", "simulate_reference", "simulate_many", "ClosedLoopResult", "PLANTS"]

PLANTS = {"full": _kernel.FULL, "canonical": _kernel.CANONICAL}
#: Where each recorded quantity sits in the kernel's record (:mod:`refshaper.vehicles._closed_loop_kernel`).
_COLS = {"x1": _kernel.R_X1, "x2": _kernel.R_X2, "dx2": _kernel.R_DX2, "tau1": _kernel.R_TAU1,
         "tau2": _kernel.R_TAU2, "y1": _kernel.R_Y1, "y2": _kernel.R_Y2, "u": _kernel.R_U, "flight": _kernel.R_FLIGHT}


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

    def to_dataframe(self) -> Any:
        """Every time series as a :class:`pandas.DataFrame`, one row per sample (columns in ``docs/data.md``: ``t``,
        then ``chi_1``, ..., ``u_3`` with axes 1, 2, 3 = L, H, Z, then ``V``, ``theta``, ``Psi``; SI units, rad).

        Needs pandas: ``pip install "refshaper[data]"``.
        """
        axes = (1, 2, 3)
        cols: dict = {"t": self.t}
        for name in ("chi", "chi_true", "x1", "x2", "dx2", "tau1", "tau2", "y1", "y2", "u"):
            cols.update(axis_columns(name, getattr(self, name), axes))
        cols.update(axis_columns("flight", self.flight, ("V", "theta", "Psi")))
        return frame({k.removeprefix("flight_"): v for k, v in cols.items()})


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
            raise InputError(f"{name} must be a refshaper.methods.lowpass.filters.FilterConstant or None")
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

    K = _kernel
    s = np.zeros(K.N_STATE)
    tau1 = chi[0].copy() if tau1_0 is None else vector("tau1_0", tau1_0, 3)
    r0 = tau1 if prefilter is not None else chi[0]
    s[K.X1:K.X1 + 3] = r0 if x1_0 is None else vector("x1_0", x1_0, 3)
    s[K.X2:K.X2 + 3] = vector("x2_0", DEFAULT_X2_0 if x2_0 is None else x2_0, 3)
    s[K.TAU1:K.TAU1 + 3] = tau1
    s[K.TAU2:K.TAU2 + 3] = vector("tau2_0", tau2_0, 3)
    if plant_state0 is None:
        V, theta, psi = flight_state(s[K.X2:K.X2 + 3])
        ps = np.array([*s[K.X1:K.X1 + 3], V, theta, psi])
    else:
        ps = vector("plant_state0", plant_state0, 6)
        if plant == "full" and not (ps[3] > 0 and abs(ps[4]) < math.pi / 2):
            raise FlightModeError(f"plant_state0 is outside the flight mode (V = {ps[3]:g}, theta = {ps[4]:g}): "
                                  "model (1) needs V > 0 and |theta| < pi/2 (the canonical form (6) accepts V = 0)")
    if plant == "full":
        s[K.Y1:K.Y1 + 6] = ps
    else:
        s[K.Y1:K.Y1 + 3] = ps[0:3]
        s[K.PLANT:K.PLANT + 3] = canonical_velocity(ps[3], ps[4], ps[5])
    cfg = np.array([gains.m1, gains.k1, gains.m2, gains.k2, T1, T2, GRAVITY])
    out = np.empty((K.N_GROUPS, n, 3))
    m = K.run(s, chi, cfg, c1, c2, n_sub, h, code, PLANTS[plant], out)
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


def simulate_reference(
    reference,
    dt: float,
    *,
    chi=None,
    chi_true=None,
    c1=PAPER_C1,
    c2=PAPER_C2,
    plant_state0=None,
    plant: str = "canonical",
    method: str = "euler",
    step: float | None = None,
    on_exit: str = "raise",
) -> ClosedLoopResult:
    """The paper's law (37) and UAV model flying a given reference: any method's ``(x, dx, ddx)`` per sample.

    The reference moves linearly between samples while the plant is integrated (Euler or RK4 at ``step``, default
    1e-4 s for Euler and 1e-3 s for RK4, at most ``dt``). This is how the comparison flies every method's output,
    and how the tracking generator drives the paper's plant (the generator (30) has its own fused loop,
    :func:`simulate`, which integrates it together with the plant).

    Parameters
    ----------
    reference : Series or tuple of three arrays
        ``x, dx, ddx`` of shape (n_samples, 3), row k at ``k dt`` (a :class:`refshaper.Series` works as it is).
    dt : float
        Sample period of the reference, s.
    chi, chi_true : array_like, optional
        The signal the method received and the useful one, kept in the result for the errors of Table 2.
    c1, c2, plant_state0, plant, method, step, on_exit :
        As for :func:`simulate` (the default plant here is the canonical form (6)); the plant starts on the
        reference's first sample by default.
    """
    if plant not in PLANTS:
        raise InputError(f"unknown plant {plant!r}: choose one of {sorted(PLANTS)}")
    if on_exit not in ("raise", "truncate"):
        raise InputError(f"on_exit must be 'raise' or 'truncate', got {on_exit!r}")
    x, dx, ddx = (reference.x, reference.dx, reference.ddx) if hasattr(reference, "ddx") else reference
    if x is None or dx is None or ddx is None:
        raise InputError("the reference needs x, dx and ddx (the control law (37) uses all three)")
    dt = positive_finite("dt", dt)
    ref = np.stack([signal_2d(name, v, n_axes=3) for name, v in (("x", x), ("dx", dx), ("ddx", ddx))])
    n = ref.shape[1]
    c1 = vector("c1", c1, 3)
    c2 = vector("c2", c2, 3)
    if np.any(c1 <= 0) or np.any(c2 <= 0):
        raise InputError("c1 and c2 must be > 0 on every axis")
    code = method_code(method)
    step = min(default_step(method), dt) if step is None else positive_finite("step", step)
    n_sub, h = substeps(dt, step)
    eig = []
    for cc1, cc2 in zip(c1, c2):
        eig += list(np.roots([1.0, cc2, cc1]))
    check_stable(h, np.array(eig), method, what="the tracking law (C1, C2)")
    if plant_state0 is None:
        V, theta, psi = flight_state(ref[1, 0])
        ps = np.array([*ref[0, 0], V, theta, psi])
    else:
        ps = vector("plant_state0", plant_state0, 6)
    sp = ps.copy() if plant == "full" else np.concatenate([ps[0:3], canonical_velocity(ps[3], ps[4], ps[5])])
    out = np.empty((_kernel.N_GROUPS, n, 3))
    m = _kernel.run_reference(sp, ref, c1, c2, GRAVITY, n_sub, h, code, PLANTS[plant], out)
    info = {"method": method, "step": h, "plant": plant, "c1": c1.tolist(), "c2": c2.tolist(), "completed": m == n,
            "exit_time": None if m == n else float(m * dt), "reference": getattr(reference, "method", "given")}
    if m < n:
        msg = (f"the UAV left the flight mode (V <= 0 or |theta| >= pi/2) between t = {(m - 1) * dt:.4g} s and "
               f"{m * dt:.4g} s: the reference asks for more than the plant can do")
        if on_exit == "raise":
            raise FlightModeError(msg)
        info["exit_message"] = msg
    col = lambda name: out[_COLS[name] // 3, :m]  # noqa: E731
    chi_a = ref[0] if chi is None else signal_2d("chi", chi, n_axes=3)
    truth = None if chi_true is None else signal_2d("chi_true", chi_true, n_axes=3)[:m]
    return ClosedLoopResult(t=dt * np.arange(m), chi=chi_a[:m], chi_true=truth, x1=col("x1"), x2=col("x2"),
                            dx2=col("dx2"), tau1=col("tau1"), tau2=col("tau2"), y1=col("y1"), y2=col("y2"), u=col("u"),
                            flight=col("flight"), info=info)


def simulate_many(chi: ArrayLike, dt: float, gains: Gains, *, chi_true: ArrayLike | None = None,
                  workers: int | None = None, **options) -> list:
    """:func:`refshaper.simulate` for several references at once (n_runs, n_samples, 3), in parallel.

    Each run is one :func:`refshaper.simulate` call; the calls run in ``workers`` threads (default: the number of
    numba threads), which overlap because the closed-loop kernel releases the GIL. Every keyword option of
    :func:`refshaper.simulate` applies to all runs. ``chi_true`` is one useful signal (n_samples, 3) shared by all
    runs, or one per run. Returns the list of :class:`refshaper.ClosedLoopResult`, equal bitwise to
    ``[simulate(chi[i], dt, gains, ...) for i]``. Memory: each run keeps its full time series; pass a few runs per
    call.
    """
    a = signals_3d("chi", chi, n_axes=3)
    truth = None
    if chi_true is not None:
        truth = np.asarray(chi_true, dtype=np.float64)
        if truth.ndim == 2 and truth.shape == a.shape[1:]:
            truth = np.broadcast_to(truth, a.shape)
        if truth.shape != a.shape:
            raise InputError(f"chi_true must have shape (n_samples, 3) or {a.shape}, got {truth.shape}")
    n_workers = numba.get_num_threads() if workers is None else max(1, int(workers))

    def one(i: int):
        return simulate(a[i], dt, gains, chi_true=None if truth is None else truth[i], **options)

    with ThreadPoolExecutor(max_workers=min(n_workers, a.shape[0])) as pool:
        return list(pool.map(one, range(a.shape[0])))
