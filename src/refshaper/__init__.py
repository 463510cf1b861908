"""refshaper: real-time smoothing, filtering and differentiation of reference signals.

The sigmoid dynamic admissible path generator of Antipov, Kokunko, Krasnova and Utkin (Sensors 2022,
22(23), 9472), with gain synthesis from a vehicle's limits, low-pass filters, the paper's UAV model and
tracking controller, and baselines to compare against.
"""

from __future__ import annotations

__version__ = "0.1.0"

from . import references
from .bounds import Bounds
from .closed_loop import ClosedLoopResult, simulate
from .constraints import ConstraintReport, check_run
from .errors import BoundsError, FlightModeError, InputError, RefshaperError, StabilityError
from .estimator import Estimate, EstimateSeries, Estimator, Stream
from .filters import FilterConstant, LowPass, lowpass
from .gains import PAPER_GAINS_39, PAPER_GAINS_43, Gains
from .generator import Generator, GeneratorResult, SigmoidGenerator, generate
from .sigmoid import sigmoid, sigmoid_derivative
from .synthesis import check_gains, k2_bar, synthesize

__all__ = [
    "__version__",
    "references",
    "Bounds",
    "Gains",
    "PAPER_GAINS_39",
    "PAPER_GAINS_43",
    "synthesize",
    "generate",
    "Generator",
    "GeneratorResult",
    "SigmoidGenerator",
    "FilterConstant",
    "LowPass",
    "lowpass",
    "simulate",
    "ClosedLoopResult",
    "check_run",
    "ConstraintReport",
    "k2_bar",
    "check_gains",
    "sigmoid",
    "sigmoid_derivative",
    "Estimate",
    "EstimateSeries",
    "Estimator",
    "Stream",
    "RefshaperError",
    "InputError",
    "BoundsError",
    "StabilityError",
    "FlightModeError",
]
