"""One task engine and one seed aggregation, for ``refshaper reproduce`` and ``refshaper sweep`` alike.

**Tasks.** :func:`run_tasks` calls ``fn(task)`` for every task and returns the results in task order, whatever
order they finish in. The tasks run

* in this process, when there is one worker or one task;
* on a local process pool of ``workers`` processes (default: all cores) started with the *fork* context, so that
  the workers inherit the loaded package and its compiled kernels instead of importing and compiling them again;
* on a Dask cluster, given ``scheduler``: the address of a ``dask.distributed`` scheduler
  (``"tcp://host:8786"``) or a ``dask.distributed.Client`` (the ``cluster`` extra).

A task that raises :class:`~refshaper.errors.RefshaperError` (a grid point the loop cannot fly, a step too long
for the gains, ...) gives a :class:`TaskError` in its place, not a crash of the whole run; any other exception is a
bug and propagates. ``fn`` must be a module-level function (it is pickled to the workers). A task's result depends
only on the task, so every runner gives the same numbers.

**Seeds.** :func:`seed_statistics` is the one summary of an indicator over seeds (mean, sample standard deviation,
min, max, 5/50/95 % quantiles), and :func:`aggregate_seeds` applies it to every indicator of a group of runs,
leaving the failed runs out.

Examples
--------
>>> seed_statistics([1.0, 2.0, 3.0], ("mean", "std", "q50"))
{'mean': 2.0, 'std': 1.0, 'q50': 2.0}
>>> rows = [{"e": 1.0}, {"e": 3.0}, {"error": "FlightModeError: left the flight mode"}]
>>> agg = aggregate_seeds(rows, {"e": lambda r: r["e"]}, stats=("mean", "max"))
>>> agg.runs, agg.failed, agg.stats["e"]
(3, 1, {'mean': 2.0, 'max': 3.0})
"""

from __future__ import annotations

import contextlib
import math
import os
import queue
import signal
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from multiprocessing import get_context
from typing import Any
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from ..errors import InputError, RefshaperError
from . import progress
from .progress import bar as progress_bar

__all__ = ["TaskError", "TaskRun", "run_tasks", "call_guarded", "SEED_STATISTICS", "seed_statistics",
           "SeedAggregate", "aggregate_seeds", "CONNECT_TIMEOUT"]

#: How long to wait for a Dask scheduler before giving up.
CONNECT_TIMEOUT = "10s"
#: Every statistic :func:`seed_statistics` knows, in table order.
SEED_STATISTICS = ("mean", "std", "min", "max", "q05", "q50", "q95")
_QUANTILES = {"q05": 0.05, "q50": 0.5, "q95": 0.95}
#: Held off while the pool forks its workers: Python runs a signal's handler in the fork hooks (logging's lock
#: release), where an exception is printed and dropped, so a Ctrl-C there was lost and the sweep went on.
_FORK_HELD = {getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)}


# ----------------------------------------------------------------------------------------------------
# tasks
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TaskError:
    """A task that raised a :class:`~refshaper.errors.RefshaperError`: the exception's class name and message."""

    kind: str
    message: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.message}"


@dataclass(frozen=True)
class TaskRun:
    """The results of :func:`run_tasks` in task order (``fn``'s return value or a :class:`TaskError` each), and
    where they ran: ``runner`` is ``"local"`` or ``"dask"``, ``workers`` the processes (local) or Dask workers."""

    results: list[Any]
    runner: str
    workers: int

    @property
    def failed(self) -> int:
        """Number of tasks that gave a :class:`TaskError`."""
        return sum(isinstance(r, TaskError) for r in self.results)


def call_guarded(fn: Callable[[Any], Any], task: Any) -> Any:
    """``fn(task)``, or a :class:`TaskError` if it raises a :class:`~refshaper.errors.RefshaperError`."""
    try:
        return fn(task)
    except RefshaperError as exc:
        return TaskError(type(exc).__name__, str(exc))


def _local(call: Callable[[Any], Any], tasks: list, workers: int, bar, units: list[int] | None) -> list:
    """``units`` None: the bar counts tasks; else the tasks report their units (:func:`progress.advance`)."""
    if workers == 1 or len(tasks) <= 1:
        out = []
        for t in tasks:
            out.append(call(t))
            if bar is not None and units is None:
                bar.update()
        return out
    results: dict[int, Any] = {}
    ctx = get_context("fork")
    counter = progress.shared_counter(ctx) if bar is not None and units is not None else None
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init, initargs=(counter,))
    # Finished tasks are announced on a queue by a done-callback (run in the pool's manager thread), and this
    # thread only waits on that queue. Not ``concurrent.futures.wait``: it takes every pending future's lock one by
    # one, and a Ctrl-C landing inside that loop leaves some held for ever; the manager thread then blocks on one
    # and the interpreter's exit joins it: the command hung after printing "interrupted" (3 Ctrl-C in 30).
    finished: queue.SimpleQueue[int] = queue.SimpleQueue()
    try:
        futs = []
        for i, t in enumerate(tasks):
            if i == 0:  # the first submit forks the workers: a signal met inside the fork hooks would be lost
                held = signal.pthread_sigmask(signal.SIG_BLOCK, _FORK_HELD)
                try:
                    f = pool.submit(call, t)
                finally:
                    signal.pthread_sigmask(signal.SIG_SETMASK, held)
            else:
                f = pool.submit(call, t)
            f.add_done_callback(partial(_announce, finished, i))
            futs.append(f)
        left = len(futs)
        while left:
            with contextlib.suppress(queue.Empty):
                i = finished.get(timeout=0.5)
                results[i] = futs[i].result()
                left -= 1
                if bar is not None and counter is None:
                    bar.update()
            if counter is not None:
                bar.update(counter.value - bar.n)
    except BaseException:  # an interruption or a bug: stop the workers now, do not wait for their tasks
        _stop(pool)
        raise
    pool.shutdown(wait=True)
    return [results[i] for i in range(len(tasks))]


def _announce(finished: queue.SimpleQueue, i: int, _future: Future) -> None:
    """Task ``i`` is finished (a done-callback: it runs in the pool's manager thread)."""
    finished.put(i)


def _worker_init(counter=None) -> None:
    """In each worker: Ctrl-C (SIGINT to the whole process group) is for the parent, which stops the workers;
    SIGTERM ends a worker at once (the parent's handler, inherited through fork, would raise in it). With a
    ``counter``, the worker's progress goes there."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _FORK_HELD)  # held by the parent while it forked
    progress._install(counter)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and terminate the workers (``ProcessPoolExecutor`` has no public way before
    Python 3.14: its ``_processes``)."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        with contextlib.suppress(Exception):
            p.terminate()
    for p in processes:
        with contextlib.suppress(Exception):
            p.join(timeout=5)


def _distributed(call: Callable[[Any], Any], tasks: list, scheduler, bar, units: list[int] | None) -> tuple[list, int]:
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise InputError("--scheduler needs dask.distributed: install refshaper with the 'cluster' extra") from None
    own = not isinstance(scheduler, Client)
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT) if own else scheduler
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
    try:
        futs = client.map(call, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(futs)}
        results: dict[int, Any] = {}
        for f in dask_completed(futs):
            results[index[f.key]] = f.result()
            if bar is not None:  # the workers' own progress does not cross machines: a task's units at its end
                bar.update(1 if units is None else units[index[f.key]])
        n_workers = len(client.scheduler_info().get("workers", {}))
    finally:
        if own:
            client.close()
    return [results[i] for i in range(len(tasks))], n_workers


def run_tasks(fn: Callable[[Any], Any], tasks: Iterable[Any], *, workers: int | None = None, scheduler=None,
              progress: bool = False, desc: str = "runs", units: Sequence[int] | None = None,
              unit: str = "run") -> TaskRun:
    """Run ``fn(task)`` for every task, locally or on a Dask cluster (module docstring); results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function of one task.
    tasks : iterable
        The tasks (picklable).
    workers : int, optional
        Local processes (default: all cores); ignored with ``scheduler``.
    scheduler : str or dask.distributed.Client, optional
        Run on this Dask cluster instead.
    progress : bool
        Show a progress bar on stderr, labelled ``desc``, with its ETA.
    units : sequence of int, optional
        The units of work of each task (``unit`` names them), which ``fn`` reports as it goes with
        :func:`refshaper.experiments.progress.advance`: the bar then counts units and moves inside a task. Default:
        the bar counts tasks.
    """
    tasks = list(tasks)
    call = partial(call_guarded, fn)
    per_task = None if units is None else [int(u) for u in units]
    if per_task is not None and len(per_task) != len(tasks):
        raise InputError(f"units: {len(per_task)} values for {len(tasks)} tasks")
    total = len(tasks) if per_task is None else sum(per_task)
    with progress_bar(total, desc, unit if per_task is not None else "task", progress) as bar:
        if scheduler is not None:
            results, n_workers = _distributed(call, tasks, scheduler, bar, per_task)
            return TaskRun(results, "dask", n_workers)
        n_workers = max(1, int(workers or os.cpu_count() or 1))
        return TaskRun(_local(call, tasks, n_workers, bar, per_task), "local", n_workers)


# ----------------------------------------------------------------------------------------------------
# seeds
# ----------------------------------------------------------------------------------------------------
def seed_statistics(values: Sequence[float], stats: Sequence[str] = SEED_STATISTICS) -> dict[str, float]:
    """The statistics ``stats`` (names of :data:`SEED_STATISTICS`) of one indicator over seeds.

    ``std`` is the sample standard deviation (``ddof = 1``; 0 for a single seed); ``q05``, ``q50``, ``q95`` are
    :func:`numpy.quantile` (linear interpolation). With no values every statistic is NaN.
    """
    unknown = [s for s in stats if s not in SEED_STATISTICS]
    if unknown:
        raise InputError(f"unknown statistic(s) {', '.join(unknown)}: choose from {', '.join(SEED_STATISTICS)}")
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return dict.fromkeys(stats, math.nan)
    every: dict[str, float] = {}
    for s in stats:
        if s == "mean":
            every[s] = float(x.mean())
        elif s == "std":
            every[s] = float(x.std(ddof=1)) if x.size > 1 else 0.0
        elif s == "min":
            every[s] = float(x.min())
        elif s == "max":
            every[s] = float(x.max())
    wanted = [s for s in stats if s in _QUANTILES]
    if wanted:
        q = np.quantile(x, [_QUANTILES[s] for s in wanted])
        every.update({s: float(v) for s, v in zip(wanted, q)})
    return {s: every[s] for s in stats}


def _failed(row: Any) -> bool:
    return isinstance(row, TaskError) or (isinstance(row, Mapping) and bool(row.get("error")))


@dataclass(frozen=True)
class SeedAggregate:
    """Runs of one group (an experiment, a grid point) over seeds, summarised per indicator.

    ``stats[name]`` is :func:`seed_statistics` of the indicator over the successful runs, or None when none of them
    gave a value; ``ok`` are the successful runs; ``first_error`` the error of the first failed run.
    """

    runs: int
    failed: int
    stats: dict[str, dict[str, float] | None]
    ok: list[Any] = field(default_factory=list)
    first_error: str | None = None


def aggregate_seeds(rows: Sequence[Any], indicators: Mapping[str, Callable[[Any], float | None]], *,
                    stats: Sequence[str] = SEED_STATISTICS,
                    failed: Callable[[Any], bool] = _failed) -> SeedAggregate:
    """Summarise ``rows`` (one per seed) over seeds, failed runs excluded.

    ``indicators`` maps a name to the function reading that indicator from a row (None where a row has none).
    A row has failed when ``failed(row)`` is true: by default a :class:`TaskError`, or a mapping with a non-empty
    ``"error"``.
    """
    ok = [r for r in rows if not failed(r)]
    bad = [r for r in rows if failed(r)]
    first_error = None
    if bad:
        first_error = str(bad[0]) if isinstance(bad[0], TaskError) else str(bad[0]["error"])
    out: dict[str, dict[str, float] | None] = {}
    for name, read in indicators.items():
        values = [v for v in (read(r) for r in ok) if v is not None]
        out[name] = seed_statistics(values, stats) if values else None
    return SeedAggregate(runs=len(rows), failed=len(bad), stats=out, ok=ok, first_error=first_error)
