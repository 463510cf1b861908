"""Section ``stream``: one 3-axis update from Python, per method, against Ruckig's update; where its time goes."""

from __future__ import annotations

import time

import numpy as np

import numba
import refshaper
import refshaper.methods
from refshaper._kernels.contract import STREAM_SIGNATURE

from .common import alternate, judged


@numba.njit(STREAM_SIGNATURE, _nrt=False)
def _noop_stream(buf, y, out):  # the call of a compiled stream kernel with nothing inside: the dispatch alone
    return True


def stream_methods():
    """The streams timed: name -> (factory of a fresh stream, nominal period, what it is)."""
    limits = refshaper.Limits(v_max=5, accel_max=3, jerk_max=4)
    return {
        "generator": (lambda x0: refshaper.Generator(refshaper.PAPER_GAINS_43, x0, dt=1e-4), 1e-4,
                      "`refshaper.Generator(PAPER_GAINS_43, x0, dt=1e-4)` (step 1e-4: one Euler step per update)"),
        "tracker": (lambda x0: refshaper.Tracker(limits, dt=0.01), 0.01,
                    "`refshaper.Tracker(Limits(v_max=5, accel_max=3, jerk_max=4), dt=0.01)`"),
        "lowpass": (lambda x0: refshaper.methods.create("lowpass").stream(dt=0.01), 0.01,
                    "`refshaper.methods.create(\"lowpass\").stream(dt=0.01)` (cutoff 10 Hz, exact)"),
    }


def bench_stream(quick):
    """Streaming: us per 3-axis update from Python (update_into, update), against Ruckig's update, per method."""
    n = 20_000 if quick else 100_000
    rep = 3 if quick else 7
    rng = np.random.default_rng(2)
    samples = np.cumsum(rng.normal(0.0, 0.01, (n, 3)), axis=0)
    arrays = [np.ascontiguousarray(s) for s in samples]  # 1-D float64 arrays, made before timing
    lists = samples.tolist()
    try:
        import ruckig
    except ImportError:
        ruckig = None
    res = {"n": n, "rep": rep, "methods": {},
           "ruckig_version": None if ruckig is None else getattr(ruckig, "__version__", "?")}

    def per_update(tm):
        return {k: {"cpu": v["cpu"] / n * 1e6, "wall": v["wall"] / n * 1e6} for k, v in tm.items()}

    for name, (make, dt, label) in stream_methods().items():
        out = np.empty((3, 3))

        def fresh():
            st = make(samples[0])
            st.update_into(arrays[0], out)  # the first sample opens the fast path
            return st

        def t_into():
            upd = fresh().update_into
            for s in arrays:
                upd(s, out)

        def t_update():
            upd = fresh().update
            for s in arrays:
                upd(s)

        def t_update_list():
            upd = fresh().update
            for s in lists:
                upd(s)

        fns = {"update_into": t_into, "update": t_update, "update_list": t_update_list}
        if ruckig is not None:
            def rk(new_target: bool, dt=dt):
                otg = ruckig.Ruckig(3, dt)
                inp, o = ruckig.InputParameter(3), ruckig.OutputParameter(3)
                inp.current_position = lists[0]
                inp.current_velocity = [0.0, 0.0, 0.0]
                inp.current_acceleration = [0.0, 0.0, 0.0]
                inp.target_position = lists[-1]
                inp.max_velocity = [5.0, 5.0, 5.0]
                inp.max_acceleration = [3.0, 3.0, 3.0]
                inp.max_jerk = [4.0, 4.0, 4.0]
                upd = otg.update
                if new_target:
                    for s in lists:
                        inp.target_position = s
                        upd(inp, o)
                        o.pass_to_input(inp)
                else:
                    for _ in lists:
                        upd(inp, o)
                        o.pass_to_input(inp)

            fns["ruckig_new_target"] = lambda: rk(True)
            fns["ruckig_same_target"] = lambda: rk(False)
        t_into()  # compile / load everything before timing
        tm = per_update(alternate(fns, rep))

        # where an update's time goes: its parts timed alone (CPU time, the timing loop's own cost subtracted)
        st = fresh()
        s, o = arrays[1], np.empty((3, 3))
        buf = st._fast[0]
        kern = st._kernel.stream
        parts = {
            "dispatch": lambda: _noop_stream(buf, s, o),
            "kernel": lambda: kern(buf, s, o),
            "asarray": lambda: np.asarray(s, dtype=np.float64),
            "empty": lambda: np.empty((3, 3)),
            "estimate": lambda: st._estimate(o),  # the method's own Estimate of the output rows
        }
        _noop_stream(buf, s, o)
        m = n

        def each(fn):
            c0 = time.process_time()
            for _ in range(m):
                fn()
            return (time.process_time() - c0) / m * 1e6

        empty = min(each(lambda: None) for _ in range(rep))
        pt = {k: max(0.0, min(each(f) for _ in range(rep)) - empty) for k, f in parts.items()}
        res["methods"][name] = {"label": label, "dt": dt, "t": tm, "parts": pt}
    return res


def report_stream(st) -> list[str]:
    rv = st["ruckig_version"]
    L = ["## Streaming: one 3-axis update from Python", "",
         f"us per update, {st['n']:,} updates of a random walk per timing, best of {st['rep']}, every call of a method "
         "and Ruckig's timed in turn; ndarray samples made beforehand (`update(list)`: Python lists). "
         "Verdicts on CPU time. "
         + (f"Ruckig {rv}: `Ruckig(3, dt)` with the same nominal period and the tracker's limits (5, 3, 4) per axis, "
            "`update(inp, out)` then `out.pass_to_input(inp)`; 'new target' sets the target to each sample (a new "
            "trajectory every call, what a generator following a stream does), 'same target' samples one trajectory."
            if rv else "Ruckig is not installed: no comparison."), ""]
    hdr = "| method | `update_into(sample, out)` | `update(sample)` | `update(list)` |"
    sep = "|---|---:|---:|---:|"
    if rv:
        hdr += " Ruckig, new target | Ruckig, same target | `update_into` / Ruckig new target |"
        sep += "---:|---:|---:|"
    L += [hdr, sep]
    for name, m in st["methods"].items():
        t = m["t"]
        cells = [f"CPU {judged(t['update_into']['cpu'], 'update_into_us', unit=' us')}, wall "
                 f"{t['update_into']['wall']:.2f}",
                 f"CPU {judged(t['update']['cpu'], 'update_us', unit=' us')}, wall {t['update']['wall']:.2f}",
                 f"{t['update_list']['cpu']:.2f}"]
        if rv:
            cells += [f"{t['ruckig_new_target']['cpu']:.2f}", f"{t['ruckig_same_target']['cpu']:.2f}",
                      f"{t['update_into']['cpu'] / t['ruckig_new_target']['cpu']:.2f}"]
        L.append(f"| {m['label']} | " + " | ".join(cells) + " |")
    L += ["", "Where an update's time goes (CPU us, each part timed alone, the timing loop's own cost subtracted): "
          "'dispatch' is a call of a compiled function with the stream kernels' typed signature that does nothing "
          "(numba's dispatcher: type-checking and unboxing three arrays); 'kernel' the method's own compiled stream "
          "call (dispatch + the step); the rest of `update_into` is the Python method (attribute look-ups, the fast-"
          "path test); `update` adds `np.asarray` of the sample, `np.empty` of the result and the `Estimate` of "
          "three row views.", "",
          "| method | dispatch | step (kernel - dispatch) | Python in `update_into` | `np.asarray` | `np.empty` | `Estimate` | rest of `update` |",
          "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name, m in st["methods"].items():
        p, t = m["parts"], m["t"]
        py_into = t["update_into"]["cpu"] - p["kernel"]
        rest = t["update"]["cpu"] - p["kernel"] - p["asarray"] - p["empty"] - p["estimate"]
        L.append(f"| {name} | {p['dispatch']:.2f} | {p['kernel'] - p['dispatch']:.2f} | {py_into:.2f} | "
                 f"{p['asarray']:.2f} | {p['empty']:.2f} | {p['estimate']:.2f} | {rest:.2f} |")
    return L + [""]
