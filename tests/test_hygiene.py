"""The source stays clean: ``ruff check src`` and ``mypy`` (configured in pyproject.toml) report nothing.

Both tools come with the test extra; a missing one is a failure, not a skip, since the README's test command
installs the extra. mypy keeps its incremental cache in ``.mypy_cache/`` at the repository's root (ignored by git):
a cold run takes a while, later runs a second or so; mypy runs in the background from the start of the session
(tests/background.py), its test checks what it reported.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

import background

ROOT = Path(__file__).parents[1]


def _proc(module: str, *args: str, timeout: float, env: dict | None = None) -> subprocess.CompletedProcess | None:
    if importlib.util.find_spec(module) is None:
        return None
    return background.run([sys.executable, "-m", module, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout, env=env)


def _check(module: str, args: tuple[str, ...], proc: subprocess.CompletedProcess | None) -> None:
    if proc is None:
        pytest.fail(f"{module} is not installed: install the test extra: pip install -e '.[test]'")
    assert proc.returncode == 0, (f"python -m {' '.join([module, *args])} failed (exit {proc.returncode}):\n"
                                  f"{proc.stdout}{proc.stderr}")


def test_ruff_check_src_is_clean():
    _check("ruff", ("check", "src"), _proc("ruff", "check", "src", timeout=300))


@background.job("mypy", needed_by=("test_mypy_is_clean",))
def _mypy(workdir: Path, env: dict) -> subprocess.CompletedProcess | None:
    """mypy over the package (in the background from the start of the session: tests/background.py)."""
    return _proc("mypy", timeout=900, env=env)


@pytest.mark.slow
def test_mypy_is_clean():
    _check("mypy", (), background.result("mypy"))
