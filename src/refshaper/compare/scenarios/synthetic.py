"""Synthetic scenarios with a known truth: the paper's polyline (38) (clean, noisy, under tight limits) and sums of
sinusoids; each training twin is another signal of the same kind.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...limits import Limits
from ...references import PAPER_CORNERS, paper_polyline, paper_polyline_velocity
from .scenario import (COMPARISON_BOUNDS, NOISE_VARIANCE, SAMPLE_PERIOD, Scenario, _constant_velocity_stretch, _noise,
                       bounds_of)

__all__ = ["paper", "sine", "random_polyline", "TIGHT_LIMITS"]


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
