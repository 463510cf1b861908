"""Experiment definitions as data: a TOML file a user can copy and edit.

Every built-in experiment of the paper is a TOML file in this package (``refshaper list`` shows them,
``refshaper run FILE.toml`` runs a user's own). Unknown keys are refused, so a typo is an error, not a
silently ignored option. See ``docs/experiments.md`` for every key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, cast

from .._validation import positive_finite
from ..errors import InputError, RefshaperError
from ..methods.lowpass.filters import FilterConstant
from ..methods.generator.gains import Gains
from ..contract.integrators import METHODS, substeps
from .noise import NOISE_GENERATORS

__all__ = ["ExperimentSpec", "NoiseSpec", "FilterSpec", "load_experiment", "builtin_names", "parse_experiment"]

_REFERENCES = ("paper_polyline",)
#: An experiment lasts longer than this (s): Table 2's windows reach t = 10 s.
MIN_DURATION = 10.0
_PLANTS = ("full", "canonical")


@dataclass(frozen=True)
class NoiseSpec:
    """Noise added to the reference: variance schedule ``[(start, variance), ...]``, sample period, seeds, and the
    generator of the normal draws (``"numpy"``: ``default_rng(seed)``; ``"philox"``: the counter-based stream the
    Monte Carlo lanes draw, :class:`refshaper.experiments.noise.PhiloxNormals`)."""

    schedule: tuple[tuple[float, float], ...]
    sample_period: float
    seeds: int = 20
    seed: int = 0
    generator: str = "numpy"

    @property
    def max_variance(self) -> float:
        return max(v for _, v in self.schedule)


@dataclass(frozen=True)
class FilterSpec:
    """A low-pass filter (44)/(46) of an experiment and its initial state (``None``: the first input)."""

    constant: FilterConstant
    tau0: float | None = 0.0


@dataclass(frozen=True)
class ExperimentSpec:
    """One experiment: reference, gains, filters, controller, plant, integration and the paper's values."""

    name: str
    title: str
    gains: Gains
    duration: float = 25.0
    dt: float = 1e-4
    method: str = "euler"
    step: float | None = None
    hold: str = "zoh"
    reference: str = "paper_polyline"
    figures: str = ""
    description: str = ""
    c1: tuple[float, float, float] = (14.0, 15.5, 14.5)
    c2: tuple[float, float, float] = (167.0, 166.0, 165.0)
    plant: str = "canonical"
    plant_initial: str | tuple[float, ...] = "generator"
    x2_0: tuple[float, float, float] = (0.01, 0.01, 0.01)
    noise: NoiseSpec | None = None
    prefilter: FilterSpec | None = None
    postfilter: FilterSpec | None = None
    paper: dict[str, dict[str, float]] = field(default_factory=dict)
    source: str = ""

    def with_changes(self, **changes: Any) -> ExperimentSpec:
        """A copy with some fields replaced (used by the sensitivity studies and sweeps)."""
        return replace(self, **changes)


def _take(table: dict, key: str, where: str, kind=float, default=...):
    if key not in table:
        if default is ...:
            raise InputError(f"{where}: missing key '{key}'")
        return default
    v = table[key]
    try:
        if kind is float:
            if isinstance(v, bool):
                raise TypeError
            v = float(v)
        elif kind is str and not isinstance(v, str):
            raise TypeError
        elif kind is int:
            if isinstance(v, bool) or int(v) != v:
                raise TypeError
            v = int(v)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{where}: {key} must be a {'number' if kind is float else kind.__name__}, got {v!r}") from None
    if kind is float and not math.isfinite(v):
        raise InputError(f"{where}: {key} must be finite, got {v}")
    return v


def _no_extra(table: dict, allowed: set[str], where: str) -> None:
    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table (a [section] with keys), got {table!r}")
    extra = sorted(set(table) - allowed)
    if extra:
        raise InputError(f"{where}: unknown key(s) {', '.join(extra)}; allowed: {', '.join(sorted(allowed))}")


_Triple = tuple[float, float, float]


def _numbers(table: dict, key: str, where: str, default, n: int = 3) -> tuple[float, ...]:
    """``table[key]`` as a tuple of ``n`` finite floats (``default`` when absent)."""
    v = table.get(key, default)
    if not (isinstance(v, (list, tuple)) and len(v) == n):
        raise InputError(f"{where}.{key} must be a list of {n} numbers, got {v!r}")
    try:
        out = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise InputError(f"{where}.{key} must be a list of {n} numbers, got {v!r}") from None
    if not all(math.isfinite(x) for x in out):
        raise InputError(f"{where}.{key} must be finite, got {v!r}")
    return out


def _filter(table: dict, where: str) -> FilterSpec:
    _no_extra(table, {"time_constant", "cutoff", "tau0"}, where)
    tc = _take(table, "time_constant", where, default=None)
    wc = _take(table, "cutoff", where, default=None)
    try:
        const = FilterConstant(time_constant=tc, cutoff=wc)
    except RefshaperError as exc:
        raise InputError(f"{where}: {exc}") from None
    if table.get("tau0") == "first_sample":
        tau0 = None
    else:
        tau0 = _take(table, "tau0", where, default=0.0)
    return FilterSpec(const, tau0)


def parse_experiment(data: dict, *, source: str = "<dict>") -> ExperimentSpec:
    """Build an :class:`ExperimentSpec` from a parsed TOML table, refusing unknown or malformed keys."""
    w = source
    _no_extra(data, {"name", "title", "figures", "description", "duration", "dt", "method", "step", "hold", "reference",
                     "gains", "controller", "plant", "noise", "prefilter", "postfilter", "paper", "generator"}, w)
    name = _take(data, "name", w, str)
    title = _take(data, "title", w, str, default=name)
    g = data.get("gains")
    if not isinstance(g, dict):
        raise InputError(f"{w}: missing table [gains] with m1, k1, m2, k2")
    _no_extra(g, {"m1", "k1", "m2", "k2"}, f"{w} [gains]")
    values = [_take(g, k, f"{w} [gains]") for k in ("m1", "k1", "m2", "k2")]
    try:
        gains = Gains(*values)
    except RefshaperError as exc:
        raise InputError(f"{w}: {exc}") from None
    duration = positive_finite(f"{w}: duration", _take(data, "duration", w, default=25.0))
    if duration <= MIN_DURATION:
        raise InputError(f"{w}: duration = {duration:g} s, but Table 2's windows reach t = {MIN_DURATION:g} s: make it "
                         f"longer than {MIN_DURATION:g}")
    dt = positive_finite(f"{w}: dt", _take(data, "dt", w, default=1e-4))
    method = _take(data, "method", w, str, default="euler")
    if method not in METHODS:
        raise InputError(f"{w}: method must be one of {sorted(METHODS)}, got {method!r}")
    step = _take(data, "step", w, default=None)
    if step is not None:
        step = positive_finite(f"{w}: step", step)
        try:
            substeps(dt, step)
        except RefshaperError as exc:
            raise InputError(f"{w}: step = {step:g} s: {exc}") from None
    hold = _take(data, "hold", w, str, default="zoh")
    if hold not in ("zoh", "linear"):
        raise InputError(f"{w}: hold must be \"zoh\" or \"linear\", got {hold!r}")
    reference = _take(data, "reference", w, str, default="paper_polyline")
    if reference not in _REFERENCES:
        raise InputError(f"{w}: reference must be one of {list(_REFERENCES)}, got {reference!r}")
    ctrl = data.get("controller", {})
    _no_extra(ctrl, {"c1", "c2"}, f"{w} [controller]")
    c1 = cast(_Triple, _numbers(ctrl, "c1", f"{w} [controller]", [14.0, 15.5, 14.5]))  # n = 3
    c2 = cast(_Triple, _numbers(ctrl, "c2", f"{w} [controller]", [167.0, 166.0, 165.0]))  # n = 3
    gen = data.get("generator", {})
    _no_extra(gen, {"x2_0"}, f"{w} [generator]")
    x2_0 = cast(_Triple, _numbers(gen, "x2_0", f"{w} [generator]", [0.01, 0.01, 0.01]))  # n = 3
    pl = data.get("plant", {})
    _no_extra(pl, {"model", "initial"}, f"{w} [plant]")
    plant = _take(pl, "model", f"{w} [plant]", str, default="canonical")
    if plant not in _PLANTS:
        raise InputError(f"{w} [plant]: model must be one of {list(_PLANTS)}, got {plant!r}")
    initial = pl.get("initial", "generator")
    if initial != "generator":  # [L, H, Z, V, theta, Psi]
        initial = _numbers(pl, "initial", f"{w} [plant]", None, 6)
    noise = None
    if "noise" in data:
        n = data["noise"]
        _no_extra(n, {"variance", "schedule", "sample_period", "seeds", "seed", "generator"}, f"{w} [noise]")
        if ("variance" in n) == ("schedule" in n):
            raise InputError(f"{w} [noise]: give exactly one of variance or schedule")
        sched: tuple[tuple[float, float], ...]
        if "variance" in n:
            var = _take(n, "variance", f"{w} [noise]")
            sched = ((0.0, var),)
        else:
            try:
                sched = tuple((float(a), float(b)) for a, b in n["schedule"])
            except (TypeError, ValueError):
                raise InputError(f"{w} [noise]: schedule must be a list of [start_time, variance] pairs") from None
        if any(v < 0 or not math.isfinite(v) for _, v in sched):
            raise InputError(f"{w} [noise]: variances must be finite and >= 0")
        starts = [a for a, _ in sched]
        if not sched or not all(math.isfinite(a) for a in starts) or any(b <= a for a, b in zip(starts, starts[1:])):
            raise InputError(f"{w} [noise]: schedule start times must be finite and strictly increasing, got "
                             f"{starts}: sort the [start_time, variance] pairs and drop repeated times")
        noise = NoiseSpec(sched, positive_finite(f"{w} [noise] sample_period", _take(n, "sample_period", f"{w} [noise]")),
                          seeds=_take(n, "seeds", f"{w} [noise]", int, default=20),
                          seed=_take(n, "seed", f"{w} [noise]", int, default=0),
                          generator=_take(n, "generator", f"{w} [noise]", str, default="numpy"))
        if noise.generator not in NOISE_GENERATORS:
            raise InputError(f"{w} [noise]: generator must be one of {', '.join(NOISE_GENERATORS)}, "
                             f"got {noise.generator!r}")
        draws = duration / noise.sample_period
        if not draws <= 10.0 * (duration / dt + 1.0) + 1e6:  # the rule of noise.held_gaussian_noise, checked here
            raise InputError(f"{w} [noise]: sample_period = {noise.sample_period:g} s means {draws:.3g} noise draws for "
                             f"{duration / dt + 1.0:.3g} samples: make it at least the sample period dt = {dt:g} s")
        if noise.seeds < 1:
            raise InputError(f"{w} [noise]: seeds must be >= 1")
        if noise.seed < 0:
            raise InputError(f"{w} [noise]: seed must be >= 0 (numpy seeds are non-negative)")
    pre = _filter(data["prefilter"], f"{w} [prefilter]") if "prefilter" in data else None
    post = _filter(data["postfilter"], f"{w} [postfilter]") if "postfilter" in data else None
    paper = data.get("paper", {})
    return ExperimentSpec(name=name, title=title, gains=gains, duration=duration, dt=dt, method=method, step=step, hold=hold,
                          reference=reference, figures=str(data.get("figures", "")),
                          description=str(data.get("description", "")), c1=c1, c2=c2, plant=plant,
                          plant_initial=initial, x2_0=x2_0, noise=noise, prefilter=pre, postfilter=post,
                          paper=paper.get("table2", {}) if isinstance(paper, dict) else {}, source=source)


def builtin_names() -> list[str]:
    """Names of the built-in experiments, in the paper's order."""
    order = ["deterministic", "exp1a", "exp1b", "exp2", "exp3", "exp4", "exp5"]
    have = {p.name[:-5] for p in resources.files(__package__).iterdir() if p.name.endswith(".toml")}
    return [n for n in order if n in have] + sorted(have - set(order))


def load_experiment(name_or_file: str | Path) -> ExperimentSpec:
    """A built-in experiment by name, or a TOML file by path."""
    s = str(name_or_file)
    if s in builtin_names():
        res = resources.files(__package__) / f"{s}.toml"
        text, source = res.read_text(encoding="utf-8"), f"{s}.toml"
    else:
        p = Path(s)
        if not p.exists():
            raise InputError(f"no built-in experiment or file named {s!r}: see 'refshaper list'")
        if p.is_dir():
            raise InputError(f"{s} is a directory, not an experiment TOML file")
        if p.stat().st_size > 1_000_000:
            raise InputError(f"{s} is larger than 1 MB: not an experiment definition")
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"{s}: not UTF-8 text (byte {exc.start}): save the experiment as UTF-8 TOML "
                             "('refshaper list --show NAME' prints one to start from)") from None
        except OSError as exc:
            raise InputError(f"{s}: cannot read the experiment file: {exc.strerror or exc}") from None
        if not text.strip():
            raise InputError(f"{s}: the file is empty: an experiment needs at least name and [gains] "
                             "('refshaper list --show NAME' prints one to start from)")
        source = str(p)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{source} is not valid TOML: {exc}") from None
    return parse_experiment(data, source=source)
