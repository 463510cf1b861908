"""Layouts declared once (``refshaper._kernels.layout``), the tracker's layout, the on-disk cache of the kernels
that read it, and the old import paths of moved modules (``refshaper._moved``)."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

from refshaper._kernels.layout import Declaration
from refshaper._moved import MOVED
from refshaper.methods.tracker import _tracker_kernel, _tracker_layout, design
from refshaper.limits import Limits


# --- the mechanism --------------------------------------------------------------------------------------------------
def test_each_declaration_takes_the_next_free_offset():
    d = Declaration("state")
    assert (d.add("X"), d.add("BLOCK", size=3, label="b"), d.add("Y")) == (0, 1, 4)
    layout = d.done({"X": 0, "BLOCK": 1, "Y": 4})
    assert layout.size == d.size == 5
    assert layout.names == ("x", "b0", "b1", "b2", "y")
    assert layout.offset("Y") == layout.offset("y") == 4
    assert layout.as_dict()["fields"][1] == {"name": "BLOCK", "label": "b", "offset": 1, "size": 3, "doc": ""}


def test_a_constant_that_does_not_hold_its_offset_is_refused():
    d = Declaration("state")
    d.add("X")
    d.add("Y")
    with pytest.raises(ValueError, match=r"\['Y'\]"):
        d.done({"X": 0, "Y": 0})
    with pytest.raises(ValueError, match="twice"):
        d.add("X")
    with pytest.raises(ValueError, match="upper-case"):
        d.add("lower")


def test_pack_fills_every_slot_by_name_exactly_once():
    d = Declaration("params")
    d.add("TAU")
    d.add("GAIN")
    layout = d.done()
    assert layout.pack(gain=2.0, tau=0.5).tolist() == [0.5, 2.0]
    with pytest.raises(KeyError, match="missing"):
        layout.pack(tau=0.5)
    with pytest.raises(KeyError, match="unknown"):
        layout.pack(tau=0.5, gain=1.0, typo=3.0)


# --- the tracker's layout -------------------------------------------------------------------------------------------
def test_the_tracker_layout_is_contiguous_and_named_once():
    for layout, n in ((_tracker_layout.STATE, _tracker_layout.N_STATE), (_tracker_layout.PARAMS,
                                                                          _tracker_layout.N_PARAMS)):
        offsets = [f.offset for f in layout.fields]
        assert offsets == sorted(offsets) and offsets[0] == 0 and layout.size == n
        assert all(a.offset + a.size == b.offset for a, b in zip(layout.fields, layout.fields[1:]))
        assert len({f.name for f in layout.fields}) == len(layout.fields)
        assert all(getattr(_tracker_layout, f.name) == f.offset for f in layout.fields)
    assert _tracker_kernel.STATE_NAMES == _tracker_layout.STATE.names and len(_tracker_kernel.STATE_NAMES) == \
        _tracker_kernel.N_STATE
    assert _tracker_layout.NBUF >= design(Limits(5.0, 3.0, 4.0), 0.01).params()[_tracker_layout.NWARM]


def test_the_tracker_parameters_are_packed_by_name():
    p = design(Limits(5.0, 3.0, 4.0), 0.01, noise_std=0.1, order=3).params()
    assert p.dtype == np.float64 and p.shape == (_tracker_layout.N_PARAMS,)
    L = _tracker_layout
    assert (p[L.NOISE], p[L.ORDER], p[L.FF], p[L.B1], p[L.B2]) == (0.1, 3.0, 1.0, 0.5, 0.7)


def _second_process(code: str) -> dict:
    """What ``code`` prints (JSON of numba's cache statistics) when run in a second fresh process: the first one
    compiles (and writes the cache) unless an earlier run did."""
    run = lambda: json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                            check=True).stdout)
    run()
    return run()


def test_a_second_process_loads_the_tracker_kernels_from_the_cache():
    code = (
        "import json, numpy as np, refshaper as rs\n"
        "from refshaper.methods.tracker import _tracker_kernel as K\n"
        "rs.track(rs.Limits(5.0, 3.0, 4.0), np.zeros(10), 0.01)\n"
        "rs.Tracker(rs.Limits(5.0, 3.0, 4.0), dt=0.01).update([0.0])\n"
        "rs.Tracker(rs.Limits(5.0, 3.0, 4.0), dt=0.01).update([0.0])\n"
        "print(json.dumps({f: [sum(getattr(K, f).stats.cache_hits.values()),\n"
        "                      sum(getattr(K, f).stats.cache_misses.values())] for f in ('run_with_std', 'stream')}))\n"
    )
    second = _second_process(code)
    assert all(hits >= 1 and misses == 0 for hits, misses in second.values()), second


def test_a_second_process_loads_every_kernel_face_from_the_cache():
    # the faces of _kernels/faces.py are compiled as code of each kernel module: numba caches them beside it
    code = (
        "import json, warnings, numpy as np\n"
        "from refshaper import methods\n"
        "t = np.arange(0.0, 0.2, 0.01); s = np.stack([np.sin(t), t], axis=1)\n"
        "out = {}\n"
        "for name in methods.names():\n"
        "    try:\n"
        "        est = methods.create(name)\n"
        "    except ImportError:\n"
        "        continue\n"
        "    kernel = getattr(est, 'kernel', None)\n"
        "    if kernel is None or not hasattr(kernel, 'run'):\n"
        "        continue\n"
        "    state = est.initial_state(s[0]); o = np.empty((3,) + s.shape)\n"
        "    kernel.run(state, np.full(len(t), 0.01), s, est.params(), o)\n"
        "    st = est.stream(dt=0.01); st.update(s[0]); st.update(s[1])\n"
        "    for face in ('run', 'stream'):\n"
        "        d = getattr(kernel, face)\n"
        "        out[f'{name}.{face}'] = [sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values())]\n"
        "print(json.dumps(out))\n"
    )
    second = _second_process(code)
    assert {"hgo.run", "hgo.stream", "lowpass.run", "tracker.stream"} <= set(second)
    assert all(hits >= 1 and misses == 0 for hits, misses in second.values()), second


# --- old import paths -----------------------------------------------------------------------------------------------
OLD_TRACKER_NAMES = ("Tracker", "TrackingGenerator", "TrackerDesign", "design", "track", "admissible", "NoiseStd",
                     "check_order", "SNAP_SCALE", "JERK_SCALE", "PREDICTOR_ORDER", "BANDWIDTH_PER_JERK_TIME",
                     "STEP_BANDWIDTH", "BRAKING_FRACTIONS", "GATE_SIGMAS", "ACCEPT_AFTER", "NOISE_CLIP", "NOISE_TIME",
                     "WARMUP_SAMPLES", "SIGMA_FLOOR")


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_import_path_warns_and_is_the_moved_module(old):
    old, new = f"refshaper.{old}", f"refshaper.{MOVED[old]}"
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=new.replace(".", r"\.")):
        module = importlib.import_module(old)
    assert module is importlib.import_module(new) and module.__spec__.name == new
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.import_module(old)  # imported: no second warning


def test_the_old_tracker_module_keeps_its_names():
    sys.modules.pop("refshaper.tracker", None)
    vars(importlib.import_module("refshaper")).pop("tracker", None)  # the attribute an earlier import set
    with pytest.warns(DeprecationWarning):
        from refshaper import tracker
    assert [n for n in OLD_TRACKER_NAMES if not hasattr(tracker, n)] == []
