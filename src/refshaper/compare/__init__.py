"""The comparison of the generator with the baselines: scenarios, metrics, tuning, runner, report, plots.

``refshaper compare`` (:mod:`refshaper.commands.compare`) is a thin caller of :func:`runner.compare`.
Metrics are pure functions on arrays (:mod:`.metrics`); plots import matplotlib lazily (:mod:`.plots`).
"""

from __future__ import annotations

__all__ = ["METHODS"]

#: Method names in result tables, in the order they are reported.
METHODS = ("generator", "hgo", "levant", "han_td", "kalman", "lowpass_fd", "ruckig")
