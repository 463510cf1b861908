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

The caller initialises ``obs`` with :func:`refshaper._kernels.step_observer.fresh` (``-inf`` maxima, ``+inf`` minima,
zero counts).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

O_VMAX, O_VMIN, O_AABS, O_JABS, O_NSTEP, O_HRATIO = 0, 1, 2, 3, 4, 5
N_OBS = 6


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
