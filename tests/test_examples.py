"""Every script of ``examples/`` runs, as a user runs it (``python examples/NAME.py`` in a subprocess), on small data
(``REFSHAPER_EXAMPLE_SMALL=1``), and prints what it promises."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import refshaper

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: Each example, the optional packages it needs and a line its output must contain.
CASES = {
    "stream_tracker_loop.py": ((), "dropped and held"),
    "follow_leader.py": ((), "RMS position error after 10 s"),
    "smooth_mission.py": ((), "wrote"),
    "compare_own_log.py": ((), "wrote"),
    "python_control_plant.py": (("control",), "largest plant error"),
    "ros2_node.py": (("rosbags",), "wrote"),
}


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py") if not p.name.startswith("_")) == sorted(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_example_runs_on_small_data(name, tmp_path):
    needs, expected = CASES[name]
    for module in needs:
        pytest.importorskip(module, reason=f"{name} needs {module}")
    # the refshaper under test (installed, or from src/ through PYTHONPATH) first on the subprocess' path
    here = str(Path(refshaper.__file__).resolve().parents[1])
    path = os.pathsep.join([here] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
    env = {**os.environ, "PYTHONPATH": path, "REFSHAPER_EXAMPLE_SMALL": "1",
           "REFSHAPER_EXAMPLE_OUT": str(tmp_path / "out"), "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, str(EXAMPLES / name)], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout}\n{proc.stderr}"
    assert expected in proc.stdout, proc.stdout
    assert "Traceback" not in proc.stderr
