"""Run the numpydoc ``>>>`` examples of every module of the installed refshaper package."""

import doctest
import importlib
import pkgutil

import pytest

import refshaper

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

#: Top-level distributions of the optional extras (pyproject: compare, cluster); a module whose import fails
#: because one of these is missing is skipped, any other import error fails the test.
OPTIONAL = {"ruckig", "filterpy", "dask", "distributed"}


def _modules():
    names = [refshaper.__name__]
    for info in pkgutil.walk_packages(refshaper.__path__, refshaper.__name__ + "."):
        if info.name.rsplit(".", 1)[-1] == "__main__":
            continue  # importing it runs the command line
        names.append(info.name)
    return sorted(names)


MODULES = _modules()


def test_walk_finds_the_core():
    for core in ("refshaper.methods.generator.generator", "refshaper.methods.generator.synthesis", "refshaper.vehicles.plant",
                 "refshaper.methods.generator.constraints"):
        assert core in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    try:
        module = importlib.import_module(name)
    except ImportError as e:
        missing = (getattr(e, "name", None) or "").split(".")[0]
        if missing in OPTIONAL:
            pytest.skip(f"{name} needs the optional dependency {missing}")
        raise
    result = doctest.testmod(module, optionflags=FLAGS, report=True, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} doctest(s) failed in {name}"
