"""The tracker's predictor: the rules that set it from the limits, and its order.

The predictor (kernel :mod:`._predictor_kernel`) estimates the target's position, velocity, acceleration and jerk
(order 4, white snap of intensity ``q``) or position, velocity and acceleration (order 3, white jerk; the jerk
estimate 0), with the noise given or estimated online from third differences; an innovation gate rejects outliers.
Its bandwidth ``omega_e = (q / (R dt))^(1 / (2 order))`` follows the noise. ``docs/tracker.md``, section 4.

Two predictors share the start-up, the noise estimate and the gate: ``"bank"`` (after the start-up, a bank of
steady white-jerk Kalman filters over log-spaced bandwidths mixed by their innovation likelihood, :mod:`.bank`: it
learns the target's agility and reports its uncertainty; the default since session 4's gate on clean records) and
``"fading"`` (0.2's fading-memory gains at the bandwidth the limits and the noise set, order 3 or 4). The C core
mirrors both bit for bit and follows :data:`PREDICTOR` (``RS_TRK_DEFAULT_BANK``, c/gen_layout.py). A third,
``"adaptive"`` (opt-in, Python only), runs the bank's paths with ONE filter whose bandwidth is adapted online
(:mod:`.adaptive`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..._validation import choice
from ...errors import InputError

__all__ = ["NoiseStd", "Predictor", "PREDICTOR", "PREDICTORS", "check_predictor", "SNAP_SCALE", "JERK_SCALE", "PREDICTOR_ORDER", "GATE_SIGMAS", "ACCEPT_AFTER", "NOISE_CLIP",
           "NOISE_TIME", "WARMUP_SAMPLES", "SIGMA_FLOOR", "check_order", "BANK_ORDER", "ADAPTIVE_ORDER",
           "runs_bank"]

NoiseStd = float | Literal["auto"]
Predictor = Literal["bank", "fading", "adaptive"]

PREDICTORS = ("bank", "fading", "adaptive")
PREDICTOR = "bank"              # the default predictor (docs/tracker.md, section 4)

SNAP_SCALE = 3e-3               # white-snap intensity of the order-4 predictor: q = 3e-3 J^3 / A
JERK_SCALE = SNAP_SCALE / 16.0  # white-jerk intensity of the order-3 predictor: q = JERK_SCALE J A (the same omega_e
                                # as order 4's where that equals the tracker's bandwidth 4 J / A: q3 = q4 (A / 4J)^2)
PREDICTOR_ORDER = 4             # the fading predictor's default order (position .. jerk); 3: position .. acceleration
BANK_ORDER = 3                  # the bank's members and its start-up: position .. acceleration (white jerk)
ADAPTIVE_ORDER = 3              # the adapted predictor's default order (3 or 4; :mod:`.adaptive`)
GATE_SIGMAS = 5.0               # an innovation beyond 5 of its standard deviations is an outlier ...
ACCEPT_AFTER = 1                # ... unless the previous sample was one too (then: a real step)
NOISE_CLIP, NOISE_TIME, WARMUP_SAMPLES = 3.0, 1.5, 20
_BETA = 0.9946287364000004      # E[min(chi2_1, 9 beta)] = beta: the clipped EWMA is consistent
SIGMA_FLOOR = 1e-12             # relative floor of the noise estimate (rounding of the samples)


def check_order(order) -> int:
    """The predictor's order, 3 or 4 (else a one-line :class:`InputError`)."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or int(order) not in (3, 4):
        raise InputError(f"order must be 3 or 4 (the predictor's states: position .. acceleration or .. jerk), "
                         f"got {order!r}")
    return int(order)


def check_predictor(predictor, order) -> tuple[Predictor, int]:
    """The predictor and its order: ``"bank"`` (order 3, its members' model), ``"fading"`` (order 3 or 4, default
    4) or ``"adaptive"`` (order 3 or 4, default 3); ``predictor=None`` is :data:`PREDICTOR` unless an ``order`` is given (then 0.2's fading predictor of that
    order, as 0.2 read ``order``); a one-line :class:`InputError` otherwise."""
    if predictor is None:
        predictor = PREDICTOR if order is None else "fading"
    if predictor == "fading" and order is None:
        order = PREDICTOR_ORDER
    if predictor not in PREDICTORS:
        raise InputError(f"predictor must be 'bank' (the default: Kalman filters that learn the target's agility), "
                         f"'fading' (0.2's fading-memory gains) or 'adaptive' (one Kalman filter whose agility is "
                         f"adapted), got {predictor!r}")
    if predictor == "adaptive":
        return "adaptive", ADAPTIVE_ORDER if order is None else check_order(order)
    if predictor == "bank":
        if order is not None and check_order(order) != BANK_ORDER:
            raise InputError(f"order {order!r} needs predictor='fading': the bank's filters are of order 3 "
                             "(position, velocity, acceleration)")
        return "bank", BANK_ORDER
    return "fading", PREDICTOR_ORDER if order is None else check_order(order)


def check_bank_option(name: str, value, choices: tuple[str, ...], predictor: str, why: str) -> str:
    """An option of the tracker's that only the bank serves: ``value`` one of ``choices`` (the first: off, the
    default), any other than the first with ``predictor="bank"`` (``why`` says what it reads of the bank); else a
    one-line :class:`InputError` saying what to do."""
    value = choice(name, value, choices)
    if value != choices[0] and predictor != "bank":
        raise InputError(f"{name}={value!r} needs predictor='bank' ({why}), got predictor={predictor!r}")
    return value


def runs_bank(predictor) -> bool:
    """Whether the predictor runs the bank's paths after the start-up (the mixture's estimate and std, the band rule,
    the gate on clean records): ``"bank"`` and ``"adaptive"`` (its one filter in the bank's place)."""
    return predictor in ("bank", "adaptive")
