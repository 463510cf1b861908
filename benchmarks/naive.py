"""Straightforward NumPy-per-step implementations of the generator and the closed loop (the baseline (a)).

One Python iteration per integration step, NumPy on the 3-axis vectors inside it: the way the equations
are first written down. They compute the same numbers as refshaper's kernels (checked by run_all.py).
"""

from __future__ import annotations

import math

import numpy as np


def _accel(x1, x2, chi, m1, k1, m2, k2):
    s1 = np.tanh(0.5 * k1 * (x1 - chi))
    s2 = np.tanh(0.5 * k2 * (x2 + m1 * s1))
    return -m2 * s2 - 0.5 * m1 * k1 * (1.0 - s1 * s1) * x2


def generator(chi: np.ndarray, p, h: float, x2_0: float = 0.01) -> np.ndarray:
    """Euler, one step per sample; returns (n, 3, n_axes) like refshaper.generator._run."""
    m1, k1, m2, k2 = p
    n, na = chi.shape
    out = np.empty((n, 3, na))
    x1 = chi[0].copy()
    x2 = np.full(na, x2_0)
    for k in range(n):
        if k > 0:
            a = _accel(x1, x2, chi[k - 1], m1, k1, m2, k2)
            x1, x2 = x1 + h * x2, x2 + h * a
        out[k, 0] = x1
        out[k, 1] = x2
        out[k, 2] = _accel(x1, x2, chi[k], m1, k1, m2, k2)
    return out


def closed_loop(s0: np.ndarray, chi: np.ndarray, cfg, c1, c2, h: float) -> np.ndarray:
    """Canonical plant (6), law (37)/(47), filters; Euler, one step per sample; returns y1 (n, 3)."""
    m1, k1, m2, k2, T1, T2, g = cfg
    a_grav = np.array([0.0, -1.0, 0.0])
    n = chi.shape[0]
    y1_out = np.empty((n, 3))
    x1, x2, tau1, tau2, y1, y2 = (s0[i:i + 3].copy() for i in range(0, 18, 3))

    def derivs(x1, x2, tau1, tau2, y1, y2, c):
        r = tau1 if T1 > 0 else c
        a = _accel(x1, x2, r, m1, k1, m2, k2)
        dtau1 = (c - tau1) / T1 if T1 > 0 else np.zeros(3)
        dtau2 = (a - tau2) / T2 if T2 > 0 else np.zeros(3)
        V = float(np.sqrt(y2 @ y2))
        theta = math.asin(max(-1.0, min(1.0, y2[1] / V)))
        psi = math.atan2(-y2[2], y2[0])
        ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
        B = np.array([[ct * cp, -st * cp, sp], [st, ct, 0.0], [-ct * sp, st * sp, cp]])
        ddr = tau2 if T2 > 0 else a
        v = c1 * (y1 - x1) + c2 * (y2 - x2) + a_grav * g - ddr
        u = -(B.T @ v) / g
        dy2 = a_grav * g + g * (B @ u)
        return x2, a, dtau1, dtau2, y2, dy2

    for k in range(n):
        if k > 0:
            d = derivs(x1, x2, tau1, tau2, y1, y2, chi[k - 1])
            x1, x2, tau1, tau2, y1, y2 = (v + h * dv for v, dv in zip((x1, x2, tau1, tau2, y1, y2), d))
        y1_out[k] = y1
    return y1_out
