"""Shared test configuration: where the real data files of ``../shared/data`` are.

The repository's CI runs on a fresh clone with a copy of ``shared/`` beside it; a developer's checkout may
have it at ``/work/shared``. Tests that need it skip when neither exists. The package is installed (not
imported from ``src``), so its own default (``<repo>/../shared/data`` from its source file) may not apply:
``REFSHAPER_DATA_DIR`` is set here for the commands the tests run.
"""

from __future__ import annotations

import os
from pathlib import Path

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
