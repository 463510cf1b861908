"""Run an experiment: build the reference and noise, simulate the closed loop, compute Table 2 and checks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._memory import fits, format_bytes
from ..methods.generator.bounds import Bounds
from ..vehicles.closed_loop import ClosedLoopResult, simulate
from ..methods.generator.constraints import check_run
from ..errors import InputError, RefshaperError
from ..references import paper_polyline
from .noise import held_gaussian_noise, noise_source
from .spec import MIN_DURATION, ExperimentSpec
from .table2 import dx2_std, table2_indicators

__all__ = ["ExperimentResult", "run_experiment", "reference_signal", "loop_options", "check_fits", "REPRODUCTION_BOUNDS",
           "RUN_BYTES_PER_SAMPLE"]

#: The limits the reproduction's design checks (18) use, on every run: those the paper's gains are consistent with
#: (our reading: (32)-(35) hold for (39) with V_bar = 4 m/s, U = 2, X2 = 2 m/s; the paper states no numbers).
#: Not the limits of the comparison (:data:`refshaper.compare.scenarios.COMPARISON_BOUNDS`).
REPRODUCTION_BOUNDS = Bounds(v_max=4.0, overload_max=2.0, overload_rate_max=800.0, ref_speed_max=2.0)


@dataclass(frozen=True)
class ExperimentResult:
    """A run: its spec and seed, the loop's time series, Table 2 indicators and constraint checks."""

    spec: ExperimentSpec
    seed: int | None
    loop: ClosedLoopResult
    metrics: dict


#: Memory one run takes per sample of its reference, bytes. Measured peak (tracemalloc over :func:`run_experiment`
#: and :func:`refshaper.experiments.run_files.write_run`): 490 with the canonical plant (6), 700 with the full
#: model (1); doubled for the figures, the interpreter and the allocator.
RUN_BYTES_PER_SAMPLE = 1400


def check_fits(spec: ExperimentSpec) -> int:
    """Refuse, before anything is allocated, a run of ``spec`` too large for the memory available; return its
    number of samples.

    Raises
    ------
    InputError
        Naming the experiment's file, its size (samples and bytes) and the largest duration (or smallest ``dt``)
        that fits (:func:`refshaper._memory.available_bytes`).
    """
    n = spec.duration / spec.dt + 1.0
    ok, need, largest, avail = fits(n, RUN_BYTES_PER_SAMPLE)
    if not ok:
        where = spec.source or spec.name
        longest = max(largest - 1, 0) * spec.dt
        advice = [f"dt at least {spec.duration / max(largest - 1, 1):.3g} s"]
        if longest > MIN_DURATION:
            advice.insert(0, f"duration at most {longest:.4g} s")
        raise InputError(
            f"{where}: duration = {spec.duration:g} s at dt = {spec.dt:g} s is "
            + (f"{n:.3g} samples, about {format_bytes(need)} to simulate" if math.isfinite(need) else
               "more samples than a float counts") + f", but the {format_bytes(avail)} of memory available here "
            f"fit at most {largest:.3g} samples: make {' or '.join(advice)}")
    return int(round(n - 1.0)) + 1


def reference_signal(spec: ExperimentSpec) -> tuple[np.ndarray, np.ndarray]:
    """Sample times and the useful reference of ``spec`` (the polyline (38))."""
    n = check_fits(spec)
    t = spec.dt * np.arange(n)
    return t, paper_polyline(t)


def loop_options(spec: ExperimentSpec, chi: np.ndarray) -> dict:
    """The keyword arguments of :func:`refshaper.vehicles.closed_loop.simulate` for ``spec`` (after the received reference,
    ``dt`` and the gains) on the useful reference ``chi``: what :func:`run_experiment` runs, and what the Monte Carlo
    lanes take their initial state and their checks from."""
    pre, post = spec.prefilter, spec.postfilter
    # the paper: x1(0) = chi_1(0) = (0, 100, 0), the useful signal's first value, not a noisy sample; a
    # pre-filter "started on the first sample" starts there too
    x1_0 = chi[0]
    tau1_0 = None if pre is None else (x1_0 if pre.tau0 is None else pre.tau0)
    return dict(
        c1=spec.c1, c2=spec.c2,
        prefilter=None if pre is None else pre.constant,
        postfilter=None if post is None else post.constant,
        tau1_0=tau1_0,
        x1_0=x1_0,
        tau2_0=0.0 if post is None or post.tau0 is None else post.tau0,
        x2_0=spec.x2_0,
        plant_state0=None if spec.plant_initial == "generator" else spec.plant_initial,
        plant=spec.plant, method=spec.method, step=spec.step, hold=spec.hold,
    )


def run_experiment(spec: ExperimentSpec, seed: int | None = None, *, noise_sample_period: float | None = None,
                   noise_generator: str | None = None, bounds: Bounds = REPRODUCTION_BOUNDS) -> ExperimentResult:
    """Simulate ``spec`` once.

    Parameters
    ----------
    spec : ExperimentSpec
    seed : int, optional
        Seed of the noise generator; default ``spec.noise.seed``. Ignored by noise-free experiments.
    noise_sample_period : float, optional
        Override the spec's noise sample period (for the sensitivity study).
    noise_generator : {"numpy", "philox"}, optional
        Override the spec's ``noise.generator``: ``"numpy"`` draws with ``np.random.default_rng(seed)``,
        ``"philox"`` the counter-based stream the Monte Carlo lanes of ``refshaper sweep`` draw (so any row of a
        lanes sweep can be re-run here).
    bounds : Bounds
        Limits for the design checks.

    Raises
    ------
    InputError
        A run too large for the memory available (:func:`check_fits`), before anything is allocated. Every
        :class:`~refshaper.errors.RefshaperError` of the run names the experiment's file.
    """
    try:
        return _run(spec, seed, noise_sample_period, noise_generator, bounds)
    except RefshaperError as exc:  # name the experiment's file: the run failed for what it asks
        where = spec.source or spec.name
        if str(exc).startswith(where):
            raise
        raise type(exc)(f"{where}: {exc}") from None


def _run(spec: ExperimentSpec, seed: int | None, noise_sample_period: float | None, noise_generator: str | None,
         bounds: Bounds) -> ExperimentResult:
    t, chi = reference_signal(spec)
    chi_in = chi
    used_seed = None
    generator = None
    if spec.noise is not None:
        used_seed = spec.noise.seed if seed is None else int(seed)
        if used_seed < 0:
            raise InputError(f"seed must be >= 0, got {used_seed}")
        generator = spec.noise.generator if noise_generator is None else noise_generator
        rng = noise_source(generator, used_seed)
        period = spec.noise.sample_period if noise_sample_period is None else noise_sample_period
        chi_in = chi + held_gaussian_noise(t, 3, schedule=list(spec.noise.schedule), sample_period=period, rng=rng)
    loop = simulate(chi_in, spec.dt, spec.gains, chi_true=chi, **loop_options(spec, chi))
    e1 = loop.e1
    metrics: dict[str, Any] = table2_indicators(loop.t, e1[:, 0], loop.zeta1[:, 0], loop.u[:, 0])
    # the same e11 indicators against the reference the loop received (noisy): Table 2's std and max of e11
    # look computed this way (docs/reproduction.md)
    metrics["e11_vs_received"] = table2_indicators(loop.t, (loop.x1 - loop.chi)[:, 0], loop.zeta1[:, 0],
                                                   loop.u[:, 0])["e11"]
    w = (loop.t > 2.0) & (loop.t < 5.0)
    metrics["u1_signed"] = {"mean": float(loop.u[w, 0].mean()), "std": float(loop.u[w, 0].std(ddof=1))}
    metrics["dx2"] = {"std": dx2_std(loop.t, loop.dx2)}  # the smoothness the filters (44)/(46) are for
    metrics["max_abs_e1"] = np.abs(e1).max(axis=0).tolist()
    metrics["max_abs_x2"] = np.abs(loop.x2).max(axis=0).tolist()
    metrics["max_abs_dx2"] = np.abs(loop.dx2).max(axis=0).tolist()
    metrics["max_abs_u"] = np.abs(loop.u).max(axis=0).tolist()
    metrics["constraints"] = check_run(loop, bounds=bounds, gains=spec.gains).as_dict()
    metrics["bounds"] = {"v_max": bounds.v_max, "overload_max": bounds.overload_max,
                         "overload_rate_max": bounds.overload_rate_max, "ref_speed_max": bounds.ref_speed_max}
    metrics["seed"] = used_seed
    metrics["noise_generator"] = generator
    metrics["noise_sample_period"] = (None if spec.noise is None else
                                      (spec.noise.sample_period if noise_sample_period is None else noise_sample_period))
    metrics["experiment"] = spec.name
    return ExperimentResult(spec=spec, seed=used_seed, loop=loop, metrics=metrics)
