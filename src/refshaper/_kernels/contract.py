"""Helpers shared by every estimator kernel's ``run`` and ``stream`` (see the package docstring).

A streaming face packs everything one step needs into one float64 buffer, so that a call from Python
unboxes three arrays (the buffer, the sample, the output) and nothing else::

    buf = [dt, n_p, p[0] .. p[n_p - 1], state (N_STATE x n_axes, row-major)]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Offsets in a packed stream buffer.
BUF_DT, BUF_NP, BUF_P = 0, 1, 2

#: The one signature of every kernel's ``stream(buf, sample, out)``: float64 C-contiguous buffer and sample, a
#: float64 C-contiguous (3, n_axes) output. Locked to it (:func:`lock_stream`), a stream refuses anything else with
#: a ``TypeError`` instead of compiling a new version, so that the streaming faces can call it without checking
#: types in Python first (:meth:`refshaper.contract.KernelStream.update_into`).
STREAM_SIGNATURE = "boolean(float64[::1], float64[::1], float64[:, ::1])"


def lock_stream(dispatcher) -> None:
    """Compile a kernel's ``stream`` for :data:`STREAM_SIGNATURE` (from numba's cache when it is there) and let it
    compile nothing else. Done by the first streaming face of the method, not at import: importing a kernel module
    compiles nothing (a command that does not stream pays nothing)."""
    if getattr(dispatcher, "_can_compile", False):
        dispatcher.compile(STREAM_SIGNATURE)
        dispatcher.disable_compile()


def pack(dt: float, p: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The packed buffer of a streaming face and views of its ``p`` and ``state`` parts (kept in sync)."""
    n_p = p.size
    buf = np.empty(BUF_P + n_p + state.size)
    buf[BUF_DT] = dt
    buf[BUF_NP] = n_p
    buf[BUF_P:BUF_P + n_p] = p
    buf[BUF_P + n_p:] = state.reshape(-1)
    return buf, buf[BUF_P:BUF_P + n_p], buf[BUF_P + n_p:].reshape(state.shape)


@njit(cache=True, inline="always", _nrt=False)
def fits(buf, y, out, n_state: int) -> bool:
    """Whether a sample ``y`` and an output ``out`` have the shapes of the buffer's state: ``y`` one value per axis,
    ``out`` (3, n_axes), the buffer exactly ``BUF_P + n_p + n_state * n_axes`` long. A stream returns False (its
    caller then checks in Python and says what is wrong) rather than read or write out of bounds."""
    n = y.shape[0]
    return out.shape[0] == 3 and out.shape[1] == n and buf.shape[0] == BUF_P + int(buf[BUF_NP]) + n_state * n


@njit(cache=True, inline="always", _nrt=False)
def all_finite(y) -> bool:
    for j in range(y.shape[0]):
        if not math.isfinite(y[j]):
            return False
    return True


@njit(cache=True, inline="always", _nrt=False)
def start_at_rest(state, y) -> None:
    """The ``init`` of a method that starts at the first sample ``y``, at rest: row 0 takes the sample, the rows
    between are zero (its derivative estimates and working rows), the last row (its ``HELD``) holds the sample."""
    last = state.shape[0] - 1
    for j in range(state.shape[1]):
        state[0, j] = y[j]
        for i in range(1, last):
            state[i, j] = 0.0
        state[last, j] = y[j]


@njit(cache=True, inline="always", _nrt=False)
def record(out, k: int, state) -> None:
    """Copy rows X, DX, DDX (0, 1, 2) of ``state`` into sample ``k`` of a batch output ``out`` (3, n, n_axes)."""
    for i in range(3):
        for j in range(state.shape[1]):
            out[i, k, j] = state[i, j]


@njit(cache=True, inline="always", _nrt=False)
def emit(out, state) -> None:
    """Copy rows X, DX, DDX (0, 1, 2) of ``state`` into a streaming output ``out`` (3, n_axes)."""
    for i in range(3):
        for j in range(state.shape[1]):
            out[i, j] = state[i, j]


@njit(cache=True, inline="always", _nrt=False)
def unpack(buf, n_axes: int, n_state: int):
    """``(dt, p, state)`` views of a packed stream buffer."""
    n_p = int(buf[BUF_NP])
    p = buf[BUF_P:BUF_P + n_p]
    state = buf[BUF_P + n_p:BUF_P + n_p + n_state * n_axes].reshape((n_state, n_axes))
    return buf[BUF_DT], p, state
