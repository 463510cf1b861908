"""Constraint checks a user can run on any result: the bounds (29), (31) and the design limits (18).

For a generator run the checks read ``x2`` and ``dx2`` directly. The overload a vehicle would need to fly
the generated reference exactly is ``w = B^T(theta, Psi) (dx2 - a g) / g`` (the analogue of ``u`` in (16)),
with ``theta, Psi`` recovered from ``x2`` by (7); its rate and the jerk are taken by finite differences
over the samples. For a closed-loop run the actual control ``u`` is checked as well.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from .bounds import Bounds
from ...constants import A_GRAVITY, GRAVITY
from ...errors import InputError
from .gains import Gains
from ...limits import LIMIT_RTOL, peak
from .synthesis import any_input_step, check_gains

__all__ = ["Check", "ConstraintReport", "check_run", "implied_overload"]


@dataclass(frozen=True)
class Check:
    """One checked constraint: the worst value seen, its limit and when it occurred."""

    name: str
    equation: str
    worst: float
    limit: float
    at_time: float
    holds: bool
    kind: str  # "guaranteed" (a bound of the gains' own analysis) or "design" (a vehicle limit)
    #: Why this run's gains guarantee the limit for this run's input, or "" when it is only checked.
    guaranteed_by: str = ""

    def as_dict(self) -> dict:
        return {"name": self.name, "equation": self.equation, "worst": self.worst, "limit": self.limit,
                "at_time": self.at_time, "holds": self.holds, "kind": self.kind, "guaranteed_by": self.guaranteed_by}


@dataclass(frozen=True)
class ConstraintReport:
    """All checks of one run."""

    checks: tuple[Check, ...]

    @property
    def all_hold(self) -> bool:
        return all(c.holds for c in self.checks)

    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.holds]

    def as_dict(self) -> dict:
        return {"all_hold": self.all_hold, "checks": [c.as_dict() for c in self.checks]}

    def __str__(self) -> str:
        rows = [f"{'ok ' if c.holds else 'FAIL'} {c.name} {c.equation}: worst {c.worst:.4g} (t={c.at_time:.4g}) "
                f"limit {c.limit:.4g} [{'guaranteed: ' + c.guaranteed_by if c.guaranteed_by else 'checked only'}]"
                for c in self.checks]
        return "\n".join(rows)


def implied_overload(x2: np.ndarray, dx2: np.ndarray, g: float = GRAVITY) -> np.ndarray:
    """Overload ``w = B^T (dx2 - a g)/g`` a vehicle needs to fly ``(x2, dx2)`` exactly; shape (n, 3).

    The angles come from ``x2`` by (7) (``Psi = atan2(-x23, x21)``); where ``x2`` has no horizontal part the
    flight-path angle is undefined and the previous one is kept (0 before the first defined one).
    """
    x2 = np.asarray(x2, float)
    dx2 = np.asarray(dx2, float)
    if x2.ndim != 2 or x2.shape[1] != 3 or dx2.shape != x2.shape:
        raise InputError("implied_overload needs x2 and dx2 of shape (n, 3)")
    V = np.sqrt(np.sum(x2 * x2, axis=1))
    defined = (V > 0) & ((x2[:, 0] != 0) | (x2[:, 2] != 0))
    idx = np.where(defined, np.arange(x2.shape[0]), -1)
    np.maximum.accumulate(idx, out=idx)  # index of the last defined sample, -1 if none yet
    safe_v = np.where(V > 0, V, 1.0)
    theta = np.where(defined, np.arcsin(np.clip(x2[:, 1] / safe_v, -1.0, 1.0)), 0.0)
    psi = np.where(defined, np.arctan2(-x2[:, 2], x2[:, 0]), 0.0)
    theta = np.where(idx >= 0, theta[np.maximum(idx, 0)], 0.0)
    psi = np.where(idx >= 0, psi[np.maximum(idx, 0)], 0.0)
    v = (dx2 - A_GRAVITY * g) / g
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    # rows of B^T are the columns of B (6)
    w = np.empty_like(x2)
    w[:, 0] = ct * cp * v[:, 0] + st * v[:, 1] - ct * sp * v[:, 2]
    w[:, 1] = -st * cp * v[:, 0] + ct * v[:, 1] + st * sp * v[:, 2]
    w[:, 2] = sp * v[:, 0] + cp * v[:, 2]
    return w


def _worst(name, equation, values, t, limit, kind, *, rate: bool = False, basis: str = "") -> Check:
    worst, k = peak(values, t, of_rate=rate)
    return Check(name, equation, worst, float(limit), float(t[k]), bool(worst <= limit * (1 + LIMIT_RTOL)), kind,
                 basis)


def _generator_input(result) -> np.ndarray | None:
    """The signal the generator integrated: the pre-filter's state in a closed loop with one, else the input."""
    info = getattr(result, "info", {}) or {}
    if info.get("prefilter_time_constant"):
        return getattr(result, "tau1", None)
    return getattr(result, "chi", None)


def guarantee_basis(result, gains: Gains, bounds: Bounds | None) -> tuple[str, str]:
    """Why ``gains`` guarantee the speed and acceleration bounds for this run: ``(any_input, admissible)`` texts.

    ``any_input``: the conditions of ``synthesize(..., guarantee="any_input")`` hold for ``bounds`` and the run
    integrated with Euler at a step within :func:`refshaper.methods.generator.synthesis.any_input_step` (``docs/k2_bar.md``, 7).
    ``admissible``: (27) holds and the run's input stayed within ``X2`` between samples, the premise of (29), (31).
    Empty strings where the premise fails (the bound is then only checked).
    """
    info = getattr(result, "info", {}) or {}
    scheme = info.get("integration", info.get("method"))
    step = info.get("step")
    any_input = ""
    if bounds is not None and scheme == "euler" and step is not None:
        rows = check_gains(gains, bounds, guarantee="any_input")
        if all(r.holds for r in rows[2:]) and step <= any_input_step(gains) * (1 + 1e-12):
            any_input = (f"any input (m1 <= V_bar, m2 + 0.5 m1 k1 V_bar <= A, Euler step {step:.3g} s <= "
                         f"{any_input_step(gains):.3g} s)")
    admissible = ""
    chi = _generator_input(result)
    if bounds is not None and chi is not None and len(chi) > 1 and not gains.check(bounds.ref_speed_max):
        t = np.asarray(result.t, float)
        speed = float(np.max(np.abs(np.diff(np.asarray(chi, float), axis=0)) / np.diff(t)[:, None]))
        if speed <= bounds.ref_speed_max * (1 + 1e-9):
            admissible = f"admissible input (its speed {speed:.3g} <= X2 = {bounds.ref_speed_max:g}, (27) holds)"
    return any_input, admissible


def check_run(result, *, bounds: Bounds | None = None, gains: Gains | None = None) -> ConstraintReport:
    """Check a generator's :class:`~refshaper.contract.series.Series` or a :class:`~refshaper.vehicles.closed_loop.ClosedLoopResult`.

    Every check says whether this run's gains *guarantee* it for this run's input (``Check.guaranteed_by``: for
    any input, or for an input within the premise (17) of the paper's analysis) or whether it is only checked.

    Parameters
    ----------
    result
        Any object with arrays ``t``, ``x2``, ``dx2`` (and ``u`` for a closed loop).
    bounds : Bounds, optional
        Vehicle limits for the design checks (18): ``||x2|| <= V_bar``, ``||dx2|| <= 3 g U``,
        ``||w|| <= U``, ``||dw/dt|| <= U_bar``, jerk ``<= g U_bar / sqrt 3``.
    gains : Gains, optional
        For the guaranteed bounds (29) and (31); taken from ``result.gains``/``result.info`` when present.

    Examples
    --------
    >>> import numpy as np
    >>> from refshaper import Bounds, Gains, generate
    >>> from refshaper.references import paper_polyline
    >>> t = np.arange(0, 25, 1e-3)
    >>> res = generate(Gains(4, 4, 22, 10), paper_polyline(t), dt=1e-3)
    >>> rep = check_run(res, bounds=Bounds(4.0, 2.0, 800.0, 2.0))
    >>> [c.name for c in rep.checks if not c.holds]   # see docs/k2_bar.md: (31) does not imply ||w|| <= U
    ['overload']
    """
    t = np.asarray(result.t, float)
    # a mission's SmoothResult names them velocity / acceleration (its x2 / dx2 are deprecated aliases)
    x2 = np.asarray(result.velocity if hasattr(result, "velocity") else result.x2, float)
    dx2 = np.asarray(result.acceleration if hasattr(result, "acceleration") else result.dx2, float)
    if gains is None:
        gains = getattr(result, "gains", None) or getattr(result, "info", {}).get("gains")
    checks: list[Check] = []
    any_input, admissible = ("", "") if gains is None else guarantee_basis(result, gains, bounds)
    if gains is not None:
        checks.append(_worst("speed", "(29) ||x2|| <= 2.2/k2 + 0.8 m1", x2, t, gains.speed_bound(), "guaranteed",
                             basis=admissible))
        checks.append(_worst("acceleration", "(31) ||dx2|| <= 0.8 m2 + 0.5 m1 k1 (2.2/k2 + 0.8 m1)", dx2, t,
                             gains.accel_bound(), "guaranteed", basis=admissible))
    if bounds is not None:
        paper = bool(admissible) and gains is not None and all(
            r.holds for r in check_gains(gains, bounds, guarantee="paper"))
        basis = any_input or (admissible + ", (32)-(35) hold" if paper else "")
        checks.append(_worst("speed", "(18) ||x2|| <= V_bar", x2, t, bounds.v_max, "design", basis=basis))
        checks.append(_worst("acceleration", "(18) ||dx2|| <= 3 g U", dx2, t, bounds.accel_max, "design",
                             basis=basis))
        if t.size > 2:
            jerk_basis = (admissible + f", jerk bound J = {gains.jerk_bound(bounds.ref_speed_max):.4g} <= g U_bar/sqrt 3"
                          if admissible and gains is not None
                          and gains.jerk_bound(bounds.ref_speed_max) <= bounds.jerk_max else "")
            checks.append(_worst("jerk", "(33) ||d dx2/dt|| <= g U_bar / sqrt 3", dx2, t, bounds.jerk_max, "design",
                                 rate=True, basis=jerk_basis))
        if x2.shape[1] == 3:
            w = implied_overload(x2, dx2)
            checks.append(_worst("overload", "(18) ||w|| <= U", w, t, bounds.overload_max, "design"))
            if t.size > 2:
                checks.append(_worst("overload rate", "(18) ||dw/dt|| <= U_bar", w, t, bounds.overload_rate_max,
                                     "design", rate=True))
        u = getattr(result, "u", None)
        if u is not None:
            u = np.asarray(u, float)
            checks.append(_worst("control", "(14) ||u|| <= U", u, t, bounds.overload_max, "design"))
            if t.size > 2:
                checks.append(_worst("control rate", "(14) ||du/dt|| <= U_bar", u, t, bounds.overload_rate_max,
                                     "design", rate=True))
    if not checks:
        raise InputError("check_run needs gains (for (29), (31)) or bounds (for (18)), or a result that carries gains")
    return ConstraintReport(tuple(checks))


