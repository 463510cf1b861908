"""The task engine and the seed aggregation shared by ``refshaper reproduce`` and ``refshaper sweep``."""

import _thread
import math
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


def test_ctrl_c_while_waiting_stops_the_pool_and_leaves_no_thread_to_join():
    """A Ctrl-C (here ``interrupt_main``) at any moment of the wait leaves no lock held: the pool's manager thread
    ends, so the interpreter's exit (which joins it) cannot hang. Waiting with ``concurrent.futures.wait`` on 4000
    futures, a Ctrl-C landed inside its lock loop and left the manager thread blocked (this test failed on that
    code; the command hung after printing "interrupted")."""
    for delay in (0.05, 0.11, 0.23, 0.37, 0.5):
        timer = threading.Timer(delay, _thread.interrupt_main)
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
