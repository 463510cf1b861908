"""The shapers of the mission pipeline: what turns the planned reference ``chi`` into a smoothed one within the limits.

Two shapers (:data:`SHAPERS`): ``"tracker"`` (the default, :func:`refshaper.track`: velocity, acceleration and jerk
within the vehicle's :class:`~refshaper.Limits` for any input; a mission's plan feeds its own velocity and
acceleration forward) and ``"paper"`` (the paper's generator (30) with gains synthesised by (32)-(35) from the
vehicle's bounds, :meth:`refshaper.vehicles.vehicle.Vehicle.bounds`).

A mission's plan is shaped as a whole, then again over a longer tail until the reference has settled on the last
waypoint (:func:`shape_path`); a stream is shaped once, sample by sample as a real-time loop would, a non-finite
sample holding the last valid one (:func:`shape_samples`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..methods.generator.bounds import Bounds
from ..errors import InputError
from ..methods.generator.gains import Gains
from ..methods.generator.generator import Generator, Method, generate
from ..limits import Limits, rate
from ..methods.generator.synthesis import synthesize
from ..methods.tracker import track
from ..vehicles.vehicle import DEFAULT_VEHICLE, Vehicle
from .plan import TimedPath
from .plan.resample import check_samples

__all__ = ["SHAPERS", "Shaped", "shaper_vehicle", "shape_path", "shape_samples"]

#: The shapers ``smooth`` offers: the tracking generator (default) and the paper's generator (30).
SHAPERS = ("tracker", "paper")
#: Time the shaper is run after chi stops, at first; doubled until the reference settles or _MAX_TAIL_S.
_TAIL_S = 20.0
_MAX_TAIL_S = 320.0


@dataclass(frozen=True)
class Shaped:
    """A shaper's output on the sample grid ``t``: ``chi`` (the input, held samples filled), the smoothed position,
    velocity, acceleration and jerk (n, 3), the held flags (n,), and the paper's bounds and gains (``"paper"``)."""

    t: np.ndarray
    chi: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    held: np.ndarray
    bounds: Bounds | None = None
    gains: Gains | None = None


def shaper_vehicle(vehicle: Vehicle | None, shaper: str, *, overload: float | None,
                   overload_rate: float | None) -> Vehicle:
    """The vehicle a shaper runs with: ``vehicle`` (default :data:`~refshaper.vehicles.vehicle.DEFAULT_VEHICLE`) with the
    paper generator's ``U``, ``U_bar`` overridden (``shaper="paper"`` only)."""
    v = DEFAULT_VEHICLE if vehicle is None else vehicle
    if not isinstance(v, Vehicle):
        raise InputError(f"vehicle must be a refshaper.vehicles.vehicle.Vehicle, got {type(v).__name__}")
    if shaper not in SHAPERS:
        raise InputError(f"unknown shaper {shaper!r}: choose one of {', '.join(SHAPERS)}")
    if shaper == "tracker" and (overload is not None or overload_rate is not None):
        raise InputError("--overload and --overload-rate are the paper generator's bounds: use them with --shaper paper "
                         "(the tracker takes the vehicle's accel_max and jerk_max)")
    return v.replace(overload_max=overload, overload_rate_max=overload_rate)


def paper_gains(vehicle: Vehicle, x2: float) -> tuple[Bounds, Gains]:
    """The paper's bounds of ``vehicle`` for the reference speed ``X2 = x2`` and the gains (32)-(35) of them."""
    bounds = vehicle.bounds(x2)
    return bounds, synthesize(bounds, overload_norm=vehicle.overload_norm)


def _run(shaper: str, vehicle: Vehicle, limits: Limits, chi: np.ndarray, vel: np.ndarray | None,
         acc: np.ndarray | None, dt: float, method: Method, x2: float, v0: np.ndarray | None):
    """Run a shaper over ``chi`` in one batch: ``(t, x, dx, ddx, jerk, bounds, gains)``."""
    if shaper == "tracker":
        res = track(limits, chi, dt, velocity=vel, acceleration=acc, v0=v0)
        return res.t, res.x, res.dx, res.ddx, res.dddx, None, None
    bounds, gains = paper_gains(vehicle, x2)
    res = generate(gains, chi, dt, x1_0=chi[0], x2_0=np.zeros(chi.shape[1]) if v0 is None else v0, method=method)
    return res.t, res.x1, res.x2, res.dx2, rate(res.dx2, res.t), bounds, gains


def shape_path(path: TimedPath, shaper: str, vehicle: Vehicle, limits: Limits, *, dt: float, method: Method,
               v0: np.ndarray | None = None) -> Shaped:
    """Shape a mission's plan ``path`` sampled every ``dt``, over a tail doubled (from 20 s up to 320 s) until the
    reference has settled on the path's end (1 cm, 1 cm/s); ``v0`` is the shaper's initial velocity."""
    target = path.end
    tail = _TAIL_S
    check_samples((path.duration + tail) / dt, dt)
    while True:
        t = np.arange(0.0, path.duration + tail + 0.5 * dt, dt)
        chi = path.sample(t)
        vel, acc = (path.velocity(t), path.acceleration(t)) if shaper == "tracker" else (None, None)
        tt, x, dx, ddx, jerk, bounds, gains = _run(shaper, vehicle, limits, chi, vel, acc, dt, method,
                                                   path.ref_speed_max, v0)
        settled = np.abs(x[-1] - target).max() <= 0.01 and np.abs(dx[-1]).max() <= 0.01
        if settled or tail >= _MAX_TAIL_S:
            break
        tail *= 2
    return Shaped(tt, chi, x, dx, ddx, jerk, np.zeros(len(tt), dtype=bool), bounds, gains)


def shape_samples(grid: np.ndarray, chi_raw: np.ndarray, shaper: str, vehicle: Vehicle, limits: Limits, *,
                  dt: float, method: Method, x2: float | None) -> Shaped:
    """Shape a resampled stream ``chi_raw`` (NaN where a sample was not finite: the last valid one is held, and
    flagged) on the grid ``grid``, as a real-time loop would; ``x2`` is the paper generator's ``X2``."""
    held = ~np.isfinite(chi_raw).all(axis=1)
    bounds = gains = None
    if shaper == "tracker":
        res = track(limits, chi_raw, dt, nan_policy="hold")
        x1, xd, xdd, jerk = res.x, res.dx, res.ddx, res.dddx
        assert x1 is not None and xd is not None and xdd is not None and jerk is not None  # the tracker estimates all
    else:
        assert x2 is not None  # the pipeline gives the paper's shaper its X2
        bounds, gains = paper_gains(vehicle, x2)
        gen = Generator(gains, chi_raw[0], x2_0=np.zeros(3), dt=dt, method=method, nan_policy="hold")
        n = len(grid)
        x1, xd, xdd = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        for k in range(n):
            est = gen.update(chi_raw[k])
            held[k] = gen.last_held
            x1[k], xd[k], xdd[k] = est.x, est.dx, est.ddx
        jerk = rate(xdd, grid)
    chi = chi_raw.copy()
    last = chi_raw[0].copy()
    for k in range(len(grid)):
        last = np.where(np.isfinite(chi_raw[k]), chi_raw[k], last)
        chi[k] = last
    return Shaped(grid - grid[0], chi, x1, xd, xdd, jerk, held, bounds, gains)
