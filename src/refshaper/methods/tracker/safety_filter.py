"""The tracker's safety filter: the invariant set it keeps, the guarantee's Python face.

Whatever the law asks, the jerk of each integration step is the one closest to it whose step ends in the set ``S``
of states from which braking at the jerk limit keeps the velocity within its limits (kernel
:mod:`._safety_filter_kernel`; the proof is ``docs/tracker.md``, section 2). :func:`admissible` tells whether a
state is in ``S`` (an initial state must be), :func:`stop_velocity` where braking from it takes the velocity.
"""

from __future__ import annotations

from . import _safety_filter_kernel as _kernel

__all__ = ["admissible", "stop_velocity", "start_margin"]


def stop_velocity(v: float, a: float, j_max: float, step: float) -> float:
    """The bound of the velocity braking from ``(v, a)`` at ``j_max`` reaches with steps ``<= step``:
    ``v + sign(a) (a^2 / 2J + min(|a| h / 2, J h^2 / 8))``."""
    return float(_kernel.v_stop(v, a, j_max, step))


def start_margin(a: float, v_lo: float, v_hi: float, j_max: float, step: float) -> float:
    """How far inside ``[v_lo, v_hi]`` braking from a given initial state must end (:func:`admissible`):
    ``4 eps (|v_hi| + |v_lo|) (|a| / (J h) + 2)``, the rounding margin the filter keeps its own states by; 0 at rest."""
    return float(_kernel.start_margin(a, v_lo, v_hi, j_max, step))


def admissible(v: float, a: float, v_lo: float, v_hi: float, a_max: float, j_max: float, step: float) -> bool:
    """Whether ``(v, a)`` is admitted as an initial state: within the limits, and braking from it at the jerk limit
    keeps the velocity within them, :func:`start_margin` inside (``v + sign(a) (a^2 / 2J + min(|a| h / 2, J h^2 /
    8))`` inside ``[v_lo + m, v_hi - m]``; at rest ``m = 0``: any ``v`` within the limits). The margin is the
    rounding the kernel keeps its own states by: a state given exactly on the boundary of ``S`` with ``a != 0`` would
    brake over ``|a| / (J h)`` steps with none (``docs/tracker.md``, section 2, "Rounding")."""
    return bool(_kernel.admitted(float(v), float(a), float(v_lo), float(v_hi), float(a_max), float(j_max),
                                 float(step)))
