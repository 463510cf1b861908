"""refshaper inside python-control: an estimator of the contract as a :class:`control.NonlinearIOSystem`.

:func:`as_iosystem` returns a python-control ``nlsys`` with named signals, ``chi[i]`` in and ``x[i]``, ``dx[i]``,
``ddx[i]`` out (``x[i]`` only for the low-pass filter), that can be interconnected with a user's plant
(``control.interconnect``) and simulated with ``control.input_output_response``:

* ``dt=None``: continuous time, the method's own differential equation (the generator (30), the filter (44));
  python-control integrates it with ``scipy.integrate.solve_ivp``;
* ``dt > 0``: discrete time (the only one of the tracking generator, whose safety filter acts at each
  integration step), one call of the method's compiled kernel per sample, exactly as its streaming face
  (:mod:`refshaper._kernels`): the state before sample ``k`` is python-control's ``x[k]``, the estimates at sample
  ``k`` its output ``y[k] = g(x[k], u[k])``, and ``x[k+1] = f(x[k], u[k])``.

:func:`initial_state` gives the method's default initial state for a first sample (the generator starts on it,
(28)); python-control's own default (zeros) starts the generator at the origin.

Needs the ``control`` extra: ``pip install "refshaper[control]"``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._optional import import_optional
from ._validation import positive_finite, vector
from .errors import InputError
from .methods.lowpass.filters import FirstOrderLowPass
from .methods.generator.generator import DEFAULT_X2_0, SigmoidGenerator
from .methods.tracker import TrackingGenerator

__all__ = ["as_iosystem", "initial_state"]


def _names(prefix: str, n: int) -> list[str]:
    return [f"{prefix}[{i}]" for i in range(n)]


def _control():
    return import_optional("control", extra="control")


def _core(method):
    """The kernel estimator behind ``method`` (a plain SigmoidGenerator or FirstOrderLowPass)."""
    if isinstance(method, SigmoidGenerator):
        if method.prefilter is not None or method.nan_policy != "raise":
            raise InputError("as_iosystem takes a SigmoidGenerator without prefilter or NaN policy: interconnect an "
                             "as_iosystem(FirstOrderLowPass(...)) in front of it for the pre-filter (44)")
        return method._pipeline
    if isinstance(method, (FirstOrderLowPass, TrackingGenerator)):
        return method
    raise InputError(f"as_iosystem supports SigmoidGenerator, FirstOrderLowPass and TrackingGenerator, got "
                     f"{type(method).__name__}")


def _generator_continuous(core, n: int, name: str):
    g = core.gains
    m1, k1, m2, k2 = g.m1, g.k1, g.m2, g.k2

    def accel(x1, x2, chi):
        s1 = np.tanh(0.5 * k1 * (x1 - chi))
        return -m2 * np.tanh(0.5 * k2 * (x2 + m1 * s1)) - 0.5 * m1 * k1 * (1.0 - s1 * s1) * x2

    def upd(t, x, u, params):
        x1, x2 = x[:n], x[n:]
        return np.concatenate([x2, accel(x1, x2, u)])

    def out(t, x, u, params):
        x1, x2 = x[:n], x[n:]
        return np.concatenate([x1, x2, accel(x1, x2, u)])

    states = _names("x1", n) + _names("x2", n)
    outputs = _names("x", n) + _names("dx", n) + _names("ddx", n)
    return upd, out, states, outputs


def _filter_continuous(core, n: int, name: str):
    T = core.constant.time_constant

    def upd(t, x, u, params):
        return (u - x) / T

    def out(t, x, u, params):
        return np.asarray(x, dtype=float)

    return upd, out, _names("tau", n), _names("x", n)


def _discrete(core, n: int, dt: float):
    """Update and output of one compiled kernel step; state = kernel state (row-major) + a 'started' flag."""
    kernel = core.kernel
    p = core.params()
    size = kernel.N_STATE * n

    def advance(x, u):
        state = np.array(x[:size], dtype=np.float64).reshape(kernel.N_STATE, n)
        y = np.ascontiguousarray(u, dtype=np.float64).reshape(n)
        if x[size] == 0.0:
            kernel.init(state, y, p)
        else:
            kernel.step(state, y, dt, p)
        return state

    def upd(t, x, u, params):
        return np.concatenate([advance(x, u).reshape(-1), [1.0]])

    def out(t, x, u, params):
        state = advance(x, u)
        rows = [i for i in range(3) if core.outputs[i]]
        return state[rows].reshape(-1)

    labels = kernel.STATE.names  # the rows' labels, declared once with the layout
    states = [f"{row}[{j}]" for row in labels for j in range(n)] + ["started"]
    outputs = [f"{q}[{j}]" for i, q in enumerate(("x", "dx", "ddx")) if core.outputs[i] for j in range(n)]
    return upd, out, states, outputs


def as_iosystem(method, *, n_axes: int = 3, dt: float | None = None, name: str | None = None):
    """``method`` as a python-control :class:`~control.NonlinearIOSystem` (module docstring).

    Parameters
    ----------
    method : SigmoidGenerator, FirstOrderLowPass or TrackingGenerator
        An estimator of the contract (the generator without pre-filter: interconnect a filter in front of it).
        The tracking generator is discrete-time only (``dt > 0``).
    n_axes : int
        Number of axes (inputs ``chi[0] .. chi[n_axes - 1]``).
    dt : float, optional
        None for continuous time, a sample period (s) for the discrete kernel.
    name : str, optional
        The system's name in interconnections (default the method's name).

    Examples
    --------
    >>> import numpy as np, control as ct
    >>> from refshaper import PAPER_GAINS_39, SigmoidGenerator
    >>> gen = as_iosystem(SigmoidGenerator(PAPER_GAINS_39), n_axes=1, dt=0.01)
    >>> gen.input_labels, gen.output_labels
    (['chi[0]'], ['x[0]', 'dx[0]', 'ddx[0]'])
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> r = ct.input_output_response(gen, t, 2.0 * t[None, :], initial_state(gen, [0.0]))
    >>> round(float(r.outputs[1, -1]), 6)       # the speed of the ramp
    2.0
    """
    ct = _control()
    core = _core(method)
    n = int(n_axes)
    if n < 1:
        raise InputError(f"n_axes must be >= 1, got {n_axes!r}")
    sysname = name or core.name
    if dt is None:
        if isinstance(core, FirstOrderLowPass):
            upd, out, states, outputs = _filter_continuous(core, n, sysname)
            kind = "filter"
        elif hasattr(core, "gains"):
            upd, out, states, outputs = _generator_continuous(core, n, sysname)
            kind = "generator"
        else:
            raise InputError(f"the {core.name} is discrete-time only (its safety filter acts at each integration "
                             "step): pass dt > 0, e.g. as_iosystem(TrackingGenerator(limits, dt=0.01), dt=0.01)")
        sys = ct.nlsys(upd, out, inputs=_names("chi", n), outputs=outputs, states=states, name=sysname)
    else:
        dt = positive_finite("dt", dt)
        core.check_interval(dt)
        upd, out, states, outputs = _discrete(core, n, dt)
        kind = "discrete"
        sys = ct.nlsys(upd, out, inputs=_names("chi", n), outputs=outputs, states=states, dt=dt, name=sysname)
    sys._refshaper = (core, kind, n)  # what initial_state needs
    return sys


def initial_state(system, first_sample: ArrayLike) -> NDArray[np.float64]:
    """The method's default initial state for a system of :func:`as_iosystem`, started on ``first_sample``.

    The generator starts at ``x1(0) = chi(0)``, ``x2(0) = 0.01`` (28); the filter at ``tau(0) = chi(0)``; a discrete
    system at "not started" (its first update initialises the kernel on the first sample, as the streaming face).
    """
    info: Any = getattr(system, "_refshaper", None)
    if info is None:
        raise InputError("initial_state takes a system made by refshaper.interop.as_iosystem")
    core, kind, n = info
    y = vector("first_sample", first_sample, n)
    if kind == "generator":
        x2 = vector("x2_0", DEFAULT_X2_0 if core.x2_0 is None else core.x2_0, n)
        return np.concatenate([y, x2])
    if kind == "filter":
        return y.copy() if core.tau0 is None else vector("tau0", core.tau0, n)
    state = core.initial_state(y)
    return np.concatenate([np.nan_to_num(state, nan=0.0).reshape(-1), [0.0]])
