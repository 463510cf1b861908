"""The tracker's design: every parameter from the vehicle's limits and the sample period.

:func:`design` applies the rules of the law (:mod:`.law`: the bandwidth ``omega = 4 J / A``, the step
``3 omega h <= 1``) and of the predictor (:mod:`.predictor`: its noise intensity and order) to the tightest axis
and returns a :class:`TrackerDesign`, whose :meth:`~TrackerDesign.params` fills the kernel's parameter slots
(:data:`._tracker_layout.PARAMS`) by name. ``docs/tracker.md``, section 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..._validation import positive_finite
from ...errors import BoundsError, InputError
from ...limits import Limits
from . import adaptive, bank, lag as _lag
from .follower import Follow, check_follow, follow_code
from .velocity_law import Law, check_law, law_code
from ._tracker_layout import NA, NAC, NB, NBC, NBL, PARAMS
from .law import BANDWIDTH_PER_JERK_TIME, BRAKING_FRACTIONS, STEP_BANDWIDTH
from .predictor import (_BETA, ACCEPT_AFTER, GATE_SIGMAS, JERK_SCALE, NOISE_CLIP, NOISE_TIME,
                        SIGMA_FLOOR, SNAP_SCALE, WARMUP_SAMPLES, NoiseStd, Predictor, check_predictor, runs_bank)

__all__ = ["TrackerDesign", "design"]


@dataclass(frozen=True)
class TrackerDesign:
    """Every parameter of the tracker for one set of limits and sample period (from :func:`design`).

    Attributes
    ----------
    limits : Limits
    dt : float
        Nominal sample period, s.
    step : float
        Largest integration step ``h``, s (each interval is split into equal steps no longer than this).
    bandwidth : float
        Tracker bandwidth ``omega`` of the linear zone, rad/s: the error dynamics
        ``e''' + 3 omega e'' + 3 omega^2 e' + omega^3 e = 0`` (a triple pole at ``-omega``); it is further capped by
        the predictor's bandwidth ``omega_e`` at run time.
    snap_intensity : float
        ``q`` of the predictor's noise model: white snap (m^2/s^7) for ``order`` 4, white jerk (m^2/s^5) for 3.
    noise_std : float or "auto"
        The measurement noise the predictor assumes, m, or online estimation.
    bandwidth_ratio : float
        The tracker's bandwidth is at most this times the predictor's (default 1: no faster than its predictor).
    order : int
        The predictor's order: 4 (position, velocity, acceleration, jerk; white snap) or 3 (position, velocity,
        acceleration; white jerk, the jerk estimate 0); the bank's is 3.
    predictor : {"bank", "fading", "adaptive"}
        After the Kalman start-up: the bank of steady Kalman filters that learns the target's agility (:mod:`.bank`),
        the fading-memory gains at ``omega_e``, or one steady Kalman filter whose bandwidth is adapted online
        (:mod:`.adaptive`, order 3 or 4; opt-in).
    """

    limits: Limits
    dt: float
    step: float
    bandwidth: float
    snap_intensity: float
    noise_std: NoiseStd
    bandwidth_ratio: float = 1.0
    order: int = 4
    predictor: Predictor = "fading"
    lag: float = 0.0
    band: bool = True
    follow: Follow = "off"
    law: Law = "nested"

    def __post_init__(self) -> None:
        check_predictor(self.predictor, self.order)
        check_follow(self.follow, self.predictor)
        check_law(self.law, self.predictor)
        _lag.check_lag(self.lag, self.dt)
        if self.lag > 0.0 and self.predictor != "bank":
            raise InputError(f"lag {self.lag:g} s needs predictor='bank' (the smoother is the bank's), got "
                             f"predictor={self.predictor!r}")

    def _w_max(self) -> float:
        return bank.omega_max(self.bandwidth / BANDWIDTH_PER_JERK_TIME, self.dt, BANDWIDTH_PER_JERK_TIME)

    @property
    def bank_omega_max(self) -> float:
        """The bank's fastest member's bandwidth, rad/s: ``min(4 J / A, 1 / dt)`` (the tightest axis)."""
        return self._w_max()

    def bank_table(self) -> NDArray[np.float64]:
        """The bank's members (:func:`.bank.table`, shape ``(NB, NBC)``): the fastest at ``min(4 J / A, 1 / dt)``."""
        return bank.table(self._w_max(), self.dt)

    def adaptive_table(self) -> NDArray[np.float64]:
        """The adapted predictor's grid (:func:`.adaptive.table`, shape ``(NA, NAC)``) from the bank's fastest member
        down over the bank's span, of the design's order."""
        return adaptive.table(self._w_max(), self.dt, self.order)

    def lag_table(self) -> NDArray[np.float64]:
        """The bank's lag columns (:func:`.lag.table`, shape ``(NB, NBL)``; zeros without a lag)."""
        return _lag.table(self._w_max(), self.dt, self.lag)

    def params(self) -> NDArray[np.float64]:
        """The kernel's parameter vector (the slots of :data:`._tracker_layout.PARAMS`)."""
        n_lag, frac = _lag.lag_samples(self.lag, self.dt)
        runs, adapt = runs_bank(self.predictor), self.predictor == "adaptive"
        p = PARAMS.pack(
            hmax=self.step, noise=-1.0 if self.noise_std == "auto" else float(self.noise_std), q=self.snap_intensity,
            gate=GATE_SIGMAS, kacc=ACCEPT_AFTER, cclip=NOISE_CLIP, tewma=NOISE_TIME, nwarm=WARMUP_SAMPLES,
            beta=_BETA, sigfloor=SIGMA_FLOOR, comega=BANDWIDTH_PER_JERK_TIME, hk=STEP_BANDWIDTH,
            b1=BRAKING_FRACTIONS[0], b2=BRAKING_FRACTIONS[1], ff=1.0, ce=self.bandwidth_ratio, order=self.order,
            bank=1.0 if runs else 0.0,
            iforget=1.0 / bank.FORGET_TIME,
            bank_table=self.bank_table() if self.predictor == "bank" else np.zeros(NB * NBC),
            lag=self.lag, lag_n=n_lag, lag_frac=frac, lag_dt=self.dt if self.lag > 0.0 else 0.0,
            lag_table=self.lag_table() if self.lag > 0.0 else np.zeros(NB * NBL),
            band=1.0 if self.band and runs else 0.0,
            bank_omega_max=self.bank_omega_max if runs else 0.0,
            bank_edge=bank.edge(self._w_max(), self.dt) if self.predictor == "bank" else np.zeros(6),
            horizontal_norm=horizontal_norm_code(self.limits), wrap_axes=float(self.limits.wrap_mask()), follow=follow_code(self.follow),
            adapt=1.0 if adapt else 0.0, adapt_prior=adaptive.prior_information() if adapt else 0.0,
            adapt_table=self.adaptive_table() if adapt else np.zeros(NA * NAC), law=law_code(self.law),
            bank_rate_dt=0.0)  # the timed face sets it (:mod:`.timed`): the members at the measurement interval
        return p


def horizontal_norm_code(limits: Limits) -> float:
    """The slot ``HNORM``: 0 for per-axis limits, ``1 + vertical_axis`` with ``horizontal_norm="euclid"``."""
    return 0.0 if limits.horizontal_norm != "euclid" or limits.vertical_axis is None else 1.0 + limits.vertical_axis


def _tightest(limits: Limits) -> tuple[float, float]:
    """The smallest ``A / J`` over the axes (the fastest jerk phase) and the matching ``J^3 / A`` of the predictor."""
    v_lo, v_hi, acc, jerk = limits.per_axis(max(1, _n_axes_of(limits)))
    k = int(np.argmin(acc / jerk))
    return float(acc[k] / jerk[k]), float(jerk[k] ** 3 / acc[k])


def _n_axes_of(limits: Limits) -> int:
    sizes = [len(v) for v in (limits.v_max, limits.accel_max, limits.jerk_max) if isinstance(v, tuple)]
    return max(sizes + [1 if limits.vertical_axis is None else limits.vertical_axis + 1]
               + [k + 1 for k in limits.wrap_axes])


def design(limits: Limits, dt: float, *, noise_std: NoiseStd = "auto", step: float | None = None,
           snap_intensity: float | None = None, bandwidth_ratio: float = 1.0,
           order: int | None = None, predictor: Predictor | None = None, lag: float = 0.0,
           follow: Follow = "off", law: Law = "nested") -> TrackerDesign:
    """The tracker's parameters from the limits (``docs/tracker.md``, section 3).

    * bandwidth ``omega = 4 J / A`` (the tightest axis): the jerk phase ``A / J`` spans a quarter of the tracker's
      time constant;
    * largest integration step ``h`` with ``3 omega h <= 1``: ``h = min(dt, A / (12 J))`` by default;
    * the predictor's white-snap intensity ``q = 3e-3 J^3 / A`` (its bandwidth then follows the noise), unless
      ``snap_intensity`` gives it (m^2/s^7): a smaller ``q`` smooths more and lags more (``docs/tracker.md``, 4);
    * ``order`` 3: a predictor of position, velocity and acceleration driven by white jerk of intensity
      ``q = 1.875e-4 J A`` (m^2/s^5; ``snap_intensity`` then gives this one);
    * ``predictor="bank"`` (default; order 3): after the same start-up, 20 steady Kalman filters of the white-jerk
      chain at bandwidths ``min(4 J / A, 1 / dt) / sqrt(2)^i`` mixed by their innovation likelihood (:mod:`.bank`);
      ``q`` above then sets only the start-up and the noise bound of the tracker's bandwidth. ``"fading"``: 0.2's
      fading-memory gains (order 4 by default).
    * ``lag`` (s, default 0): the law follows the bank's fixed-lag smoothed estimate of ``t_k - lag``
      (:mod:`.lag`; needs the bank; at most ``NLAG`` periods ``dt``).
    * ``follow="estimate"``: the law follows the bank's estimate made a trajectory (:mod:`.follower`; needs the bank).
    * ``law="time_optimal"``: where the band rule binds, the chain follows the estimate's velocity and acceleration
      time-optimally (:mod:`.velocity_law`; needs the bank). Default ``"nested"``.

    Raises
    ------
    BoundsError
        ``step`` too large for the bandwidth (the message names the step that works and the limit to lower).
    """
    if not isinstance(limits, Limits):
        raise InputError(f"limits must be a refshaper.Limits (v_max, accel_max, jerk_max), got {type(limits).__name__}")
    dt = positive_finite("dt", dt)
    if noise_std != "auto":
        noise_std = float(noise_std) if isinstance(noise_std, (int, float)) and not isinstance(noise_std, bool) \
            else noise_std
        if not isinstance(noise_std, float) or not (math.isfinite(noise_std) and noise_std >= 0.0):
            raise InputError(f"noise_std must be a number >= 0 (m) or 'auto', got {noise_std!r}")
    lag = _lag.check_lag(lag, dt)
    if lag > 0.0 and predictor is None and order is None:  # the smoother is the bank's
        predictor = "bank"
    chosen, order = check_predictor(predictor, order)
    a_over_j, j3_over_a = _tightest(limits)
    omega = BANDWIDTH_PER_JERK_TIME / a_over_j
    h_ok = STEP_BANDWIDTH / (3.0 * omega)
    if step is None:
        h = min(dt, h_ok)
    else:
        h = positive_finite("step", step)
        if h > h_ok * (1.0 + 1e-12):
            j_ratio = STEP_BANDWIDTH / (3.0 * BANDWIDTH_PER_JERK_TIME * h)
            raise BoundsError(
                f"step {h:g} s is too large for the tracker's bandwidth 4 jerk_max/accel_max = {omega:.4g} rad/s "
                f"(it needs 3 omega step <= 1): use step <= {h_ok:.4g} s (or leave step unset), or lower jerk_max "
                f"to at most {j_ratio:.4g} accel_max per second")
    if snap_intensity is not None:
        q = positive_finite("snap_intensity", snap_intensity)
    elif order == 4:
        q = SNAP_SCALE * j3_over_a
    else:  # J A = (J^3 / A) (A / J)^2
        q = JERK_SCALE * j3_over_a * a_over_j * a_over_j
    return TrackerDesign(limits, dt, h, omega, q, noise_std, positive_finite("bandwidth_ratio", bandwidth_ratio),
                         order, chosen, lag, follow=check_follow(follow, chosen),
                         law=check_law(law, chosen))
