"""refshaper: real-time smoothing, filtering and differentiation of reference signals.

The sigmoid dynamic admissible path generator of Antipov, Kokunko, Krasnova and Utkin (Sensors 2022,
22(23), 9472), with gain synthesis from a vehicle's limits, the tracking generator of its hypothesis 3, low-pass
filters, the paper's UAV model and tracking controller, and baselines to compare against.

The public names below are imported on first use (PEP 562): ``import refshaper`` loads NumPy but neither numba nor
SciPy, so a command line or a test collection that never touches a kernel starts fast.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__version__ = "0.2.0"

# the 0.2 paths of moved modules import the new ones, with a DeprecationWarning (one release)
from ._moved import install as _install_moved  # noqa: E402

_install_moved()

#: Public name -> the module that defines it (relative to the package).
_EXPORTS = {
    "references": None,
    "Bounds": "bounds",
    "Limits": "limits",
    "track": "methods.tracker.tracker",
    "Tracker": "methods.tracker.tracker",
    "TrackingGenerator": "methods.tracker.tracker",
    "Gains": "gains",
    "PAPER_GAINS_39": "gains",
    "PAPER_GAINS_43": "gains",
    "synthesize": "synthesis",
    "k2_bar": "synthesis",
    "check_gains": "synthesis",
    "generate": "generator",
    "Generator": "generator",
    "SigmoidGenerator": "generator",
    "Series": "series",
    "Estimate": "series",
    "FilterConstant": "filters",
    "FirstOrderLowPass": "filters",
    "LowPass": "filters",
    "lowpass": "filters",
    "Prefiltered": "wrappers",
    "NanHold": "wrappers",
    "simulate": "vehicles.closed_loop",
    "simulate_reference": "vehicles.closed_loop",
    "ClosedLoopResult": "vehicles.closed_loop",
    "check_run": "constraints",
    "ConstraintReport": "constraints",
    "Estimator": "estimator",
    "Stream": "estimator",
    "RefshaperError": "errors",
    "InputError": "errors",
    "BoundsError": "errors",
    "StabilityError": "errors",
    "FlightModeError": "errors",
}

#: Names of 0.1 that still work for this release, with a warning naming their replacement.
_DEPRECATED = {"GeneratorResult": "Series", "EstimateSeries": "Series"}

# ``sigmoid`` names both a submodule and its function: bind the function now (the module needs NumPy only), so that
# importing the submodule elsewhere cannot shadow it
from .sigmoid import sigmoid, sigmoid_derivative  # noqa: E402

__all__ = ["__version__", *_EXPORTS, "sigmoid", "sigmoid_derivative"]


def __getattr__(name: str):
    if name in _DEPRECATED:
        import warnings

        new = _DEPRECATED[name]
        warnings.warn(f"refshaper.{name} is deprecated since 0.2.0: use refshaper.{new}", DeprecationWarning,
                      stacklevel=2)
        return __getattr__(new)
    if name in _EXPORTS:
        module = _EXPORTS[name]
        if module is None:
            value = importlib.import_module(f".{name}", __name__)
        else:
            value = getattr(importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value  # the next access is a plain attribute
        return value
    raise AttributeError(f"module 'refshaper' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:  # what static analysers and IDEs see
    from . import references
    from .bounds import Bounds
    from .vehicles.closed_loop import ClosedLoopResult, simulate, simulate_reference
    from .constraints import ConstraintReport, check_run
    from .errors import BoundsError, FlightModeError, InputError, RefshaperError, StabilityError
    from .estimator import Estimator, Stream
    from .filters import FilterConstant, FirstOrderLowPass, LowPass, lowpass
    from .gains import PAPER_GAINS_39, PAPER_GAINS_43, Gains
    from .generator import Generator, SigmoidGenerator, generate
    from .limits import Limits
    from .series import Estimate, Series
    from .synthesis import check_gains, k2_bar, synthesize
    from .methods.tracker.tracker import Tracker, TrackingGenerator, track
    from .wrappers import NanHold, Prefiltered
