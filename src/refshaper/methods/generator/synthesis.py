"""Gain synthesis (32)-(36): gains of the generator (30) from the limits of a vehicle.

The procedure follows Section 3.2.1:

1. ``k2`` in ``(4.4 / (V_bar - X2), k2_bar(U_bar)]``, eq. (33); ``k2_bar`` is derived in ``docs/k2_bar.md``
   from the bound :meth:`refshaper.Gains.jerk_bound` and the jerk limit :attr:`refshaper.Bounds.jerk_max`.
2. ``m1`` in ``(2.75/k2 + 1.25 X2, 1.25 V_bar - 2.75/k2]``, eq. (34); to minimise the tracking error (36)
   the paper takes the lower end plus a small ``alpha``.
3. ``k1`` in ``(0, 6 g U / (m1 (V_bar + X2)))`` and ``m2`` in ``(0.625 m1 k1 X2, 3.75 g U - 0.625 m1 k1 V_bar]``,
   eq. (35).

What is guaranteed analytically, once these hold: the stabilisation conditions (27) and the bounds
(29) ``||x2|| <= V_bar`` and (31) ``||dx2/dt|| <= 3 g U``, for a reference whose speed stays within ``X2``
and with the initial state (28). The jerk bound behind ``k2_bar`` is sufficient, not necessary, and the
step from jerk to overload rate neglects the rotation of ``B`` (``docs/k2_bar.md``); the rate constraint
is therefore checked on simulated runs (:mod:`refshaper.methods.generator.constraints`), not only promised.

Two guarantees (``synthesize(bounds, guarantee=...)``):

* ``"any_input"`` (the default): (29) ``||x2|| <= V_bar`` and (31) ``||dx2/dt|| <= 3 g U`` hold for *every*
  input sequence (steps, noise, outliers, speeds above ``X2``) and every initial ``|x2(0)| <= V_bar``, with
  the Euler scheme at a step ``h <= 2 / (m1 k1 + m2 k2)``. The conditions (``docs/k2_bar.md``, section 7)
  replace the upper ends of (34) and (35): ``m1 <= V_bar`` and ``m2 + 0.5 m1 k1 V_bar <= 3 g U``; the
  lower ends (27), which make the generator track a reference within ``X2``, and (33) stay.
* ``"paper"``: (32)-(35) as printed, whose bounds hold only for references inside the premise (17).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..._validation import positive_finite
from .bounds import Bounds
from ...constants import GRAVITY
from ...errors import BoundsError, InputError
from .gains import Gains
from ...contract.integrators import default_step
from .steady_state import ramp_tracking_error

__all__ = ["synthesize", "k2_bar", "k2_min", "check_gains", "any_input_step", "Inequality", "GUARANTEES"]

#: The guarantees :func:`synthesize` can build gains for.
GUARANTEES = ("any_input", "paper")
Guarantee = Literal["any_input", "paper"]


def _guarantee(guarantee: str) -> str:
    if guarantee not in GUARANTEES:
        raise BoundsError(f"guarantee must be 'any_input' or 'paper', got {guarantee!r}")
    return guarantee


def any_input_step(gains: Gains) -> float:
    """Largest Euler step for which (29), (31) hold for any input under the ``"any_input"`` conditions: ``2/(m1 k1 + m2 k2)``.

    One Euler step maps ``x2 -> x2 - h (m2 sigma(k2 e2) + 0.5 m1 k1 Lambda1 x2)``; with this step the map is
    non-decreasing in ``x2`` for every value of the input, so it maps ``[-V_bar, V_bar]`` into itself
    (``docs/k2_bar.md``, section 7).

    Examples
    --------
    >>> round(any_input_step(Gains(4, 4, 22, 10)), 6)   # (39): 2 / (16 + 220)
    0.008475
    """
    return 2.0 / (gains.m1 * gains.k1 + gains.m2 * gains.k2)


@dataclass(frozen=True)
class Inequality:
    """One inequality of (27), (32)-(35) evaluated for a gain set: ``lower < value <= upper``."""

    label: str
    lower: float
    value: float
    upper: float
    holds: bool

    def __str__(self) -> str:
        mark = "ok" if self.holds else "FAILS"
        return f"{self.label}: {self.lower:.6g} < {self.value:.6g} <= {self.upper:.6g}  [{mark}]"


def k2_min(bounds: Bounds, guarantee: Guarantee = "any_input") -> float:
    """Lower end of (33): ``k2 > 4.4 / (V_bar - X2)``; under ``"any_input"`` ``k2 > 2.75 / (V_bar - 1.25 X2)``.

    Both are where the interval of ``m1`` becomes non-empty: (34), or ``(2.75/k2 + 1.25 X2, V_bar]``.
    """
    if _guarantee(guarantee) == "paper":
        return 4.4 / (bounds.v_max - bounds.ref_speed_max)
    if not bounds.ref_speed_max < 0.8 * bounds.v_max:
        raise BoundsError(
            f"guarantee='any_input' needs ref_speed_max X2 < 0.8 v_max (from (27) m1 > 2.75/k2 + 1.25 X2 and "
            f"m1 <= V_bar), got X2 = {bounds.ref_speed_max:g}, V_bar = {bounds.v_max:g}: lower ref_speed_max to "
            f"below {0.8 * bounds.v_max:g}, raise v_max, or use guarantee='paper'")
    return 2.75 / (bounds.v_max - 1.25 * bounds.ref_speed_max)


def _m1_interval(bounds: Bounds, k2: float, guarantee: str) -> tuple[float, float]:
    lo = 2.75 / k2 + 1.25 * bounds.ref_speed_max
    hi = 1.25 * bounds.v_max - 2.75 / k2 if guarantee == "paper" else bounds.v_max
    return lo, hi


def _dependent_gains(bounds: Bounds, k2: float, alpha: float, k1_fraction: float, m2_fraction: float,
                     overload_norm: str = "paper", guarantee: str = "paper") -> Gains:
    """m1 (lower end of its interval + alpha), then k1 and m2, for a given k2.

    ``"paper"``: (34), (35), written for the budget ``A = 3 g U`` (``6 g U = 2 A``, ``3.75 g U = 1.25 A``).
    ``"any_input"``: ``m1`` in ``(2.75/k2 + 1.25 X2, V_bar]``, ``k1 < 2 A / (m1 (V_bar + 1.25 X2))`` and
    ``m2`` in ``(0.625 m1 k1 X2, A - 0.5 m1 k1 V_bar]`` (``docs/k2_bar.md``, section 7).
    """
    vb, x2 = bounds.v_max, bounds.ref_speed_max
    acc = bounds.accel_budget(overload_norm)
    m1_lo, m1_hi = _m1_interval(bounds, k2, guarantee)
    m1 = m1_lo + alpha
    if m1 > m1_hi:  # alpha too large for a k2 this close to k2_min: take the middle of the interval
        m1 = 0.5 * (m1_lo + m1_hi)
    if guarantee == "paper":
        k1 = k1_fraction * 2.0 * acc / (m1 * (vb + x2))
        m2_hi = 1.25 * acc - 0.625 * m1 * k1 * vb
    else:
        k1 = k1_fraction * 2.0 * acc / (m1 * (vb + 1.25 * x2))
        m2_hi = acc - 0.5 * m1 * k1 * vb
    m2_lo = 0.625 * m1 * k1 * x2
    m2 = m2_lo + m2_fraction * (m2_hi - m2_lo)
    try:
        return Gains(m1=m1, k1=k1, m2=m2, k2=k2)
    except (BoundsError, InputError) as exc:  # the formulas over- or underflowed: limits no vehicle has
        raise BoundsError(f"{bounds} are beyond what the synthesis computes in floating point ({exc} for k2 = {k2:g}): "
                          "give limits in SI units of a real vehicle") from None


def k2_bar(bounds: Bounds, *, alpha: float = 0.05, k1_fraction: float = 0.9, m2_fraction: float = 0.5,
           overload_norm: str = "paper", guarantee: Guarantee = "any_input") -> float:
    """Largest ``k2`` for which the jerk bound of the resulting gains stays within ``g U_bar / sqrt(3)``.

    The paper names ``k2_bar(U_bar)`` in (33) without deriving it. With m1, k1, m2 chosen from k2 by the
    rules of :func:`synthesize`, the bound ``J(k2)`` of :meth:`Gains.jerk_bound` is evaluated on a
    logarithmic grid and the last crossing of ``J = jerk_max`` is refined by bisection.

    Returns ``nan`` when no ``k2`` above :func:`k2_min` satisfies the jerk limit. ``guarantee`` selects the
    rules of ``m1``, ``k1``, ``m2`` (:func:`synthesize`).
    """
    lo = k2_min(bounds, guarantee)
    jmax = bounds.jerk_max

    def ok(k2: float) -> bool:
        g = _dependent_gains(bounds, k2, alpha, k1_fraction, m2_fraction, overload_norm, guarantee)
        return g.jerk_bound(bounds.ref_speed_max) <= jmax

    grid = lo * np.logspace(1e-9, 9, 600)
    feasible = np.array([ok(float(k)) for k in grid])
    if not feasible.any():
        return math.nan
    i = int(np.flatnonzero(feasible)[-1])
    if i == grid.size - 1:
        return float(grid[-1])
    a, b = float(grid[i]), float(grid[i + 1])
    for _ in range(80):
        mid = 0.5 * (a + b)
        a, b = (mid, b) if ok(mid) else (a, mid)
    return a


#: (k1_fraction, m2_fraction) pairs tried in order by :func:`synthesize` when neither is given.
_AUTO_FRACTIONS = [(0.9, 0.5)] + [(f, 0.05) for f in (0.9, 0.5, 0.25, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001)]


def synthesize(
    bounds: Bounds,
    *,
    k2: float | None = None,
    alpha: float = 0.05,
    k1_fraction: float | None = None,
    m2_fraction: float | None = None,
    overload_norm: str = "paper",
    guarantee: Guarantee = "any_input",
) -> Gains:
    """Gains (m1, k1, m2, k2) from the vehicle's limits, minimising the tracking error (36).

    Parameters
    ----------
    bounds : Bounds
        The vehicle's limits and the reference speed bound X2.
    guarantee : {"any_input", "paper"}
        ``"any_input"`` (default): gains for which ``||x2|| <= V_bar`` and ``||dx2/dt|| <= 3 g U`` hold for every
        input sequence and every initial ``|x2(0)| <= V_bar`` (Euler steps no longer than
        :func:`any_input_step`; module docstring). ``"paper"``: (32)-(35) as printed, whose bounds hold for
        references within ``X2`` only (the reproduction uses these).
    k2 : float, optional
        Take this ``k2`` instead of ``k2_bar(U_bar) - alpha``. It is checked against (33); the jerk limit is
        then reported by :func:`check_gains` but not enforced.
    alpha : float
        The "positive small constant" of the text after (36).
    k1_fraction : float, optional
        ``k1`` as a fraction, in (0, 1), of its upper bound in (35). The tracking error shrinks as k1 grows.
    m2_fraction : float, optional
        Position of ``m2`` in its interval (35), in (0, 1]: 1 uses the whole acceleration budget 3 g U.
        When neither fraction is given, the pair (0.9, 0.5) is tried first; if the overload-rate limit
        U_bar leaves (33) without solution, k1 and m2 are lowered step by step (smaller corrective
        actions, a slower but admissible generator) and the first pair that admits (33) is kept.
    overload_norm : {"paper", "strict"}
        The acceleration budget of (32)-(35) (:meth:`Bounds.accel_budget`): the paper's ``3 g U``, or
        ``g (U - 1) / sqrt(3)``, which also guarantees that the overload needed to fly the reference,
        ``||B^T (dx2 - a g)|| / g``, stays within ``U`` (the paper's budget does not, see ``docs/k2_bar.md``).

    Raises
    ------
    BoundsError
        When (33) has no solution: the message names the limit to change.

    Examples
    --------
    >>> b = Bounds(v_max=5.0, overload_max=2.0, overload_rate_max=2000.0, ref_speed_max=2.0)
    >>> g = synthesize(b)
    >>> all(i.holds for i in check_gains(g, b, jerk=True))
    True
    """
    if not isinstance(bounds, Bounds):
        raise BoundsError(f"synthesize needs a Bounds object, got {type(bounds).__name__}")
    alpha = positive_finite("alpha", alpha, error=BoundsError)
    for name, v in (("k1_fraction", k1_fraction), ("m2_fraction", m2_fraction)):
        if v is None:
            continue
        v = positive_finite(name, v, error=BoundsError)
        if v > 1.0 or (name == "k1_fraction" and v == 1.0):
            raise BoundsError(f"{name} must lie in (0, 1{']' if name == 'm2_fraction' else ')'}, got {v:g}")
    _guarantee(guarantee)
    kmin = k2_min(bounds, guarantee)
    kmin_text = "4.4/(V_bar - X2)" if guarantee == "paper" else "2.75/(V_bar - 1.25 X2)"
    auto = k2 is None and k1_fraction is None and m2_fraction is None
    if auto:
        for k1f, m2f in _AUTO_FRACTIONS:
            kbar = k2_bar(bounds, alpha=alpha, k1_fraction=k1f, m2_fraction=m2f, overload_norm=overload_norm,
                          guarantee=guarantee)
            if math.isfinite(kbar) and kbar - alpha > kmin:
                gains = _dependent_gains(bounds, _below_k2_bar(bounds, kbar, alpha, k1f, m2f, overload_norm, guarantee),
                                         alpha, k1f, m2f, overload_norm, guarantee)
                _warn_step(gains, guarantee)
                if k1f <= 0.1:  # a tenth of the admissible slope or less: say so
                    warnings.warn(
                        f"overload_rate_max U_bar = {bounds.overload_rate_max:g} only admits (33) with k1 at "
                        f"{k1f:g} of its bound (35) and m2 near its lower end: the generator is slow "
                        f"(steady lag on a ramp at X2: {abs(ramp_tracking_error(gains, bounds.ref_speed_max)[0]):.3g} m); "
                        "raise overload_rate_max for a tighter reference", RuntimeWarning, stacklevel=2)
                return gains
    k1_fraction = 0.9 if k1_fraction is None else k1_fraction
    m2_fraction = 0.5 if m2_fraction is None else m2_fraction
    if k2 is None:
        kbar = k2_bar(bounds, alpha=alpha, k1_fraction=k1_fraction, m2_fraction=m2_fraction,
                      overload_norm=overload_norm, guarantee=guarantee)
        if not math.isfinite(kbar) or kbar - alpha <= kmin:
            # the smallest overload rate that would admit k2 just above k2_min
            k1f, m2f = _AUTO_FRACTIONS[-1] if auto else (k1_fraction, m2_fraction)
            g_min = _dependent_gains(bounds, kmin * (1 + 1e-6) + alpha, alpha, k1f, m2f, overload_norm, guarantee)
            need = _round_up(g_min.jerk_bound(bounds.ref_speed_max) * math.sqrt(3.0) / GRAVITY)
            if not math.isfinite(need):
                raise BoundsError(f"{bounds} are beyond what the synthesis computes in floating point (the jerk bound "
                                  "overflows): give limits in SI units of a real vehicle")
            raise BoundsError(
                f"(33) has no solution: k2_bar(U_bar) must exceed {kmin_text} = {kmin:.4g}, but with "
                f"overload_rate_max U_bar = {bounds.overload_rate_max:g} it is {kbar:.4g}; raise overload_rate_max "
                f"to at least {need:.4g}, lower overload_max or ref_speed_max, or give k2 explicitly"
            )
        k2 = _below_k2_bar(bounds, kbar, alpha, k1_fraction, m2_fraction, overload_norm, guarantee)
    else:
        k2 = positive_finite("k2", k2, error=BoundsError)
        if not k2 > kmin:
            raise BoundsError(
                f"(33) fails: k2 = {k2:g} must exceed {kmin_text} = {kmin:.4g}; raise k2 or v_max"
            )
    gains = _dependent_gains(bounds, k2, alpha, k1_fraction, m2_fraction, overload_norm, guarantee)
    _warn_step(gains, guarantee)
    return gains


def _below_k2_bar(bounds: Bounds, kbar: float, alpha: float, k1_fraction: float, m2_fraction: float,
                  overload_norm: str, guarantee: str) -> float:
    """``k2 = k2_bar - alpha`` (the text after (36)), the margin halved until the jerk bound (33) holds at it.

    :func:`k2_bar` is the last crossing of ``J(k2) = g U_bar / sqrt 3``; ``J`` need not be monotone below it (the
    rules give ``m1`` from ``k2``), so where ``alpha`` is not small against ``k2_bar`` the gains at ``k2_bar - alpha``
    can break (33) (found by Hypothesis: ``Bounds(47.25, 0.28515625, 0.34598916608699326, 13.658203125)``, ``k2_bar``
    0.2255, the jerk bound 1.9628 > 1.95762 at ``k2_bar - 0.05``). Where it holds (every case before) ``k2`` is
    ``k2_bar - alpha`` exactly; ``k2_bar`` itself satisfies (33) by construction, so the halving ends."""
    jmax = bounds.jerk_max
    margin = alpha
    for _ in range(60):
        k2 = kbar - margin
        g = _dependent_gains(bounds, k2, alpha, k1_fraction, m2_fraction, overload_norm, guarantee)
        if g.jerk_bound(bounds.ref_speed_max) <= jmax:
            return k2
        margin *= 0.5
    return kbar


def _round_up(x: float, digits: int = 4) -> float:
    """``x`` rounded up to ``digits`` significant digits, so that an "at least" printed with ``:.4g`` is enough.

    >>> f"{_round_up(1.0000312):.4g}", f"{_round_up(0.12341):.4g}"
    ('1.001', '0.1235')
    """
    if not (math.isfinite(x) and x > 0.0):
        return x
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.ceil(x / scale - 1e-9) * scale


def _warn_step(gains: Gains, guarantee: str) -> None:
    h = any_input_step(gains)
    if guarantee == "any_input" and h < default_step("euler"):
        warnings.warn(f"the any-input guarantee of {gains} needs Euler steps of at most {h:.3g} s, shorter than "
                      f"the default {default_step('euler'):g} s: pass step={h:.3g} (or less) to the generator",
                      RuntimeWarning, stacklevel=3)


def check_gains(gains: Gains, bounds: Bounds, *, jerk: bool = False, overload_norm: str = "paper",
                guarantee: Guarantee = "any_input") -> list[Inequality]:
    """Evaluate the conditions of ``guarantee`` for ``gains`` (and, with ``jerk=True``, the jerk limit behind (33)).

    ``"paper"``: (27) and (32)-(35). ``"any_input"``: (27) (tracking of a reference within ``X2``) and the two
    conditions that make (29) and (31) hold for any input, ``m1 <= V_bar`` and ``m2 + 0.5 m1 k1 V_bar <= A``
    (``docs/k2_bar.md``, section 7). Returns one :class:`Inequality` per condition; a condition fails when
    ``holds`` is False.
    """
    _guarantee(guarantee)
    vb, x2 = bounds.v_max, bounds.ref_speed_max
    acc = bounds.accel_budget(overload_norm)
    paper = overload_norm == "paper"
    two_a, a125, a1 = ("6 g U", "3.75 g U", "3 g U") if paper else ("2 A", "1.25 A", "A = g (U - 1)/sqrt 3")
    m1, k1, m2, k2 = gains.m1, gains.k1, gains.m2, gains.k2
    inf = math.inf
    rows = [
        ("(27) m2 > 0.625 m1 k1 X2", 0.625 * m1 * k1 * x2, m2, inf),
        ("(27) m1 > 2.75/k2 + 1.25 X2", 2.75 / k2 + 1.25 * x2, m1, inf),
    ]
    if guarantee == "paper":
        rows += [
            ("(33) k2 > 4.4/(V_bar - X2)", 4.4 / (vb - x2), k2, inf),
            ("(34) 2.75/k2 + 1.25 X2 < m1 <= 1.25 V_bar - 2.75/k2", 2.75 / k2 + 1.25 * x2, m1, 1.25 * vb - 2.75 / k2),
            (f"(35) 0 < k1 < {two_a} / (m1 (V_bar + X2))", 0.0, k1, 2.0 * acc / (m1 * (vb + x2))),
            (f"(35) 0.625 m1 k1 X2 < m2 <= {a125} - 0.625 m1 k1 V_bar", 0.625 * m1 * k1 * x2, m2,
             1.25 * acc - 0.625 * m1 * k1 * vb),
            ("(29) ||x2|| bound 2.2/k2 + 0.8 m1 <= V_bar", 0.0, gains.speed_bound(), vb),
            (f"(31) ||dx2|| bound <= {a1}", 0.0, gains.accel_bound(), acc),
        ]
    else:
        rows += [
            ("(any input) m1 <= V_bar, so ||x2|| <= V_bar", 0.0, m1, vb),
            (f"(any input) m2 + 0.5 m1 k1 V_bar <= {a1}, so ||dx2|| <= {a1}", 0.0, m2 + 0.5 * m1 * k1 * vb, acc),
        ]
    if jerk:
        rows.append(("(33) jerk bound <= g U_bar / sqrt 3", 0.0, gains.jerk_bound(x2), bounds.jerk_max))
    out = []
    for label, lo, val, hi in rows:
        strict_hi = label.startswith("(35) 0 < k1")
        holds = (val > lo) and (val < hi if strict_hi else val <= hi * (1 + 1e-12))
        out.append(Inequality(label, lo, val, hi, bool(holds)))
    return out
