"""The registry of methods: every estimator and generator of the contract, by name.

The streaming objects, the batch faces, the closed loop, the comparison and the tests look methods up here; none
of them lists the methods again. Adding a method is one kernel module in :mod:`refshaper._kernels`, one small
estimator class (its parameters, validated) and one line below (``docs/architecture.md`` walks through it).

Entries are ``"module:Class"`` strings, imported on first use, so that ``import refshaper`` stays light and no
optional dependency (Ruckig) is needed to list the methods.

Examples
--------
>>> "generator" in names() and "levant" in names()
True
>>> get("hgo").__name__
'HighGainObserver'
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ..errors import InputError

if TYPE_CHECKING:
    from ..estimator import Estimator

__all__ = ["REGISTRY", "names", "get", "create"]

#: Method name -> ``"module:Class"`` of its estimator (a :class:`refshaper.estimator.Estimator`).
REGISTRY: dict[str, str] = {
    "generator": "refshaper.generator:SigmoidGenerator",
    "tracker": "refshaper.methods.tracker.tracker:TrackingGenerator",
    "lowpass": "refshaper.filters:FirstOrderLowPass",
    "hgo": "refshaper.baselines.hgo:HighGainObserver",
    "levant": "refshaper.baselines.levant:LevantDifferentiator",
    "han_td": "refshaper.baselines.han_td:HanTrackingDifferentiator",
    "kalman": "refshaper.baselines.kalman:ConstantAccelerationKalman",
    "lowpass_fd": "refshaper.baselines.lowpass_fd:LowPassFiniteDifference",
    "ruckig": "refshaper.baselines.ruckig_online:RuckigOnline",
    "sqrt_shaper": "refshaper.baselines.sqrt_shaper:SqrtShaper",
}


def names() -> list[str]:
    """The registered method names, in registry order."""
    return list(REGISTRY)


def get(name: str) -> type[Estimator]:
    """The estimator class registered under ``name``."""
    try:
        target = REGISTRY[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown method {name!r}: choose one of {', '.join(REGISTRY)}") from None
    module, _, cls = target.partition(":")
    return getattr(importlib.import_module(module), cls)


def create(name: str, **params: Any) -> Estimator:
    """An instance of method ``name`` with ``params`` (its keyword options); :meth:`example` when none are given."""
    cls = get(name)
    return cls.example() if not params else cls(**params)
