"""Scenarios of the comparison: a sampled input, the truth (signal and derivatives) and the limits.

Every scenario carries a *training twin*: a different signal of the same kind (another noise seed,
another polyline, other phases, or the first half of a real record) on which the tunable parameters
of every method are chosen (:mod:`.tuning`); the metrics are computed on the scenario itself.

=============== =================================================================================
name            what
=============== =================================================================================
``paper_clean`` the polyline (38), 0-25 s, sampled at 100 Hz
``paper_noisy`` (38) plus the paper's noise: normal, zero mean, variance 0.1, one draw per 10 ms sample
``sine_clean``  a sum of three sinusoids per axis (known derivatives), 0-30 s at 100 Hz
``sine_noisy``  the same plus the paper's noise
``tum``         TUM RGB-D freiburg1_xyz motion-capture positions (100 Hz), truth by a smoothing spline
``mission_*``   each readable mission of ``missions/``, flown at the plan's cruise speed (100 Hz)
``input``       a user's CSV (``t,x,y,z`` and optional ``vx,vy,vz``), via ``--input``
=============== =================================================================================

Noise sample period: the paper does not state the sample time of its Simulink "Random Number" block;
we draw one independent normal value per axis per 10 ms sample (power spectral density
0.1 m^2 x 0.01 s = 1e-3 m^2/Hz).
"""

from __future__ import annotations

import csv
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..methods.generator.bounds import Bounds
from ..constants import GRAVITY
from ..errors import BoundsError, InputError, RefshaperError
from ..limits import Limits
from ..missions.smooth import load_input
from ..missions.timing import time_parametrise
from ..references import PAPER_CORNERS, paper_polyline, paper_polyline_velocity
from ..methods.generator.synthesis import synthesize
from ..vehicle import DEFAULT_VEHICLE

__all__ = [
    "Scenario",
    "COMPARISON_BOUNDS",
    "NOISE_VARIANCE",
    "SAMPLE_PERIOD",
    "SCENARIO_NAMES",
    "data_dir",
    "build",
    "build_all",
    "paper",
    "sine",
    "pynumdiff",
    "mojallizadeh",
    "bounds_of",
    "TIGHT_LIMITS",
    "NOISY_SCENARIOS",
    "tum",
    "missions",
    "from_csv",
    "reference_derivatives",
    "random_polyline",
]

#: Noise variance of Section 3.3 ("normal random variable with zero mean and variance 0.1").
NOISE_VARIANCE = 0.1
#: Sample period of the synthetic scenarios and of the noise, s.
SAMPLE_PERIOD = 0.01
#: The limits of the comparison's synthetic scenarios (the polyline (38) and the sinusoids): V_bar = 4 m/s,
#: U = 0.65 g (3 g U = 19.1 m/s^2), U_bar = 110 g/s, X2 = 2 m/s. The paper's gains (43) satisfy (27), (32)-(35)
#: and the jerk bound for them (the paper does not give U or U_bar; these are the smallest round values that admit
#: (43)). Not the limits of the reproduction's design checks (:data:`refshaper.experiments.REPRODUCTION_BOUNDS`).
COMPARISON_BOUNDS = Bounds(v_max=4.0, overload_max=0.65, overload_rate_max=110.0, ref_speed_max=2.0)

#: Scenario names accepted by :func:`build` ("missions" expands to one scenario per readable file).
SCENARIO_NAMES = ("paper_clean", "paper_noisy", "paper_tight_clean", "paper_tight_noisy", "sine_clean", "sine_noisy",
                  "pynumdiff_sine_clean", "pynumdiff_sine_noisy", "pynumdiff_triangle_clean",
                  "pynumdiff_triangle_noisy", "mojallizadeh_sin", "tum", "missions")
#: Scenarios whose input carries synthetic noise: run over several seeds (noise redrawn).
NOISY_SCENARIOS = ("paper_noisy", "paper_tight_noisy", "sine_noisy", "pynumdiff_sine_noisy",
                   "pynumdiff_triangle_noisy", "mojallizadeh_sin")

_TUM_FILE = Path("trajectories") / "tum_freiburg1_xyz_groundtruth.txt"
_MISSION_DIR = Path("missions")


@dataclass(frozen=True)
class Scenario:
    """One comparison case.

    Attributes
    ----------
    name, description : str
    t : numpy.ndarray
        Sample times (n,).
    signal : numpy.ndarray
        What every estimator is fed, (n, n_axes).
    x, dx, ddx : numpy.ndarray or None
        The truth: signal and first and second derivatives (n, n_axes).
    bounds : Bounds
        The paper's form of the limits (``V_bar``, ``U``, ``U_bar``, ``X2``), for the sigmoid generator's synthesis.
    limits : Limits
        The binding limits (velocity, acceleration, jerk, SI units): violations of every method are counted
        against them, and the shapers (tracker, Ruckig, the square-root shaper) are built on them.
    corners : tuple of float
        Times where the true velocity jumps (polylines), for the overshoot metric.
    stretch : (float, float) or None
        A constant-velocity interval, for the noise-amplification metric.
    score_from : float
        Metrics use samples with ``t >= score_from`` (the second half of real records).
    notes : tuple of str
        How the truth was built, its own error, anything skipped.
    training : Scenario or None
        The twin the tuning runs on.
    """

    name: str
    description: str
    t: np.ndarray
    signal: np.ndarray
    x: np.ndarray
    dx: np.ndarray | None
    ddx: np.ndarray | None
    bounds: Bounds
    corners: tuple[float, ...] = ()
    stretch: tuple[float, float] | None = None
    score_from: float = -math.inf
    notes: tuple[str, ...] = ()
    training: Scenario | None = field(default=None, repr=False)
    limits: Limits | None = None
    #: The noise seed (the evaluation and the training noise are drawn from it), 0 for a clean scenario.
    seed: int = 0
    #: What kind of case: ``"clean"``, ``"noisy"`` (synthetic noise), ``"real"`` (a real record).
    kind: str = "clean"
    #: Whether the limits are tight enough to bind (the truth itself breaks them somewhere).
    tight: bool = False

    def __post_init__(self) -> None:
        if self.limits is None:
            object.__setattr__(self, "limits", Limits.from_bounds(self.bounds))

    @property
    def mask(self) -> np.ndarray:
        """Samples that are scored."""
        return self.t >= self.score_from

    @property
    def n_samples(self) -> int:
        return int(self.t.size)


def data_dir(path: str | os.PathLike | None = None) -> Path:
    """The shared data folder: ``path``, else ``$REFSHAPER_DATA_DIR``, else the first that exists of
    ``<checkout>/../shared/data`` (when running from a source checkout), ``./shared/data`` and
    ``../shared/data`` (from the working directory); the first candidate when none does."""
    if path is not None:
        return Path(path)
    env = os.environ.get("REFSHAPER_DATA_DIR")
    if env:
        return Path(env)
    root = Path(__file__).resolve().parents[3]
    candidates = ([root.parent / "shared" / "data"] if (root / "pyproject.toml").exists() else []) + [
        Path.cwd() / "shared" / "data", Path.cwd().parent / "shared" / "data"]
    return next((c for c in candidates if c.is_dir()), candidates[0])


def _noise(rng: np.random.Generator, shape) -> np.ndarray:
    return math.sqrt(NOISE_VARIANCE) * rng.standard_normal(shape)


def _constant_velocity_stretch(t: np.ndarray, dx: np.ndarray, *, keep: float = 0.6) -> tuple[float, float] | None:
    """The last ``keep`` fraction of the longest interval on which ``dx`` is constant (and moving)."""
    same = np.all(np.abs(np.diff(dx, axis=0)) < 1e-9, axis=1)
    best, start, best_len = None, 0, 0.0
    for k in range(same.size + 1):
        if k == same.size or not same[k]:
            length = t[k] - t[start]
            if length > best_len and np.abs(dx[start]).max() > 0:
                best, best_len = (start, k), length
            start = k + 1
    if best is None or best_len <= 0:
        return None
    a, b = t[best[0]], t[best[1]]
    return (float(b - keep * (b - a)), float(b))


def random_polyline(rng: np.random.Generator, *, duration: float = 25.0, segment: float = 5.0,
                    speed: float = 2.0, start=(0.0, 100.0, 0.0)):
    """A polyline like (38): per-axis speeds drawn from ``{-speed, -speed/2, 0, speed/2, speed}`` per segment.

    Returns ``(chi(t), dchi(t), corners)`` as functions of an array ``t`` and the corner times.
    """
    n_seg = int(math.ceil(duration / segment))
    levels = speed * np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
    vel = rng.choice(levels, size=(n_seg, len(start)))
    for k in range(1, n_seg):  # make every corner a real corner
        while np.allclose(vel[k], vel[k - 1]):
            vel[k] = rng.choice(levels, size=len(start))
    knots_t = segment * np.arange(n_seg + 1)
    knots_x = np.vstack([np.asarray(start, float), np.asarray(start, float) + np.cumsum(vel * segment, axis=0)])

    def chi(t):
        return np.column_stack([np.interp(t, knots_t, knots_x[:, j]) for j in range(len(start))])

    def dchi(t):
        k = np.clip(np.searchsorted(knots_t, t, side="right") - 1, 0, n_seg - 1)
        return vel[k]

    return chi, dchi, tuple(float(c) for c in knots_t[1:-1])


#: Limits a vehicle cannot follow the polyline (38) within: its corners change a velocity component by up to
#: 4 m/s, which takes 2.7 s at 1.5 m/s^2 (a jerk of 2 m/s^3 adds 0.75 s): every method must cut the corners.
TIGHT_LIMITS = Limits(v_max=4.0, accel_max=1.5, jerk_max=2.0)


def bounds_of(limits: Limits, ref_speed_max: float) -> Bounds:
    """The paper's form of SI limits (for the sigmoid generator's synthesis): ``V_bar = v_max``,
    ``U = accel_max / (3 g)`` (15), ``U_bar = sqrt(3) jerk_max / g`` (the jerk of ``docs/k2_bar.md`` section 1),
    ``X2 = ref_speed_max``."""
    v, a, j = (float(np.min(np.atleast_1d(q))) for q in (limits.v_max, limits.accel_max, limits.jerk_max))
    return Bounds(v_max=v, overload_max=a / (3.0 * GRAVITY), overload_rate_max=math.sqrt(3.0) * j / GRAVITY,
                  ref_speed_max=ref_speed_max)


def paper(*, noisy: bool, seed: int = 0, duration: float = 25.0, tight: bool = False) -> Scenario:
    """The polyline (38), optionally with the paper's noise; training twin: a random polyline like it.

    ``tight``: the limits :data:`TIGHT_LIMITS`, which the polyline's corners break (every method must round them),
    instead of the loose :data:`COMPARISON_BOUNDS`.
    """
    t = np.arange(0.0, duration + 0.5 * SAMPLE_PERIOD, SAMPLE_PERIOD)
    x, dx = paper_polyline(t), paper_polyline_velocity(t)
    rng_eval = np.random.default_rng([seed, 1])
    rng_train = np.random.default_rng([seed, 2])
    chi, dchi, corners = random_polyline(rng_train, duration=duration)
    xt, dxt = chi(t), dchi(t)
    sig = x + _noise(rng_eval, x.shape) if noisy else x.copy()
    sig_t = xt + _noise(rng_train, xt.shape) if noisy else xt.copy()
    kind = "noisy" if noisy else "clean"
    name = f"paper_{'tight_' if tight else ''}{kind}"
    limits = TIGHT_LIMITS if tight else Limits.from_bounds(COMPARISON_BOUNDS)
    bounds = bounds_of(TIGHT_LIMITS, 2.0) if tight else COMPARISON_BOUNDS
    note = (f"noise: normal, variance {NOISE_VARIANCE}, one draw per axis every {SAMPLE_PERIOD} s, "
            f"np.random.default_rng([{seed}, 1])") if noisy else "no noise"
    notes: tuple[str, ...] = (note, "true acceleration: 0 between corners (impulses at the corners are not "
                                    "representable)")
    if tight:
        notes += ("tight limits: v 4 m/s, a 1.5 m/s^2, jerk 2 m/s^3; a corner of (38) needs up to 2.7 s of full "
                  "acceleration, so no method can follow the polyline within them",)
    common: dict[str, Any] = dict(limits=limits, seed=seed, kind=kind, tight=tight)
    train = Scenario(f"{name}/train", "random polyline like (38)", t, sig_t, xt, dxt, np.zeros_like(xt),
                     bounds, corners, _constant_velocity_stretch(t, dxt), **common)
    return Scenario(name, f"polyline (38), {kind}{', tight limits' if tight else ''}, 100 Hz", t, sig, x, dx,
                    np.zeros_like(x), bounds, tuple(PAPER_CORNERS), (7.0, 10.0), notes=notes, training=train,
                    **common)


#: Amplitudes (m) and angular frequencies (rad/s) of the sinusoids; max speed 1.985 m/s <= X2 = 2.
_SINE_A = np.array([1.4, 0.4, 0.15])
_SINE_W = np.array([0.6, 1.7, 3.1])


def _sines(t: np.ndarray, phases: np.ndarray):
    """x, dx, ddx of sum_i A_i sin(w_i t + phase_ij) per axis j; phases (3 terms, n_axes)."""
    arg = _SINE_W[None, :, None] * t[:, None, None] + phases[None, :, :]
    a = _SINE_A[None, :, None]
    w = _SINE_W[None, :, None]
    return (np.sum(a * np.sin(arg), axis=1), np.sum(a * w * np.cos(arg), axis=1),
            -np.sum(a * w * w * np.sin(arg), axis=1))


def sine(*, noisy: bool, seed: int = 0, duration: float = 30.0) -> Scenario:
    """Sums of sinusoids with known derivatives, per axis; training twin: other phases (and noise)."""
    t = np.arange(0.0, duration + 0.5 * SAMPLE_PERIOD, SAMPLE_PERIOD)
    rng_eval = np.random.default_rng([seed, 3])
    rng_train = np.random.default_rng([seed, 4])
    kind = "noisy" if noisy else "clean"
    out = []
    for rng in (rng_train, rng_eval):
        x, dx, ddx = _sines(t, rng.uniform(0.0, 2.0 * math.pi, (3, 3)))
        sig = x + _noise(rng, x.shape) if noisy else x.copy()
        out.append((x, dx, ddx, sig))
    (xt, dxt, ddxt, st), (x, dx, ddx, s) = out
    common: dict[str, Any] = dict(seed=seed, kind=kind)
    train = Scenario(f"sine_{kind}/train", "sinusoids, other phases", t, st, xt, dxt, ddxt, COMPARISON_BOUNDS,
                     **common)
    notes: tuple[str, ...] = ("x_j = sum_i A_i sin(w_i t + phi_ij), A = (1.4, 0.4, 0.15) m, w = (0.6, 1.7, 3.1) rad/s",)
    if noisy:
        notes += (f"noise: normal, variance {NOISE_VARIANCE}, one draw per axis every {SAMPLE_PERIOD} s",)
    return Scenario(f"sine_{kind}", f"sum of sinusoids, {kind}, 100 Hz", t, s, x, dx, ddx, COMPARISON_BOUNDS,
                    notes=notes, training=train, **common)


# ------------------------------------------------------------------------------------- benchmark signals
def _derived_limits(dx, ddx, dddx, margin: float = 1.5) -> Limits:
    """Limits a margin above the truth's own largest speed, acceleration and jerk (signals with no vehicle)."""
    return Limits(v_max=margin * float(np.abs(dx).max()), accel_max=margin * float(np.abs(ddx).max()),
                  jerk_max=margin * float(np.abs(dddx).max()))


def _one_axis(name, description, t, truth, truth_train, noise_std, seed, notes, *, kind, limits_from=None):
    """A 1-axis scenario from ``truth = (x, dx, ddx, dddx)`` values, noise redrawn per seed; the limits from the
    truth's derivatives (or from ``limits_from = (dx, ddx, dddx)``)."""
    rng_eval = np.random.default_rng([seed, 11])
    rng_train = np.random.default_rng([seed, 12])
    x, dx, ddx, dddx = (np.asarray(a, dtype=float).reshape(-1, 1) for a in truth)
    xt, dxt, ddxt, dddxt = (np.asarray(a, dtype=float).reshape(-1, 1) for a in truth_train)
    if limits_from is None:
        limits = _derived_limits(np.vstack([dx, dxt]), np.vstack([ddx, ddxt]), np.vstack([dddx, dddxt]))
    else:
        lv, la, lj = (np.asarray(a, dtype=float) for a in limits_from)
        limits = _derived_limits(np.concatenate([lv.ravel(), dx.ravel(), dxt.ravel()]), la, lj)
    x2 = float(max(np.abs(dx).max(), np.abs(dxt).max())) * 1.0001
    bounds = bounds_of(limits, x2)
    sig = x + noise_std * rng_eval.standard_normal(x.shape) if noise_std else x.copy()
    sig_t = xt + noise_std * rng_train.standard_normal(xt.shape) if noise_std else xt.copy()
    common = dict(limits=limits, seed=seed, kind=kind)
    notes = tuple(notes) + (f"limits 1.5 times the truth's largest speed, acceleration and jerk: v {limits.v_max:.3g}, "
                            f"a {limits.accel_max:.3g}, jerk {limits.jerk_max:.3g}",)
    if noise_std:
        notes += (f"noise: normal, std {noise_std:.4g}, one draw per sample, np.random.default_rng([{seed}, 11])",)
    train = Scenario(f"{name}/train", "the same signal shifted in time, other noise", t, sig_t, xt, dxt, ddxt,
                     bounds, **common)
    return Scenario(name, description, t, sig, x, dx, ddx, bounds, notes=notes, training=train, **common)


def _pynumdiff_sine(t):
    """PyNumDiff's ``sine`` test signal: ``1 + (1/2) (sin 2 pi t + sin 2 pi 1.7 t)`` (frequencies (1, 1.7), magnitude 1)."""
    w1, w2 = 2.0 * math.pi, 2.0 * math.pi * 1.7
    return (1.0 + 0.5 * (np.sin(w1 * t) + np.sin(w2 * t)), 0.5 * (w1 * np.cos(w1 * t) + w2 * np.cos(w2 * t)),
            -0.5 * (w1 ** 2 * np.sin(w1 * t) + w2 ** 2 * np.sin(w2 * t)),
            -0.5 * (w1 ** 3 * np.cos(w1 * t) + w2 ** 3 * np.cos(w2 * t)))


def _pynumdiff_triangle(t):
    """PyNumDiff's ``triangle`` signal: straight lines between the extrema of ``sin(t^2)`` (a triangle wave of rising
    frequency), from 0 at ``t = 0``; its acceleration is 0 between the extrema (impulses there)."""
    k = np.arange(0, 64)
    tk = np.sqrt(math.pi * (k + 0.5))
    knots_t = np.concatenate(([0.0], tk))
    knots_x = np.concatenate(([0.0], np.sin(tk ** 2)))
    x = np.interp(t, knots_t, knots_x)
    seg = np.clip(np.searchsorted(knots_t, t, side="right") - 1, 0, knots_t.size - 2)
    dx = (knots_x[seg + 1] - knots_x[seg]) / (knots_t[seg + 1] - knots_t[seg])
    z = np.zeros_like(t)
    return x, dx, z, z


def pynumdiff(signal: str, *, noisy: bool, seed: int = 0) -> Scenario:
    """PyNumDiff's test signals (``sine``, ``triangle``) at its defaults: 4 s at dt = 0.01 s, normal noise of std 0.1
    (its tutorial's level); source: florisvb/PyNumDiff ``pynumdiff/utils/simulate.py``."""
    dt = 0.01
    t = np.arange(0.0, 4.0 + 0.5 * dt, dt)
    f = _pynumdiff_sine if signal == "sine" else _pynumdiff_triangle
    kind = "noisy" if noisy else "clean"
    notes: tuple[str, ...] = (f"PyNumDiff's {signal} test signal (pynumdiff/utils/simulate.py), 4 s at dt = 0.01 s",)
    limits_from = None
    if signal == "triangle":  # acceleration and jerk are impulses at the corners: take the sine's for the limits
        sine_truth = _pynumdiff_sine(t)
        limits_from = (sine_truth[1], sine_truth[2], sine_truth[3])
        notes += ("the triangle's acceleration and jerk are impulses at its corners; its acceleration and jerk limits "
                  "are the sine signal's (same time scale), so they bind at every corner",)
    return _one_axis(f"pynumdiff_{signal}_{kind}", f"PyNumDiff {signal}, {kind}", t, f(t), f(t + 0.37),
                     0.1 if noisy else 0.0, seed, notes, kind=kind, limits_from=limits_from)


def mojallizadeh(*, seed: int = 0) -> Scenario:
    """``sin(t)`` sampled every 50 ms with noise at a signal-to-noise ratio of 30 dB (``10 log10(P_signal / P_noise)``,
    ``P_signal = 1/2``, so the noise std is ``sqrt(0.5e-3) = 0.0224``), 20 s: the test signal of Mojallizadeh,
    Brogliato and Acary's comparison of discrete-time differentiators as the issue states it (the paper's own text
    was not available to us: the SNR definition is ours)."""
    h = 0.05
    t = np.arange(0.0, 20.0 + 0.5 * h, h)
    truth = (np.sin(t), np.cos(t), -np.sin(t), -np.cos(t))
    train = (np.sin(t + 0.9), np.cos(t + 0.9), -np.sin(t + 0.9), -np.cos(t + 0.9))
    notes = ("sin(t), h = 50 ms, SNR 30 dB (noise std sqrt(0.5 / 10^3))",)
    return _one_axis("mojallizadeh_sin", "sin(t), h = 50 ms, 30 dB", t, truth, train, math.sqrt(0.5e-3), seed, notes,
                     kind="noisy")


# --------------------------------------------------------------------------------------------- real data
def reference_derivatives(t: np.ndarray, y: np.ndarray):
    """Non-causal reference x, dx, ddx of noisy samples: a cubic smoothing spline per axis.

    ``scipy.interpolate.make_smoothing_spline`` with its smoothing parameter chosen by generalised
    cross-validation (GCV); derivatives are those of the spline. Returns ``(x, dx, ddx, residual_std)``.
    """
    from scipy.interpolate import make_smoothing_spline

    xs, dxs, ddxs = [], [], []
    for j in range(y.shape[1]):
        spl = make_smoothing_spline(t, y[:, j])
        xs.append(spl(t))
        dxs.append(spl.derivative(1)(t))
        ddxs.append(spl.derivative(2)(t))
    x, dx, ddx = (np.column_stack(a) for a in (xs, dxs, ddxs))
    return x, dx, ddx, float(np.std(y - x))


def _reference_error(t: np.ndarray, noise_std: float, speed_rms: float, seed: int) -> tuple[float, float, float]:
    """RMSE of :func:`reference_derivatives` on a synthetic twin: sinusoids with the record's RMS speed,
    sampled at the record's times, with white noise of the record's residual std."""
    rng = np.random.default_rng([seed, 9])
    phases = rng.uniform(0, 2 * math.pi, (3, 3))
    x, dx, ddx = _sines(t - t[0], phases)
    k = speed_rms / max(float(np.sqrt(np.mean(dx**2))), 1e-12)
    x, dx, ddx = k * x, k * dx, k * ddx
    xr, dxr, ddxr, _ = reference_derivatives(t, x + noise_std * rng.standard_normal(x.shape))
    inner = slice(int(0.05 * t.size), int(0.95 * t.size))  # spline ends are less accurate
    r = lambda a, b: float(np.sqrt(np.mean((a[inner] - b[inner]) ** 2)))  # noqa: E731
    return r(xr, x), r(dxr, dx), r(ddxr, ddx)


def derive_bounds(dx: np.ndarray, ddx: np.ndarray, *, margin: float = 1.5) -> tuple[Bounds, str]:
    """Limits for a record with no vehicle: X2 = max ||dx||, V_bar = margin X2, 3 g U = margin max ||ddx||,
    and U_bar the smallest of 10 g/s x 2^k for which (33) is solvable, times 4 (room for tuning k2)."""
    x2 = float(np.abs(dx).max()) * 1.0001
    amax = margin * float(np.abs(ddx).max())
    u = amax / (3.0 * GRAVITY)
    ubar = 10.0
    for _ in range(60):
        try:
            b = Bounds(v_max=margin * x2, overload_max=u, overload_rate_max=ubar, ref_speed_max=x2)
            synthesize(b)
            break
        except BoundsError:
            ubar *= 2.0
    else:  # pragma: no cover - (33) always becomes solvable for a large enough U_bar
        raise InputError("no overload-rate limit makes the gain synthesis (33) solvable for this record")
    b = Bounds(v_max=margin * x2, overload_max=u, overload_rate_max=4.0 * ubar, ref_speed_max=x2)
    note = (f"limits derived from the truth (margin {margin}): V_bar = {b.v_max:.3g} m/s, 3gU = {b.accel_max:.3g} m/s^2, "
            f"U_bar = {b.overload_rate_max:.3g} g/s, X2 = {x2:.3g} m/s")
    return b, note


def _split_record(name: str, description: str, t, signal, x, dx, ddx, bounds, notes, *, corners=(), stretch=None,
                  kind: str = "real", limits: Limits | None = None, tight: bool = False):
    """Score on the second half; tune on the first half (run on its own)."""
    half = int(t.size // 2)
    train = Scenario(f"{name}/train", "first half", t[:half], signal[:half], x[:half],
                     None if dx is None else dx[:half], None if ddx is None else ddx[:half], bounds,
                     tuple(c for c in corners if c < t[half - 1]), kind=kind, limits=limits, tight=tight)
    return Scenario(name, description, t, signal, x, dx, ddx, bounds, tuple(corners), stretch,
                    score_from=float(t[half]), notes=tuple(notes) + ("tuned on the first half, scored on the second",),
                    training=train, kind=kind, limits=limits, tight=tight)


def tum(*, data: Path | None = None, seed: int = 0) -> Scenario:
    """The TUM RGB-D freiburg1_xyz ground truth: raw positions in, spline reference as the truth."""
    path = data_dir(data) / _TUM_FILE
    if not path.is_file():
        raise FileNotFoundError(str(path))
    raw = np.loadtxt(path, comments="#")
    t = raw[:, 0] - raw[0, 0]
    keep = np.concatenate(([True], np.diff(t) > 0))
    t, pos = t[keep], raw[keep, 1:4]
    x, dx, ddx, res_std = reference_derivatives(t, pos)
    ex, edx, eddx = _reference_error(t, res_std, float(np.sqrt(np.mean(dx**2))), seed)
    bounds, bnote = derive_bounds(dx, ddx)
    notes = (
        f"{path.name}: {t.size} samples, {t[-1]:.1f} s, median period {np.median(np.diff(t)) * 1e3:.1f} ms",
        f"truth: cubic smoothing spline per axis (GCV); residual std {res_std * 1e3:.2f} mm",
        f"truth error on a synthetic twin (same times, same residual noise): x {ex * 1e3:.3f} mm, "
        f"dx {edx * 1e3:.2f} mm/s, ddx {eddx * 1e3:.1f} mm/s^2 RMSE",
        bnote,
    )
    return _split_record("tum", "TUM RGB-D freiburg1_xyz, hand-held motion capture", t, pos, x, dx, ddx, bounds, notes)


def missions(*, data: Path | None = None, dt: float = SAMPLE_PERIOD) -> tuple[list[Scenario], list[str]]:
    """One scenario per mission file that its reader accepts; returns (scenarios, notes on skipped files).

    The truth is the plan flown leg by leg at constant speed (the polyline, at the plan's speeds, default 5 m/s), the
    input the same polyline sampled; the binding limits are those of the default vehicle, PX4's multicopter
    (:data:`refshaper.vehicle.DEFAULT_VEHICLE`: v 12 m/s horizontal, 3 up, 1.5 down, a 3 m/s^2, jerk 4 m/s^3,
    vertical axis H of the missions' frame (North, Up, East)). Its corners need an infinite acceleration, so these
    limits bind at every corner (``tight``): every method must round them. (Before 0.2 the comparison used the
    loose limits of 0.1's default vehicle, ``PRESETS["refshaper-0.1"]``.)
    """
    veh = DEFAULT_VEHICLE
    folder = data_dir(data) / _MISSION_DIR
    if not folder.is_dir():
        raise FileNotFoundError(str(folder))
    out, skipped = [], []
    for path in sorted(folder.iterdir()):
        if not path.is_file():
            continue
        try:
            mission = load_input(path)
            tp = time_parametrise(mission, default_speed=veh.default_speed, ref_speed_cap=veh.ref_speed_max)
        except RefshaperError as exc:
            skipped.append(f"{path.name}: skipped, its reader refuses it ({exc})")
            continue
        except AttributeError:
            skipped.append(f"{path.name}: skipped, not a waypoint mission")
            continue
        t = np.arange(0.0, tp.duration + 10.0, dt)
        x, dx = tp.sample(t), tp.velocity(t)
        bounds = veh.bounds(tp.ref_speed_max)
        corners = tuple(float(c) for c in np.unique(tp.knot_t[1:-1]) if c < t[-1])
        notes = (f"{path.name}: {len(mission)} waypoints, {tp.duration:.1f} s at the plan's speeds "
                 f"(default {veh.default_speed:g} m/s), X2 = {tp.ref_speed_max:.3g} m/s; vehicle {veh.name!r} limits",
                 "clean polyline input; true acceleration 0 between corners",
                 "tight limits: the corners need an infinite acceleration, every method must round them",
                 "closed loop: the point-mass multicopter of refshaper.multicopter (PX4's gains and limits)")
        name = "mission_" + path.stem.replace("-", "_")
        out.append(_split_record(name, f"mission {path.name}", t, x.copy(), x, dx, np.zeros_like(x), bounds, notes,
                                 corners=corners, stretch=_constant_velocity_stretch(t, dx), kind="clean",
                                 limits=veh.limits(), tight=True))
    return out, skipped


#: Largest ``--input`` record file (bytes) and number of samples: the comparison tunes every method on the record
#: (``--budget`` runs per method) and runs each through its streaming face, so a longer record takes hours.
MAX_RECORD_BYTES = 64 * 1024 * 1024
MAX_RECORD_SAMPLES = 200_000
#: Largest magnitude of a value of an ``--input`` record (s, m, m/s). Beyond it the record is not in SI units,
#: and the spline truth (its squared second differences) would overflow.
MAX_RECORD_MAGNITUDE = 1e10
#: Shortest interval between two samples of a record, s (the streaming faces refuse shorter ones).
MIN_RECORD_INTERVAL = 1e-9
#: Slowest record the comparison takes: its largest speed component must reach this, m/s.
MIN_RECORD_SPEED = 1e-6


def _record_text(p: Path) -> str:
    """The text of a record file, refusing what is not a UTF-8 text file of a sensible size, in one line."""
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise InputError(f"{p}: is a directory: give a CSV file with the header t,x,y,z[,vx,vy,vz]")
        if size > MAX_RECORD_BYTES:
            raise InputError(f"{p}: {size} bytes is larger than a record can be ({MAX_RECORD_BYTES} bytes, "
                             f"{MAX_RECORD_SAMPLES} samples): cut or decimate it")
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read the input file: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(f"{p}: line {line}: not UTF-8 text (byte {exc.start}): save the record as a UTF-8 CSV "
                         "with the header t,x,y,z[,vx,vy,vz]") from None
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise InputError(f"{p}: line {line}: contains NUL bytes, so it is not a text CSV (UTF-16?): save it as UTF-8")
    return text


def from_csv(path: str | os.PathLike, *, seed: int = 0, vehicle=None) -> Scenario:
    """A user's record: columns ``t,x,y,z`` and optional ``vx,vy,vz`` (taken as the true velocity).

    Refused with an :class:`InputError` naming the file and line: a file that is not UTF-8 CSV text, more than
    :data:`MAX_RECORD_SAMPLES` samples, a missing column, a non-numeric or non-finite value, a value beyond
    :data:`MAX_RECORD_MAGNITUDE` (not SI units), times not increasing by at least :data:`MIN_RECORD_INTERVAL`,
    fewer than 20 samples, a record that does not move.
    """
    p = Path(path)
    text = _record_text(p)
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{p}: the file is empty: expected a header t,x,y,z[,vx,vy,vz]")
    if len(lines) - 1 > MAX_RECORD_SAMPLES:
        n = lines[MAX_RECORD_SAMPLES + 1][0]
        raise InputError(f"{p}: line {n}: more than {MAX_RECORD_SAMPLES} samples, the most the comparison takes "
                         "(it tunes every method on the record): cut or decimate it")
    try:
        rows = [(n, row) for (n, _), row in zip(lines, csv.reader(line for _, line in lines))]
    except csv.Error as exc:
        raise InputError(f"{p}: malformed CSV: {exc}") from None
    head = [h.strip().lower() for h in rows[0][1]]
    for col in ("t", "x", "y", "z"):
        if col not in head:
            raise InputError(f"{p}: column {col!r} is missing: the header must name t,x,y,z (and optionally vx,vy,vz)")
    has_v = all(c in head for c in ("vx", "vy", "vz"))
    if not has_v and any(c in head for c in ("vx", "vy", "vz")):
        raise InputError(f"{p}: give all of vx,vy,vz or none of them")
    cols = ["t", "x", "y", "z"] + (["vx", "vy", "vz"] if has_v else [])
    idx = [head.index(c) for c in cols]
    data = []
    for n, row in rows[1:]:
        try:
            vals = [float(row[i]) for i in idx]
        except (IndexError, ValueError):
            raise InputError(f"{p}: line {n}: expected numbers in columns {','.join(cols)}, "
                             f"got {','.join(row)[:80]!r}") from None
        for c, v in zip(cols, vals):
            if not math.isfinite(v):
                raise InputError(f"{p}: line {n}: column {c} is not finite ({v}): remove or fill the sample")
            if abs(v) > MAX_RECORD_MAGNITUDE:
                raise InputError(f"{p}: line {n}: column {c} = {v:g} is beyond +-{MAX_RECORD_MAGNITUDE:g}: the record "
                                 "must be in s, m and m/s")
        data.append(vals)
    if len(data) < 20:
        raise InputError(f"{p}: needs at least 20 samples, got {len(data)}")
    a = np.array(data)
    t = a[:, 0]
    short = np.flatnonzero(~(np.diff(t) >= MIN_RECORD_INTERVAL))
    if short.size:
        k = int(short[0]) + 1
        what = ("decreasing" if t[k] < t[k - 1] else "repeated" if t[k] == t[k - 1]
                else f"less than {MIN_RECORD_INTERVAL:g} s after the previous")
        raise InputError(f"{p}: line {rows[k + 1][0]}: time t = {float(t[k])!r} is {what} ({float(t[k - 1])!r} "
                         "before it): sort, de-duplicate or resample the samples")
    t = t - t[0]
    pos = a[:, 1:4]
    x, dx, ddx, res_std = reference_derivatives(t, pos)
    notes = [f"{p.name}: {t.size} samples, {t[-1]:.2f} s", f"truth x: cubic smoothing spline (GCV), residual std {res_std:.3g}"]
    if has_v:
        dx = a[:, 4:7]
        from scipy.interpolate import make_smoothing_spline

        ddx = np.column_stack([make_smoothing_spline(t, dx[:, j]).derivative(1)(t) for j in range(3)])
        notes.append("truth dx: the file's vx,vy,vz; truth ddx: derivative of a smoothing spline of them")
    else:
        ex, edx, eddx = _reference_error(t, res_std, float(np.sqrt(np.mean(dx**2))), seed)
        notes.append(f"truth dx, ddx: spline derivatives; their error on a synthetic twin: dx {edx:.3g}, ddx {eddx:.3g} RMSE")
    speed = float(np.abs(dx).max())
    if not speed >= MIN_RECORD_SPEED:
        raise InputError(f"{p}: the record does not move (largest speed component {speed:.3g} m/s, below "
                         f"{MIN_RECORD_SPEED:g}): nothing to compare the methods on")
    limits = None
    if vehicle is None:
        try:
            bounds, bnote = derive_bounds(dx, ddx)
        except RefshaperError as exc:
            raise InputError(f"{p}: no limits can be derived from the record ({exc}): give them with --vehicle") from None
    else:  # the user's vehicle limits; X2 is the record's own largest speed component
        x2 = float(np.abs(dx).max()) * 1.0001
        try:
            bounds = vehicle.bounds(x2)
        except BoundsError as exc:
            raise InputError(f"{p}: the record does not fit vehicle {vehicle.name!r}: {exc}") from None
        limits = input_limits(vehicle)
        bnote = (f"binding limits of vehicle {vehicle.name!r}: v {vehicle.v_max:.3g} m/s, a {vehicle.accel_max:.3g} "
                 f"m/s^2, jerk {vehicle.jerk_max:.3g} m/s^3"
                 + ("" if limits.vertical_axis is None else
                    f" (z: up {vehicle.v_up_max:.3g}, down {vehicle.v_down_max:.3g} m/s, a {limits.accel_vertical_max:.3g} m/s^2)")
                 + f"; the sigmoid generators' V_bar = {bounds.v_max:.3g} m/s, 3gU = {bounds.accel_max:.3g} m/s^2, "
                 f"U_bar = {bounds.overload_rate_max:.3g} g/s; X2 = {x2:.3g} m/s from the record")
    notes.append(bnote)
    return _split_record("input", f"user file {p.name}", t, pos, x, dx, ddx, bounds, notes, limits=limits)


def input_limits(vehicle) -> Limits:
    """The binding limits of a ``--input`` record flown by ``vehicle``: its ``v_max``, ``accel_max`` and ``jerk_max``
    on every axis, and its vertical limits (``v_up_max``, ``v_down_max``, ``accel_vertical_max``, when it has them)
    on the record's third column, ``z`` (the columns are ``t, x, y, z`` with ``z`` up)."""
    vertical = any(getattr(vehicle, k, None) is not None for k in ("v_up_max", "v_down_max", "accel_vertical_max"))
    if not vertical:
        return Limits(vehicle.v_max, vehicle.accel_max, vehicle.jerk_max)
    return Limits(vehicle.v_max, vehicle.accel_max, vehicle.jerk_max, v_up_max=vehicle.v_up_max,
                  v_down_max=vehicle.v_down_max, accel_vertical_max=vehicle.accel_vertical_max, vertical_axis=2)


def build(name: str, *, seed: int = 0, data: Path | None = None, input_path=None,
          vehicle=None) -> tuple[list[Scenario], list[str]]:
    """Scenarios for ``name`` (one of :data:`SCENARIO_NAMES`, ``input`` or ``all``) and notes on skipped ones.

    ``vehicle`` (a :class:`refshaper.vehicle.Vehicle`) sets the limits of the ``input`` scenario; without
    it they are derived from the record (:func:`derive_bounds`).
    """
    if name == "all":
        return build_all(seed=seed, data=data, input_path=input_path, vehicle=vehicle)
    if name == "input":
        if input_path is None:
            raise InputError("--scenario input needs --input FILE.csv")
        return [from_csv(input_path, seed=seed, vehicle=vehicle)], []
    if name in ("paper_clean", "paper_noisy", "paper_tight_clean", "paper_tight_noisy"):
        return [paper(noisy=name.endswith("noisy"), seed=seed, tight="tight" in name)], []
    if name.startswith("pynumdiff_"):
        _, signal, kind = name.split("_")
        return [pynumdiff(signal, noisy=kind == "noisy", seed=seed)], []
    if name == "mojallizadeh_sin":
        return [mojallizadeh(seed=seed)], []
    if name == "sine_clean":
        return [sine(noisy=False, seed=seed)], []
    if name == "sine_noisy":
        return [sine(noisy=True, seed=seed)], []
    if name == "tum":
        try:
            return [tum(data=data, seed=seed)], []
        except FileNotFoundError as exc:
            return [], [f"tum: skipped, data file {exc} is absent (give the data folder with --data-dir or REFSHAPER_DATA_DIR)"]
    if name == "missions" or name.startswith("mission_"):
        try:
            found, skipped = missions(data=data)
        except FileNotFoundError as exc:
            return [], [f"missions: skipped, folder {exc} is absent (give the data folder with --data-dir or REFSHAPER_DATA_DIR)"]
        if name != "missions":
            names = [s.name for s in found]
            found = [s for s in found if s.name == name]
            if not found:
                raise InputError(f"no readable mission scenario named {name!r}: choose one of {', '.join(names)}")
        return found, skipped
    raise InputError(f"unknown scenario {name!r}: choose one of {', '.join(SCENARIO_NAMES + ('input', 'all'))}")


def build_all(*, seed: int = 0, data: Path | None = None, input_path=None,
              vehicle=None) -> tuple[list[Scenario], list[str]]:
    """Every scenario (plus ``input`` when a file is given)."""
    out, notes = [], []
    for name in SCENARIO_NAMES + (("input",) if input_path is not None else ()):
        s, n = build(name, seed=seed, data=data, input_path=input_path, vehicle=vehicle)
        out += s
        notes += n
    return out, notes


def __getattr__(name: str):
    if name == "PAPER_BOUNDS":  # the 0.1 name, shared with a different constant of refshaper.experiments
        warnings.warn("refshaper.compare.scenarios.PAPER_BOUNDS is deprecated since 0.2.0: use "
                      "refshaper.compare.scenarios.COMPARISON_BOUNDS",
                      DeprecationWarning, stacklevel=2)
        return COMPARISON_BOUNDS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
