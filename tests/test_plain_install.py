"""``pip install .`` without extras gives the main commands everything they write by default: a fresh virtual
environment (it sees none of the test extras, nor this interpreter's packages), the project installed into it from a
copy of its sources as a user would, then ``refshaper smooth`` writes ``report.html`` with no warning.

What this proves: the declared dependencies (``pyproject.toml``) are enough for the default outputs, and the built
package holds what they read. It installs from the configured package index (pip's cache makes a second run fast);
on the 2-core development machine it took 69 s at load 4.3 (31 s of CPU; the install about half, the command
with numba compiling cold the other half) until session 10; since the bank's members at the measurement interval
(the grid path compiled beside the nominal one) the command's cold compile is 119-138 s of CPU (54 s before;
session 10's note) and the whole test 138 s idle, which at load 6-7 exceeded the 300 s guard: the guard (a hang, not
a speed test) is 600 s. The install and the command run in the background from the start of the
session, on the other core while the other tests run (tests/background.py); the test checks what they did.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import venv
from pathlib import Path

import pytest

import background

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "tests" / "data" / "missions" / "px4_MC_mission_box.plan"


def _copy_sources(dest: Path) -> Path:
    dest.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, dest / name)
    shutil.copytree(ROOT / "src" / "refshaper", dest / "src" / "refshaper",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.egg-info"))
    return dest


@background.job("plain-install", needed_by=("test_a_plain_install_writes_the_report_page",))
def _install_and_smooth(workdir: Path, env: dict):
    """The install and the command (in the background from the start of the session: tests/background.py)."""
    project = _copy_sources(workdir / "project")
    env_dir = workdir / "venv"
    venv.create(env_dir, with_pip=True, system_site_packages=False)
    bindir = env_dir / ("Scripts" if os.name == "nt" else "bin")
    py = bindir / "python"
    env = {k: v for k, v in env.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    background.run([str(py), "-m", "pip", "install", "-q", str(project)], env=env, check=True, timeout=540,
                   stdout=subprocess.DEVNULL)
    # the environment is the dependencies alone: no test extra, no package of the interpreter running the tests
    seen = background.run([str(py), "-c", "import importlib.util as u, refshaper; print(refshaper.__file__, "
                           "[m for m in ('pytest', 'pandas', 'ruckig', 'control') if u.find_spec(m)])"],
                          env=env, check=True, capture_output=True, text=True, cwd=workdir, timeout=120).stdout
    out = workdir / "out"
    run = background.run([str(bindir / "refshaper"), "smooth", str(MISSION), "--out", str(out)], env=env,
                         capture_output=True, text=True, cwd=workdir, timeout=600)
    return env_dir, seen, run, out


@pytest.mark.slow
def test_a_plain_install_writes_the_report_page():
    env_dir, seen, run, out = background.result("plain-install")
    assert str(env_dir) in seen and seen.strip().endswith("[]"), seen
    assert run.returncode == 0, run.stderr
    assert "warning" not in run.stderr, run.stderr
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "js-plotly-plot" in page or "Plotly.newPlot" in page
    assert {"reference.csv", "limits.md", "timeseries.png"} <= {p.name for p in out.iterdir()}
