"""The tracking generator, one concept a file.

==========================  ===========================================================================================
``tracker.py``              the faces: :func:`track` (batch), :class:`TrackerStream` (streaming), :class:`TrackingGenerator`
                            (the estimator contract, ``name = "tracker"``); kernel ``_tracker_kernel.py``
                            (``init``, ``step``, ``run``, ``stream``, the loops with the jerk or a given feedforward)
``design.py``               :func:`design`, :class:`TrackerDesign`: every parameter from the limits
``law.py``                  the nested law's rules; kernel ``_law_kernel.py`` (the law integrated over an interval)
``predictor.py``            the predictor's rules and order; kernel ``_predictor_kernel.py`` (estimate, noise, gate)
``safety_filter.py``        :func:`admissible`, the invariant set; kernel ``_safety_filter_kernel.py`` (braking, the
                            safe jerk: the guarantee)
``bank.py``                 the predictor's bank of steady Kalman filters; kernel ``_bank_kernel.py``
``lag.py``                  the declared lag, the bank's fixed-lag smoother; kernel ``_lag_kernel.py``
``band.py``                 the law's bandwidth from the bank's estimate's noise; kernel ``_band_kernel.py``
``uncertainty.py``          the output's standard deviation (what ``Series.x_std .. ddx_std``, ``Tracker.std`` publish)
``_tracker_layout.py``      the state rows and parameter slots, declared once (:mod:`refshaper._kernels.layout`)
==========================  ===========================================================================================

The method, its derivation and its guarantee: ``docs/tracker.md``. This package's namespace is the public face of
the tracker (what ``refshaper.tracker`` held in 0.2, which still imports, with a deprecation warning).
"""

from __future__ import annotations

from .design import TrackerDesign, design
from .law import BANDWIDTH_PER_JERK_TIME, BRAKING_FRACTIONS, STEP_BANDWIDTH
from .predictor import (ACCEPT_AFTER, GATE_SIGMAS, JERK_SCALE, NOISE_CLIP, NOISE_TIME, PREDICTOR_ORDER, SIGMA_FLOOR,
                        SNAP_SCALE, WARMUP_SAMPLES, NoiseStd, check_order)
from .safety_filter import admissible
from .tracker import Tracker, TrackerStream, TrackingGenerator, track

__all__ = ["TrackerStream", "Tracker", "TrackingGenerator", "TrackerDesign", "design", "track", "admissible", "NoiseStd",
           "check_order", "BANDWIDTH_PER_JERK_TIME", "STEP_BANDWIDTH", "BRAKING_FRACTIONS", "SNAP_SCALE", "JERK_SCALE",
           "PREDICTOR_ORDER", "GATE_SIGMAS", "ACCEPT_AFTER", "NOISE_CLIP", "NOISE_TIME", "WARMUP_SAMPLES",
           "SIGMA_FLOOR"]
