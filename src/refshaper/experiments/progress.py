"""Progress at the level of the work, from inside a task: one bar on stderr with an ETA, and phase timings.

A long command is a few tasks (``refshaper compare --input`` is one), each of many units of work (a candidate
parameter set tried, a method evaluated, a run flown). The work calls :func:`advance` for every unit it finishes,
wherever it runs: in this process, or in a worker of the task engine's local pool (:func:`refshaper.experiments.
tasks.run_tasks` shares one counter with its forked workers, :func:`shared_counter`), and the engine's bar counts
units, not tasks, so that it moves inside a task and its ETA (tqdm's: the units left at the rate so far) means
something. On a Dask cluster the bar counts tasks (the counter is not shared across machines).

:class:`Phases` times a command's phases (scenarios, tuning, evaluation, plots, report) for its summary line, so that
a slow phase is visible.

Examples
--------
>>> ph = Phases()
>>> with ph("plots"):
...     pass
>>> ph.add("tuning", 12.5)
>>> ph.summary(total=13.0)
'13 s: plots 0 s, tuning 12 s'
>>> ph.summary(total=13.0).startswith("13 s")
True
>>> advance()  # outside any run: nothing to report, nothing happens
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["advance", "share", "shared_counter", "Phases", "bar"]

#: The counter the workers of a local pool add to (a ``multiprocessing.Value``), None outside a pool.
_counter: Any = None
#: In-process runs: the bar's update, called with the units done.
_on_advance: Callable[[int], Any] | None = None


def advance(n: int = 1) -> None:
    """Report ``n`` more units of work done (a no-op outside a run that shows progress)."""
    if _counter is not None:
        with _counter.get_lock():
            _counter.value += n
    elif _on_advance is not None:
        _on_advance(n)


@contextlib.contextmanager
def share(units: int) -> Iterator[Callable[[], None]]:
    """A block of work worth ``units``: the block's ``step()`` advances one unit (at most ``units`` in all), and
    leaving the block advances what is left, so the total is exact whatever the block did (a candidate skipped, an
    error)."""
    done = 0

    def step() -> None:
        nonlocal done
        if done < units:
            done += 1
            advance(1)

    try:
        yield step
    finally:
        if units > done:
            advance(units - done)


def shared_counter(ctx) -> Any:
    """A counter of units shared with the workers a ``multiprocessing`` context ``ctx`` forks."""
    return ctx.Value("q", 0)


def _install(counter: Any) -> None:
    """In a worker of the pool: report to the shared ``counter`` (the pool's initializer calls it)."""
    global _counter, _on_advance
    _counter, _on_advance = counter, None


@contextlib.contextmanager
def bar(total: int, desc: str, unit: str, enabled: bool):
    """The progress bar of one run on stderr (tqdm: count, rate, elapsed and remaining time), or None; while it is
    open, :func:`advance` in this process moves it."""
    global _on_advance
    if not enabled:
        yield None
        return
    import sys

    from tqdm import tqdm

    b = tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, mininterval=0.5, smoothing=0.1)
    previous, _on_advance = _on_advance, b.update
    try:
        yield b
    finally:
        _on_advance = previous
        b.refresh()  # the last count, which the rate limit of the display may have skipped
        b.close()


class Phases:
    """Wall time per phase of a command, in the order first seen; ``with phases("plots"): ...`` times a block,
    :meth:`add` adds a time measured elsewhere (a worker's tuning, summed)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextlib.contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.add(name, time.perf_counter() - start)

    def add(self, name: str, seconds: float) -> None:
        self.seconds[name] = self.seconds.get(name, 0.0) + float(seconds)

    def summary(self, *, total: float | None = None, note: str = "") -> str:
        """``"T s: phase A s, phase B s"`` (``note`` after the phases, e.g. that some are summed over workers)."""
        parts = ", ".join(f"{k} {v:.0f} s" for k, v in self.seconds.items())
        head = "" if total is None else f"{total:.0f} s: "
        return f"{head}{parts}{f' ({note})' if note else ''}"
