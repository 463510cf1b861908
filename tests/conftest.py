"""Shared test configuration: where the real data files of ``../shared/data`` are.

The repository's CI runs on a fresh clone with a copy of ``shared/`` beside it; a developer's checkout may
have it at ``/work/shared``. Tests that need it skip when neither exists. The package is installed (not
imported from ``src``), so its own default (``<repo>/../shared/data`` from its source file) may not apply:
``REFSHAPER_DATA_DIR`` is set here for the commands the tests run.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

_CANDIDATES = (Path(__file__).resolve().parents[1].parent / "shared" / "data", Path("/work/shared/data"))

#: The shared data folder (may not exist: tests using it skip then).
SHARED_DATA = next((p for p in _CANDIDATES if p.is_dir()), _CANDIDATES[0])

os.environ.setdefault("REFSHAPER_DATA_DIR", str(SHARED_DATA))

# Property tests: random examples on a developer's machine (new cases each run, failures kept in the local
# .hypothesis database), a fixed sequence in CI (CI=true), so that a green or red CI run repeats.
from hypothesis import settings  # noqa: E402

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

# The slow subprocess jobs of a few tests (the site's build, mypy, the plain install, the quick start's reproduce)
# start when the collection ends and run on the other core while the rest of the suite runs (tests/background.py).
import background  # noqa: E402


def pytest_collection_finish(session):
    if not session.config.option.collectonly:
        background.start(session.items)


def pytest_sessionfinish(session, exitstatus):
    background.stop()


#: The small reproduction both tests/test_experiments.py (its tables and report) and tests/test_html_report_browser.py
#: (its report.html in the browser) check: run once per session (``reproduced``).
REPRODUCE_SMALL = ["reproduce", "--seeds", "2", "--no-studies", "--no-figures", "--workers", "2"]


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """``refshaper reproduce`` of ``REPRODUCE_SMALL`` (with ``--html`` where plotly is installed), once per session:
    ``(folder, exit code, seconds)``."""
    from refshaper.cli import main
    from refshaper.output import html as html_report

    out = tmp_path_factory.mktemp("reproduced") / "reproduce"
    t0 = time.perf_counter()
    rc = main([*REPRODUCE_SMALL, "--out", str(out), *(["--html"] if html_report.available() else [])])
    return out, rc, time.perf_counter() - t0
