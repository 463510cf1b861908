"""The estimator contract every registered method gets, and ``docs/architecture.md``'s worked example run through it.

:func:`check_contract` is the contract test: registration, the kernel layout, stream against batch (bitwise), the
NaN policies and one-line errors on bad input. It runs over every name of :data:`refshaper.methods.REGISTRY`, and
over the doc's alpha-beta filter, built from the doc's own code blocks: the kernel module and the estimator module
are written to ``tmp_path`` and imported under the names they would have in the package, and the doc's registry line
is added to the registry with ``monkeypatch``. Editing the example in the doc edits what is tested here.
"""

from __future__ import annotations

import ast
import doctest
import importlib.util
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import refshaper.methods.baselines
import refshaper._kernels
import test_architecture as arch
from refshaper import methods
from refshaper._optional import MissingDependencyError
from refshaper.errors import InputError
from refshaper.contract import Estimator, KernelEstimator
from refshaper.contract.wrappers import NanHold

DOC = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"
KERNEL_FILE = "src/refshaper/methods/baselines/_alpha_beta_kernel.py"
ESTIMATOR_FILE = "src/refshaper/methods/baselines/alpha_beta.py"
REGISTRY_FILE = "src/refshaper/methods/__init__.py"
FIELDS = ("x", "dx", "ddx")


# --- the contract checks -----------------------------------------------------------------------------------
def _signal(n: int = 300, seed: int = 1):
    """Irregular sample times and a noisy three-axis signal."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.005, 0.015, n))
    s = np.stack([np.sin(t), 2.0 * t, np.cos(3 * t)], axis=1) + 0.05 * rng.standard_normal((n, 3))
    return t, s


def refused(fn) -> str:
    """``fn()`` raises an InputError whose message is one non-empty line; returns the message."""
    with pytest.raises(InputError) as info:
        fn()
    message = str(info.value)
    assert message and "\n" not in message, f"not a one-line message: {message!r}"
    return message


def check_registration(name: str) -> Estimator:
    cls = methods.get(name)
    assert isinstance(cls, type) and issubclass(cls, Estimator) and cls.name == name
    est = methods.create(name)
    assert type(est) is cls and isinstance(est.describe(), dict) and repr(est).startswith(cls.__name__ + "(")
    assert len(est.outputs) == 3 and est.outputs[0]
    if isinstance(est, KernelEstimator):
        k = est.kernel
        assert all(callable(getattr(k, f, None)) for f in ("init", "step", "run", "stream"))
        assert 3 <= k.HELD < k.N_STATE, "rows 0, 1, 2 are x, dx, ddx; HELD is another row of the state"
        p = est.params()
        assert p.dtype == np.float64 and p.shape == (k.N_PARAMS,)
        # the streaming faces call stream without checking types in Python: it must be compiled for the one
        # signature (no recompilation for other types) and check the shapes itself
        from numba.core.sigutils import normalize_signature

        from refshaper._kernels.contract import STREAM_SIGNATURE

        est.stream()  # the first streaming face locks the kernel's stream to the one signature
        want = normalize_signature(STREAM_SIGNATURE)[0]
        assert tuple(want) in [tuple(sig) for sig in k.stream.signatures], "stream: compiled for STREAM_SIGNATURE"
        assert not k.stream._can_compile, "stream: locked (contract.lock_stream), so other types are refused"
        try:
            k.stream(np.zeros(8, dtype=np.int64), np.zeros(3), np.empty((3, 3)))
        except TypeError:
            pass
        else:
            raise AssertionError("stream: an int64 buffer must be a TypeError, not a new compilation")
        buf = np.zeros(64)
        buf[1] = 0.0  # no parameters, 62 state values: no state of 3 axes fits, and fits() must say so
        assert not k.stream(buf, np.zeros(3), np.empty((3, 3)))
        assert not k.stream(buf, np.zeros(3), np.empty((3, 2)))
    return est


def _assert_faces_equal(est, series, rows) -> None:
    """The streamed estimates ``rows`` equal the batch ``series`` bitwise, None exactly where ``outputs`` says."""
    for i, field in enumerate(FIELDS):
        batch = getattr(series, field)
        if not est.outputs[i]:
            assert batch is None and all(r[i] is None for r in rows), f"{field} is not estimated"
            continue
        assert batch is not None and batch.shape == (len(rows), rows[0][i].size)
        np.testing.assert_array_equal(np.vstack([r[i] for r in rows]), batch, err_msg=field)


def check_stream_equals_batch(est) -> None:
    t, s = _signal()
    batch = est.run(t, s)
    st = est.stream()
    _assert_faces_equal(est, batch, [st.update(sk, t=tk) for tk, sk in zip(t, s)])
    np.testing.assert_array_equal(batch.x[0], s[0])  # the first estimate is the first sample
    # at the nominal period: 2**-7 s is exact in binary, so the batch intervals are exactly the stream's dt
    h = 2.0 ** -7
    tu = np.arange(len(s)) * h
    nominal = est.run(tu, s)
    st, st_into = est.stream(dt=h), est.stream(dt=h)
    out = np.empty((3, s.shape[1]))
    rows, rows_into = [], []
    for sk in s:
        rows.append(st.update(sk))
        st_into.update_into(sk, out)
        rows_into.append(tuple(out[i].copy() if est.outputs[i] else None for i in range(3)))
    _assert_faces_equal(est, nominal, rows)
    _assert_faces_equal(est, nominal, rows_into)


def check_nan_policy(est) -> None:
    t, s = _signal()
    bad = s.copy()
    bad[[5, 6, 50], 1] = np.nan
    bad[100] = np.inf
    bad[101, 0] = -np.inf
    # "raise", the default: both faces refuse
    refused(lambda: est.run(t, bad))
    st = est.stream()
    for k in range(5):
        st.update(bad[k], t=t[k])
    refused(lambda: st.update(bad[5], t=t[5]))
    st = est.stream(dt=0.01)
    st.update(s[0])
    refused(lambda: st.update(bad[5]))
    # "hold": the same as feeding the last valid value of each axis, in both faces
    filled = bad.copy()
    for k in range(1, len(filled)):
        filled[k] = np.where(np.isfinite(filled[k]), filled[k], filled[k - 1])
    want = est.run(t, filled)
    held = NanHold(est)
    got = held.run(t, bad)
    st = held.stream()
    rows = [st.update(sk, t=tk) for tk, sk in zip(t, bad)]
    assert st.held_count == 5
    for field in FIELDS:
        if getattr(want, field) is None:
            assert getattr(got, field) is None
        else:
            np.testing.assert_array_equal(getattr(got, field), getattr(want, field), err_msg=field)
    _assert_faces_equal(est, want, rows)
    # nothing to hold before the first valid sample
    refused(lambda: held.run(t[:3], np.vstack([[np.nan, 0.0], [1.0, 1.0], [2.0, 2.0]])))
    refused(lambda: held.stream().update([np.nan, 1.0], t=0.0))
    refused(lambda: est.stream(dt=0.01).update([np.nan, 1.0]))


def check_bad_input(est) -> None:
    refused(lambda: est.run([0.0, 0.0, 1.0], [1.0, 2.0, 3.0]))  # time does not advance
    refused(lambda: est.run([0.0, 1.0], [1.0, 2.0, 3.0]))  # times and samples of different lengths
    refused(lambda: est.run([0.0, 1.0], ["a", "b"]))

    def started(**kw):
        st = est.stream(**kw)
        st.update([1.0, 2.0], t=None if kw else 0.0)
        return st

    refused(lambda: started().update([1.0, 2.0], t=0.0))  # repeated time
    refused(lambda: started().update([1.0, 2.0], t=-1.0))  # time goes back
    refused(lambda: started().update([1.0, 2.0], t=math.nan))
    refused(lambda: started().update([1.0, 2.0, 3.0], t=1.0))  # the axis count changed
    refused(lambda: started().update(["a", "b"], t=1.0))
    refused(lambda: started().update([1.0, 2.0]))  # timed, then untimed
    no_dt = est.stream()
    no_dt.update([1.0])  # the first sample only starts the state
    refused(lambda: no_dt.update([1.0]))  # the next one needs a time or the stream's dt
    refused(lambda: est.stream(dt=-1.0))
    refused(lambda: started(dt=0.01).update_into(np.array([1.0, 2.0]), np.empty((3, 3))))


def check_contract(name: str) -> None:
    """Every check of the contract on the method registered as ``name``."""
    est = check_registration(name)
    check_stream_equals_batch(est)
    check_nan_policy(est)
    check_bad_input(est)


def _registered(name: str) -> str:
    try:
        methods.create(name)
    except MissingDependencyError as e:
        pytest.skip(f"{name}: {e}")
    return name


@pytest.mark.parametrize("name", methods.names())
def test_registered_method_honours_the_contract(name):
    check_contract(_registered(name))


# --- the worked example of docs/architecture.md ------------------------------------------------------------
def doc_blocks() -> dict[str, str]:
    """The doc's ```python blocks whose first line is ``# <path>``: path -> the code after that line."""
    text = DOC.read_text(encoding="utf-8")
    return {m[1]: m[2] for m in re.finditer(r"```python\n# (\S+)[^\n]*\n(.*?)```", text, re.S)}


def _module_name(path: str) -> str:
    return ".".join(Path(path).relative_to("src").with_suffix("").parts)


def _load(path: str, code: str, folder: Path, mp: pytest.MonkeyPatch):
    """Import ``code`` as the module ``path`` would be in the package (its relative imports resolve there)."""
    name = _module_name(path)
    file = folder / Path(path).name
    file.write_text(code, encoding="utf-8")
    spec = importlib.util.spec_from_file_location(name, file)
    module = importlib.util.module_from_spec(spec)
    mp.setitem(sys.modules, name, module)
    parent, _, leaf = name.rpartition(".")
    mp.setattr(sys.modules[parent], leaf, module, raising=False)
    spec.loader.exec_module(module)
    return module


def _registry_line() -> tuple[str, str]:
    (entry,) = ast.literal_eval("{" + doc_blocks()[REGISTRY_FILE].strip() + "}").items()
    return entry


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The doc's kernel and estimator modules, imported (compiled once for this file)."""
    blocks = doc_blocks()
    folder = tmp_path_factory.mktemp("alpha_beta_example")
    with pytest.MonkeyPatch.context() as mp:
        kernel = _load(KERNEL_FILE, blocks[KERNEL_FILE], folder, mp)
        module = _load(ESTIMATOR_FILE, blocks[ESTIMATOR_FILE], folder, mp)
        yield kernel, module


@pytest.fixture
def registered(example, monkeypatch):
    """The doc's registry line added to :data:`refshaper.methods.REGISTRY` for one test; the method's name."""
    name, target = _registry_line()
    assert name not in methods.REGISTRY, "the worked example must be a method the package does not have yet"
    monkeypatch.setitem(methods.REGISTRY, name, target)
    return name


def test_the_doc_holds_the_three_pieces():
    blocks = doc_blocks()
    assert {KERNEL_FILE, ESTIMATOR_FILE, REGISTRY_FILE} <= set(blocks)
    name, target = _registry_line()
    assert target == f"{_module_name(ESTIMATOR_FILE)}:AlphaBetaFilter" and name == "alpha_beta"


def test_the_worked_example_honours_the_contract(registered):
    check_contract(registered)


def test_the_worked_example_keeps_the_layout_rules():
    # the two new files would keep file names unique and their imports within their layers
    existing = {p.name for p in arch.FILES}
    assert Path(KERNEL_FILE).name not in existing and Path(ESTIMATOR_FILE).name not in existing
    assert Path(KERNEL_FILE).name != Path(ESTIMATOR_FILE).name
    for path in (KERNEL_FILE, ESTIMATOR_FILE):
        source = _module_name(path)
        for node in ast.walk(ast.parse(doc_blocks()[path])):
            for target in arch._targets(source, node):
                assert arch._layer(target) in arch.ALLOWED[arch._layer(source)], f"{source} imports {target}"


def test_the_worked_example_docstrings_run(example):
    for module in example:
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        assert result.failed == 0


def _naive_alpha_beta(t, s, alpha, beta):
    """The alpha-beta filter from the equations of its docstring, one axis at a time, in plain Python."""
    x = np.empty_like(s)
    v = np.empty_like(s)
    for j in range(s.shape[1]):
        xj, vj = float(s[0, j]), 0.0
        x[0, j], v[0, j] = xj, vj
        for k in range(1, len(t)):
            dt = float(t[k] - t[k - 1])
            pred = xj + dt * vj
            r = float(s[k, j]) - pred
            xj, vj = pred + alpha * r, vj + beta / dt * r
            x[k, j], v[k, j] = xj, vj
    return x, v


def test_the_worked_example_against_its_naive_twin_and_a_ramp(example):
    cls = example[1].AlphaBetaFilter
    t, s = _signal()
    got = cls(alpha=0.6, beta=0.2).run(t, s)
    x, v = _naive_alpha_beta(t, s, 0.6, 0.2)
    np.testing.assert_allclose(got.x, x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got.dx, v, rtol=1e-12, atol=1e-10)
    # a ramp of slope c is followed with no steady error (the error system decays, |z| = sqrt(1 - alpha))
    c = 2.5
    ramp = cls.example().run(t, c * t[:, None] + 1.0)
    np.testing.assert_allclose(ramp.x[-1], c * t[-1] + 1.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ramp.dx[-1], c, rtol=0, atol=1e-9)


@pytest.mark.parametrize("opts", [dict(alpha=0.0, beta=0.1), dict(alpha=1.5, beta=0.1), dict(alpha=0.5, beta=-1.0),
                                  dict(alpha=0.5, beta=3.0), dict(alpha="x", beta=0.1), dict(alpha=0.5, beta=np.nan)])
def test_the_worked_example_refuses_bad_options(example, opts):
    refused(lambda: example[1].AlphaBetaFilter(**opts))


def test_the_doc_layer_table_is_the_enforced_rule():
    rooms = "|".join(arch.ALLOWED)
    rows = re.findall(rf"^\| ({rooms}) \| (.*?) \| (.*?) \|$", DOC.read_text(encoding="utf-8"), re.M)
    assert {room: set(allowed.split(", ")) for room, _, allowed in rows} == arch.ALLOWED
    members = {room: set(re.findall(r"`([^`]+)`", what)) for room, what, _ in rows}
    assert members["application"] == set(arch.APPLICATIONS)
    assert members["command line"] == set(arch.COMMAND_LINE)
