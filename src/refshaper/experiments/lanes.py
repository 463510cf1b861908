"""Monte Carlo lanes: one compiled kernel advances many runs of an experiment at once (:mod:`refshaper.experiments._lanes_kernel`).

What ``refshaper sweep`` runs when the experiment is in the supported class (:func:`unsupported` says why not):

* Euler with one integration step per sample (so the input hold does not matter);
* the canonical plant (6) with the law (37); the plant starting on the generator or at a given state;
* the pre-filter (44) (any time constant and initial state) or none; **no post-filter** (46);
* Gaussian noise with a new draw every sample (``noise.sample_period`` = ``dt``), any variance schedule, drawn in
  the kernel from the Philox stream keyed by the seed (``[noise] generator = "philox"``), whatever the spec's
  generator says: row ``s`` of a lanes sweep is ``refshaper run EXPERIMENT --seed s --noise-generator philox``.

Everything the kernel needs is taken from refshaper's own functions, on the same sample times: the reference
(:func:`.execute.reference_signal`), the noise's standard deviation per sample (:func:`.noise.noise_plan`), the
initial state and every check of the loop's options (record 0 of a 2-sample :func:`refshaper.vehicles.closed_loop.simulate`
with :func:`.execute.loop_options`, which also raises what the per-run path raises: an unstable step, a plant start
outside the flight mode), the Table 2 windows (:data:`.table2.WINDOWS`) and the limits of
:func:`refshaper.methods.generator.constraints.check_run` (:data:`.execute.REPRODUCTION_BOUNDS`).

Threads: the lanes are padded to whole blocks of :data:`refshaper.experiments._lanes_kernel.L`; the blocks are split into
``threads`` contiguous shares (default: the CPUs this process may use, at most one per block), each run by a Python
thread calling the ``nogil`` kernel. A run's numbers depend on its seed only, not on the blocks, threads or tasks.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from . import _lanes_kernel as K
from .._kernels.philox import key_of
from ..methods.generator.bounds import Bounds
from ..vehicles.closed_loop import simulate
from ..constants import GRAVITY
from ..contract.integrators import default_step, substeps
from ..limits import LIMIT_RTOL
from .execute import REPRODUCTION_BOUNDS, loop_options, reference_signal
from .noise import noise_plan
from .progress import advance
from .spec import ExperimentSpec
from .table2 import WINDOWS

__all__ = ["LanesSetup", "unsupported", "run_lanes", "lane_results", "default_threads", "CHECKS",
           "NS_PER_RUN_STEP"]

#: check_run's checks as the lanes accumulate them: (check name, accumulator); both speed checks read the peak of
#: |x2|, both acceleration checks that of |dx2|.
CHECKS = (("speed (29)", "x2_max"), ("acceleration (31)", "dx2_max"), ("speed (18)", "x2_max"),
          ("acceleration (18)", "dx2_max"), ("jerk", "jerk_max"), ("overload", "w_max"),
          ("overload rate", "w_rate_max"), ("control", "u_abs_max"), ("control rate", "u_rate_max"))
#: CPU time per run and step of the fast kernel (256-bit vectors, this machine, docs/benchmarks.md), for estimates.
NS_PER_RUN_STEP = 40.0


def default_threads() -> int:
    """The CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def unsupported(spec: ExperimentSpec) -> str | None:
    """Why ``spec`` is outside what the lanes kernel runs (one line), or None when it is inside."""
    if spec.noise is None:
        return "the experiment has no noise (one run)"
    if spec.method != "euler":
        return f"method {spec.method!r} (the lanes integrate with Euler only)"
    step = min(default_step(spec.method), spec.dt) if spec.step is None else spec.step
    if substeps(spec.dt, step)[0] != 1:
        return "several integration steps per sample (the lanes take one Euler step per sample)"
    if spec.plant != "canonical":
        return f"plant {spec.plant!r} (the lanes fly the canonical form (6) only)"
    if spec.postfilter is not None:
        return "a post-filter (46) (not in the lanes kernel)"
    t, _ = reference_signal(spec)
    idx, _ = noise_plan(t, schedule=list(spec.noise.schedule), sample_period=spec.noise.sample_period)
    if not np.array_equal(idx, np.arange(t.size)):
        return "a noise sample period other than the step dt (the lanes draw once per sample)"
    return None


def _index_range(t: np.ndarray, lo: float, hi: float) -> tuple[int, int]:
    """[i0, i1) of the samples with lo < t < hi (table2._window's open interval, contiguous on a uniform grid)."""
    idx = np.nonzero((t > lo) & (t < hi))[0]
    if idx.size < 2 or not np.all(np.diff(idx) == 1):
        raise ValueError(f"window ({lo}; {hi}) s: not a contiguous range of at least 2 samples")
    return int(idx[0]), int(idx[-1]) + 1


@dataclass(frozen=True)
class LanesSetup:
    """The kernel's inputs for one experiment (one grid point); picklable, so a Dask task can carry it."""

    experiment: str
    chi: np.ndarray  # (n, 3) the useful reference
    sdk: np.ndarray  # (n,) the noise's standard deviation at each sample
    par: np.ndarray  # (N_PAR,)
    ilim: np.ndarray  # (N_ILIM,) int64
    x0: np.ndarray  # (15,) x1, x2, tau1, y1, y2 at t = 0
    limits: tuple[float, ...]  # the limit of each of CHECKS

    @property
    def n_steps(self) -> int:
        return int(self.chi.shape[0])

    @classmethod
    def from_spec(cls, spec: ExperimentSpec, bounds: Bounds = REPRODUCTION_BOUNDS) -> LanesSetup:
        why = unsupported(spec)
        if why is not None:
            raise ValueError(f"{spec.name} is outside the lanes kernel's class: {why}")
        assert spec.noise is not None  # unsupported() turns a noiseless experiment away
        t, chi = reference_signal(spec)
        opts = loop_options(spec, chi)
        # record 0 of the per-run path's own loop: the initial state, and its checks (StabilityError, ...)
        first = simulate(chi[:2], spec.dt, spec.gains, **opts)
        x0 = np.concatenate([first.x1[0], first.x2[0], first.tau1[0], first.y1[0], first.y2[0]])
        _, std = noise_plan(t, schedule=list(spec.noise.schedule), sample_period=spec.noise.sample_period)
        g = spec.gains
        T1 = first.info["prefilter_time_constant"]
        par = np.zeros(K.N_PAR)
        par[K.P_M1], par[K.P_CH1], par[K.P_M2], par[K.P_CH2] = g.m1, 0.5 * g.k1, g.m2, 0.5 * g.k2
        par[K.P_CACC] = 0.5 * g.m1 * g.k1
        par[K.P_T1] = T1 if T1 else 1.0  # without a pre-filter its state is integrated but never read
        par[K.P_PRE] = 1.0 if T1 else 0.0
        par[K.P_G] = GRAVITY
        par[K.P_H] = first.info["step"]
        par[K.P_C1:K.P_C1 + 3] = first.info["c1"]
        par[K.P_C2:K.P_C2 + 3] = first.info["c2"]
        par[K.P_DT] = spec.dt
        (a, b), (c, d) = WINDOWS["e11"]
        (e, f), (p, q) = WINDOWS["zeta11"]
        if WINDOWS["u1"] != WINDOWS["zeta11"]:
            raise ValueError("the lanes kernel assumes u1 and zeta11 share their Table 2 windows")
        ilim = np.array([*_index_range(t, a, b), *_index_range(t, c, d), *_index_range(t, e, f),
                         *_index_range(t, p, q)], dtype=np.int64)
        limits = (g.speed_bound(), g.accel_bound(), bounds.v_max, bounds.accel_max, bounds.jerk_max,
                  bounds.overload_max, bounds.overload_rate_max, bounds.overload_max, bounds.overload_rate_max)
        return cls(spec.name, np.ascontiguousarray(chi), np.ascontiguousarray(std), par, ilim, x0,
                   tuple(float(v) for v in limits))


#: Blocks per kernel call of a thread, between two progress reports (:func:`refshaper.experiments.progress.advance`,
#: one per run): 4 blocks of 32 lanes. A run's numbers do not depend on how the blocks are cut.
PROGRESS_BLOCKS = 4


def run_lanes(setup: LanesSetup, seeds, *, threads: int | None = None, exact: bool = False) -> dict[str, np.ndarray]:
    """The accumulators (``_lanes_kernel.ACC_NAMES``) of every seed: arrays of ``len(seeds)``, in the seeds' order.

    ``threads``: Python threads over the blocks (default :func:`default_threads`, at most one per block).
    ``exact``: the exact variant (:func:`refshaper.experiments._lanes_kernel.exact_variant`; the test oracle, slower).
    """
    seeds = [int(s) for s in seeds]
    n_real = len(seeds)
    if n_real == 0:
        return {name: np.empty(0) for name in K.ACC_NAMES}
    n_blocks = -(-n_real // K.L)
    padded = seeds + [seeds[-1]] * (n_blocks * K.L - n_real)
    keys = np.array([key_of(s) for s in padded], dtype=np.uint64)
    k0, k1 = np.ascontiguousarray(keys[:, 0]), np.ascontiguousarray(keys[:, 1])
    out = np.empty((K.N_ACC, n_blocks * K.L))
    kern = K.exact_variant() if exact else K.run_blocks
    args = (setup.chi, setup.sdk, setup.par, setup.ilim, setup.x0, k0, k1, out)
    n_threads = max(1, min(int(threads or default_threads()), n_blocks))

    def share(b0: int, b1: int) -> None:  # blocks [b0, b1) in chunks, each chunk's real runs reported when done
        for c0 in range(b0, b1, PROGRESS_BLOCKS):
            c1 = min(c0 + PROGRESS_BLOCKS, b1)
            kern(c0, c1, *args)
            advance(min(c1 * K.L, n_real) - min(c0 * K.L, n_real))

    if n_threads == 1:
        share(0, n_blocks)
    else:
        cuts = [n_blocks * i // n_threads for i in range(n_threads + 1)]
        with ThreadPoolExecutor(n_threads) as pool:
            for f in [pool.submit(share, cuts[i], cuts[i + 1]) for i in range(n_threads)]:
                f.result()
    return {name: out[i, :n_real].copy() for i, name in enumerate(K.ACC_NAMES)}


def lane_results(setup: LanesSetup, acc: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per seed: the Table 2 indicators (``sweep.INDICATORS`` names), the worst value of each accumulated check,
    ``ok`` (stayed in the flight mode) and ``constraints_hold`` (every check of :data:`CHECKS` within its limit,
    ``|value| <= limit (1 + LIMIT_RTOL)`` as check_run)."""
    ke0, ke1, _, _, kz0, kz1, _, _ = (int(v) for v in setup.ilim)
    res: dict[str, np.ndarray] = {}
    for var, pre, n in (("e11", "e", ke1 - ke0), ("zeta11", "z", kz1 - kz0), ("u1", "u", kz1 - kz0)):
        s, s2, sh = acc[f"{pre}_sum"], acc[f"{pre}_sum2"], acc[f"{pre}_shift"]
        res[f"{var}_mean"] = sh + s / n
        res[f"{var}_std"] = np.sqrt(np.maximum(s2 - s * s / n, 0.0) / (n - 1))
        res[f"{var}_max"] = acc[f"{pre}_max"].copy()
    res["zeta11_max_abs"] = acc["z_max_abs"].copy()
    ok = acc["ok"] > 0.5
    hold = ok.copy()
    for (_, name), limit in zip(CHECKS, setup.limits):
        hold &= acc[name] <= limit * (1 + LIMIT_RTOL)
    res["ok"] = ok
    res["constraints_hold"] = hold
    for name in dict.fromkeys(n for _, n in CHECKS):
        res[name] = acc[name].copy()
    return res


def estimate_seconds(n_runs: int, n_steps: int, threads: int) -> float:
    """Wall time the fast kernel needs for ``n_runs`` runs of ``n_steps`` samples on ``threads`` threads."""
    return n_runs * n_steps * NS_PER_RUN_STEP * 1e-9 / max(1, threads) if n_runs else 0.0

