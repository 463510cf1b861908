"""The yardstick follower of ``benchmarks/estimation_protocol.py``: what a causal limit-keeping follower of a given
estimate can do, as good as its kind is made on the truth (issue 19 item 2).

Its kind: at every sample the estimate ``(x^, v^, a^, j^)`` of ``t_k`` (``j^ = 0`` where the estimate has none),
extrapolated back over the interval ``[t_(k-1), t_k]`` as the tracker's law extrapolates it (section 3 of
``docs/tracker.md``), drives a linear-quadratic state feedback on the error ``e = (x^, v^, a^)(t_(k-1)) - (p, v, a)``:
the jerk ``u = j^ + K e`` held over the interval, ``K`` the infinite-horizon discrete LQ regulator of the triple
integrator at the sample period for the cost ``sum cx w^2 e_x^2 + e_v^2 + ca e_a^2 / w^2 + u^2 / w^4`` (certainty
equivalence: the estimate extrapolated by its own model is the target's best prediction, so for a linear-Gaussian
estimate this is the optimal linear follower of that cost). The jerk is clipped to ``+-J`` and passed through the
tracker's own safety filter (:func:`refshaper.methods.tracker._safety_filter_kernel.safe_jerk`, one step a sample),
so its output keeps ``v, a, jerk`` within the limits at every instant, as the tracker's. ``(w, cx, ca)`` are tuned
**on the truth** (the mean dx RMSE over the seeds; a grid of 17 x 8 x 6, ``w`` over 2-1e4 rad/s, then ``w``
refined), like the oracle's ``q``; also the best whose x RMSE stays within a given bound (the tracker's own), since
the dx-best is free to let its position drift (``cx = 0``).

A second kind, nonlinear (:func:`time_optimal`): at every sample Ruckig's time-optimal trajectory from the output's
state to the estimate's velocity and acceleration (its velocity interface: the jerk-limited profile that reaches
``(v^ - w_r (p - x^), a^)`` soonest within the limits, ``v^, a^, x^`` the estimate of ``t_k`` extrapolated back to
``t_(k-1)``), followed for one sample period; the position corrected only through that velocity target at the rate
``w_r``, tuned on the truth over :data:`WR_GRID` (``w_r = 0``: the position free). The profile's mean jerk over
the sample period is the step's jerk, through the same safety filter, so this output keeps the limits at every
instant too.

Both start at rest at the estimate's first position, as the tracker does. They are yardsticks of their kinds, not
bounds on every follower: a follower with preview (an MPC) could do better.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from refshaper.methods.tracker._safety_filter_kernel import safe_jerk

W_GRID = tuple(float(w) for w in np.exp(np.linspace(math.log(2.0), math.log(10000.0), 17)))
CX = (0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
CA = (0.0, 0.3, 3.0, 30.0, 300.0, 3000.0)


@functools.cache
def lq_gain(dt: float, w: float, cx: float, ca: float) -> np.ndarray:
    """The LQ regulator's gain ``K`` (3,) of the triple integrator held over ``dt`` for the weights above."""
    import scipy.linalg as sla

    F = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    G = np.array([[dt ** 3 / 6.0], [0.5 * dt * dt], [dt]])
    Q = np.diag([cx * w * w, 1.0, ca / (w * w)])
    R = np.array([[w ** -4.0]])
    P = sla.solve_discrete_are(F, G, Q, R)
    return np.linalg.solve(R + G.T @ P @ G, G.T @ P @ F)[0]


@njit(cache=True)
def follow(est, jff, K, dt, vmax, amax, jmax, out):
    """The follower over the rows: ``est`` (n, 3) the estimate's ``x, v, a`` of each row, ``jff`` (n,) its jerk;
    writes the output's ``p, v, a`` of each row into ``out`` (n, 3)."""
    n = est.shape[0]
    p, v, a = est[0, 0], 0.0, 0.0
    out[0, 0], out[0, 1], out[0, 2] = p, v, a
    for k in range(1, n):
        x0, x1, x2, x3 = est[k, 0], est[k, 1], est[k, 2], jff[k]
        xb = x0 - dt * (x1 - dt * (0.5 * x2 - dt * x3 / 6.0))  # the estimate of t_k at t_(k-1)
        vb = x1 - dt * (x2 - 0.5 * dt * x3)
        ab = x2 - dt * x3
        u = x3 + K[0] * (xb - p) + K[1] * (vb - v) + K[2] * (ab - a)
        if not math.isfinite(u):
            u = 0.0
        u = min(max(u, -jmax), jmax)
        j = safe_jerk(v, a, u, -vmax, vmax, amax, jmax, dt, dt)
        p = p + dt * (v + dt * (0.5 * a + dt * j / 6.0))
        v = v + dt * (a + 0.5 * dt * j)
        a = a + dt * j
        out[k, 0], out[k, 1], out[k, 2] = p, v, a


def split(out_dx: np.ndarray, est_dx: np.ndarray, true_dx: np.ndarray) -> np.ndarray:
    """The output's mean-square dx error split about the estimate it follows: ``E(y - z)^2 = E(y - e)^2 + E(e - z)^2
    + 2 E(y - e)(e - z)`` (output ``y``, estimate ``e``, truth ``z``): the four terms."""
    d, e = out_dx - est_dx, est_dx - true_dx
    return np.array([np.mean((out_dx - true_dx) ** 2), np.mean(d * d), np.mean(e * e), 2.0 * np.mean(d * e)])


def held(est: np.ndarray) -> np.ndarray:
    """The estimate with its non-finite rows held at the last finite one (the first finite one before it)."""
    e = np.array(est, dtype=float)
    ok = np.all(np.isfinite(e), axis=1)
    if not ok.any():
        return np.zeros_like(e)
    last = e[np.argmax(ok)].copy()
    for k in range(e.shape[0]):
        if ok[k]:
            last = e[k]
        else:
            e[k] = last
    return np.ascontiguousarray(e)


def _run(cases, K, dt, lim):
    outs = []
    for est, jff, *_ in cases:
        o = np.empty_like(est)
        follow(est, jff, K, dt, lim.v_max, lim.accel_max, lim.jerk_max, o)
        outs.append(o)
    return outs


def _scores(outs, cases):
    """Mean over the cases of the dx RMSE and the x RMSE over each case's scored rows."""
    dx = [math.sqrt(np.mean((o[m, 1] - tdx[m]) ** 2)) for o, (_, _, tx, tdx, m) in zip(outs, cases)]
    x = [math.sqrt(np.mean((o[m, 0] - tx[m]) ** 2)) for o, (_, _, tx, tdx, m) in zip(outs, cases)]
    return float(np.mean(dx)), float(np.mean(x)), outs


def yardstick(cases, dt: float, lim, x_cap: float = math.inf):
    """The best follower of its kind on ``cases`` (a list of ``(est (n, 3), jerk (n,), true x, true dx, scored
    rows)``, one per seed): ``{"dx", "x", "params"}`` for the dx-best and, under ``"capped"``, for the dx-best whose x
    RMSE is within ``x_cap`` (None where no grid point is), and the dx-best's outputs under ``"outs"``."""
    best, capped = None, None
    tried = {}

    def look(w, cx, ca):
        nonlocal best, capped
        if (w, cx, ca) in tried:
            return
        try:
            K = lq_gain(dt, w, cx, ca)
        except (ValueError, np.linalg.LinAlgError):
            return
        d, x, outs = _scores(_run(cases, K, dt, lim), cases)
        tried[(w, cx, ca)] = (d, x)
        if best is None or d < best["dx"]:
            best = {"dx": d, "x": x, "params": (w, cx, ca), "outs": outs}
        if x <= x_cap and (capped is None or d < capped["dx"]):
            capped = {"dx": d, "x": x, "params": (w, cx, ca)}

    for w in W_GRID:
        for cx in CX:
            for ca in CA:
                look(w, cx, ca)
    for which in ("best", "capped"):
        b = best if which == "best" else capped
        if b is None:
            continue
        w0, cx, ca = b["params"]
        for f in np.exp(np.linspace(-0.3, 0.3, 7)):
            look(float(w0 * f), cx, ca)
    best["capped"] = capped
    return best


#: The position rates of :func:`time_optimal` tried (rad/s).
WR_GRID = (0.0, 0.3, 1.0, 3.0, 10.0, 30.0)


def time_optimal(est: np.ndarray, dt: float, lim, wr: float) -> np.ndarray:
    """The time-optimal follower's ``p, v, a`` at each row (``est`` (n, 3) the estimate's ``x, v, a``; ``wr`` the
    position rate): Ruckig's velocity interface re-targeted every sample, the profile's mean jerk over the sample
    period through the safety filter."""
    from ruckig import ControlInterface, InputParameter, Ruckig, RuckigError, Trajectory

    otg, inp, traj = Ruckig(1), InputParameter(1), Trajectory(1)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [lim.v_max], [lim.accel_max], [lim.jerk_max]
    inp.control_interface = ControlInterface.Velocity
    vt, at = 0.999 * lim.v_max, 0.999 * lim.accel_max  # targets strictly inside the limits
    p, v, a = float(est[0, 0]), 0.0, 0.0
    out = np.empty_like(est)
    out[0] = p, v, a
    for k in range(1, est.shape[0]):
        x0, x1, x2 = est[k]
        xb, vb = x0 - dt * (x1 - 0.5 * dt * x2), x1 - dt * x2  # the estimate of t_k at t_(k-1)
        inp.current_position, inp.current_velocity, inp.current_acceleration = [p], [v], [a]
        inp.target_velocity = [min(max(vb - wr * (p - xb), -vt), vt)]
        inp.target_acceleration = [min(max(x2, -at), at)]
        try:
            otg.calculate(inp, traj)
            _, _, (a1,) = traj.at_time(min(dt, traj.duration))
        except RuckigError:  # a target acceleration that would overshoot the velocity limit: none
            inp.target_acceleration = [0.0]
            try:
                otg.calculate(inp, traj)
                _, _, (a1,) = traj.at_time(min(dt, traj.duration))
            except RuckigError:
                a1 = a
        j = safe_jerk(v, a, (a1 - a) / dt, -lim.v_max, lim.v_max, lim.accel_max, lim.jerk_max, dt, dt)
        p, v, a = p + dt * (v + dt * (0.5 * a + dt * j / 6.0)), v + dt * (a + 0.5 * dt * j), a + dt * j
        out[k] = p, v, a
    return out


def time_optimal_yardstick(cases, dt: float, lim, x_cap: float = math.inf):
    """As :func:`yardstick` for :func:`time_optimal`, ``w_r`` over :data:`WR_GRID`: ``{"dx", "x", "params": (w_r,),
    "capped"}``."""
    best, capped = None, None
    for wr in WR_GRID:
        outs = [time_optimal(est, dt, lim, wr) for est, *_ in cases]
        d, x, _ = _scores(outs, cases)
        ratio = max(max(float(np.abs(o[:, 1]).max()) / lim.v_max, float(np.abs(o[:, 2]).max()) / lim.accel_max)
                    for o in outs)  # the sampled v and a against their limits (a check of the filter's)
        if best is None or d < best["dx"]:
            best = {"dx": d, "x": x, "params": (wr,), "max_ratio": ratio}
        if x <= x_cap and (capped is None or d < capped["dx"]):
            capped = {"dx": d, "x": x, "params": (wr,), "max_ratio": ratio}
    best["capped"] = capped
    return best
