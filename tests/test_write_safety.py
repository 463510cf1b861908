"""Interrupted and failing writes lose nothing: SIGINT, SIGTERM, a full disk (issue 11, item 4).

Every case runs the real command in a subprocess. The interruptions are delivered at chosen points by the process
itself (``os.kill(os.getpid(), ...)`` from a patched function: while computing, half-way through writing a file,
between the two renames that swap a ``--force`` output into place), or from outside to a sweep whose worker
processes are running. The full disk is a file-size limit (``RLIMIT_FSIZE``, SIGXFSZ ignored, so that a write past
it fails with EFBIG). After each: no output directory (or the existing one exactly as it was), no ``.NAME.partial-*``
or ``.NAME.old-*`` beside it, no worker process left, and one line on stderr.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import fuzz_corpus as fc
import pytest

import refshaper

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and resource limits")
SRC = str(Path(refshaper.__file__).resolve().parents[1])
ENV = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}

#: Runs ``refshaper.cli.main(argv)`` after arranging for a signal at a point of the run.
HOOK = r"""
import os, signal, sys
import numpy as np
import refshaper.commands.cmd_run as cmd_run
from refshaper.cli import main

point, sig, argv = sys.argv[1], getattr(signal, sys.argv[2]), sys.argv[3:]
fire = lambda: os.kill(os.getpid(), sig)
if point == "compute":  # while the experiment runs, before any output exists
    run = cmd_run.run_experiment
    cmd_run.run_experiment = lambda *a, **k: (fire(), run(*a, **k))[1]
elif point == "mid-write":  # half of timeseries.csv written (metrics.json already is)
    def savetxt(fname, *a, **k):
        with open(fname, "w") as fh:
            fh.write("t,chi_1,chi_2\n0.0,0.0,10")
            fh.flush()
            fire()
        raise AssertionError("the signal did not stop the write")
    np.savetxt = savetxt
elif point == "swap":  # between the two renames of a --force output
    replace = os.replace
    def once_then_signal(a, b):
        replace(a, b)
        if ".out.old-" in str(b):  # the old output moved aside: the new one is not in place yet
            fire()
    os.replace = once_then_signal
sys.exit(main(argv))
"""


def _experiment(tmp_path: Path) -> Path:
    f = tmp_path / "small.toml"
    f.write_bytes(fc.toml_bytes(fc.experiment_table()))
    return f


def _existing(out: Path) -> dict[str, bytes]:
    out.mkdir()
    (out / "precious.txt").write_text("results of last week\n")
    (out / "metrics.json").write_text("{}\n")
    return _snapshot(out)


def _snapshot(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


def _one_line(stderr: str, expect: str) -> None:
    lines = [line for line in stderr.strip().splitlines() if not line.startswith("running ")]
    assert "Traceback" not in stderr, stderr
    assert len(lines) == 1 and expect in lines[0], stderr


def _sigint_as_a_terminal_sends_it() -> None:
    """In the child: SIGINT back to its default action. A job started in the background of a non-interactive shell
    (``cmd &``, as a CI runner may start the suite) inherits SIGINT *ignored*, and Python then installs no
    KeyboardInterrupt handler; the command is tested as a user's Ctrl-C reaches it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _hooked(point: str, sig: str, argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", HOOK, point, sig, *argv], capture_output=True, text=True, env=ENV,
                          cwd=cwd, timeout=120, preexec_fn=_sigint_as_a_terminal_sends_it)


@pytest.mark.parametrize("point,existing,sig,code", [
    ("compute", False, "SIGINT", 130), ("mid-write", False, "SIGTERM", 143),
    ("mid-write", True, "SIGINT", 130), ("mid-write", True, "SIGTERM", 143)],
    ids=["computing-SIGINT", "writing-SIGTERM", "writing over --force-SIGINT", "writing over --force-SIGTERM"])
def test_an_interrupted_run_leaves_nothing_and_never_damages_an_existing_output(point, existing, sig, code, tmp_path):
    out = tmp_path / "out"
    before = _existing(out) if existing else None
    p = _hooked(point, sig, ["run", str(_experiment(tmp_path)), "--out", str(out), "--no-figures"]
                + (["--force"] if existing else []), tmp_path)
    assert p.returncode == code, p.stderr
    _one_line(p.stderr, "interrupted (SIGINT)" if sig == "SIGINT" else "terminated (SIGTERM)")
    assert fc.leftovers(out) == []
    assert (_snapshot(out) == before) if existing else not out.exists()


def test_a_signal_while_the_output_is_swapped_acts_after_it(tmp_path):
    out = tmp_path / "out"
    _existing(out)
    p = _hooked("swap", "SIGTERM", ["run", str(_experiment(tmp_path)), "--out", str(out), "--no-figures", "--force"],
                tmp_path)
    assert p.returncode == 143, p.stderr  # terminated, but only once the new output was in place
    assert sorted(_snapshot(out)) == ["metrics.json", "timeseries.csv"] and fc.leftovers(out) == []
    assert (out / "metrics.json").read_text() != "{}\n"


def _limited(limit: int):
    def apply():
        import resource

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG instead of killing
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


@pytest.mark.parametrize("command,existing", [("run", False), ("smooth", True)], ids=["run-new", "smooth-force"])
def test_a_full_disk_leaves_nothing_and_never_damages_an_existing_output(command, existing, tmp_path):
    out = tmp_path / "out"
    before = _existing(out) if existing else None
    if command == "run":  # timeseries.csv: 1051 rows of 25 values, about 250 kB
        argv = ["run", str(_experiment(tmp_path)), "--out", str(out), "--no-figures"]
    else:  # reference.csv: about 4000 rows, 350 kB
        plan = tmp_path / "m.plan"
        plan.write_bytes(fc.plan_bytes(fc.plan_template()))
        argv = ["smooth", str(plan), "--out", str(out), "--no-plots", "--no-html"]
    p = subprocess.run([sys.executable, "-m", "refshaper", *argv] + (["--force"] if existing else []),
                       capture_output=True, text=True, env=ENV, cwd=tmp_path, timeout=120, preexec_fn=_limited(100_000))
    assert p.returncode == 1, p.stderr
    _one_line(p.stderr, "File too large")
    assert "nothing was written" in p.stderr and (("the existing one is unchanged" in p.stderr) == existing)
    assert fc.leftovers(out) == []
    assert (_snapshot(out) == before) if existing else not out.exists()


def _processes_naming(marker: str) -> list[int]:
    """Live processes whose command line contains ``marker`` (the sweep and its forked workers)."""
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if marker.encode() in (d / "cmdline").read_bytes():
                    found.append(int(d.name))
            except OSError:
                continue
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the worker processes")
@pytest.mark.parametrize("sig,group,code", [("SIGINT", True, 130), ("SIGTERM", False, 143)],
                         ids=["ctrl-c to the process group", "SIGTERM to the parent"])
def test_an_interrupted_sweep_stops_its_workers_and_leaves_nothing(sig, group, code, tmp_path):
    out = tmp_path / "sweep-out"
    proc = subprocess.Popen([sys.executable, "-m", "refshaper", "sweep", str(_experiment(tmp_path)), "--seeds", "4000",
                             "--workers", "2", "--no-progress", "--no-plot", "--no-html", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, cwd=tmp_path,
                            start_new_session=True, preexec_fn=_sigint_as_a_terminal_sends_it)
    deadline = time.monotonic() + 60
    while not fc.leftovers(out) and time.monotonic() < deadline and proc.poll() is None:  # the output is open
        time.sleep(0.02)
    while len(_processes_naming(str(out))) < 3 and time.monotonic() < deadline and proc.poll() is None:  # workers
        time.sleep(0.02)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    time.sleep(0.3)  # the workers are running tasks
    (os.killpg(proc.pid, getattr(signal, sig)) if group else proc.send_signal(getattr(signal, sig)))
    try:
        # generous: a fresh install compiles its kernels on first use, and a signal waits for a compilation (a C
        # call) to return; at load 8 on 2 cores this took over 30 s once (a hang still fails, at 120 s)
        _, err = proc.communicate(timeout=120)
    finally:
        for pid in _processes_naming(str(out)):  # never leave them, even when the test fails
            os.kill(pid, signal.SIGKILL)
    assert proc.returncode == code, err
    _one_line(err, "interrupted" if sig == "SIGINT" else "terminated")
    time.sleep(0.2)
    assert _processes_naming(str(out)) == [], "worker processes left running"
    assert not out.exists() and fc.leftovers(out) == []


def test_main_in_process_restores_the_signal_handlers(tmp_path):
    from refshaper.cli import main

    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)
    assert main(["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)) == before
