"""The comparison's entries: which methods of the registry (:mod:`refshaper.methods`) are compared, as what.

An entry is a row of the comparison's tables: a registry method, possibly in a variant the comparison builds
(``generator_any`` is the registry's ``generator`` with the input-agnostic synthesis, ``ruckig_ff`` the registry's
``ruckig`` with an estimated target). The estimator classes come from the registry (:func:`estimator_class`): this
module names none of them. Every registry method is an entry or is in :data:`EXCLUDED` with the reason
(``tests/test_comparison.py`` holds the two to the registry).

The order of :data:`ENTRIES` is the tables' order (refshaper's generators first) and keys each entry's tuning draws
(:func:`refshaper.compare.tuning.candidates` seeds its generator with the entry's index), so it is kept as in 0.2.

Examples
--------
>>> [e.name for e in ENTRIES if e.method == "generator"]
['generator_any', 'generator']
>>> estimator_class("hgo").__name__
'HighGainObserver'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .. import methods as _registry
from ..errors import InputError

if TYPE_CHECKING:
    from ..contract import Estimator

__all__ = ["Entry", "ENTRIES", "EXCLUDED", "METHODS", "OURS", "entry", "estimator_class"]


@dataclass(frozen=True)
class Entry:
    """One compared entry: its table ``name``, the registry ``method`` it builds, whether it is refshaper's own
    (``ours``) and, for a variant, what differs from the registry method."""

    name: str
    method: str
    ours: bool = False
    variant: str = ""


#: The compared entries, in the tables' order.
ENTRIES = (
    Entry("tracker", "tracker", ours=True),
    Entry("generator_any", "generator", ours=True, variant='gains synthesize(..., guarantee="any_input")'),
    Entry("generator", "generator", ours=True, variant='gains synthesize(..., guarantee="paper"), (32)-(35) as printed'),
    Entry("sqrt_shaper", "sqrt_shaper"),
    Entry("ruckig", "ruckig"),
    Entry("ruckig_ff", "ruckig", variant='target="estimated": a target velocity and acceleration estimated online'),
    Entry("hgo", "hgo"),
    Entry("levant", "levant"),
    Entry("han_td", "han_td"),
    Entry("kalman", "kalman"),
    Entry("lowpass_fd", "lowpass_fd"),
)

#: Registry methods that are not an entry, and why.
EXCLUDED = {
    "lowpass": "the paper's first-order filter (44) estimates no derivative; the generators use it as their "
               "pre-filter option (tuned with them)",
}

#: Entry names, in the tables' order.
METHODS = tuple(e.name for e in ENTRIES)
#: refshaper's own generators (the others are the baselines).
OURS = tuple(e.name for e in ENTRIES if e.ours)

_BY_NAME = {e.name: e for e in ENTRIES}


def entry(name: str) -> Entry:
    """The entry called ``name`` (an :class:`InputError` naming the entries when there is none)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise InputError(f"unknown method {name!r}: choose from {', '.join(METHODS)}") from None


def estimator_class(name: str) -> Callable[..., Estimator]:
    """The registry's estimator class of entry ``name`` (each class takes its own keyword parameters)."""
    return _registry.get(entry(name).method)
