"""The two faces every estimator kernel shares, written once: ``run`` (the batch loop) and ``stream`` (one step on a
packed buffer), compiled as code of each kernel module so that numba's on-disk cache serves them.

The contract of a face is in the package docstring. A shared face cannot be a function that takes ``step`` (numba
compiles a new version per kernel and does not inline the call) nor a closure made by a factory (numba keys a
closure's cache entry by its source line, so every kernel's face would share one entry: a second process finds
none and compiles every face again; measured with numba 0.68). Here the faces' source, :data:`BATCH` and
:data:`STREAM`, is compiled once *per kernel module*, as that module's code: :func:`batch_face` and
:func:`stream_face` compile it under the module's file name and run it in the module's namespace. The face reads
the module's own ``init``, ``step`` and ``N_STATE`` as globals (numba freezes them into the compiled code, as any
module constant), and numba's cache finds the face's source file (the kernel module, whose changes invalidate it)
and names its entries after the module (``_hgo_kernel.run-3.py311.nbi`` beside ``_hgo_kernel.py``): the next
process loads them like any other function of the module (``tests/test_layout.py`` checks it for every kernel).

Editing :data:`BATCH` or :data:`STREAM` does not invalidate the kernels' caches (their stamp is the kernel module's
file, as for any helper a kernel inlines: ``docs/architecture.md``, "The numba cache hazard"): delete the caches.
"""

from __future__ import annotations

from typing import Any

__all__ = ["BATCH", "STREAM", "batch_face", "stream_face"]

#: ``run(state, intervals, signal, p, out)``: ``init`` on the first sample, ``step`` on each next one over its
#: interval, ``record`` after each (``out`` is ``(3, n, n_axes)``).
BATCH = '''
from numba import njit
from refshaper._kernels.contract import record


@njit(cache=True{options})
def run(state, intervals, signal, p, out) -> None:
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p)
        record(out, k, state)
'''

#: ``stream(buf, y, out) -> bool``: one ``step`` over the nominal interval on a packed buffer, then ``emit``; False,
#: touching nothing, when the shapes do not fit the buffer or ``y`` is not finite.
STREAM = '''
from numba import njit
from refshaper._kernels.contract import all_finite, emit, fits, unpack


@njit(cache=True{options})
def stream(buf, y, out) -> bool:
    if not (fits(buf, y, out, N_STATE) and all_finite(y)):
        return False
    dt, p, state = unpack(buf, y.shape[0], N_STATE)
    step(state, y, dt, p), emit(out, state)
    return True
'''


def _define(source: str, name: str, namespace: dict[str, Any], nrt: bool) -> Any:
    code = compile(source.format(options="" if nrt else ", _nrt=False"), namespace["__file__"], "exec")
    exec(code, namespace)  # noqa: S102 - the package's own template, run as the kernel module's code
    return namespace[name]


def batch_face(namespace: dict[str, Any], *, nrt: bool = True) -> Any:
    """The kernel module's ``run``, compiled from :data:`BATCH` in its ``namespace`` (its ``globals()``).

    ``nrt=False`` compiles it without numba's reference counting (``_nrt=False``), as the module's other functions."""
    return _define(BATCH, "run", namespace, nrt)


def stream_face(namespace: dict[str, Any], *, nrt: bool = True) -> Any:
    """The kernel module's ``stream``, compiled from :data:`STREAM` in its ``namespace`` (its ``globals()``)."""
    return _define(STREAM, "stream", namespace, nrt)
