"""Build the C core and drive it from Python through ctypes (the tests and ``benchmarks/c_core_bench.py``).

``build(out_dir)`` runs ``make -C c O=out_dir`` with the first C compiler found and returns the shared library's
path; :class:`Core` loads it and wraps each C object in a small class whose methods return the C error code and
write into numpy arrays. Nothing here is part of the package: it is the test harness of ``c/``.
"""

from __future__ import annotations

import ctypes
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
_DBL = ctypes.POINTER(ctypes.c_double)


def compiler() -> str | None:
    """The C compiler to build with: $CC, else cc, gcc or clang on the PATH (None: none)."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def build(out_dir: Path, *, cc: str | None = None, target: str = "all", cflags: str | None = None) -> Path:
    """``make -C c O=out_dir target`` (quiet); raises CalledProcessError with the compiler's output on failure."""
    cc = cc or compiler()
    if cc is None:
        raise RuntimeError("no C compiler on the PATH")
    cmd = ["make", "-s", "-C", str(HERE), f"O={out_dir}", f"CC={cc}", target]
    if cflags is not None:
        cmd.append(f"CFLAGS={cflags}")
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return Path(out_dir) / "librefshaper.so"


def constants() -> dict[str, float]:
    """Every ``#define RS_*`` number of the public header and the generated layout header."""
    out: dict[str, float] = {}
    for name in ("rs_layout.h", "refshaper.h"):
        for m in re.finditer(r"^#define (RS_\w+) \(?(-?[0-9][0-9.e+-]*)\)?\s*$", (HERE / name).read_text(), re.M):
            v = m.group(2)
            out[m.group(1)] = float(v) if any(c in v for c in ".e") else int(v)
    return out


def ptr(a: np.ndarray | None):
    """A double* to a C-contiguous float64 array (NULL for None)."""
    if a is None:
        return None
    assert a.dtype == np.float64 and a.flags.c_contiguous
    return a.ctypes.data_as(_DBL)


class Core:
    """The loaded library and the sizes of its objects."""

    def __init__(self, path: Path) -> None:
        self.lib = ctypes.CDLL(str(path))
        self.dir = Path(path).parent
        self.c = constants()
        lib, d, i, p = self.lib, ctypes.c_double, ctypes.c_int, _DBL
        vp = ctypes.c_void_p
        lib.rs_strerror.restype = ctypes.c_char_p
        lib.rs_strerror.argtypes = [i]
        lib.rs_generator_init_opt.argtypes = [vp, i, d, d, d, d, d, d, p, vp]
        lib.rs_generator_init.argtypes = [vp, i, d, d, d, d, d, d, p]
        lib.rs_generator_update.argtypes = [vp, p, p, p, p]
        lib.rs_generator_update_at.argtypes = [vp, d, p, p, p, p]
        lib.rs_generator_state_row.argtypes = [vp, i, p]
        lib.rs_generator_options_default.argtypes = [vp]
        for name in ("rs_tracker_init", "rs_tracker_init_opt"):
            f = getattr(lib, name, None)
            if f is not None:
                f.argtypes = [vp, i, p, p, p, d, p] + ([vp] if name.endswith("opt") else [])
        if hasattr(lib, "rs_tracker_update"):
            lib.rs_tracker_update.argtypes = [vp, p, p, p, p]
            lib.rs_tracker_update_at.argtypes = [vp, d, p, p, p, p]
            lib.rs_tracker_state_row.argtypes = [vp, i, p]
            lib.rs_tracker_params.argtypes = [vp, p]
            lib.rs_tracker_options_default.argtypes = [vp]
        max_axes = int(self.c["RS_MAX_AXES"])
        # generous upper bounds of sizeof (the fixed arrays plus a few scalars)
        self.generator_size = 8 * (self.c["RS_GEN_N_PARAMS"] + self.c["RS_GEN_N_STATE"] * max_axes) + 256
        self.tracker_size = 8 * (self.c["RS_TRK_N_PARAMS"] + self.c["RS_TRK_N_STATE"] * max_axes) + 256


class GeneratorOptions(ctypes.Structure):
    _fields_ = [("method", ctypes.c_int), ("hold", ctypes.c_int), ("nan_policy", ctypes.c_int),
                ("x2_0", ctypes.c_void_p)]


class TrackerOptions(ctypes.Structure):
    _fields_ = [("noise_std", ctypes.c_double), ("order", ctypes.c_int), ("nan_policy", ctypes.c_int),
                ("step", ctypes.c_double), ("snap_intensity", ctypes.c_double), ("bandwidth_ratio", ctypes.c_double),
                ("vertical_axis", ctypes.c_int), ("v_up_max", ctypes.c_double), ("v_down_max", ctypes.c_double),
                ("accel_vertical_max", ctypes.c_double), ("v0", ctypes.c_void_p), ("a0", ctypes.c_void_p),
                ("predictor", ctypes.c_int), ("follow", ctypes.c_int), ("law", ctypes.c_int)]


class CGenerator:
    """An rs_generator in a ctypes buffer."""

    def __init__(self, core: Core, n_axes: int, gains, dt: float, step: float, x1_0, *, method: int = 0,
                 hold: int = 0, nan_policy: int = 0, x2_0=None) -> None:
        self.core, self.n = core, n_axes
        self.buf = ctypes.create_string_buffer(int(core.generator_size))
        self._x1_0 = np.ascontiguousarray(x1_0, dtype=np.float64)
        self._x2_0 = None if x2_0 is None else np.ascontiguousarray(x2_0, dtype=np.float64)
        self.opt = GeneratorOptions(method, hold, nan_policy,
                                    None if self._x2_0 is None else self._x2_0.ctypes.data)
        self.rc = core.lib.rs_generator_init_opt(self.buf, n_axes, *map(float, gains), float(dt), float(step),
                                                 ptr(self._x1_0), ctypes.byref(self.opt))
        self.out = np.empty((3, n_axes))

    def update(self, sample, t: float | None = None) -> int:
        s = np.ascontiguousarray(sample, dtype=np.float64)
        o = self.out
        if t is None:
            return self.core.lib.rs_generator_update(self.buf, ptr(s), ptr(o[0]), ptr(o[1]), ptr(o[2]))
        return self.core.lib.rs_generator_update_at(self.buf, float(t), ptr(s), ptr(o[0]), ptr(o[1]), ptr(o[2]))

    def run(self, signal, t=None) -> tuple[np.ndarray, list[int]]:
        """Every row of ``signal`` (n, n_axes) in turn (at times ``t`` when given): outputs (3, n, n_axes), codes."""
        signal = np.ascontiguousarray(signal, dtype=np.float64)
        out = np.full((3, signal.shape[0], self.n), np.nan)
        codes = []
        for k in range(signal.shape[0]):
            codes.append(self.update(signal[k], None if t is None else t[k]))
            out[:, k] = self.out
        return out, codes

    def state_row(self, row: int) -> np.ndarray:
        o = np.empty(self.n)
        rc = self.core.lib.rs_generator_state_row(self.buf, row, ptr(o))
        assert rc == 0, rc
        return o

    def raw(self) -> bytes:
        return self.buf.raw


class CTracker:
    """An rs_tracker in a ctypes buffer."""

    def __init__(self, core: Core, n_axes: int, v_max, accel_max, jerk_max, dt: float, x0=None, *,
                 noise_std: float = -1.0, order: int = 0, nan_policy: int = 0, step: float = 0.0,
                 snap_intensity: float = 0.0, bandwidth_ratio: float = 1.0, vertical_axis: int = -1,
                 v_up_max: float = 0.0, v_down_max: float = 0.0, accel_vertical_max: float = 0.0, v0=None,
                 a0=None, predictor: int = 0, follow: int = 0, law: int = 0) -> None:
        self.core, self.n = core, n_axes
        self.buf = ctypes.create_string_buffer(int(core.tracker_size))
        arr = lambda v: None if v is None else np.ascontiguousarray(np.broadcast_to(v, (n_axes,)), dtype=np.float64)
        self._keep = [arr(v_max), arr(accel_max), arr(jerk_max), arr(x0), arr(v0), arr(a0)]
        vm, am, jm, x, v, a = self._keep
        self.opt = TrackerOptions(noise_std, order, nan_policy, step, snap_intensity, bandwidth_ratio, vertical_axis,
                                  v_up_max, v_down_max, accel_vertical_max, None if v is None else v.ctypes.data,
                                  None if a is None else a.ctypes.data, predictor, follow, law)
        self.rc = core.lib.rs_tracker_init_opt(self.buf, n_axes, ptr(vm), ptr(am), ptr(jm), float(dt), ptr(x),
                                               ctypes.byref(self.opt))
        self.out = np.empty((3, n_axes))

    def update(self, sample, t: float | None = None) -> int:
        s = np.ascontiguousarray(sample, dtype=np.float64)
        o = self.out
        if t is None:
            return self.core.lib.rs_tracker_update(self.buf, ptr(s), ptr(o[0]), ptr(o[1]), ptr(o[2]))
        return self.core.lib.rs_tracker_update_at(self.buf, float(t), ptr(s), ptr(o[0]), ptr(o[1]), ptr(o[2]))

    def run(self, signal, t=None) -> tuple[np.ndarray, np.ndarray, list[int]]:
        """Every row in turn: outputs (3, n, n_axes), the jerk applied (n, n_axes), the codes."""
        signal = np.ascontiguousarray(signal, dtype=np.float64)
        out = np.full((3, signal.shape[0], self.n), np.nan)
        jerk = np.full((signal.shape[0], self.n), np.nan)
        codes = []
        row = int(self.core.c["RS_TRK_JERK"])
        for k in range(signal.shape[0]):
            codes.append(self.update(signal[k], None if t is None else t[k]))
            out[:, k] = self.out
            jerk[k] = self.state_row(row)
        return out, jerk, codes

    def state_row(self, row: int) -> np.ndarray:
        o = np.empty(self.n)
        rc = self.core.lib.rs_tracker_state_row(self.buf, row, ptr(o))
        assert rc == 0, rc
        return o

    def params(self) -> np.ndarray:
        o = np.empty(int(self.core.c["RS_TRK_N_PARAMS"]))
        assert self.core.lib.rs_tracker_params(self.buf, ptr(o)) == 0
        return o
