"""The comparison of the generator with the baselines: scenarios, error metrics, tuning, the comparison loop,
its report and its plots.

``refshaper compare`` (:mod:`refshaper.commands.cmd_compare`) is a thin caller of :func:`.comparison.compare`.
The compared entries are methods of the one registry, :mod:`refshaper.methods` (:mod:`.entries`); the scenarios
are a package by kind (:mod:`.scenarios`); error metrics are pure functions on arrays (:mod:`.error_metrics`);
:mod:`.tuning` chooses every entry's parameters by one procedure; :mod:`.comparison_report` writes the report's
tables (Markdown, CSV), :mod:`.comparison_html` its page and :mod:`.comparison_plots` its figures (matplotlib
imported lazily).
"""

from __future__ import annotations

from .entries import METHODS, OURS

__all__ = ["METHODS", "OURS"]
