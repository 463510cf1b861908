"""The paper's hypothesis 3 answered: its closed loop with the third-order (tracking) generator in place of (40).

Section 3.3.1 of the paper proposes to build the generator on the extended canonical model, one more integrator
block, so that the second derivative fed to the control law is the output of an integrator rather than the noisy
right side of (30); it leaves the hypothesis untested. :mod:`refshaper.methods.tracker` is that generator (with an online
predictor of the target). This study runs it in the conditions of Experiments 1b-4: the polyline (38) with the
noise of the spec (variance 0.1, a new draw every 1e-4 s), sampled every 1e-4 s, flown by the paper's law (37) on
the canonical plant (6) with the printed C1, C2 (:func:`refshaper.vehicles.closed_loop.simulate_reference`), and reports the
indicators of Table 2 plus the std of dx2 (the reference's second derivative, the signal the filters (44)/(46) were
added to smooth) on the constant-velocity stretch (7; 10) s.

The tracker's limits are those of the reproduction's design checks (:data:`.execute.REPRODUCTION_BOUNDS` as
:class:`refshaper.Limits`: v 4 m/s, a = 3 g U = 58.8 m/s^2, jerk = g U_bar / sqrt 3 = 4526 m/s^3). Settings
(:data:`SETTINGS`):

* ``tracker (design)``: the default design (``track``'s defaults: the default predictor,
  :data:`refshaper.methods.tracker.predictor.PREDICTOR`, the rules of ``docs/tracker.md`` from these limits, noise
  estimated online);
* ``tracker (omega_e=w)``: the fading predictor (order 4) with its bandwidth set to ``w`` rad/s through its
  white-snap intensity ``q = w^8 R dt`` (``R`` the spec's largest noise variance, 0.1, given as the noise), to
  compare at a bandwidth like the pre-filter's (44) (cutoff 10 rad/s in Experiment 2); the rule ``q = w^8 R dt`` is
  that predictor's, so it is named whatever the default is.

The tracker starts on the useful reference's first value with the generator's ``x2(0) = 0.01`` m/s (the aircraft
model needs a non-zero speed), as (40) does in the reproduction.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..vehicles.closed_loop import simulate_reference
from ..errors import InputError
from ..limits import Limits, check_limits
from ..methods.tracker import track
from .execute import REPRODUCTION_BOUNDS, reference_signal
from .noise import held_gaussian_noise
from .spec import ExperimentSpec
from .table2 import dx2_std, table2_indicators

__all__ = ["SETTINGS", "run_tracker_experiment"]

#: Study label -> predictor bandwidth omega_e (rad/s), None for the design rules' own.
SETTINGS: dict[str, float | None] = {"tracker (design)": None, "tracker (omega_e=10)": 10.0,
                                     "tracker (omega_e=5)": 5.0, "tracker (omega_e=3)": 3.0}
def run_tracker_experiment(spec: ExperimentSpec, seed: int | None, setting: str) -> dict:
    """One run of ``spec``'s conditions with the tracking generator (module docstring); the metrics of
    :func:`.execute.run_experiment` that apply (Table 2's, ``dx2``, the limits as ``constraints``)."""
    if setting not in SETTINGS:
        raise InputError(f"unknown hypothesis-3 setting {setting!r}: choose one of {', '.join(SETTINGS)}")
    if spec.noise is None:
        raise InputError(f"{spec.name} has no noise: the hypothesis-3 study runs the noisy experiments")
    t, chi = reference_signal(spec)
    used_seed = spec.noise.seed if seed is None else int(seed)
    rng = np.random.default_rng(used_seed)
    chi_in = chi + held_gaussian_noise(t, 3, schedule=list(spec.noise.schedule),
                                       sample_period=spec.noise.sample_period, rng=rng)
    limits = Limits.from_bounds(REPRODUCTION_BOUNDS)
    omega = SETTINGS[setting]
    opts: dict = {}
    if omega is not None:
        r = spec.noise.max_variance
        opts = {"noise_std": math.sqrt(r), "snap_intensity": omega ** 8 * r * spec.dt, "predictor": "fading"}
    ref = track(limits, chi_in, spec.dt, x0=chi[0], v0=np.asarray(spec.x2_0, dtype=float), **opts)
    loop = simulate_reference(ref, spec.dt, chi=chi_in, chi_true=chi, c1=spec.c1, c2=spec.c2, plant=spec.plant,
                              method=spec.method, step=spec.step)
    e1 = loop.x1 - chi[: loop.t.size]
    zeta = loop.y1 - loop.x1
    metrics: dict[str, Any] = table2_indicators(loop.t, e1[:, 0], zeta[:, 0], loop.u[:, 0])
    metrics["dx2"] = {"std": dx2_std(loop.t, loop.dx2)}
    assert ref.dx is not None and ref.ddx is not None and ref.dddx is not None  # the tracker estimates all
    checks = check_limits(ref.t, ref.dx, ref.ddx, limits)
    metrics["constraints"] = {
        "all_hold": all(c.holds for c in checks),
        "checks": [{"name": c.name, "equation": "(Limits)", "holds": bool(c.holds)} for c in checks]}
    metrics["max_abs_jerk"] = float(np.abs(ref.dddx).max())
    metrics["seed"] = used_seed
    metrics["experiment"] = spec.name
    metrics["setting"] = setting
    return metrics
