"""The task engine and the seed aggregation shared by ``refshaper reproduce`` and ``refshaper sweep``."""

import _thread
import math
import multiprocessing
import signal
import threading
import time

import numpy as np
import pytest

from refshaper.errors import FlightModeError, InputError
from refshaper.experiments.tasks import TaskError, aggregate_seeds, run_tasks, seed_statistics


def square_or_fail(k: int) -> int:
    """A task: k squared; a RefshaperError for 3, a bug (ZeroDivisionError) for -1."""
    if k == 3:
        raise FlightModeError("left the flight mode")
    if k == -1:
        return 1 // 0
    return k * k


@pytest.mark.parametrize("workers", [1, 2])
def test_results_in_task_order_and_errors_become_rows(workers):
    done = run_tasks(square_or_fail, range(8), workers=workers)
    assert done.runner == "local" and done.workers == workers
    assert done.results[:3] == [0, 1, 4] and done.results[4:] == [16, 25, 36, 49]
    assert done.results[3] == TaskError("FlightModeError", "left the flight mode")
    assert str(done.results[3]) == "FlightModeError: left the flight mode" and done.failed == 1


def a_short_task(k: int) -> int:
    time.sleep(0.001)
    return k


def _manager_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if type(t).__name__ == "_ExecutorManagerThread"]


@pytest.fixture
def ctrl_c_acts():
    """Ctrl-C raising KeyboardInterrupt, as in a terminal. A suite started in the background of a non-interactive
    shell (``pytest &``) inherits SIGINT *ignored*: Python then installs no handler, ``interrupt_main`` does nothing
    and the test below failed with "DID NOT RAISE" (seen once, in such a run)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_while_waiting_stops_the_pool_and_leaves_no_thread_to_join(ctrl_c_acts):
    """A Ctrl-C (here ``interrupt_main``) at any moment of a pooled run raises KeyboardInterrupt and leaves no lock of
    the executor held: the pool's manager thread ends, so the interpreter's exit (which joins it) cannot hang. On the
    code that let the KeyboardInterrupt fly inside ``concurrent.futures.wait`` (its per-future lock loop) or inside a
    ``Condition.__enter__`` of ``submit``, the manager thread stayed blocked on a lock (this test failed there in
    most runs; the command hung after printing "interrupted")."""

    def interrupt_after(delay: float) -> None:
        # from when both workers are forked, so that the interrupt meets the submits and the wait, not the fork
        deadline = time.monotonic() + 60
        while len(multiprocessing.active_children()) < 2 and time.monotonic() < deadline:
            time.sleep(0.001)
        time.sleep(delay)
        _thread.interrupt_main()

    for delay in (0.0, 0.05, 0.11, 0.23, 0.37):
        timer = threading.Thread(target=interrupt_after, args=(delay,))
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            run_tasks(a_short_task, range(4000), workers=2)
        timer.join()
        deadline = time.monotonic() + 10
        while _manager_threads() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not _manager_threads(), f"the pool's manager thread is still running {delay} s into the wait"


def test_an_exception_that_is_not_a_refshaper_error_propagates():
    with pytest.raises(ZeroDivisionError):
        run_tasks(square_or_fail, [1, -1], workers=1)


def test_dask_runner_gives_the_same_results():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as c:
        remote = run_tasks(square_or_fail, range(6), scheduler=c.scheduler_address)
    assert remote.runner == "dask" and remote.workers == 1
    assert remote.results == run_tasks(square_or_fail, range(6), workers=2).results


def test_seed_statistics_are_numpys():
    x = np.array([0.3, 1.2, -0.5, 2.0, 0.7])
    s = seed_statistics(x)
    assert list(s) == ["mean", "std", "min", "max", "q05", "q50", "q95"]
    assert s["mean"] == x.mean() and s["std"] == x.std(ddof=1) and (s["min"], s["max"]) == (-0.5, 2.0)
    assert [s["q05"], s["q50"], s["q95"]] == np.quantile(x, [0.05, 0.5, 0.95]).tolist()
    assert seed_statistics([4.0], ("std", "mean")) == {"std": 0.0, "mean": 4.0}  # one seed: no spread
    assert all(math.isnan(v) for v in seed_statistics([], ("mean", "q95")).values())
    with pytest.raises(InputError, match="unknown statistic"):
        seed_statistics(x, ("median",))


def test_aggregate_seeds_leaves_failed_runs_out():
    rows = [{"e": 1.0, "f": 2.0}, {"error": "FlightModeError: ..."}, {"e": 3.0, "error": ""},
            TaskError("StabilityError", "step too long")]
    agg = aggregate_seeds(rows, {"e": lambda r: r["e"], "f": lambda r: r.get("f")}, stats=("mean", "max"))
    assert (agg.runs, agg.failed, len(agg.ok)) == (4, 2, 2)
    assert agg.stats["e"] == {"mean": 2.0, "max": 3.0}
    assert agg.stats["f"] == {"mean": 2.0, "max": 2.0}  # a row without the indicator gives no value
    assert agg.first_error == "FlightModeError: ..."
    none = aggregate_seeds([TaskError("InputError", "bad")], {"e": lambda r: r["e"]})
    assert none.stats["e"] is None and none.first_error == "InputError: bad"
