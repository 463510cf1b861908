"""Baselines the sigmoid generator is compared against, each an :class:`refshaper.Estimator`.

===============  =============================================  =======================================
name             class                                          source
===============  =============================================  =======================================
``hgo``          :class:`~.hgo.HighGainObserver`                the paper's eq. (12), linear high gains
``levant``       :class:`~.levant.LevantDifferentiator`         Levant (2003), 2nd-order robust exact
``han_td``       :class:`~.han_td.HanTrackingDifferentiator`    Han (2009), discrete fhan TD of ADRC
``kalman``       :class:`~.kalman.ConstantAccelerationKalman`   constant-acceleration Kalman filter
``lowpass_fd``   :class:`~.lowpass_fd.LowPassFiniteDifference`  1st-order low-pass + finite differences
``ruckig``       :class:`~.ruckig_online.RuckigOnline`          Ruckig online (optional ``ruckig``)
``sqrt_shaper``  :class:`~.sqrt_shaper.SqrtShaper`              ArduPilot-style square-root shaper
===============  =============================================  =======================================

See ``docs/baselines.md`` for each method's discretisation and the tuning procedure.
"""

from __future__ import annotations

from collections.abc import Callable

from ...contract import Estimator
from .. import get, names
from .han_td import HanTrackingDifferentiator, fhan
from .hgo import HighGainObserver
from .kalman import ConstantAccelerationKalman
from .levant import LevantDifferentiator
from .lowpass_fd import LowPassFiniteDifference
from .ruckig_online import MissingDependencyError, RuckigOnline
from .sqrt_shaper import SqrtShaper

__all__ = [
    "BASELINES",
    "HighGainObserver",
    "LevantDifferentiator",
    "HanTrackingDifferentiator",
    "ConstantAccelerationKalman",
    "LowPassFiniteDifference",
    "RuckigOnline",
    "SqrtShaper",
    "MissingDependencyError",
    "fhan",
]

#: Baseline name (as in result tables) -> estimator class (each takes its own keyword parameters): the view of the
#: registry (:data:`refshaper.methods.REGISTRY`) on the family ``baselines``.
BASELINES: dict[str, Callable[..., Estimator]] = {name: get(name) for name in names(family="baselines")}
