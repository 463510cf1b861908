"""The methods, one room per family, and the one registry of them: every estimator and generator of the contract.

==============  ===================================================================================================
``generator/``  the paper's sigmoid generator (30)/(40): gains, synthesis, sigmoid, steady states, bounds,
                constraints, the estimator and its kernel, the batch face
``tracker/``    the tracking generator: design, law, predictor, safety filter, faces (``docs/tracker.md``)
``lowpass/``    the low-pass filters (44)/(46), the pre-filter wrapper, the batch face
``baselines/``  the methods the generator is compared against, one file each (``docs/baselines.md``)
==============  ===================================================================================================

The streaming objects, the batch faces, the closed loop, the comparison, the docs' tables and the tests look
methods up in :data:`REGISTRY`; none of them lists the methods again (``baselines.BASELINES`` is the registry's
view of the family ``baselines``). Adding a method is one kernel file beside one small estimator class in its room
and one line below (``docs/architecture.md`` walks through it); its family is the room its module lives in.

Entries are ``"module:Class"`` strings, imported on first use, so that ``import refshaper`` stays light and no
optional dependency (Ruckig) is needed to list the methods.

Examples
--------
>>> "generator" in names() and "levant" in names()
True
>>> get("hgo").__name__
'HighGainObserver'
>>> names(family="lowpass"), family("sqrt_shaper")
(['lowpass'], 'baselines')
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ..errors import InputError

if TYPE_CHECKING:
    from ..contract import Estimator

__all__ = ["REGISTRY", "FAMILIES", "names", "family", "get", "create"]

#: The rooms of :mod:`refshaper.methods`, each a family of methods.
FAMILIES = ("generator", "tracker", "lowpass", "baselines")

#: Method name -> ``"module:Class"`` of its estimator (a :class:`refshaper.contract.Estimator`).
REGISTRY: dict[str, str] = {
    "generator": "refshaper.methods.generator.generator:SigmoidGenerator",
    "tracker": "refshaper.methods.tracker.tracker:TrackingGenerator",
    "lowpass": "refshaper.methods.lowpass.filters:FirstOrderLowPass",
    "hgo": "refshaper.methods.baselines.hgo:HighGainObserver",
    "levant": "refshaper.methods.baselines.levant:LevantDifferentiator",
    "han_td": "refshaper.methods.baselines.han_td:HanTrackingDifferentiator",
    "kalman": "refshaper.methods.baselines.kalman:ConstantAccelerationKalman",
    "lowpass_fd": "refshaper.methods.baselines.lowpass_fd:LowPassFiniteDifference",
    "ruckig": "refshaper.methods.baselines.ruckig_online:RuckigOnline",
    "sqrt_shaper": "refshaper.methods.baselines.sqrt_shaper:SqrtShaper",
}


def _room(name: str) -> str:
    return REGISTRY[name].split(":")[0].split(".")[2]  # refshaper.methods.<room>.<module>:<Class>


def family(name: str) -> str:
    """The family of method ``name``: the room of :mod:`refshaper.methods` its class lives in."""
    if name not in REGISTRY:
        get(name)  # the one-line error
    return _room(name)


def names(family: str | None = None) -> list[str]:
    """The registered method names, in registry order (of one family of :data:`FAMILIES` only, when given)."""
    if family is not None and family not in FAMILIES:
        raise InputError(f"unknown family {family!r}: choose one of {', '.join(FAMILIES)}")
    return [n for n in REGISTRY if family is None or _room(n) == family]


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
