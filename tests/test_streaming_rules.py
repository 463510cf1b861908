"""The streaming rules of :class:`refshaper.contract.KernelStream`, over every streaming object (issue 11, item 5).

Every method of the registry (``methods.create(name).stream(...)``, Ruckig included), the wrappers (``NanHold``, a
pre-filtered generator) and the public streaming classes (``Generator``, ``Tracker``, ``LowPass``) meet wrong shapes,
non-finite samples, repeated, decreasing and too close times, a gap of an hour and changes of ``dt``. Each has one
defined behaviour, the same for all: a refusal (``InputError``) that changes nothing, a hold under the NaN policy, or
an integration; the tests check it by running a *twin* stream that never saw the refused update, and comparing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import refshaper as rs
from refshaper import methods
from refshaper.errors import InputError
from refshaper.contract import KernelStream
from refshaper.contract.wrappers import NanHold

DT = 0.01


def _pre_filtered():
    return rs.SigmoidGenerator(rs.PAPER_GAINS_39, prefilter=rs.FilterConstant(cutoff=10.0))


#: label -> a function ``(dt) -> stream`` of two axes. Every registry entry, two wrappers, and the public classes.
FACTORIES = {name: (lambda dt, name=name: methods.create(name).stream(dt=dt)) for name in methods.names()}
FACTORIES.update({
    "NanHold(levant)": lambda dt: NanHold(methods.create("levant")).stream(dt=dt),
    "generator+prefilter": lambda dt: _pre_filtered().stream(dt=dt),
    "Generator": lambda dt: rs.Generator(rs.PAPER_GAINS_39, [0.0, 1.0], dt=dt),
    "Tracker": lambda dt: rs.Tracker(rs.Limits(5.0, 3.0, 4.0), dt=dt),
    "LowPass": lambda dt: rs.LowPass(2, dt=dt, cutoff=10.0),
})
ALL = list(FACTORIES)
SAMPLES = [np.array([0.0, 1.0]), np.array([0.02, 1.01]), np.array([0.05, 1.0]), np.array([0.09, 0.98]),
           np.array([0.14, 0.97])]


def _arrays(est) -> list:
    """An update's output as arrays (``LowPass.update`` returns the filter output alone)."""
    if isinstance(est, np.ndarray):
        return [est]
    return [None if v is None else np.asarray(v) for v in est]


def _same(a, b) -> bool:
    return all((x is None and y is None) or np.array_equal(x, y, equal_nan=True) for x, y in zip(_arrays(a), _arrays(b)))


def _close(a, b) -> bool:
    """Equal to rounding (a timed interval ``0.03 - 0.01`` is not the float 0.02)."""
    return all((x is None and y is None) or np.allclose(x, y, rtol=1e-9, atol=1e-12, equal_nan=True)
               for x, y in zip(_arrays(a), _arrays(b)))


def _fed(label: str, n: int, *, dt=DT, timed=False):
    s = FACTORIES[label](None if timed else dt)
    for k in range(n):
        s.update(SAMPLES[k], t=k * DT if timed else None)
    return s


def _continues_like_a_twin(label: str, stream, n: int, *, timed=False) -> None:
    """After a refused update, ``stream`` (fed ``n`` samples) gives what a twin that never saw it gives."""
    twin = _fed(label, n, timed=timed)
    for k in range(n, len(SAMPLES)):
        t = k * DT if timed else None
        assert _same(stream.update(SAMPLES[k], t=t), twin.update(SAMPLES[k], t=t)), f"{label}: state changed"


# ------------------------------------------------------------------------------------------ shapes
BAD_SHAPES = {
    "three values": [0.0, 1.0, 2.0], "one value": [0.5], "a scalar": 0.5, "2-D (1, 2)": [[0.0, 1.0]],
    "2-D (2, 1)": np.zeros((2, 1)), "empty": [], "text": "ab", "numbers as text": ["0.1", "1.0"], "None": None,
    "booleans": [True, False], "complex": [1 + 2j, 0.0], "ragged": [[0.0], [1.0, 2.0]], "objects": [0.1, None],
}


@pytest.mark.parametrize("label", ALL)
def test_a_sample_of_the_wrong_shape_or_type_is_refused_and_changes_nothing(label):
    stream = _fed(label, 2)
    for what, bad in BAD_SHAPES.items():
        with pytest.raises(InputError):
            stream.update(bad)
        if hasattr(stream, "update_into"):
            with pytest.raises(InputError):
                stream.update_into(bad, np.empty((3, 2)))
    _continues_like_a_twin(label, stream, 2)


@pytest.mark.parametrize("label", ALL)
def test_the_first_sample_fixes_the_axes(label):
    stream = FACTORIES[label](DT)
    for bad in ([], "x", [[1.0, 2.0]], [math.nan, 1.0]):
        with pytest.raises(InputError):
            stream.update(bad)
    stream.update(SAMPLES[0])  # a refused first sample did not start the stream
    _continues_like_a_twin(label, stream, 1)


# ------------------------------------------------------------------------------------------ non-finite samples
@pytest.mark.parametrize("label", [n for n in ALL if n != "NanHold(levant)"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_a_non_finite_sample_is_refused_under_raise(label, value):
    stream = _fed(label, 2)
    with pytest.raises(InputError, match="not finite"):
        stream.update([value, 1.0])
    _continues_like_a_twin(label, stream, 2)


@pytest.mark.parametrize("name", methods.names())
def test_hold_feeds_the_last_valid_value_and_says_so(name):
    held = NanHold(methods.create(name)).stream(dt=DT)
    plain = methods.create(name).stream(dt=DT)
    with pytest.raises(InputError, match="first sample is not finite"):
        held.update([math.nan, 1.0])
    last = None
    for k, sample in enumerate([[0.0, 1.0], [0.02, math.nan], [math.inf, -math.inf], [0.09, 0.98]]):
        filled = [v if math.isfinite(v) else last[j] for j, v in enumerate(sample)]
        assert _same(held.update(sample), plain.update(filled))
        assert held.last_held == (k in (1, 2))
        last = filled
    assert held.held_count == 2


@pytest.mark.parametrize("label", ["Generator", "Tracker"])
def test_the_streaming_classes_hold_under_their_nan_policy(label):
    make = {"Generator": lambda p: rs.Generator(rs.PAPER_GAINS_39, [0.0, 1.0], dt=DT, nan_policy=p),
            "Tracker": lambda p: rs.Tracker(rs.Limits(5.0, 3.0, 4.0), dt=DT, nan_policy=p)}[label]
    held, plain = make("hold"), make("raise")
    for sample, filled in (([0.0, 1.0], [0.0, 1.0]), ([math.nan, 1.1], [0.0, 1.1]), ([0.05, math.inf], [0.05, 1.1])):
        assert _same(held.update(sample), plain.update(filled))
    assert held.held_count == 2 and held.last_held


# ------------------------------------------------------------------------------------------ times
@pytest.mark.parametrize("label", ALL)
def test_repeated_decreasing_too_close_and_non_finite_times_are_refused(label):
    stream = _fed(label, 2, timed=True)  # samples at t = 0 and 0.01
    for t in (DT, 0.005, DT + 1e-10, math.nan, math.inf, None, "soon"):
        with pytest.raises(InputError):
            stream.update(SAMPLES[2], t=t)
    _continues_like_a_twin(label, stream, 2, timed=True)
    untimed = _fed(label, 2)
    with pytest.raises(InputError, match="started without sample times"):
        untimed.update(SAMPLES[2], t=0.02)
    no_dt = FACTORIES[label](None)
    no_dt.update(SAMPLES[0])
    with pytest.raises(InputError, match="no dt"):
        no_dt.update(SAMPLES[1])


# ------------------------------------------------------------------------------------------ a gap of an hour
HOUR = 3600.0


@pytest.mark.parametrize("label", ALL + ["generator (rk4)"])
def test_a_gap_of_an_hour_is_integrated_or_refused_by_the_step_budget(label):
    make = FACTORIES.get(label, lambda dt: rs.SigmoidGenerator(rs.PAPER_GAINS_39, method="rk4").stream(dt=dt))
    stream = make(None)
    stream.update([0.0, 1.0], t=0.0)
    stream.update([0.0, 1.0], t=DT)
    try:
        gap = stream.update([5.0, 1.0], t=DT + HOUR)
    except InputError as exc:  # the Euler generator: 3.6e7 sub-steps of 1e-4 s, over the 1e7 budget
        assert "start a new stream" in str(exc) and "integration steps" in str(exc)
        assert label in ("generator", "Generator", "generator+prefilter")
        return
    assert label not in ("generator", "Generator", "generator+prefilter")
    outs = [gap] + [stream.update([5.0, 1.0], t=DT + HOUR + k * DT) for k in range(1, 3001)]  # then 30 s there
    for e in outs:
        assert all(np.all(np.isfinite(v)) for v in _arrays(e) if v is not None)
    x = _arrays(outs[-1])[0]
    assert abs(x[0] - 5.0) < 0.01 and abs(x[1] - 1.0) < 0.01, f"{label} did not settle on the new sample: {x}"
    if label in ("tracker", "Tracker", "ruckig", "sqrt_shaper"):  # the generators with limits keep them
        for e in outs:
            _, dx, ddx = _arrays(e)
            assert np.abs(dx).max() <= 5.0 * (1 + 1e-9) and np.abs(ddx).max() <= 3.0 * (1 + 1e-9)


def test_after_a_refused_gap_the_generator_continues_unchanged():
    stream = rs.Generator(rs.PAPER_GAINS_39, [0.0, 1.0])
    stream.update([0.0, 1.0], t=0.0)
    stream.update([0.02, 1.01], t=DT)
    with pytest.raises(InputError, match="after a gap this long start a new stream"):
        stream.update([5.0, 1.0], t=DT + HOUR)
    twin = rs.Generator(rs.PAPER_GAINS_39, [0.0, 1.0])
    twin.update([0.0, 1.0], t=0.0)
    twin.update([0.02, 1.01], t=DT)
    assert _same(stream.update([0.05, 1.0], t=2 * DT), twin.update([0.05, 1.0], t=2 * DT))


# ------------------------------------------------------------------------------------------ dt changes
@pytest.mark.parametrize("label", ALL)
def test_assigning_dt_changes_the_period_from_the_next_update(label):
    stream = _fed(label, 2)  # untimed at 0.01 s: t = 0, 0.01
    for bad in (0.0, -0.01, math.nan, math.inf, "fast", None):
        with pytest.raises(InputError):
            stream.dt = bad
    assert stream.dt == DT
    stream.dt = 0.02
    assert stream.dt == 0.02
    timed = _fed(label, 2, timed=True)
    for k, t in ((2, 0.03), (3, 0.05), (4, 0.07)):
        assert _close(stream.update(SAMPLES[k]), timed.update(SAMPLES[k], t=t)), f"{label}: dt not honoured"


@pytest.mark.parametrize("label", ["generator", "Generator", "generator+prefilter"])
def test_a_dt_the_step_budget_cannot_integrate_is_refused(label):
    stream = _fed(label, 2)
    with pytest.raises(InputError, match="integration steps"):
        stream.dt = 5000.0
    assert stream.dt == DT
    _continues_like_a_twin(label, stream, 2)


def test_irregular_intervals_are_integrated_as_given():
    """A timed stream whose interval changes (10 ms, 50 ms, 1 ms, 2 s) equals the batch face on the same times."""
    t = np.array([0.0, 0.01, 0.06, 0.061, 2.061, 2.071])
    y = np.column_stack([np.sin(t), np.cos(t)])
    for name in methods.names():
        est = methods.create(name)
        batch = est.run(t, y)
        stream = est.stream()
        for k in range(t.size):
            e = stream.update(y[k], t=t[k])
            for i, v in enumerate((batch.x, batch.dx, batch.ddx)):
                if v is not None:
                    np.testing.assert_allclose(_arrays(e)[i], v[k], rtol=1e-12, atol=1e-12, err_msg=name)


# ------------------------------------------------------------------------------------------ outputs stay finite
@settings(max_examples=25, deadline=None)
@given(st.sampled_from(methods.names()), st.data())
def test_outputs_are_finite_for_any_accepted_input(name, data):
    """Samples up to 1e250 in magnitude, intervals from 1 ns to 10 s: finite estimates, or (Ruckig only) a refusal
    of a target beyond its numerical range."""
    n = data.draw(st.integers(2, 12))
    mags = data.draw(st.lists(st.floats(-300, 250), min_size=2 * n, max_size=2 * n))
    signs = data.draw(st.lists(st.sampled_from([-1.0, 1.0]), min_size=2 * n, max_size=2 * n))
    gaps = data.draw(st.lists(st.floats(-8.99, 1), min_size=n, max_size=n))  # 1.02 ns (above rounding) to 10 s
    stream = methods.create(name).stream()
    t = 0.0
    for k in range(n):
        sample = [signs[2 * k] * 10 ** mags[2 * k], signs[2 * k + 1] * 10 ** mags[2 * k + 1]]
        try:
            e = stream.update(sample, t=t)
        except InputError as exc:
            assert name == "ruckig" and "ruckig cannot plan" in str(exc)
            return
        assert all(np.all(np.isfinite(v)) for v in _arrays(e) if v is not None), (name, sample, t)
        t += 10 ** gaps[k]


# ------------------------------------------------------------------------------------------ the rules are stated
def test_the_rules_are_stated_where_the_streams_are():
    doc = KernelStream.__doc__
    for rule in ("A refused update changes nothing", "Shapes", "Non-finite values", "Times", "Gaps", "dt changes",
                 "Outputs"):
        assert rule in doc
    for cls in (rs.Generator, rs.Tracker, rs.LowPass):
        assert "KernelStream" in cls.__doc__
    assert "streaming rules" in type(methods.create("ruckig").stream(dt=DT)).__doc__
