"""refshaper: real-time smoothing, filtering and differentiation of reference signals.

The sigmoid dynamic admissible path generator of Antipov, Kokunko, Krasnova and Utkin (Sensors 2022,
22(23), 9472), with gain synthesis from a vehicle's limits, the tracking generator of its hypothesis 3, low-pass
filters, the paper's UAV model and tracking controller, and baselines to compare against.

The public names below are imported on first use (PEP 562): ``import refshaper`` loads NumPy but neither numba nor
SciPy, so a command line or a test collection that never touches a kernel starts fast.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING

__version__ = "0.3.0"

# numba's caches of a kernel go stale when a file it inlines changes and its own does not: purge those first
from ._kernels.cache_guard import guard as _guard_caches  # noqa: E402

_guard_caches()

# the 0.2 paths of moved modules import the new ones, with a DeprecationWarning (one release)
from ._moved import install as _install_moved  # noqa: E402

_install_moved()

#: Public name -> the module that defines it (relative to the package).
_EXPORTS = {
    "references": None,
    "Bounds": "methods.generator.bounds",
    "Limits": "limits",
    "track": "methods.tracker.tracker",
    "Tracker": "methods.tracker.tracker",
    "TrackerStream": "methods.tracker.tracker",
    "TrackingGenerator": "methods.tracker.tracker",
    "Gains": "methods.generator.gains",
    "PAPER_GAINS_39": "methods.generator.gains",
    "PAPER_GAINS_43": "methods.generator.gains",
    "synthesize": "methods.generator.synthesis",
    "k2_bar": "methods.generator.synthesis",
    "check_gains": "methods.generator.synthesis",
    "generate": "methods.generator.generator",
    "Generator": "methods.generator.generator",
    "GeneratorStream": "methods.generator.generator",
    "SigmoidGenerator": "methods.generator.generator",
    "Series": "contract.series",
    "Estimate": "contract.series",
    "FilterConstant": "methods.lowpass.filters",
    "FirstOrderLowPass": "methods.lowpass.filters",
    "LowPass": "methods.lowpass.filters",
    "LowPassStream": "methods.lowpass.filters",
    "lowpass": "methods.lowpass.filters",
    "Prefiltered": "methods.lowpass.prefiltered",
    "NanHold": "contract.wrappers",
    "simulate": "vehicles.closed_loop",
    "simulate_reference": "vehicles.closed_loop",
    "ClosedLoopResult": "vehicles.closed_loop",
    "check_run": "methods.generator.constraints",
    "ConstraintReport": "methods.generator.constraints",
    "Estimator": "contract.estimator",
    "Stream": "contract.estimator",
    "RefshaperError": "errors",
    "InputError": "errors",
    "BoundsError": "errors",
    "StabilityError": "errors",
    "FlightModeError": "errors",
}

#: Names of 0.1 that still work for this release, with a warning naming their replacement.
_DEPRECATED = {"GeneratorResult": "Series", "EstimateSeries": "Series"}

# ``sigmoid`` names the function and, until 0.4, the 0.2 path of its module (refshaper.sigmoid, now
# refshaper.methods.generator.sigmoid): bind the function now (the module needs NumPy only), and keep the import of
# the old path from replacing it by the module in this namespace (the import system sets a module on its parent)
from .methods.generator.sigmoid import sigmoid, sigmoid_derivative  # noqa: E402


class _Namespace(types.ModuleType):
    def __setattr__(self, name: str, value) -> None:
        if name == "sigmoid" and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Namespace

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
    from .methods.generator.bounds import Bounds
    from .vehicles.closed_loop import ClosedLoopResult, simulate, simulate_reference
    from .methods.generator.constraints import ConstraintReport, check_run
    from .errors import BoundsError, FlightModeError, InputError, RefshaperError, StabilityError
    from .contract import Estimator, Stream
    from .methods.lowpass.filters import FilterConstant, FirstOrderLowPass, LowPass, LowPassStream, lowpass
    from .methods.generator.gains import PAPER_GAINS_39, PAPER_GAINS_43, Gains
    from .methods.generator.generator import Generator, GeneratorStream, SigmoidGenerator, generate
    from .limits import Limits
    from .contract.series import Estimate, Series
    from .methods.generator.synthesis import check_gains, k2_bar, synthesize
    from .methods.tracker.tracker import Tracker, TrackerStream, TrackingGenerator, track
    from .contract.wrappers import NanHold
    from .methods.lowpass.prefiltered import Prefiltered
