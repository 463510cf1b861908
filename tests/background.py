"""The few slow subprocess jobs of the suite, started early and run on the other core while the tests run.

Most of the suite keeps one core busy (one Python process, one test at a time); a handful of tests spend their time
waiting on a subprocess that shares nothing with the rest of the session: the documentation site's build, mypy, a
fresh virtual environment installing the package, the quick start's full ``refshaper reproduce``. Those tests
declare their job here (``@job(...)`` at import, that is at collection); when the collection ends
(``conftest.pytest_collection_finish``) the jobs that a selected test needs start, one after another in the order
the tests come, in one background thread. A test asks for its job's result with ``result(name)`` (waiting for it
if it is still running, running it there and then if it never started) and checks it exactly as it checked the
command it used to run itself: a job only moves *when* a command runs, never what it runs or what is checked.

Isolation: a job writes only into its own fresh folder (``workdir``, removed when the session ends) and its commands
run with their own numba cache (``NUMBA_CACHE_DIR``, one for the session's jobs, which run one at a time): numba's
cache index is read-modified-written by each process saving a kernel, so two processes saving specialisations of one
kernel at once could lose one's entry (a later ``cache_misses`` in tests/test_layout.py). When the session ends
(normally, on ``-x``, on Ctrl-C) a job still running is killed (the process this module started, by its handle).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import threading
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Job:
    """One job: ``run(workdir, env)`` returns what its test checks (``env``: the environment for its commands, as the
    session started, with the jobs' own numba cache); ``needed_by`` names the tests (or fixtures) of module
    ``module`` that wait for it."""

    name: str
    module: str
    needed_by: tuple[str, ...]
    run: Callable[[Path, dict], object]
    done: threading.Event = field(default_factory=threading.Event)
    started: bool = False
    value: object = None
    error: BaseException | None = None
    trace: str = ""


_JOBS: dict[str, Job] = {}
_LOCK = threading.Lock()
_RUNNING: list[subprocess.Popen] = []
_ROOT: list[Path] = []
_STOP = threading.Event()
_CWD = os.getcwd()


def job(name: str, *, needed_by: tuple[str, ...]) -> Callable:
    """Declare ``fn(workdir, env)`` as the job ``name`` of the calling test module, needed by the tests or fixtures
    of that module named in ``needed_by``."""
    def register(fn: Callable[[Path, dict], object]) -> Callable[[Path, dict], object]:
        _JOBS[name] = Job(name, fn.__module__, tuple(needed_by), fn)
        return fn
    return register


def run(args, *, timeout: float, **kwargs) -> subprocess.CompletedProcess:
    """``subprocess.run(args, timeout=timeout, **kwargs)`` (``capture_output``, ``text``, ``check`` as there; no
    ``cwd``: the folder the session started in), with the process known to this module so that the end of the
    session can stop it."""
    check = kwargs.pop("check", False)
    if kwargs.get("cwd") is None:  # where the session started, not where a test running meanwhile has gone (chdir)
        kwargs["cwd"] = _CWD
    if kwargs.pop("capture_output", False):
        kwargs["stdout"] = kwargs["stderr"] = subprocess.PIPE
    with subprocess.Popen(args, **kwargs) as proc:
        with _LOCK:
            _RUNNING.append(proc)
        try:
            if _STOP.is_set():
                proc.kill()
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise
        finally:
            with _LOCK:
                _RUNNING.remove(proc)
    done = subprocess.CompletedProcess(proc.args, proc.returncode, out, err)
    if check:
        done.check_returncode()
    return done


def _root() -> Path:
    with _LOCK:
        if not _ROOT:
            _ROOT.append(Path(tempfile.mkdtemp(prefix="refshaper-background-")))
        return _ROOT[0]


def _execute(j: Job, environ: dict) -> None:
    try:
        workdir = _root() / j.name
        workdir.mkdir()
        env = {**environ, "NUMBA_CACHE_DIR": str(_root() / "numba-cache")}
        j.value = j.run(workdir, env)
    except BaseException as exc:  # noqa: BLE001 - handed to the test that waits for it
        j.error, j.trace = exc, traceback.format_exc()
    finally:
        j.done.set()


def start(items) -> list[str]:
    """Start, in one background thread, the jobs that the selected test items need (in the order of the first item
    needing each); return their names."""
    order: list[Job] = []
    for item in items:
        module = getattr(getattr(item, "module", None), "__name__", None)
        names = {getattr(item, "originalname", item.name), *getattr(item, "fixturenames", ())}
        for j in _JOBS.values():
            if j.module == module and names & set(j.needed_by) and j not in order:
                order.append(j)
    for j in order:
        j.started = True
    # the environment as the session starts: a test running meanwhile may change os.environ (monkeypatch.setenv)
    environ = dict(os.environ)

    def worker() -> None:
        for j in order:
            if _STOP.is_set():
                j.error = RuntimeError("the session ended before the job ran")
                j.done.set()
                continue
            _execute(j, environ)

    if order:
        threading.Thread(target=worker, name="background-jobs", daemon=True).start()
    return [j.name for j in order]


def result(name: str) -> object:
    """The job's result (waits for it); a job not started (its test selected some other way) runs now. An error of
    the job is raised here, in the test, with the job's traceback."""
    j = _JOBS[name]
    if not j.started:
        j.started = True
        _execute(j, dict(os.environ))
    j.done.wait()
    if j.error is not None:
        raise RuntimeError(f"background job {name!r} failed:\n{j.trace}") from j.error
    return j.value


def stop() -> None:
    """End of the session: kill what still runs, remove the jobs' folders."""
    _STOP.set()
    with _LOCK:
        for proc in _RUNNING:
            proc.kill()
    for j in _JOBS.values():
        if j.started:
            j.done.wait(timeout=30)
    if _ROOT:
        shutil.rmtree(_ROOT[0], ignore_errors=True)
