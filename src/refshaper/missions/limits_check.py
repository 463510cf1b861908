"""The limits check of a smoothed reference: worst speed, acceleration and jerk against the vehicle's limits, how
close the smoothed path passes each waypoint (against its acceptance radius), the loiter circles, and the time to
complete against the polyline's.

The worst values come from the package's one limits checker, :mod:`refshaper.limits`:
:func:`~refshaper.limits.check_limits` against the vehicle's :class:`~refshaper.Limits` (per axis, the vertical ones on the vertical axis;
the jerk is the rate of the acceleration, :func:`numpy.gradient` along the sample times) for the verdicts, and
:func:`~refshaper.limits.peak` for the largest components (the l-infinity norms of the paper's bounds); a value holds
its limit within :data:`~refshaper.limits.LIMIT_RTOL`. For the paper's generator the report also gives its bounds
``V_bar``, ``U``, ``U_bar`` and its own a-priori bounds (29), (31).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..methods.generator.bounds import Bounds
from ..methods.generator.gains import Gains
from ..limits import Limits, check_limits, check_limits_per_axis, peak

__all__ = ["AXIS_NAMES", "LimitsCheck", "WaypointDeviation", "OrbitDeviation", "check_reference", "distance_to_path",
           "distance_to_circle", "settle_time", "SETTLE_POSITION_M", "SETTLE_SPEED_MS"]

#: The missions' axes, as the reports name them (frame (L, H, Z) = (North, Up, East)).
AXIS_NAMES = ("L (North)", "H (Up)", "Z (East)")

#: The reference has "arrived" when it stays within this distance (m, every axis) of the last place ...
SETTLE_POSITION_M = 0.05
#: ... with every speed component below this (m/s).
SETTLE_SPEED_MS = 0.05


@dataclass(frozen=True)
class WaypointDeviation:
    """How close the smoothed path ``x1`` passes one waypoint (for a loiter: its circle), against its allowance."""

    index: int
    item: str | None
    kind: str
    position: tuple[float, float, float]
    arrival_s: float
    deviation_m: float
    allowance_m: float | None = None
    within: bool | None = None


@dataclass(frozen=True)
class OrbitDeviation:
    """A loiter circle: how it was flown by the reference ``chi`` and how far the smoothed path strayed from it."""

    item: str | None
    centre: tuple[float, float, float]
    radius_m: float
    clockwise: bool
    turns: float
    speed: float
    t_start: float
    t_end: float
    max_radial_deviation_m: float


@dataclass(frozen=True)
class LimitsCheck:
    """Figures of one smoothed reference against its limits. Speeds m/s, accelerations m/s^2, jerks m/s^3.

    ``*_inf`` are l-infinity norms (largest axis component); ``checks`` are :func:`refshaper.limits.check_limits`'s
    verdicts against ``limits`` (the vertical limits on the vertical axis), from which ``speed_ok``, ``accel_ok``,
    ``jerk_ok`` are taken. ``bounds``, ``gains``, ``speed_bound_29``, ``accel_bound_31`` are the paper generator's
    (None for the tracker).
    """

    source: str
    vehicle: str
    shaper: str
    limits: dict[str, Any]
    bounds: dict[str, float] | None
    gains: dict[str, float] | None
    ref_speed_max: float
    speed_bound_29: float | None
    accel_bound_31: float | None
    worst_speed_inf: float
    worst_speed_euclid: float
    worst_accel_inf: float
    worst_jerk_inf: float
    jerk_max: float
    checks: tuple[dict[str, Any], ...]
    speed_ok: bool
    accel_ok: bool
    jerk_ok: bool
    max_tracking_error_m: float
    max_corner_deviation_m: float
    waypoints: tuple[WaypointDeviation, ...]
    reference_duration_s: float
    polyline_duration_s: float | None
    time_to_complete_s: float | None
    n_samples: int
    dt: float
    orbits: tuple[OrbitDeviation, ...] = ()
    held_samples: int = 0
    notes: tuple[str, ...] = field(default_factory=tuple)
    extra: dict[str, Any] = field(default_factory=dict)
    #: Per axis (L, H, Z): ``{"axis": name, "velocity": check, "acceleration": check, "jerk": check}``, each check
    #: a :meth:`refshaper.limits.LimitCheck.as_dict` against that axis' own limit.
    per_axis: tuple[dict[str, Any], ...] = ()

    def per_axis_rows(self) -> list[list[str]]:
        """The per-axis breakdown as table rows: axis, then worst / limit (ratio) of velocity, acceleration, jerk."""
        cell = lambda c: f"{c['worst']:.3f} / {c['limit']:.4g} ({c['ratio']:.3f})" + ("" if c["holds"] else " EXCEEDED")
        return [[a["axis"], *(cell(a[q]) for q in ("velocity", "acceleration", "jerk"))] for a in self.per_axis]

    @property
    def all_within(self) -> bool:
        """Speed, acceleration and jerk within the limits."""
        return self.speed_ok and self.accel_ok and self.jerk_ok

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dictionary (NaN/inf written as null)."""
        return _clean(asdict(self))

    def to_json(self) -> str:
        """:meth:`to_dict` as indented JSON."""
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    def to_markdown(self) -> str:
        """A short human-readable summary."""
        ok = lambda f: "ok" if f else "EXCEEDED"  # noqa: E731
        ttc = "not settled" if self.time_to_complete_s is None else f"{self.time_to_complete_s:.2f} s"
        lim = self.limits
        lines = [
            f"# Limits report: {self.source}",
            "",
            f"Vehicle: {self.vehicle}; shaper: {self.shaper}. Limits: v_max {lim['v_max']:g} m/s (up "
            f"{lim['v_up_max']:g}, down {lim['v_down_max']:g}), accel_max {lim['accel_max']:g} m/s^2 (vertical "
            f"{lim['accel_vertical_max']:g}), jerk_max {lim['jerk_max']:g} m/s^3. Largest planned speed component {self.ref_speed_max:.3g} m/s "
            "(the paper's X2).",
        ]
        if self.bounds is not None:
            b, g = self.bounds, self.gains
            assert g is not None  # the paper's shaper reports its bounds and its gains together
            lines += [f"Paper's bounds: V_bar = {b['v_max']:g} m/s, U = {b['overload_max']:.4g} g, U_bar = "
                      f"{b['overload_rate_max']:.4g} g/s; gains (30): m1 = {g['m1']:.4g}, k1 = {g['k1']:.4g}, "
                      f"m2 = {g['m2']:.4g}, k2 = {g['k2']:.4g}; a-priori bounds (29) {self.speed_bound_29:.3f} m/s, "
                      f"(31) {self.accel_bound_31:.3f} m/s^2."]
        lines += ["", "| quantity | worst | limit | worst / limit | |", "|---|---|---|---|---|"]
        for c in self.checks:
            lines.append(f"| {c['name']} | {c['worst']:.3f} | {c['limit']:.4g} | {c['ratio']:.4f} | "
                         f"{ok(c['holds'])} |")
        if self.per_axis:
            lines += ["", "Per axis, worst / limit (ratio); the vertical limits on H (a descent is checked against "
                      "v_down_max):", "", "| axis | velocity (m/s) | acceleration (m/s^2) | jerk (m/s^3) |",
                      "|---|---|---|---|"]
            lines += [f"| {' | '.join(row)} |" for row in self.per_axis_rows()]
        lines += [
            "",
            f"Largest components: speed {self.worst_speed_inf:.3f} m/s (Euclidean {self.worst_speed_euclid:.3f}), "
            f"acceleration {self.worst_accel_inf:.3f} m/s^2, jerk {self.worst_jerk_inf:.3f} m/s^3. Largest tracking "
            f"error |position - plan| {self.max_tracking_error_m:.3f} m. Largest corner deviation "
            f"{self.max_corner_deviation_m:.3f} m.",
            f"Reference duration {self.reference_duration_s:.2f} s"
            + ("" if self.polyline_duration_s is None else f" (the constant-speed polyline: "
               f"{self.polyline_duration_s:.2f} s)")
            + f"; time to complete (x within {SETTLE_POSITION_M} m and speed below {SETTLE_SPEED_MS} m/s of the end, "
            f"for good): {ttc}.",
        ]
        if self.waypoints:
            lines += ["", "| # | item | kind | L (N) m | H (up) m | Z (E) m | plan arrives (s) | closest pass (m) | "
                      "allowance (m) |", "|---|---|---|---|---|---|---|---|---|"]
            for w in self.waypoints:
                L, H, Z = w.position
                allow = "-" if w.allowance_m is None else f"{w.allowance_m:g}" + ("" if w.within else " EXCEEDED")
                lines.append(f"| {w.index} | {w.item or '-'} | {w.kind} | {L:.2f} | {H:.2f} | {Z:.2f} | "
                             f"{w.arrival_s:.2f} | {w.deviation_m:.3f} | {allow} |")
        if self.orbits:
            lines += ["", "| loiter item | radius (m) | direction | turns | speed (m/s) | largest radial deviation (m) |",
                      "|---|---|---|---|---|---|"]
            for o in self.orbits:
                lines.append(f"| {o.item or '-'} | {o.radius_m:g} | {'CW' if o.clockwise else 'CCW'} | {o.turns:.3g} "
                             f"| {o.speed:.3g} | {o.max_radial_deviation_m:.3f} |")
        cl = self.extra.get("closed_loop")
        if cl:
            lines += ["", f"Closed loop ({cl['model']}): flown path within {cl['max_deviation_m']:.3f} m of the "
                      f"reference (RMS {cl['rms_deviation_m']:.3f} m), largest corner deviation of the flown path "
                      f"{cl['max_corner_deviation_m']:.3f} m."]
            lines += [f"- {k}: {v:.4g}" if isinstance(v, float) else f"- {k}: {v}" for k, v in cl["effort"].items()]
        if self.held_samples:
            lines += ["", f"{self.held_samples} input samples were not finite and held at the last valid value."]
        if self.notes:
            lines += ["", "Notes:"] + [f"- {n}" for n in self.notes]
        return "\n".join(lines) + "\n"


def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def distance_to_path(points, path) -> np.ndarray:
    """Euclidean distance from each of ``points`` (m, 3) to the polyline through ``path`` (n, 3).

    Examples
    --------
    >>> distance_to_path([[1.0, 1.0, 0.0]], [[0, 0, 0], [2, 0, 0]]).tolist()
    [1.0]
    """
    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    a = np.asarray(path, dtype=np.float64)
    if a.shape[0] == 1:
        return np.linalg.norm(pts - a[0], axis=1)
    s0, d = a[:-1], np.diff(a, axis=0)
    dd = np.einsum("ij,ij->i", d, d)
    out = np.empty(len(pts))
    for i, p in enumerate(pts):
        w = p - s0
        u = np.clip(np.einsum("ij,ij->i", w, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
        out[i] = float(np.sqrt(np.min(np.einsum("ij,ij->i", w - u[:, None] * d, w - u[:, None] * d))))
    return out


def distance_to_circle(points, centre, radius: float) -> np.ndarray:
    """Distance (m) of each of ``points`` (n, 3) in (L, H, Z) to the horizontal circle of ``radius`` about ``centre``.

    >>> distance_to_circle([[3.0, 4.0, 0.0], [0.0, 0.0, 1.0]], (0.0, 0.0, 0.0), 2.0).round(3).tolist()
    [4.123, 1.0]
    """
    p = np.atleast_2d(np.asarray(points, dtype=np.float64)) - np.asarray(centre, dtype=np.float64)
    radial = np.hypot(p[:, 0], p[:, 2]) - radius
    return np.hypot(radial, p[:, 1])


def settle_time(t, x1, x2, target, *, pos_tol: float = SETTLE_POSITION_M, speed_tol: float = SETTLE_SPEED_MS) -> float | None:
    """First time after which ``x1`` stays within ``pos_tol`` of ``target`` and ``|x2| < speed_tol`` (l-inf).

    Returns None when the condition does not hold at the last sample.
    """
    ok = (np.abs(x1 - np.asarray(target)).max(axis=1) <= pos_tol) & (np.abs(x2).max(axis=1) <= speed_tol)
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(t[0] if bad.size == 0 else t[bad[-1] + 1])


def check_reference(
    *,
    source: str,
    vehicle: str,
    limits: Limits,
    t: np.ndarray,
    chi: np.ndarray,
    x1: np.ndarray,
    x2: np.ndarray,
    dx2: np.ndarray,
    waypoints: list[tuple] | None,
    reference_duration: float,
    target,
    shaper: str = "tracker",
    bounds: Bounds | None = None,
    gains: Gains | None = None,
    ref_speed_max: float | None = None,
    polyline_duration: float | None = None,
    orbits: tuple = (),
    held_samples: int = 0,
    notes: tuple[str, ...] = (),
    extra: dict[str, Any] | None = None,
) -> LimitsCheck:
    """Measure a shaper's output against ``limits`` (see :class:`LimitsCheck`).

    Parameters
    ----------
    source, vehicle : str
    limits : Limits
        The vehicle's limits; the verdicts are :func:`refshaper.limits.check_limits`'s.
    t, chi, x1, x2, dx2 : numpy.ndarray
        Times (n,), the reference, the smoothed reference and its first and second derivatives (n, 3).
    waypoints : list of tuple, optional
        ``(item, kind, position, arrival_time, allowance, orbit_radius)`` per waypoint (``allowance`` None when the
        waypoint has none; ``orbit_radius`` None, or the radius of its loiter circle); None for streams.
    reference_duration : float
        When ``chi`` stops, s.
    target : array_like
        Where ``chi`` stops (the time to complete is measured there).
    shaper : str
    bounds, gains : optional
        The paper generator's.
    ref_speed_max : float, optional
        ``X2`` (default: ``bounds.ref_speed_max``, or the largest component of the reference's own speed).
    polyline_duration : float, optional
        Duration of the mission flown as the constant-speed polyline.
    orbits : tuple of refshaper.missions.plan.OrbitFlight
    held_samples : int
    notes : tuple of str
    extra : dict, optional
    """
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    speed_inf, _ = peak(x2)
    accel_inf, _ = peak(dx2)
    jerk_inf, _ = peak(dx2, t, of_rate=True)
    checks = check_limits(t, x2, dx2, limits)
    verdict = {c.name: c.holds for c in checks}
    names = AXIS_NAMES if x2.shape[1] == 3 else tuple(f"axis {j}" for j in range(x2.shape[1]))
    per_axis = tuple({"axis": names[j], **{c.name: c.as_dict() for c in axis}}
                     for j, axis in enumerate(check_limits_per_axis(t, x2, dx2, limits)))
    devs: list[WaypointDeviation] = []
    if waypoints:
        pts = np.array([w[2] for w in waypoints])
        d = distance_to_path(pts, x1)
        for i, w in enumerate(waypoints):
            dev = float(d[i])
            if len(w) > 5 and w[5] is not None:  # a loiter: the distance to its circle
                dev = float(distance_to_circle(x1, w[2], w[5]).min())
            allow = w[4] if len(w) > 4 else None
            xyz = (float(w[2][0]), float(w[2][1]), float(w[2][2]))
            devs.append(WaypointDeviation(i, w[0], w[1], xyz, float(w[3]), dev, allow,
                                          None if allow is None else bool(dev <= allow * (1 + 1e-9))))
    orbit_devs = []
    for o in orbits:
        m = (t >= o.t_start) & (t <= o.t_end)
        r = math.nan
        if m.any():  # horizontal radial deviation (the height of a helix changes along it)
            p = x1[m] - np.asarray(o.centre)
            r = float(np.abs(np.hypot(p[:, 0], p[:, 2]) - o.radius).max())
        orbit_devs.append(OrbitDeviation(o.item, o.centre, o.radius, o.clockwise, o.turns, o.speed, o.t_start,
                                         o.t_end, r))
    v_lo, v_hi, acc, jerk = limits.per_axis(x2.shape[1])
    k = limits.vertical_axis
    h = [j for j in range(x2.shape[1]) if j != k]
    lim = {"v_max": float(v_hi[h].max()) if h else float(v_hi.max()),
           "v_up_max": float(v_hi[k]) if k is not None else float(v_hi.max()),
           "v_down_max": float(-v_lo[k]) if k is not None else float(v_hi.max()),
           "accel_max": float(acc[h].max()) if h else float(acc.max()),
           "accel_vertical_max": float(acc[k]) if k is not None else float(acc.max()),
           "jerk_max": float(jerk.max())}
    x2_bound = ref_speed_max if ref_speed_max is not None else (
        bounds.ref_speed_max if bounds is not None else float(np.abs(np.gradient(chi, t, axis=0)).max()) if len(t) > 1
        else 0.0)
    return LimitsCheck(
        source=source,
        vehicle=vehicle,
        shaper=shaper,
        limits=lim,
        bounds=None if bounds is None else {"v_max": bounds.v_max, "overload_max": bounds.overload_max,
                                            "overload_rate_max": bounds.overload_rate_max,
                                            "ref_speed_max": bounds.ref_speed_max, "accel_max": bounds.accel_max,
                                            "jerk_max": bounds.jerk_max},
        gains=None if gains is None else {"m1": gains.m1, "k1": gains.k1, "m2": gains.m2, "k2": gains.k2},
        ref_speed_max=float(x2_bound),
        speed_bound_29=None if gains is None else gains.speed_bound(),
        accel_bound_31=None if gains is None else gains.accel_bound(),
        worst_speed_inf=speed_inf,
        worst_speed_euclid=float(np.linalg.norm(x2, axis=1).max()),
        worst_accel_inf=accel_inf,
        worst_jerk_inf=jerk_inf,
        jerk_max=lim["jerk_max"],
        checks=tuple(c.as_dict() for c in checks),
        per_axis=per_axis,
        speed_ok=verdict["velocity"],
        accel_ok=verdict["acceleration"],
        jerk_ok=verdict["jerk"],
        max_tracking_error_m=float(np.abs(x1 - chi).max()),
        max_corner_deviation_m=float(max((w.deviation_m for w in devs), default=0.0)),
        waypoints=tuple(devs),
        reference_duration_s=float(reference_duration),
        polyline_duration_s=None if polyline_duration is None else float(polyline_duration),
        time_to_complete_s=settle_time(t, x1, x2, target),
        n_samples=int(len(t)),
        dt=dt,
        orbits=tuple(orbit_devs),
        held_samples=int(held_samples),
        notes=tuple(notes),
        extra=dict(extra or {}),
    )


def __getattr__(name: str):
    if name in ("LimitsReport", "limits_report"):  # the names of 0.2: a "report" is what a command writes
        import warnings

        new = {"LimitsReport": "LimitsCheck", "limits_report": "check_reference"}[name]
        warnings.warn(f"refshaper.missions.limits_report.{name} is deprecated since 0.3.0: use "
                      f"refshaper.missions.limits_check.{new}", DeprecationWarning, stacklevel=2)
        return globals()[new]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
