"""Kernel of the tracker's batch face with limits changed in flight: the samples ``k0 .. k1 - 1`` of a run.

``track(..., limits_schedule=...)`` runs the signal in segments, the new limits written into the state between two
of them (:func:`.limits_change.apply_limits`), exactly as :meth:`Tracker.set_limits` between two updates: batch and
stream agree bitwise. Rows and slots: :mod:`._tracker_layout`.
"""

from __future__ import annotations

from numba import njit

from ..._kernels.contract import record
from ._tracker_kernel import EXTRA_ROWS, init, step
from ._tracker_layout import JERK

__all__ = ["run_range"]

_EXTRA = EXTRA_ROWS


@njit(cache=True, _nrt=False)
def run_range(state, intervals, signal, p, out, jerk, extra, k0: int, k1: int, obs=None) -> None:
    """:func:`._tracker_kernel.run_with_std` over the samples ``k0 <= k < k1`` of ``signal`` (``k = 0`` starts the
    state); ``obs``: the step observer of the checking path, omitted in production."""
    for k in range(k0, k1):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p, obs)
        record(out, k, state)
        for j in range(state.shape[1]):
            jerk[k, j] = state[JERK, j]
            for i in range(7):
                extra[i, k, j] = state[_EXTRA[i], j]
