"""One tuning procedure for every method: same objective, same budget, same training signal; limits as constraints.

Procedure (for each method, scenario and seed):

1. The candidates are the method's default parameters followed by ``budget - 1`` draws from its search space
   (:data:`SEARCH_SPACES`; log-uniform for scale parameters), from ``np.random.default_rng([seed, 7, k])`` with
   ``k`` the method's index, so every method gets the same number of evaluations.
2. Each candidate runs (batch face) on the scenario's *training twin* (:attr:`Scenario.training`: another noise
   draw, another polyline, other phases, or the first half of a real record).
3. **Limits are constraints**: a candidate whose velocity, acceleration or jerk breaks the scenario's limits
   (:attr:`Scenario.limits`, counted by :func:`refshaper.limits.exceedances` on the scored samples; the jerk is
   :func:`refshaper.limits.rate` of the acceleration) on the training twin is discarded. When every candidate
   breaks a limit, the one with the fewest violating samples is kept and the result says so
   (``Tuned.limits_ok = False``).
4. Among the rest, the smallest objective wins, the same for every method::

       J = rmse_x / (X2 * 1 s) + rmse_dx / X2 + rmse_ddx / A + gamma * TV(ddx) / A

   the RMS errors made dimensionless with the reference's speed bound ``X2`` and the acceleration limit ``A``,
   plus the roughness of the output (total variation of ``ddx`` per sample, :func:`.error_metrics.roughness`),
   weighted as PyNumDiff weights the total variation of its derivative estimate (van Breugel, Kutz and Brunton,
   IEEE Access 2020): ``ln gamma = -1.6 ln f_c - 0.71 ln dt - 5.1``, with ``f_c = 1 Hz`` (the bandwidth of the
   references here) and ``dt`` the median sample period. A missing estimate counts as an error of 1 there.
5. The winner is evaluated on the scenario itself.

The sigmoid generators are tuned *inside* their guaranteed sets: ``k1_fraction`` and ``m2_fraction`` place k1 and
m2 in their intervals, ``m1_margin`` sets ``alpha`` of (36) and ``k2`` lies between the lower end of (33) and
``k2_bar(U_bar)``, for the printed synthesis (``generator``, ``guarantee="paper"``) and the any-input one
(``generator_any``). The tracking generator, the square-root shaper and Ruckig are built on the scenario's limits
per axis, vertical ones included (:meth:`refshaper.limits.Limits.per_axis` of the scenario's signal: the velocity
bounds ``[v_lo, v_hi]``, the acceleration and jerk limits of each axis); their tuning parameters do not loosen them
(Ruckig's ``jerk_fraction`` scales every axis' jerk limit down).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any
from collections.abc import Callable

import numpy as np

from ..errors import RefshaperError
from ..contract import Estimator
from ..methods.lowpass.filters import FilterConstant
from ..limits import exceedances, rate
from ..contract.series import Series
from ..methods.generator.synthesis import Guarantee, k2_bar, k2_min, synthesize
from ..methods.tracker import PREDICTOR_ORDER, NoiseStd, design
from ..methods.tracker.predictor import PREDICTOR
from ..methods.tracker.timed import run_stamped
from . import METHODS, error_metrics
from .entries import estimator_class
from .scenarios import Scenario

__all__ = ["SEARCH_SPACES", "DEFAULTS", "make_estimator", "objective", "violations", "tune", "Tuned",
           "roughness_weight"]


@dataclass(frozen=True)
class Param:
    """One dimension of a search space: ``kind`` "log" or "lin" over ``[lo, hi]``, or "choice" of ``options``.

    ``lo`` and ``hi`` are callables of the scenario (limits and sample period set the scales)."""

    name: str
    kind: str
    lo: Callable[[Scenario], float] | None = None
    hi: Callable[[Scenario], float] | None = None
    options: tuple = ()

    def draw(self, rng: np.random.Generator, sc: Scenario):
        if self.kind == "choice":
            return self.options[int(rng.integers(len(self.options)))]
        assert self.lo is not None and self.hi is not None  # a "log" or "lin" parameter has its range
        lo, hi = self.lo(sc), self.hi(sc)
        if self.kind == "log":
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        return float(rng.uniform(lo, hi))


def _c(v):
    return lambda sc: v


def _amax(sc: Scenario) -> float:
    assert sc.limits is not None  # Scenario.__post_init__ fills it in
    return float(np.min(np.atleast_1d(sc.limits.accel_max)))


def _vmax(sc: Scenario) -> float:
    assert sc.limits is not None  # Scenario.__post_init__ fills it in
    return float(np.min(np.atleast_1d(sc.limits.v_max)))


def _axis_limits(sc: Scenario) -> tuple[tuple[float, ...], ...]:
    """``(v_lo, v_hi, accel_max, jerk_max)`` of the scenario's limits, one value per axis of its signal (tuples)."""
    assert sc.limits is not None  # Scenario.__post_init__ fills it in
    return tuple(tuple(float(v) for v in a) for a in sc.limits.per_axis(sc.signal.shape[1]))


_GENERATOR_SPACE = (Param("k2_position", "lin", _c(0.05), _c(1.0)),
                    Param("k1_fraction", "log", _c(0.01), _c(0.95)),
                    Param("m2_fraction", "log", _c(0.02), _c(1.0)),
                    Param("m1_margin", "log", _c(0.01), _c(1.0)),
                    Param("hold", "choice", options=("zoh", "linear")),
                    Param("prefilter", "choice", options=(False, True)),
                    Param("prefilter_cutoff", "log", _c(1.0), _c(100.0)))

SEARCH_SPACES: dict[str, tuple[Param, ...]] = {
    "generator": _GENERATOR_SPACE,
    "generator_any": _GENERATOR_SPACE,
    "tracker": (Param("noise", "choice", options=("auto", "given")),
                Param("noise_std", "log", lambda sc: 1e-4 * _vmax(sc), lambda sc: 0.3 * _vmax(sc)),
                Param("snap_scale", "log", _c(1e-9), _c(1.0)),
                Param("bandwidth_ratio", "log", _c(0.3), _c(10.0)),
                Param("predictor", "choice", options=("bank", "fading")),
                Param("order", "choice", options=(3, 4))),  # the fading predictor's (the bank's is 3)
    "sqrt_shaper": (Param("feedforward", "choice", options=(True, False)),
                    Param("ff_time_constant", "log", _c(0.01), _c(2.0))),
    "hgo": (Param("bandwidth", "log", _c(0.2), _c(50.0)),),
    "levant": (Param("lipschitz", "log", _c(0.01), _c(1000.0)),
               Param("discretisation", "choice", options=("explicit", "implicit"))),
    "han_td": (Param("r", "log", lambda sc: 0.01 * _amax(sc), lambda sc: 2.0 * _amax(sc)),
               Param("h0_ratio", "log", _c(1.0), _c(100.0))),
    "kalman": (Param("q", "log", _c(1e-4), _c(1e4)), Param("r", "log", _c(1e-5), _c(1.0))),
    "lowpass_fd": (Param("tau", "log", _c(0.01), _c(3.0)),),
    "ruckig": (Param("jerk_fraction", "log", _c(1e-3), _c(1.0)),),
    "ruckig_ff": (Param("jerk_fraction", "log", _c(1e-3), _c(1.0)),
                  Param("ff_time_constant", "log", _c(0.01), _c(2.0))),
}

#: Candidate 0 of every search: the method's defaults (documented in docs/baselines.md).
DEFAULTS: dict[str, Callable[[Scenario], dict]] = {
    "generator": lambda sc: {"auto": True, "hold": "linear"},
    "generator_any": lambda sc: {"auto": True, "hold": "linear"},
    "tracker": lambda sc: {"noise": "auto", "snap_scale": 1.0, "bandwidth_ratio": 1.0, "predictor": PREDICTOR,
                           "order": PREDICTOR_ORDER},  # the default design (the order is the fading predictor's)
    "sqrt_shaper": lambda sc: {"feedforward": True, "ff_time_constant": 0.1},
    "hgo": lambda sc: {"bandwidth": 5.0},
    "levant": lambda sc: {"lipschitz": 1.0, "discretisation": "implicit"},
    "han_td": lambda sc: {"r": _amax(sc), "h0_ratio": 1.0},
    "kalman": lambda sc: {"q": 1.0, "r": 0.1},
    "lowpass_fd": lambda sc: {"tau": 0.1},
    "ruckig": lambda sc: {"jerk_fraction": 1.0},
    "ruckig_ff": lambda sc: {"jerk_fraction": 1.0, "ff_time_constant": 0.1},
}


def _generator(params: dict, sc: Scenario, guarantee: Guarantee) -> Estimator:
    b = sc.bounds
    # input hold between samples, and the pre-filter (44) of the paper's Experiment 2 (cutoff in rad/s)
    opts = {"hold": params.get("hold", "linear"),
            "prefilter": FilterConstant(cutoff=params["prefilter_cutoff"]) if params.get("prefilter") else None}
    with warnings.catch_warnings():  # the synthesis' notices (a slow generator, a short step) are not errors here
        warnings.simplefilter("ignore", RuntimeWarning)
        if params.get("auto"):
            return estimator_class("generator")(synthesize(b, guarantee=guarantee), **opts)
        k1f, m2f = params["k1_fraction"], params["m2_fraction"]
        # alpha of (36): m1 above the lower end of its interval, as a fraction of the widest interval allows
        alpha = params["m1_margin"] * 1.25 * (b.v_max - b.ref_speed_max)
        lo = k2_min(b, guarantee)
        hi = k2_bar(b, alpha=alpha, k1_fraction=k1f, m2_fraction=m2f, guarantee=guarantee) - alpha
        if not (math.isfinite(hi) and hi > lo):
            raise RefshaperError(f"(33) has no solution for k1_fraction={k1f:.3g}, m2_fraction={m2f:.3g}")
        k2 = lo + params["k2_position"] * (hi - lo)
        gains = synthesize(b, k2=k2, alpha=alpha, k1_fraction=k1f, m2_fraction=m2f, guarantee=guarantee)
    return estimator_class("generator")(gains, **opts)


def make_estimator(method: str, params: dict, sc: Scenario) -> Estimator:
    """Build entry ``method`` with ``params`` (a point of its search space) for scenario ``sc``; its class is the
    registry's (:func:`.entries.estimator_class`)."""
    dt = float(np.median(np.diff(sc.t)))
    if method == "generator":
        return _generator(params, sc, "paper")
    if method == "generator_any":
        return _generator(params, sc, "any_input")
    if method == "tracker":
        noise: NoiseStd = "auto" if params.get("noise", "auto") == "auto" else params["noise_std"]
        assert sc.limits is not None  # Scenario.__post_init__ fills it in
        predictor = params.get("predictor", PREDICTOR)
        order = None if predictor == "bank" else params.get("order", PREDICTOR_ORDER)  # the bank's order is 3
        q = design(sc.limits, dt, order=order, predictor=predictor).snap_intensity * params.get("snap_scale", 1.0)
        return estimator_class("tracker")(sc.limits, dt=dt, noise_std=noise, snap_intensity=q,
                                          bandwidth_ratio=params.get("bandwidth_ratio", 1.0), order=order,
                                          predictor=predictor)
    if method == "sqrt_shaper":
        v_lo, v_hi, acc, jerk = _axis_limits(sc)
        ff = params["ff_time_constant"] if params.get("feedforward") else None
        return estimator_class("sqrt_shaper")(v_max=v_hi, v_min=v_lo, a_max=acc, j_max=jerk, ff_time_constant=ff)
    if method in ("ruckig", "ruckig_ff"):
        extra = {"target": "estimated", "ff_time_constant": params["ff_time_constant"]} if method == "ruckig_ff" else {}
        v_lo, v_hi, acc, jerk = _axis_limits(sc)
        return estimator_class(method)(v_max=v_hi, v_min=v_lo, a_max=acc,
                                       j_max=tuple(params["jerk_fraction"] * j for j in jerk), **extra)
    return estimator_class(method)(**params)


def roughness_weight(dt: float, cutoff_hz: float = 1.0) -> float:
    """PyNumDiff's weight of the total variation: ``ln gamma = -1.6 ln f_c - 0.71 ln dt - 5.1``.

    >>> round(roughness_weight(0.01), 4)
    0.1604
    """
    return math.exp(-1.6 * math.log(cutoff_hz) - 0.71 * math.log(dt) - 5.1)


def violations(series: Series, sc: Scenario) -> dict[str, int]:
    """Scored samples whose velocity, acceleration or jerk breaks ``sc.limits`` (the one limits checker)."""
    m = sc.mask
    assert sc.limits is not None  # Scenario.__post_init__ fills it in
    v_lo, v_hi, acc, jerk = sc.limits.per_axis(sc.signal.shape[1])
    out = {"v": 0, "a": 0, "j": 0}
    if series.dx is not None:
        out["v"] = exceedances(series.dx, v_hi, v_lo, mask=m)[0]
    if series.ddx is not None:
        out["a"] = exceedances(series.ddx, acc, mask=m)[0]
        out["j"] = exceedances(rate(series.ddx, sc.t), jerk, mask=m)[0]
    return out


def objective(series: Series, sc: Scenario) -> float:
    """The tuning objective J (module docstring) of estimates ``series`` on scenario ``sc``."""
    m = sc.mask
    x2 = sc.bounds.ref_speed_max
    a = _amax(sc)

    def term(est, truth, scale):
        if truth is None:
            return 0.0
        if est is None:
            return 1.0
        v = error_metrics.rmse(est, truth, m) / scale
        return v if math.isfinite(v) else 1e6

    j = term(series.x, sc.x, x2 * 1.0) + term(series.dx, sc.dx, x2) + term(series.ddx, sc.ddx, a)
    if series.ddx is not None:
        tv = error_metrics.roughness(series.ddx, m)
        j += roughness_weight(float(np.median(np.diff(sc.t)))) * (tv / a if math.isfinite(tv) else 1e6)
    return float(j)


@dataclass(frozen=True)
class Tuned:
    """Result of :func:`tune`: the chosen parameters, their training objective, how many were tried, whether a
    candidate kept within the limits on the training twin."""

    method: str
    params: dict[str, Any]
    objective: float
    evaluations: int
    failures: int
    estimator: Estimator
    limits_ok: bool = True
    discarded: int = 0


def candidates(method: str, sc: Scenario, budget: int, seed: int) -> list[dict]:
    """The ``budget`` parameter sets tried for ``method`` (defaults first)."""
    rng = np.random.default_rng([seed, 7, METHODS.index(method)])
    out = [DEFAULTS[method](sc)]
    while len(out) < max(budget, 1):
        out.append({p.name: p.draw(rng, sc) for p in SEARCH_SPACES[method]})
    return out


def tune(method: str, sc: Scenario, *, budget: int = 30, seed: int = 0,
         on_candidate: Callable[[], None] | None = None) -> Tuned:
    """Choose ``method``'s parameters for ``sc`` by the procedure of the module docstring.

    ``budget = 1`` keeps the defaults (evaluated on the training twin all the same, for the limits verdict). The
    training twin is ``sc.training`` (``sc`` itself if none). ``on_candidate()`` is called after each candidate
    (the progress of :mod:`refshaper.experiments.progress`).
    """
    train = sc.training if sc.training is not None else sc
    best_ok = None
    best_bad = None
    failures = discarded = 0
    cands = candidates(method, train, budget, seed)
    for params in cands:
        if on_candidate is not None:
            on_candidate()
        try:
            est = make_estimator(method, params, train)
            series = (run_stamped(est, train.t, train.signal, train.stamps)
                      if train.stamps is not None and getattr(est, "takes_stamps", False)
                      else est.run(train.t, train.signal))
        except RefshaperError:
            failures += 1
            continue
        j = objective(series, train)
        n_bad = sum(violations(series, train).values())
        if n_bad == 0:
            if best_ok is None or (math.isfinite(j) and (not math.isfinite(best_ok[0]) or j < best_ok[0])):
                best_ok = (j, params)
        else:
            discarded += 1
            if best_bad is None or (n_bad, j) < best_bad[:2]:
                best_bad = (n_bad, j, params)
    if best_ok is None and best_bad is None:
        raise RefshaperError(f"{method}: no candidate parameter set could be built for {sc.name}")
    if best_ok is not None:
        j, params = best_ok
        return Tuned(method, params, j, len(cands), failures, make_estimator(method, params, sc), True, discarded)
    assert best_bad is not None  # raised above when neither is set
    _, j, params = best_bad
    return Tuned(method, params, j, len(cands), failures, make_estimator(method, params, sc), False, discarded)
