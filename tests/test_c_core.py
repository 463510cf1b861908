"""The C core (``c/``): built with the suite's compiler, driven through ctypes, equal to the Python faces bit for bit.

Tiers: the generated layout header is what ``c/gen_layout.py`` writes from the kernels; the library builds clean
(``-std=c99 -Wall -Wextra -Werror -pedantic``) with gcc and clang; on a corpus of random inputs (steps, noise,
outliers, fast ramps, NaN bursts under the hold policy, jittered sample times, huge values), of the stress inputs and
of the missions, every output of the C objects equals the numba kernel's through the public Python faces
(``rs.generate``, ``rs.Generator``, ``rs.track``, ``rs.Tracker``), compared as bit patterns, and so does the whole
kernel state at the end; every refusal of the Python face is a refusal of the C one, and leaves the object's bytes
unchanged; the C unit tests and the fuzz corpus run clean under AddressSanitizer and UndefinedBehaviorSanitizer.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import inspect
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import refshaper as rs
from refshaper.errors import RefshaperError

C_DIR = Path(__file__).resolve().parents[1] / "c"
sys.path.insert(0, str(C_DIR))
import gen_layout  # noqa: E402
import rs_ctypes  # noqa: E402

CC = rs_ctypes.compiler()
#: Whether the Python tracker has the predictor's bank (issue 19): the C core follows its layout (c/gen_layout.py).
HAS_BANK = "predictor" in inspect.signature(rs.track).parameters
IN_CI = bool(os.environ.get("CI"))


def need(*tools: str) -> None:
    """Skip (fail in CI: .ci/run installs them) when a tool the C core's tests need is missing."""
    missing = [t for t in tools if shutil.which(t) is None]
    if missing:
        reason = f"{', '.join(missing)} not on the PATH: the C core cannot be built or checked"
        if IN_CI:
            pytest.fail(f"CI=true but {reason}: .ci/run must install it")
        pytest.skip(reason)


@pytest.fixture(autouse=True)
def _compiler():
    need(CC or "cc", "make")


@pytest.fixture(scope="module")
def core(tmp_path_factory) -> rs_ctypes.Core:
    return rs_ctypes.Core(rs_ctypes.build(tmp_path_factory.mktemp("c_core")))


def bits(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def assert_bitwise(c, py, what: str) -> None:
    c, py = np.asarray(c, dtype=np.float64), np.asarray(py, dtype=np.float64)
    assert c.shape == py.shape, (what, c.shape, py.shape)
    diff = bits(c) != bits(py)
    if diff.any():
        k = np.argwhere(diff)[0]
        raise AssertionError(f"{what}: {int(diff.sum())} of {diff.size} values differ, first at {tuple(k)}: "
                             f"C {c[tuple(k)]!r} vs Python {py[tuple(k)]!r}")


# ------------------------------------------------------------------------------------------- the header
def test_the_layout_header_is_generated_from_the_kernels():
    assert (C_DIR / "rs_layout.h").read_text() == gen_layout.render(), "run python c/gen_layout.py"


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_builds_clean_as_c99_with_warnings_as_errors(cc, tmp_path):
    need(cc)
    rs_ctypes.build(tmp_path, cc=cc, target=str(tmp_path / "librefshaper.a"))  # -std=c99 -Wall -Wextra -Werror -pedantic ... (c/Makefile), raises on a warning
    assert (tmp_path / "librefshaper.a").is_file()


LIBM = {"ceil", "exp", "sqrt", "tanh", "pow", "copysign", "fabs", "log"}


def test_links_nothing_but_libm_and_keeps_no_global_state(core):
    """``nm``: the only undefined symbols are libm's, and no object has a writable data or bss symbol."""
    need("nm")
    lib = core.dir / "librefshaper.a"
    undefined, writable = set(), set()
    for line in subprocess.run(["nm", str(lib)], check=True, capture_output=True, text=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "U":
            undefined.add(parts[1])
        elif len(parts) == 3 and parts[1] in "BbDdCGgSs":
            writable.add(parts[2])
    defined_here = {ln.split()[2] for ln in subprocess.run(["nm", "--defined-only", str(lib)], check=True,
                                                         capture_output=True, text=True).stdout.splitlines()
                    if len(ln.split()) == 3}
    assert undefined - defined_here <= LIBM, undefined - defined_here - LIBM
    assert not writable, writable
    for f in sorted(C_DIR.glob("*.[ch]")):
        text = f.read_text()
        assert set(re.findall(r"#include <([^>]+)>", text)) <= {"math.h"}, f.name
        for word in ("malloc", "calloc", "realloc", "free(", "alloca"):
            assert word not in text, (f.name, word)


def _call_graph(tmp_path) -> tuple[dict[str, set[str]], dict[str, int]]:
    """gcc's -fcallgraph-info of every source at -O0 (no inlining): caller -> callees, and each frame's bytes."""
    edges: dict[str, set[str]] = {}
    frame: dict[str, int] = {}
    for src in sorted(C_DIR.glob("*.c")):
        subprocess.run(["gcc", "-std=c99", "-O0", "-fcallgraph-info=su", "-c", str(src), "-o",
                        str(tmp_path / (src.stem + ".o"))], check=True, capture_output=True, cwd=tmp_path)
        text = (tmp_path / (src.stem + ".ci")).read_text()
        name = lambda title: title.split(":")[-1]  # a static function's title is "file:name"
        for m in re.finditer(r'node: \{ title: "([^"]+)" label: "[^"]*?\\n[^"]*?\\n(\d+) bytes \(([\w,]+)\)', text):
            # no VLA, no alloca: a fixed frame ("dynamic,bounded": arguments pushed for a call, a bounded amount)
            assert m.group(3) in ("static", "dynamic,bounded"), (m.group(1), m.group(3))
            frame[name(m.group(1))] = int(m.group(2))
        for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
            edges.setdefault(name(m.group(1)), set()).add(name(m.group(2)))
    return edges, frame


def test_no_recursion_and_a_bounded_stack(tmp_path):
    need("gcc")  # its -fcallgraph-info gives the call graph and the frames
    edges, frame = _call_graph(tmp_path)
    depth: dict[str, int] = {}

    def deepest(f: str, path: tuple[str, ...]) -> int:  # the test's own recursion walks the C call graph
        assert f not in path, f"recursion: {' -> '.join(path + (f,))}"
        if f not in depth:
            depth[f] = frame.get(f, 0) + max((deepest(g, path + (f,)) for g in edges.get(f, ())), default=0)
        return depth[f]

    public = [f for f in frame if f.startswith("rs_") and not f.startswith(("rs_gen_", "rs_trk_"))]
    worst = {f: deepest(f, ()) for f in public}
    assert max(worst.values()) < 4096, worst  # bytes of stack at -O0, the library's own frames (libm's aside)


def test_numba_calls_the_same_libm_as_c():
    """The premise of the bitwise equality: numba's math.exp, math.tanh, x ** y and math.sqrt give libm's results
    (it calls the same library), checked on 20 000 values each against libm called from ctypes."""
    from numba import njit

    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(0, 3, 10000), np.exp(rng.uniform(-30, 30, 10000))])
    fns = {"exp": (njit(lambda v: np.array([math.exp(-a) for a in v])), lambda a: libm.exp(-a)),
           "tanh": (njit(lambda v: np.array([math.tanh(a) for a in v])), libm.tanh),
           "pow": (njit(lambda v: np.array([abs(a) ** (1.0 / 6.0) for a in v])), lambda a: libm.pow(abs(a), 1.0 / 6.0)),
           "sqrt": (njit(lambda v: np.array([math.sqrt(abs(a)) for a in v])), lambda a: libm.sqrt(abs(a)))}
    for name in ("exp", "tanh", "pow", "sqrt"):
        getattr(libm, name).restype = ctypes.c_double
        getattr(libm, name).argtypes = [ctypes.c_double] * (2 if name == "pow" else 1)
    for name, (jitted, c) in fns.items():
        assert_bitwise(jitted(x), np.array([c(float(a)) for a in x]), f"numba {name} vs libm")


# ------------------------------------------------------------------------------------------- the generator
def _signal(rng, kind: str, n: int, n_axes: int, dt: float, scale: float) -> np.ndarray:
    """Random adversarial inputs, the kinds of refshaper.reliability's stress test and the property tests."""
    t = dt * np.arange(n)[:, None]
    if kind == "steps":
        jumps = np.where(rng.random((n, n_axes)) < 0.02, rng.uniform(-1000, 1000, (n, n_axes)) * scale, 0.0)
        return np.cumsum(jumps, axis=0)
    if kind == "noise":
        return rng.normal(0.0, rng.uniform(0.01, 100.0) * scale, (n, n_axes))
    if kind == "outliers":
        s = rng.uniform(0.01, 1.0) * scale
        x = 0.3 * scale * t + rng.normal(0.0, s, (n, n_axes))
        return x + np.where(rng.random((n, n_axes)) < 0.01, 100.0 * s * rng.choice([-1.0, 1.0], (n, n_axes)), 0.0)
    if kind == "fast_ramp":
        return rng.uniform(3.0, 10.0) * scale * rng.choice([-1.0, 1.0], n_axes) * t
    if kind == "sine":
        return rng.uniform(0.1, 5.0) * scale * np.sin(rng.uniform(0.2, 5.0) * t + rng.uniform(0, 6, n_axes))
    if kind == "huge":
        return rng.uniform(-1e300, 1e300) + rng.normal(0.0, scale, (n, n_axes))
    raise ValueError(kind)


KINDS = ("steps", "noise", "outliers", "fast_ramp", "sine", "huge")


def _with_nan_bursts(rng, x: np.ndarray) -> np.ndarray:
    x = x.copy()
    for _ in range(5):
        start, length = int(rng.integers(1, x.shape[0] - 1)), int(rng.integers(1, 30))
        axes = rng.random(x.shape[1]) < 0.7
        x[start:start + length, axes] = rng.choice([np.nan, np.inf, -np.inf])
    return x


def _gains(rng) -> rs.Gains:
    if rng.random() < 0.3:
        return rs.PAPER_GAINS_39 if rng.random() < 0.5 else rs.PAPER_GAINS_43
    return rs.Gains(*np.exp(rng.uniform(np.log(0.3), np.log(30.0), 4)))


def _generator_case(seed: int):
    rng = np.random.default_rng([seed, 23])
    n_axes = int(rng.integers(1, 5))
    gains = _gains(rng)
    method = "rk4" if rng.random() < 0.4 else "euler"
    hold = "zoh" if rng.random() < 0.3 else "linear"
    dt = float(rng.uniform(1e-3, 3e-2))
    step = 0.0 if rng.random() < 0.5 else float(rng.uniform(2e-4, 2e-3) if method == "rk4" else rng.uniform(5e-5, 5e-4))
    kind = KINDS[seed % len(KINDS)]
    n = 150
    chi = _signal(rng, kind, n, n_axes, dt, float(np.exp(rng.uniform(np.log(0.3), np.log(30.0)))))
    x1_0 = chi[0] + (rng.normal(0.0, 1.0, n_axes) if rng.random() < 0.3 else 0.0)
    x2_0 = None if rng.random() < 0.6 else rng.uniform(-0.1, 0.1, n_axes)
    return gains, method, hold, dt, step, chi, x1_0, x2_0


def _c_generator(core, gains, method, hold, dt, step, x1_0, x2_0=None, nan_policy=0):
    return rs_ctypes.CGenerator(core, len(x1_0), (gains.m1, gains.k1, gains.m2, gains.k2), dt, step, x1_0,
                                method=int(method == "rk4"), hold=int(hold == "zoh"), nan_policy=nan_policy,
                                x2_0=x2_0)


def test_the_adapted_predictor_is_refused_and_the_object_left_unchanged(core):
    """predictor="adaptive" is Python only: RS_PREDICTOR_ADAPTIVE is RS_EINVAL and writes nothing."""
    case = (np.array([2.0]), np.array([3.0]), np.array([5.0]), {})
    c = _c_tracker(core, case, 0.01, {"predictor": "bank"})
    assert c.rc == 0
    before = c.buf.raw
    assert "#define RS_PREDICTOR_ADAPTIVE 3 " in (C_DIR / "refshaper.h").read_text()
    c.opt.predictor = 3
    rc = core.lib.rs_tracker_init_opt(c.buf, 1, rs_ctypes.ptr(c._keep[0]), rs_ctypes.ptr(c._keep[1]),
                                      rs_ctypes.ptr(c._keep[2]), 0.01, None, ctypes.byref(c.opt))
    assert rc == core.c["RS_EINVAL"] and c.buf.raw == before


@pytest.mark.parametrize("seed", range(36))
def test_generator_equals_generate_bitwise(core, seed):
    gains, method, hold, dt, step, chi, x1_0, x2_0 = _generator_case(seed)
    try:
        py = rs.generate(gains, chi, dt, x1_0=x1_0, x2_0=x2_0, method=method, hold=hold, step=step or None)
    except rs.StabilityError:
        py = None
    g = _c_generator(core, gains, method, hold, dt, step, x1_0, x2_0)
    if py is None:  # refused alike (the stable step agrees to rounding, not bitwise: no case sits on the boundary)
        assert g.rc == core.c["RS_ESTEP"]
        return
    assert g.rc == 0
    out, codes = g.run(chi)
    assert set(codes) == {0}
    for i, name in enumerate(("x1", "x2", "dx2")):
        assert_bitwise(out[i], getattr(py, name), f"seed {seed} ({method}, {hold}) {name}")


@pytest.mark.parametrize("seed", range(12))
def test_generator_stream_timed_and_nan_hold_bitwise(core, seed):
    """rs.Generator at jittered sample times, NaN and inf bursts held: the C stream, update for update, and the whole
    kernel state at the end."""
    gains, method, hold, dt, step, chi, x1_0, x2_0 = _generator_case(1000 + seed)
    rng = np.random.default_rng([seed, 231])
    t = np.cumsum(np.r_[rng.uniform(0, 5), dt * rng.uniform(0.2, 3.0, chi.shape[0] - 1)])
    chi = _with_nan_bursts(rng, chi)
    try:
        py = rs.Generator(gains, x1_0=x1_0, x2_0=x2_0, dt=dt, method=method, hold=hold, step=step or None,
                          nan_policy="hold")
    except rs.StabilityError:
        return
    g = _c_generator(core, gains, method, hold, dt, step, x1_0, x2_0, nan_policy=1)
    assert g.rc == 0
    for k in range(chi.shape[0]):
        try:
            e = py.update(chi[k], t=t[k])
        except RefshaperError:
            e = None
        rc = g.update(chi[k], t[k])
        assert (rc == 0) == (e is not None), (k, rc)
        if e is not None:
            assert_bitwise(g.out, np.array([e.x, e.dx, e.ddx]), f"seed {seed} sample {k}")
    state = py._state
    for row in range(int(core.c["RS_GEN_N_STATE"])):
        assert_bitwise(g.state_row(row), state[row], f"state row {row}")


# ------------------------------------------------------------------------------------------- the tracker
def _limits_case(rng, n_axes: int):
    """Random per-axis limits (the stress test's ranges), a vertical axis with its own limits one time in three."""
    v = np.exp(rng.uniform(np.log(0.3), np.log(30.0), n_axes))
    a = np.exp(rng.uniform(np.log(0.1), np.log(30.0), n_axes))
    j = np.exp(rng.uniform(np.log(0.1), np.log(300.0), n_axes))
    vertical = {}
    if rng.random() < 1 / 3:
        vertical = {"vertical_axis": int(rng.integers(0, n_axes)), "v_up_max": float(v.min() * rng.uniform(0.2, 1)),
                    "v_down_max": float(v.min() * rng.uniform(0.1, 1))}
        if rng.random() < 0.5:
            vertical["accel_vertical_max"] = float(a.min() * rng.uniform(0.3, 1))
    return rs.Limits(tuple(v), tuple(a), tuple(j), **vertical), v, a, j, vertical


def _tracker_case(seed: int):
    rng = np.random.default_rng([seed, 2323])
    n_axes = int(rng.integers(1, 5))
    limits, v, a, j, vertical = _limits_case(rng, n_axes)
    dt = float(rng.uniform(1e-3, 3e-2))
    r = rng.random()  # the bank (the default) half of the time, else the fading predictor of order 3 or 4
    if HAS_BANK:
        opts = {"predictor": "bank"} if r < 0.5 else {"predictor": "fading", "order": 3 if r < 0.75 else 4}
    else:
        opts = {"order": 3 if r < 0.5 else 4}
    if rng.random() < 0.25:
        opts["noise_std"] = float(rng.uniform(0.0, 0.5))
    if rng.random() < 0.2:
        opts["bandwidth_ratio"] = float(rng.uniform(0.3, 3.0))
    if rng.random() < 0.2:
        opts["snap_intensity"] = float(np.exp(rng.uniform(-5, 5)))
    if rng.random() < 0.2:
        opts["step"] = float(rng.uniform(0.3, 1.2) * min(dt, float(np.min(a / j)) / 12.0))
    x0 = None if rng.random() < 0.6 else rng.normal(0.0, 5.0, n_axes)
    v0 = a0 = None
    if rng.random() < 0.3:
        v0 = rng.uniform(-0.5, 0.5, n_axes) * v
        a0 = rng.uniform(-0.5, 0.5, n_axes) * a
    kind = KINDS[seed % len(KINDS)]
    chi = _signal(rng, kind, 300, n_axes, dt, float(v.min()))
    return limits, v, a, j, vertical, dt, opts, x0, v0, a0, chi


def _c_tracker(core, limits_case, dt, opts, x0=None, v0=None, a0=None, nan_policy=0):
    v, a, j, vertical = limits_case
    c_opts = {"noise_std": opts.get("noise_std", -1.0), "order": opts.get("order", 0),
              "predictor": {None: 0, "bank": 1, "fading": 2}[opts.get("predictor")],
              "step": opts.get("step", 0.0), "snap_intensity": opts.get("snap_intensity", 0.0),
              "bandwidth_ratio": opts.get("bandwidth_ratio", 1.0), "vertical_axis": vertical.get("vertical_axis", -1),
              "v_up_max": vertical.get("v_up_max", 0.0), "v_down_max": vertical.get("v_down_max", 0.0),
              "accel_vertical_max": vertical.get("accel_vertical_max", 0.0)}
    return rs_ctypes.CTracker(core, len(v), v, a, j, dt, x0, nan_policy=nan_policy, v0=v0, a0=a0, **c_opts)


@pytest.mark.parametrize("seed", range(12))
def test_tracker_parameters_are_the_design_rules_bitwise(core, seed):
    limits, v, a, j, vertical, dt, opts, *_ = _tracker_case(seed)
    try:
        py = rs.TrackingGenerator(limits, dt=dt, **opts).params()
    except rs.BoundsError:
        py = None
    c = _c_tracker(core, (v, a, j, vertical), dt, opts)
    if py is None:
        assert c.rc == core.c["RS_ESTEP"]
        return
    assert c.rc == 0
    assert_bitwise(c.params(), py, f"seed {seed} params")


@pytest.mark.parametrize("field, value, py_opts", [("follow", 1, {}), ("law", 2, {"law": "nested"})])
def test_an_option_the_core_does_not_run_is_refused_and_the_object_left_unchanged(core, field, value, py_opts):
    """The follower (follow="estimate") is Python only: options.follow != 0 is RS_EINVAL and writes nothing; the law
    is 0 (nested) or 1 (time-optimal): any other is RS_EINVAL. The defaults are Python's follow="off" and
    law="nested" bit for bit (their slots 0)."""
    case = (np.array([2.0]), np.array([3.0]), np.array([5.0]), {})
    c = _c_tracker(core, case, 0.01, {"predictor": "bank"})
    assert c.rc == 0
    before = c.buf.raw
    setattr(c.opt, field, value)
    rc = core.lib.rs_tracker_init_opt(c.buf, 1, rs_ctypes.ptr(c._keep[0]), rs_ctypes.ptr(c._keep[1]),
                                      rs_ctypes.ptr(c._keep[2]), 0.01, None, ctypes.byref(c.opt))
    assert rc == core.c["RS_EINVAL"] and c.buf.raw == before
    py = rs.TrackingGenerator(rs.Limits(2.0, 3.0, 5.0), dt=0.01, predictor="bank", **py_opts).params()
    assert_bitwise(c.params(), py, f"{field} default")


@pytest.mark.skipif(not HAS_BANK, reason="the time-optimal law acts where the bank's band rule binds")
@pytest.mark.parametrize("seed", range(8))
def test_the_time_optimal_law_equals_track_bitwise(core, seed):
    """law="time_optimal" (options.law 1) on noisy records, where it acts (the band rule binds on the noise): C's
    outputs and jerk are numba's bit for bit, with NaN bursts held on every third seed; and the law did act (the
    output differs from the nested law's, so the case is not the nested law's test again)."""
    rng = np.random.default_rng([seed, 4141])
    n_axes = int(rng.integers(1, 4))
    limits, v, a, j, vertical = _limits_case(rng, n_axes)
    dt = float(rng.uniform(5e-3, 2e-2))
    n = 300
    t = np.arange(n) * dt
    f = rng.uniform(0.2, 1.5, n_axes)
    amp = np.minimum(0.3 * v / (2 * np.pi * f), 0.3 * a / (2 * np.pi * f) ** 2)
    chi = amp * np.sin(2 * np.pi * f * t[:, None]) + rng.normal(0.0, 1.0, (n, n_axes)) * rng.uniform(0.02, 0.3) * amp
    hold = seed % 3 == 0
    if hold:
        chi = _with_nan_bursts(np.random.default_rng([seed, 5]), chi)
    opts = {"predictor": "bank", "law": "time_optimal"}
    policy = "hold" if hold else "raise"
    py = rs.track(limits, chi, dt, nan_policy=policy, **opts)
    nested = rs.track(limits, chi, dt, nan_policy=policy, predictor="bank")
    assert not np.array_equal(py.dx, nested.dx), "the time-optimal law did not act on this record"
    c = _c_tracker(core, (v, a, j, vertical), dt, {"predictor": "bank"}, nan_policy=int(hold))
    c.opt.law = 1
    c.rc = core.lib.rs_tracker_init_opt(c.buf, n_axes, rs_ctypes.ptr(c._keep[0]), rs_ctypes.ptr(c._keep[1]),
                                        rs_ctypes.ptr(c._keep[2]), dt, None, ctypes.byref(c.opt))
    assert c.rc == 0
    assert_bitwise(c.params(), rs.TrackingGenerator(limits, dt=dt, **opts).params(), f"seed {seed} params")
    out, jerk, codes = c.run(chi)
    assert set(codes) == {0}
    for i, name in enumerate(("x", "dx", "ddx")):
        assert_bitwise(out[i], getattr(py, name), f"seed {seed} {name}")
    assert_bitwise(jerk, py.dddx, f"seed {seed} jerk")


@pytest.mark.parametrize("seed", [*range(36), 502])  # 502: a bank record where the noise member tops (no band bound)
def test_tracker_equals_track_bitwise(core, seed):
    limits, v, a, j, vertical, dt, opts, x0, v0, a0, chi = _tracker_case(seed)
    hold = seed % 3 == 0
    if hold:
        chi = _with_nan_bursts(np.random.default_rng([seed, 5]), chi)
    try:
        py = rs.track(limits, chi, dt, x0=x0, v0=v0, a0=a0, nan_policy="hold" if hold else "raise", **opts)
    except rs.BoundsError as exc:
        py = exc
    c = _c_tracker(core, (v, a, j, vertical), dt, opts, x0, v0, a0, nan_policy=int(hold))
    if isinstance(py, Exception):  # an initial state outside the invariant set, or a step too long
        assert c.rc in (core.c["RS_ESTATE"], core.c["RS_ESTEP"]), (c.rc, py)
        return
    assert c.rc == 0
    out, jerk, codes = c.run(chi)
    assert set(codes) == {0}
    for i, name in enumerate(("x", "dx", "ddx")):
        assert_bitwise(out[i], getattr(py, name), f"seed {seed} {name}")
    assert_bitwise(jerk, py.dddx, f"seed {seed} jerk")



@pytest.mark.skipif(not HAS_BANK, reason="the band rule needs the bank")
def test_tracker_law_gains_follow_the_band_verdict_bitwise(core):
    """The law's interval in C (rs_trk_integrate) on a bank's state where the band clears its bound with w exactly
    unchanged, then sets it again (tests/test_tracker_band.py): the state after each, row by row, is numba's."""
    from test_tracker_band import DT, deadbeat_state

    from refshaper.methods.tracker import _law_kernel
    from refshaper.methods.tracker import _tracker_layout as lay
    st, p = deadbeat_state()
    lib = core.lib
    lib.rs_trk_integrate.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_void_p]
    lib.rs_trk_integrate.restype = None
    cst = np.zeros((lay.N_STATE, int(core.c["RS_MAX_AXES"])))
    cst[:, :1] = st
    for bw in (0.0, st[lay.BW, 0]):
        st[lay.BW, 0] = cst[lay.BW, 0] = bw  # WE kept: w the same
        _law_kernel.integrate(st, DT, p)
        lib.rs_trk_integrate(rs_ctypes.ptr(cst), 1, DT, rs_ctypes.ptr(p))
        assert_bitwise(cst[:, 0], st[:, 0], f"BW {bw}")


@pytest.mark.parametrize("seed", range(10))
def test_tracker_stream_timed_and_nan_hold_bitwise(core, seed):
    """rs.Tracker at jittered sample times with NaN and inf bursts held: update for update, refusals included, and the
    whole kernel state (every row: estimate, noise, covariance, counters, caches) at the end."""
    limits, v, a, j, vertical, dt, opts, x0, v0, a0, chi = _tracker_case(500 + seed)
    rng = np.random.default_rng([seed, 77])
    t = np.cumsum(np.r_[rng.uniform(0, 5), dt * rng.uniform(0.2, 3.0, chi.shape[0] - 1)])
    if seed % 2:
        t[1:] = t[0] + dt * np.arange(1, chi.shape[0])  # regular times: the noise estimate's third differences run
    chi = _with_nan_bursts(rng, chi)
    try:
        py = rs.Tracker(limits, dt=dt, x0=x0, v0=v0, a0=a0, nan_policy="hold", **opts)
    except rs.BoundsError:
        return
    c = _c_tracker(core, (v, a, j, vertical), dt, opts, x0, v0, a0, nan_policy=1)
    assert c.rc == 0
    for k in range(chi.shape[0]):
        try:
            e = py.update(chi[k], t=t[k])
        except RefshaperError:
            e = None
        rc = c.update(chi[k], t[k])
        assert (rc == 0) == (e is not None), (k, rc)
        if e is not None:
            assert_bitwise(c.out, np.array([e.x, e.dx, e.ddx]), f"seed {seed} sample {k}")
    state = py.state
    for row in range(int(core.c["RS_TRK_N_STATE"])):
        assert_bitwise(c.state_row(row), state[row], f"seed {seed} state row {row}")


MISSIONS = ("px4_MC_mission_box.plan", "refshaper_corridor_v2.plan")


@pytest.mark.parametrize("name", MISSIONS)
def test_missions_through_both_bitwise(core, name):
    """A mission's sampled reference (refshaper.missions: the plan timed within PX4's default multicopter's limits)
    through the tracker (its vertical limits included) and through the paper's generator: C equals Python."""
    from refshaper.missions import load_input, smooth_mission

    r = smooth_mission(load_input(Path(__file__).parent / "data" / "missions" / name))
    chi, dt = r.chi, float(r.t[1] - r.t[0])
    n = chi.shape[1]
    v_lo, v_hi, acc, jerk = r.limits.per_axis(n)
    k = r.limits.vertical_axis
    vertical = {} if k is None else {"vertical_axis": k, "v_up_max": float(v_hi[k]), "v_down_max": float(-v_lo[k])}
    py = rs.track(r.limits, chi, dt)
    c = _c_tracker(core, (v_hi, acc, jerk, vertical), dt, {})
    assert c.rc == 0
    out, jerk_c, codes = c.run(chi)
    assert set(codes) == {0}
    for i, nm in enumerate(("x", "dx", "ddx")):
        assert_bitwise(out[i], getattr(py, nm), f"{name} tracker {nm}")
    gains = rs.PAPER_GAINS_39
    pg = rs.generate(gains, chi, dt, x1_0=chi[0])
    g = _c_generator(core, gains, "euler", "linear", dt, 0.0, chi[0])
    out, codes = g.run(chi)
    assert set(codes) == {0}
    for i, nm in enumerate(("x1", "x2", "dx2")):
        assert_bitwise(out[i], getattr(pg, nm), f"{name} generator {nm}")


@pytest.fixture(scope="module")
def clang_core(tmp_path_factory) -> rs_ctypes.Core:
    need("clang")
    return rs_ctypes.Core(rs_ctypes.build(tmp_path_factory.mktemp("c_core_clang"), cc="clang"))


@pytest.mark.parametrize("seed", [0, 3, 7])
def test_a_clang_build_gives_the_same_bits(clang_core, seed):
    """The suite's library is built by the first compiler found (gcc here); clang's (-O2 -ffp-contract=off, its own
    inlining and scheduling) computes the same numbers: a few tracker and generator cases through it."""
    other = clang_core
    test_tracker_equals_track_bitwise(other, seed)
    test_tracker_stream_timed_and_nan_hold_bitwise(other, seed)
    test_generator_equals_generate_bitwise(other, seed)

def test_the_fixed_rate_loop_example_is_the_python_tracker(tmp_path):
    """c/examples/fixed_rate_loop.c: setpoints on stdin (a dropout as "nan"), the shaped reference on stdout, equal to
    rs.Tracker with the hold policy (printed with 17 digits: the same doubles)."""
    rs_ctypes.build(tmp_path, target=str(tmp_path / "fixed_rate_loop"))
    rng = np.random.default_rng(7)
    sp = np.cumsum(rng.normal(0.0, 0.3, (400, 3)), axis=0)
    sp[100:120, 1] = np.nan
    text = "\n".join(" ".join("nan" if np.isnan(v) else repr(float(v)) for v in row) for row in sp) + "\n"
    run = subprocess.run([str(tmp_path / "fixed_rate_loop")], input=text, capture_output=True, text=True, check=True)
    got = np.array([[float(v) for v in line.split()] for line in run.stdout.splitlines()])
    trk = rs.Tracker(rs.Limits((8.0, 8.0, 3.0), (3.0, 3.0, 2.0), (4.0, 4.0, 4.0)), dt=0.01, nan_policy="hold")
    want = np.array([np.concatenate(trk.update(row)) for row in sp])
    assert_bitwise(got, want, "fixed_rate_loop")


# ------------------------------------------------------------------------------------------- C tests, sanitized
def test_unit_tests_and_fuzz_corpus_under_address_and_undefined_behaviour_sanitizers(tmp_path):
    """``make -C c sanitize``: c/tests/unit_tests.c (every RS_E* path, refusals leave the object's bytes) and the fuzz
    corpus (c/tests/fuzz.c over c/tests/fuzz_corpus.txt), built with -fsanitize=address,undefined (any report aborts)."""
    cc = "clang" if shutil.which("clang") or IN_CI else "gcc"
    need(cc)
    env = {**os.environ, "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=1",
           "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"}
    r = subprocess.run(["make", "-s", "-C", str(C_DIR), f"O={tmp_path}", f"CC={cc}", "sanitize"], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "unit tests: ok" in r.stdout and " 0 failures" in r.stdout, r.stdout
