"""Test signals of the differentiation literature, one axis each: PyNumDiff's ``sine`` and ``triangle`` and the sine of
Mojallizadeh, Brogliato and Acary; limits a margin above the truth's own (no vehicle flies them).
"""

from __future__ import annotations

import math

import numpy as np

from ...limits import Limits
from .scenario import Scenario, bounds_of

__all__ = ["pynumdiff", "mojallizadeh"]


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
    Brogliato and Acary's comparison of discrete-time differentiators as issue 4 states it, h = 50 ms and SNR 30 dB (the paper's own text
    was not available to us: the SNR definition is ours)."""
    h = 0.05
    t = np.arange(0.0, 20.0 + 0.5 * h, h)
    truth = (np.sin(t), np.cos(t), -np.sin(t), -np.cos(t))
    train = (np.sin(t + 0.9), np.cos(t + 0.9), -np.sin(t + 0.9), -np.cos(t + 0.9))
    notes = ("sin(t), h = 50 ms, SNR 30 dB (noise std sqrt(0.5 / 10^3))",)
    return _one_axis("mojallizadeh_sin", "sin(t), h = 50 ms, 30 dB", t, truth, train, math.sqrt(0.5e-3), seed, notes,
                     kind="noisy")
