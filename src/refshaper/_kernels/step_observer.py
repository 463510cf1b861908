"""The checking path of the integrating kernels: an observer of every integration sub-step, compiled away when absent.

A guarantee stated "at every integration step (and between steps)" (``docs/reliability.md``, section 1) is checked
where it is stated: the kernels that carry one (the tracker's :func:`refshaper.methods.tracker._law_kernel.integrate`,
the paper's generator's :func:`refshaper.methods.generator._generator_kernel.step`) take an optional ``obs`` array and call
the functions below after each sub-step. With ``obs`` omitted or ``None`` they compile to nothing (numba types the
argument as ``none`` / ``omitted`` and the overload below returns an empty body), so the production specialisation is
the same machine code as without an observer and its numbers are the same bit for bit; with an array, the *same*
kernel source runs and the observer records, per axis (row ``j`` of ``obs``, shape ``(n_axes, N_OBS)``):

``O_VMAX``, ``O_VMIN``
    the largest and smallest velocity over every sub-step, **including the extremum inside a sub-step**: under a
    constant jerk ``j`` the velocity ``v + a t + j t^2 / 2`` has its extremum ``v - a^2 / (2 j)`` at ``t = -a / j``,
    inside the step when ``a`` and the step's final acceleration have opposite signs; under an Euler step the
    velocity is linear (its extremes are the ends).
``O_AABS``, ``O_JABS``
    the largest ``|acceleration|`` (linear in a jerk step: the ends; the constant slope of an Euler step) and
    ``|jerk|`` over the sub-steps.
``O_NSTEP``
    the sub-steps observed.
``O_HRATIO``
    the largest ratio of a sub-step to the largest step it was planned under (``h / h_max``): the claim "the step
    never exceeds ``h_max``" is ``O_HRATIO <= 1`` exactly.
``O_HVMAX``, ``O_HAMAX``, ``O_HJMAX``
    with ``horizontal_norm="euclid"`` (the tracker's horizontal group, :func:`observe_norm_step`; on every row of
    the group): the largest Euclidean norm of the horizontal velocity **over the whole step** (the maximum of
    ``|v + a t + j t^2 / 2|`` on ``[0, h]``, at the ends or where ``d|v|^2/dt``, a cubic, vanishes: its roots
    bracketed between those of its derivative and bisected), of the acceleration (linear: the ends) and of the jerk.
    ``-inf`` where no norm step was observed.

The caller initialises ``obs`` with :func:`refshaper._kernels.step_observer.fresh` (``-inf`` maxima, ``+inf`` minima,
zero counts).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

O_VMAX, O_VMIN, O_AABS, O_JABS, O_NSTEP, O_HRATIO = 0, 1, 2, 3, 4, 5
O_HVMAX, O_HAMAX, O_HJMAX = 6, 7, 8
N_OBS = 9


def fresh(n_axes: int) -> np.ndarray:
    """An observer for ``n_axes`` axes: maxima at ``-inf``, the minimum at ``+inf``, no sub-step seen."""
    obs = np.full((n_axes, N_OBS), -np.inf)
    obs[:, O_VMIN] = np.inf
    obs[:, O_NSTEP] = 0.0
    return obs


@njit(cache=True)
def reset(obs) -> None:
    """:func:`fresh` in place (inside a kernel loop)."""
    for j in range(obs.shape[0]):
        for c in range(N_OBS):
            obs[j, c] = -np.inf
        obs[j, O_VMIN] = np.inf
        obs[j, O_NSTEP] = 0.0


def _absent(obs) -> bool:
    return isinstance(obs, (types.NoneType, types.Omitted))


def observe_jerk_step(obs, j, v, a, jerk, v1, a1, h, hmax):  # pragma: no cover - replaced by the overload
    """Record a constant-jerk sub-step of axis ``j`` from ``(v, a)`` with ``jerk`` over ``h`` to ``(v1, a1)``."""


@overload(observe_jerk_step, inline="always")
def _observe_jerk_step(obs, j, v, a, jerk, v1, a1, h, hmax):
    if _absent(obs):
        return lambda obs, j, v, a, jerk, v1, a1, h, hmax: None

    def impl(obs, j, v, a, jerk, v1, a1, h, hmax):
        hi = max(v, v1)
        lo = min(v, v1)
        if a * a1 < 0.0:  # a crosses zero inside the step: the velocity's extremum is there
            ve = v - 0.5 * a * a / jerk
            hi = max(hi, ve)
            lo = min(lo, ve)
        obs[j, O_VMAX] = max(obs[j, O_VMAX], hi)
        obs[j, O_VMIN] = min(obs[j, O_VMIN], lo)
        obs[j, O_AABS] = max(obs[j, O_AABS], abs(a), abs(a1))
        obs[j, O_JABS] = max(obs[j, O_JABS], abs(jerk))
        obs[j, O_NSTEP] += 1.0
        obs[j, O_HRATIO] = max(obs[j, O_HRATIO], h / hmax)
    return impl


@njit(cache=True, inline="always")
def _member(j, hn, wm) -> bool:
    """Axis ``j`` in the tracker's horizontal group (``hn = 1 + the vertical axis``, ``wm`` the angle axes' mask)."""
    return hn > 0.0 and j != int(hn) - 1 and ((wm >> j) & 1) == 0


@njit(cache=True)
def _speed2(st, rv, ra, rj, hn, wm, t) -> float:
    """``|v + a t + j t^2 / 2|^2`` over the group."""
    s = 0.0
    for k in range(st.shape[1]):
        if _member(k, hn, wm):
            c = st[rv, k] + t * (st[ra, k] + 0.5 * t * st[rj, k])
            s += c * c
    return s


@njit(cache=True)
def _cubic(c0, c1, c2, c3, t) -> float:
    return c0 + t * (c1 + t * (c2 + t * c3))


@njit(cache=True)
def _root(c0, c1, c2, c3, lo, hi) -> float:
    """A root of the cubic in ``[lo, hi]`` where it changes sign (bisection to the last bits)."""
    glo = _cubic(c0, c1, c2, c3, lo)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        gm = _cubic(c0, c1, c2, c3, mid)
        if (gm < 0.0) == (glo < 0.0):
            lo, glo = mid, gm
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True)
def peak_speed(st, rv, ra, rj, hn, wm, h) -> float:
    """The largest ``|v(t)|`` of the group over ``[0, h]``, ``v(t) = v + a t + j t^2 / 2`` (rows ``rv, ra, rj``):
    ``d|v|^2/dt = 2 (c0 + c1 t + c2 t^2 + c3 t^3)``, ``c0 = v.a``, ``c1 = a.a + v.j``, ``c2 = 3 a.j / 2``,
    ``c3 = j.j / 2``; the maximum is at 0, ``h`` or a root, found between the roots of the cubic's derivative."""
    c0 = c1 = c2 = c3 = 0.0
    for k in range(st.shape[1]):
        if _member(k, hn, wm):
            v, a, j = st[rv, k], st[ra, k], st[rj, k]
            c0 += v * a
            c1 += a * a + v * j
            c2 += 1.5 * a * j
            c3 += 0.5 * j * j
    r1 = r2 = h  # the roots of 3 c3 t^2 + 2 c2 t + c1 inside (0, h), else h
    qa, qb, qc = 3.0 * c3, 2.0 * c2, c1
    if qa != 0.0:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            sq = np.sqrt(disc)
            r1, r2 = (-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)
    elif qb != 0.0:
        r1 = -qc / qb
    r1 = min(max(r1, 0.0), h)
    r2 = min(max(r2, 0.0), h)
    if r2 < r1:
        r1, r2 = r2, r1
    best = max(_speed2(st, rv, ra, rj, hn, wm, 0.0), _speed2(st, rv, ra, rj, hn, wm, h))
    lo = 0.0
    for hi in (r1, r2, h):
        if hi > lo:
            best = max(best, _speed2(st, rv, ra, rj, hn, wm, hi))
            if (_cubic(c0, c1, c2, c3, lo) < 0.0) != (_cubic(c0, c1, c2, c3, hi) < 0.0):
                best = max(best, _speed2(st, rv, ra, rj, hn, wm, _root(c0, c1, c2, c3, lo, hi)))
            lo = hi
    return np.sqrt(best)


def observe_norm_step(obs, st, rv, ra, rj, hn, wm, h):  # pragma: no cover - replaced by the overload
    """Record a constant-jerk step of the tracker's horizontal group (rows ``rv, ra, rj`` of ``st``: the velocity,
    acceleration and jerk at the step's start) over ``h``: the norms' maxima over the step."""


@overload(observe_norm_step, inline="always")
def _observe_norm_step(obs, st, rv, ra, rj, hn, wm, h):
    if _absent(obs):
        return lambda obs, st, rv, ra, rj, hn, wm, h: None

    def impl(obs, st, rv, ra, rj, hn, wm, h):
        sa = sa1 = sj = 0.0
        for k in range(st.shape[1]):
            if _member(k, hn, wm):
                a, j = st[ra, k], st[rj, k]
                sa += a * a
                sa1 += (a + h * j) * (a + h * j)
                sj += j * j
        vmax = peak_speed(st, rv, ra, rj, hn, wm, h)
        for k in range(st.shape[1]):
            if _member(k, hn, wm):
                obs[k, O_HVMAX] = max(obs[k, O_HVMAX], vmax)
                obs[k, O_HAMAX] = max(obs[k, O_HAMAX], np.sqrt(sa), np.sqrt(sa1))
                obs[k, O_HJMAX] = max(obs[k, O_HJMAX], np.sqrt(sj))
    return impl


def observe_euler_step(obs, j, v, slope, v1, h, hmax):  # pragma: no cover - replaced by the overload
    """Record an explicit sub-step of axis ``j``: velocity ``v`` to ``v1`` over ``h`` with the mean slope ``slope``."""


@overload(observe_euler_step, inline="always")
def _observe_euler_step(obs, j, v, slope, v1, h, hmax):
    if _absent(obs):
        return lambda obs, j, v, slope, v1, h, hmax: None

    def impl(obs, j, v, slope, v1, h, hmax):
        obs[j, O_VMAX] = max(obs[j, O_VMAX], v, v1)
        obs[j, O_VMIN] = min(obs[j, O_VMIN], v, v1)
        obs[j, O_AABS] = max(obs[j, O_AABS], abs(slope))
        obs[j, O_NSTEP] += 1.0
        obs[j, O_HRATIO] = max(obs[j, O_HRATIO], h / hmax)
    return impl
