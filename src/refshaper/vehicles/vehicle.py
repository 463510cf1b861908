"""Vehicles for smoothing missions: named presets, or a small TOML file of limits.

A vehicle holds the limits a reference must respect, in SI units and with the names of :class:`refshaper.Limits`
(horizontal ``v_max``, ``accel_max``, ``jerk_max``; vertical ``v_up_max``, ``v_down_max``, ``accel_vertical_max``),
how missions are flown (leg speeds, the corner rule), the closed-loop model's limits, and optionally the paper's
overload bounds for ``--shaper paper``. Presets (:data:`PRESETS`, sources in ``docs/missions.md``):

* ``px4-multicopter`` (the default, :data:`DEFAULT_VEHICLE`): PX4's multicopter defaults (MPC_XY_VEL_MAX,
  MPC_ACC_HOR, MPC_JERK_AUTO, MPC_Z_V_AUTO_UP/DN, ...). PX4 bounds the horizontal speed, acceleration and jerk as
  vectors; the preset still applies them per axis (``horizontal_norm = "inf"``, as before) because the missions'
  corner rule is sized for that authority (``docs/missions.md``, "Vehicles": the measured cost of the norm); a
  vehicle file sets ``horizontal_norm = "euclid"`` for the Euclidean norms;
* ``px4-fixed-wing``: PX4's fixed-wing defaults (FW_AIRSPD_MAX/TRIM, FW_T_CLMB_MAX, FW_T_SINK_MAX, FW_T_VERT_ACC);
* ``paper-aircraft``: the paper's point-mass aircraft (1) with the reproduction's design limits;
* ``refshaper-0.1``: the default vehicle of refshaper 0.1 (kept for the comparison's mission scenarios).

A vehicle file names a preset to start from (``base``, default ``px4-multicopter``) and overrides keys::

    name = "my quad"
    base = "px4-multicopter"
    v_max = 10.0               # m/s, largest horizontal speed (the norm; a component with horizontal_norm = "inf")
    accel_max = 2.5            # m/s^2
    jerk_max = 3.0             # m/s^3
    v_up_max = 2.0             # m/s, climb
    v_down_max = 1.0           # m/s, descent
    accel_vertical_max = 2.0   # m/s^2
    default_speed = 4.0        # m/s, leg speed when neither the mission nor --speed gives one
    horizontal_norm = "euclid" # the horizontal limits bound the Euclidean norm (default "inf": each axis)

Every key is optional. A key the file does not set is its base preset's, except the keys defined relative to the
limits (:data:`DERIVED`), which follow the file's own limits: when a file sets ``v_max`` and not ``ref_speed_max``,
the preset's ``ref_speed_max`` is scaled by the file's ``v_max`` over the preset's (and so are ``default_speed`` with
``v_max``, ``corner_accel`` and ``overload_max`` with ``accel_max``, ``overload_rate_max`` with ``jerk_max``); the
limits themselves are never derived from one another (:meth:`Vehicle.derive`). The paper's overload bounds ``overload_max`` (U, g) and ``overload_rate_max`` (U_bar, g/s)
are used by ``--shaper paper`` when given; otherwise they are derived from the limits (:meth:`Vehicle.bounds`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._validation import positive_finite
from ..methods.generator.bounds import Bounds
from ..constants import GRAVITY
from ..errors import InputError
from ..limits import Limits

__all__ = ["Vehicle", "DEFAULT_VEHICLE", "PRESETS", "KINDS", "DERIVED", "load_vehicle", "vehicle_preset",
           "VERTICAL_AXIS"]

#: What a vehicle is, for the closed loop: a multicopter (point mass with a thrust vector,
#: :mod:`refshaper.vehicles.multicopter`) or an aeroplane (the paper's point-mass aircraft (1)).
KINDS = ("multicopter", "fixed_wing")
#: The vertical (up) axis of the missions' frame (L, H, Z) = (North, Up, East).
VERTICAL_AXIS = 1


def _nonnegative(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v >= 0.0):
        raise InputError(f"{name} must be a finite number >= 0, got {v!r}")
    return v


#: The keys defined relative to a limit, and that limit: a key not given follows its limit in proportion
#: (:meth:`Vehicle.derive`). ``corner_accel`` is PX4's ``MPC_XY_TRAJ_P * MPC_ACC_HOR``, a share of the acceleration
#: limit; ``ref_speed_max`` (the legs' speed cap) and ``default_speed`` (the cruise) are shares of the speed limit;
#: the paper's ``U`` and ``U_bar`` bound the acceleration (15) and the jerk (18).
DERIVED = {"ref_speed_max": "v_max", "default_speed": "v_max", "corner_accel": "accel_max",
           "overload_max": "accel_max", "overload_rate_max": "jerk_max"}

#: Plausible ranges of a vehicle's limits (a value outside is a typo or the wrong unit).
_PLAUSIBLE = {**{f: (1e-3, 1e3, "m/s") for f in ("v_max", "v_up_max", "v_down_max", "ref_speed_max", "default_speed")},
              **{f: (1e-3, 1e3, "m/s^2") for f in ("accel_max", "accel_vertical_max")},
              "jerk_max": (1e-3, 1e6, "m/s^3"), "overload_max": (1e-4, 100.0, "g"), "overload_rate_max": (1e-4, 1e5, "g/s"),
              "acceptance_radius": (0.0, 1e4, "m"), "corner_accel": (0.0, 1e3, "m/s^2"), "thrust_max": (1.0, 100.0, "g"),
              "drag": (0.0, 100.0, "1/s"), "response_time": (0.0, 10.0, "s"), "rtl_altitude": (0.0, 2e4, "m"),
              "yaw_rate_max": (0.1, 3600.0, "deg/s"), "yaw_accel_max": (0.1, 1e5, "deg/s^2"),
              "yaw_jerk_max": (0.1, 1e7, "deg/s^3")}


@dataclass(frozen=True)
class Vehicle:
    """Limits of a vehicle for :func:`refshaper.missions.smooth_mission`, SI units (field defaults: PX4 multicopter).

    Parameters
    ----------
    name : str
    kind : {"multicopter", "fixed_wing"}
        Which model ``--closed-loop`` flies: :mod:`refshaper.vehicles.multicopter` or the paper's aircraft (1).
    v_max, accel_max, jerk_max : float
        Largest horizontal speed (m/s), acceleration (m/s^2) and jerk (m/s^3): of their Euclidean norms with
        ``horizontal_norm="euclid"`` (the jerk limit also the vertical axis'), per axis with ``"inf"``.
    v_up_max, v_down_max, accel_vertical_max : float
        Largest climb and descent speeds (m/s) and vertical acceleration (m/s^2).
    ref_speed_max : float
        Cap on a leg's largest horizontal speed component (m/s, below ``v_max``); also ``X2`` (17) for the paper's
        generator.
    default_speed : float
        Leg speed (m/s, along the leg) when neither the mission nor ``--speed`` gives one.
    acceptance_radius : float
        Radius (m) within which a waypoint counts as reached when the item gives none (PX4's NAV_ACC_RAD): the corner
        allowance of the report and the radius of the corner-speed rule.
    corner_accel : float
        Lateral acceleration (m/s^2) of the corner-speed rule: a leg's speed at a corner of turning angle ``theta``
        is at most ``sqrt(corner_accel R tan((pi - theta) / 2))`` with ``R`` the acceptance radius (PX4's
        ``MPC_XY_TRAJ_P * MPC_ACC_HOR``). 0 flies through corners at the leg speed, as the paper's polyline (38).
    overload_max, overload_rate_max : float, optional
        The paper's ``U`` (g) and ``U_bar`` (g/s) for ``--shaper paper``; derived from the limits when not given.
    overload_norm : {"paper", "strict"}
        Acceleration budget of the paper's synthesis (:meth:`refshaper.Bounds.accel_budget`).
    tilt_max : float
        Largest tilt of the thrust vector from the vertical, degrees (multicopter closed loop).
    thrust_max, thrust_min : float
        Largest and smallest thrust, in g (thrust over weight; multicopter closed loop).
    drag : float
        Linear drag coefficient, 1/s (acceleration ``-drag * velocity``; multicopter closed loop).
    response_time : float
        Time constant (s) of the thrust vector's response to its command (multicopter closed loop; 0 = instant).
    rtl_altitude : float
        RETURN_TO_LAUNCH climbs to at least this height above home before flying home (m; 0 = return at the
        current altitude).
    horizontal_norm : {"euclid", "inf"}
        The horizontal limits bound the Euclidean norm of the horizontal velocity, acceleration and jerk (as PX4's
        multicopter limits are meant) or each horizontal axis (the default; :class:`refshaper.Limits`).
    yaw_rate_max, yaw_accel_max, yaw_jerk_max : float
        Largest rate (deg/s), acceleration (deg/s^2) and jerk (deg/s^3) of the heading reference, for missions
        that give a heading (:meth:`heading_limits`); PX4's MPC_YAWRAUTO_MAX 60 and MPC_YAWRAUTO_ACC 20 by default.

    Examples
    --------
    >>> DEFAULT_VEHICLE.name, DEFAULT_VEHICLE.v_max, DEFAULT_VEHICLE.accel_max, DEFAULT_VEHICLE.jerk_max
    ('px4-multicopter', 12.0, 3.0, 4.0)
    >>> Vehicle(v_max=5.0, ref_speed_max=6.0)
    Traceback (most recent call last):
    ...
    refshaper.errors.InputError: vehicle 'custom': ref_speed_max = 6 must be below v_max = 5
    """

    name: str = "custom"
    kind: str = "multicopter"
    v_max: float = 12.0
    accel_max: float = 3.0
    jerk_max: float = 4.0
    v_up_max: float = 3.0
    v_down_max: float = 1.5
    accel_vertical_max: float = 3.0
    ref_speed_max: float = 10.0
    default_speed: float = 5.0
    acceptance_radius: float = 2.0
    corner_accel: float = 1.5
    overload_max: float | None = None
    overload_rate_max: float | None = None
    overload_norm: str = "paper"
    tilt_max: float = 45.0
    thrust_max: float = 2.0
    thrust_min: float = 0.24
    drag: float = 0.0
    response_time: float = 0.15
    rtl_altitude: float = 0.0
    horizontal_norm: str = "inf"
    yaw_rate_max: float = 60.0
    yaw_accel_max: float = 20.0
    yaw_jerk_max: float = 100.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise InputError(f"vehicle name must be a non-empty string, got {self.name!r}")
        who = f"vehicle {self.name!r}"
        if self.kind not in KINDS:
            raise InputError(f"{who}: kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if self.horizontal_norm not in ("euclid", "inf"):
            raise InputError(f"{who}: horizontal_norm must be \"euclid\" (the Euclidean norm) or \"inf\" (each axis), "
                             f"got {self.horizontal_norm!r}")
        if self.overload_norm not in ("strict", "paper"):
            raise InputError(f"{who}: overload_norm must be \"strict\" or \"paper\", got {self.overload_norm!r}")
        for f in ("v_max", "accel_max", "jerk_max", "v_up_max", "v_down_max", "accel_vertical_max", "ref_speed_max",
                  "default_speed", "tilt_max", "thrust_max", "yaw_rate_max", "yaw_accel_max", "yaw_jerk_max"):
            object.__setattr__(self, f, positive_finite(f"{who}: {f}", getattr(self, f)))
        for f in ("acceptance_radius", "corner_accel", "thrust_min", "drag", "response_time", "rtl_altitude"):
            object.__setattr__(self, f, _nonnegative(f"{who}: {f}", getattr(self, f)))
        for f in ("overload_max", "overload_rate_max"):
            if getattr(self, f) is not None:
                object.__setattr__(self, f, positive_finite(f"{who}: {f}", getattr(self, f)))
        for f, (lo, hi, unit) in _PLAUSIBLE.items():
            v = getattr(self, f)
            if v is not None and not lo <= v <= hi:
                raise InputError(f"{who}: {f} = {v:g} {unit} is not plausible (between {lo:g} and {hi:g} {unit})")
        if not self.ref_speed_max < self.v_max:
            raise InputError(f"{who}: ref_speed_max = {self.ref_speed_max:g} must be below v_max = {self.v_max:g}")
        if self.overload_norm == "strict" and not self.overloads()[0] > 1.0:
            raise InputError(f"{who}: overload_norm \"strict\" needs overload_max > 1 g "
                             f"(gravity alone takes 1 g), got {self.overloads()[0]:.4g}; raise it or use \"paper\"")
        if not self.tilt_max < 90.0:
            raise InputError(f"{who}: tilt_max = {self.tilt_max:g} degrees must be below 90")
        if not self.thrust_min < 1.0 < self.thrust_max:
            raise InputError(f"{who}: thrust_min = {self.thrust_min:g} g and thrust_max = {self.thrust_max:g} g must "
                             "bracket the weight (thrust_min < 1 < thrust_max)")

    # --- what the shapers need ---------------------------------------------------------------------------------
    def limits(self) -> Limits:
        """The :class:`refshaper.Limits` of this vehicle in the missions' frame (North, Up, East): vertical axis 1."""
        return Limits(self.v_max, self.accel_max, self.jerk_max, v_up_max=self.v_up_max, v_down_max=self.v_down_max,
                      accel_vertical_max=self.accel_vertical_max, vertical_axis=VERTICAL_AXIS,
                      horizontal_norm=self.horizontal_norm)  # type: ignore[arg-type]

    def heading_limits(self) -> Limits:
        """The :class:`refshaper.Limits` of the heading reference: one angle axis (``wrap_axes=(0,)``, radians) with
        :attr:`yaw_rate_max`, :attr:`yaw_accel_max` and :attr:`yaw_jerk_max` converted to rad/s, rad/s^2, rad/s^3."""
        return Limits(math.radians(self.yaw_rate_max), math.radians(self.yaw_accel_max),
                      math.radians(self.yaw_jerk_max), wrap_axes=(0,))

    def overloads(self) -> tuple[float, float, bool]:
        """``(U, U_bar, derived)``: the paper's overload bounds, the vehicle's own or derived from its limits.

        Derived: ``U = accel_max / (3 g)`` (so that (15)'s ``3 g U`` is ``accel_max``) and
        ``U_bar = sqrt(3) jerk_max / g`` (so that the jerk bound ``g U_bar / sqrt 3`` is ``jerk_max``).
        """
        derived = self.overload_max is None or self.overload_rate_max is None
        u = self.overload_max if self.overload_max is not None else self.accel_max / (3.0 * GRAVITY)
        ubar = self.overload_rate_max if self.overload_rate_max is not None else math.sqrt(3.0) * self.jerk_max / GRAVITY
        return float(u), float(ubar), derived

    def bounds(self, ref_speed_max: float | None = None) -> Bounds:
        """The paper's :class:`refshaper.Bounds`: ``V_bar = v_max``, ``U``, ``U_bar`` of :meth:`overloads` and
        ``X2 = ref_speed_max`` (default the vehicle's cap)."""
        u, ubar, _ = self.overloads()
        return Bounds(v_max=self.v_max, overload_max=u, overload_rate_max=ubar,
                      ref_speed_max=self.ref_speed_max if ref_speed_max is None else ref_speed_max)

    def derive(self, *, name: str | None = None, **given) -> Vehicle:
        """A vehicle with the keys ``given`` set and the keys defined relative to them (:data:`DERIVED`) following.

        A key of :data:`DERIVED` that is not given, whose limit is, is this vehicle's value scaled by the new limit
        over this vehicle's (a preset's ``ref_speed_max`` 10 of ``v_max`` 12 becomes 2.5 for a ``v_max`` of 3). A
        refusal names the key given that causes it, and says where the other key's value came from.

        Examples
        --------
        >>> v = DEFAULT_VEHICLE.derive(name="small quad", v_max=3.0, accel_max=2.0, jerk_max=3.0)
        >>> v.ref_speed_max, v.default_speed, v.corner_accel
        (2.5, 1.25, 1.0)
        >>> DEFAULT_VEHICLE.derive(ref_speed_max=15.0)
        Traceback (most recent call last):
        ...
        refshaper.errors.InputError: vehicle 'px4-multicopter': ref_speed_max = 15 must be below v_max = 12 (v_max comes from the base vehicle 'px4-multicopter': change ref_speed_max or set v_max)
        """
        unknown = sorted(set(given) - _KEYS)
        if unknown:
            raise InputError(f"unknown vehicle key(s) {', '.join(unknown)} (known: {', '.join(sorted(_KEYS))})")
        fields = dict(given)
        for key, limit in DERIVED.items():
            old_limit, old_value = getattr(self, limit), getattr(self, key)
            if key not in given and limit in given and old_value is not None:
                who = f"vehicle {name or self.name!r}: {limit}"
                new_limit = positive_finite(who, given[limit])
                lo, hi, unit = _PLAUSIBLE[limit]
                if not lo <= new_limit <= hi:  # refused here, before a derived key is refused for it
                    raise InputError(f"{who} = {new_limit:g} {unit} is not plausible (between {lo:g} and {hi:g} {unit})")
                fields[key] = old_value * new_limit / old_limit
        try:
            return dataclasses.replace(self, name=self.name if name is None else name, **fields)
        except InputError as exc:
            msg = str(exc)
            scaled = [k for k in DERIVED if k not in given and DERIVED[k] in given and re.search(rf"\b{k} = ", msg)]
            if scaled:
                k = scaled[0]
                raise InputError(f"{msg} ({k} is derived from {DERIVED[k]} = {given[DERIVED[k]]:g} in proportion to "
                                 f"the base vehicle {self.name!r}: set {k})") from None
            inherited = [k for k in _KEYS - set(given) - {"name"} - set(DERIVED)
                         if re.search(rf"\b{k} = ", msg)]
            if not inherited or not given:
                raise
            keys = ", ".join(sorted(inherited))
            set_keys = [k for k in given if re.search(rf"\b{k} = ", msg)]
            fix = f"change {', '.join(set_keys)} or set {keys}" if set_keys else f"set {keys}"
            raise InputError(f"{msg} ({keys} {'comes' if len(inherited) == 1 else 'come'} from the base vehicle "
                             f"{self.name!r}: {fix})") from None

    def replace(self, **changes) -> Vehicle:
        """A copy with some fields changed (validated again); ``None`` values are ignored."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})

    def as_dict(self) -> dict:
        """The fields, as a vehicle file would hold them."""
        return dataclasses.asdict(self)


#: Named vehicles; their sources are in ``docs/missions.md`` ("Vehicles").
PRESETS: dict[str, Vehicle] = {
    # PX4 multicopter defaults: MPC_XY_VEL_MAX 12, MPC_ACC_HOR 3, MPC_JERK_AUTO 4, MPC_Z_V_AUTO_UP 3, _DN 1.5,
    # MPC_ACC_DOWN_MAX 3 (the smaller of it and MPC_ACC_UP_MAX 4), MPC_XY_CRUISE 5, NAV_ACC_RAD 2 (multicopter),
    # MPC_XY_TRAJ_P 0.5 x MPC_ACC_HOR 3; MPC_TILTMAX_AIR 45; MPC_THR_MAX / MPC_THR_HOVER = 2 g,
    # MPC_THR_MIN / MPC_THR_HOVER = 0.24 g; response time: ArduCopter's ATC_INPUT_TC 0.15 s; heading:
    # MPC_YAWRAUTO_MAX 60 deg/s, MPC_YAWRAUTO_ACC 20 deg/s^2 (PX4 bounds no heading jerk: its heading smoothing
    # steps the yaw acceleration; 100 deg/s^3, the acceleration limit reached in 0.2 s, is our choice)
    "px4-multicopter": Vehicle(name="px4-multicopter"),
    # PX4 fixed-wing defaults: FW_AIRSPD_MAX 20, FW_AIRSPD_TRIM 15, FW_T_CLMB_MAX 5, FW_T_SINK_MAX 5, FW_T_VERT_ACC 7
    # (taken for every axis), NAV_ACC_RAD 10; corner_accel g tan(FW_R_LIM 50 deg); jerk 7 m/s^3 is our choice
    "px4-fixed-wing": Vehicle(name="px4-fixed-wing", kind="fixed_wing", v_max=20.0, accel_max=7.0, jerk_max=7.0,
                              v_up_max=5.0, v_down_max=5.0, accel_vertical_max=7.0, ref_speed_max=18.0,
                              default_speed=15.0, acceptance_radius=10.0,
                              corner_accel=round(GRAVITY * math.tan(math.radians(50.0)), 3)),
    # the paper's aircraft (1) with the reproduction's design limits V_bar 4 m/s, U 2 g, U_bar 800 g/s, X2 2 m/s
    # (refshaper.experiments.REPRODUCTION_BOUNDS); the limits are the bounds they imply (15), (18)
    "paper-aircraft": Vehicle(name="paper-aircraft", kind="fixed_wing", v_max=4.0, accel_max=3.0 * GRAVITY * 2.0,
                              jerk_max=GRAVITY * 800.0 / math.sqrt(3.0), v_up_max=4.0, v_down_max=4.0,
                              accel_vertical_max=3.0 * GRAVITY * 2.0, ref_speed_max=2.0, default_speed=2.0,
                              acceptance_radius=0.0, corner_accel=0.0, overload_max=2.0, overload_rate_max=800.0),
    # refshaper 0.1's default multicopter (V_bar 12, U 2, U_bar 200, X2 6, 5 m/s legs, the paper's budget);
    # the comparison's mission scenarios were measured with it
    "refshaper-0.1": Vehicle(name="refshaper-0.1", v_max=12.0, accel_max=3.0 * GRAVITY * 2.0,
                             jerk_max=GRAVITY * 200.0 / math.sqrt(3.0), v_up_max=12.0, v_down_max=12.0,
                             accel_vertical_max=3.0 * GRAVITY * 2.0, ref_speed_max=6.0, default_speed=5.0,
                             acceptance_radius=0.0, corner_accel=0.0, overload_max=2.0, overload_rate_max=200.0),
}

#: The default vehicle: PX4's default multicopter (``docs/missions.md``).
DEFAULT_VEHICLE = PRESETS["px4-multicopter"]

_KEYS = {f.name for f in dataclasses.fields(Vehicle)}
_TEXT_KEYS = {"name", "kind", "overload_norm", "base", "horizontal_norm"}


def vehicle_preset(name: str) -> Vehicle:
    """The preset called ``name`` (:data:`PRESETS`).

    Raises
    ------
    InputError
        No preset has that name (the message lists them).
    """
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown vehicle {name!r}: the presets are {', '.join(PRESETS)} "
                         "(or give a vehicle .toml file)") from None


def load_vehicle(path: str | os.PathLike, *, require: tuple[str, ...] = ()) -> Vehicle:
    """A preset by name, or a vehicle TOML file (module docstring) whose keys override its ``base`` preset.

    ``require`` names keys a file must state itself unless it names its ``base`` preset explicitly (``refshaper
    compare --vehicle`` requires the binding limits ``v_max``, ``accel_max`` and ``jerk_max``, so that a file that
    forgets one is not silently given the default preset's).

    Raises
    ------
    InputError
        An unknown name, an unreadable or malformed file, unknown keys, non-numeric or out-of-range limits, a
        required key missing.
    """
    if isinstance(path, str) and path in PRESETS:
        return PRESETS[path]
    p = Path(path)
    if not p.exists() and p.suffix.lower() != ".toml" and os.sep not in str(path):
        raise InputError(f"unknown vehicle {str(path)!r}: the presets are {', '.join(PRESETS)} (or give a .toml file)")
    try:
        if p.is_dir():
            raise InputError(f"{p}: is a directory, not a vehicle file")
        if p.stat().st_size > 1_000_000:
            raise InputError(f"{p}: too large to be a vehicle file")
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{p}: cannot read the vehicle file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{p}: the vehicle file is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: malformed TOML: {str(exc).splitlines()[0] if str(exc) else exc}") from None
    unknown = sorted(set(data) - _KEYS - {"base"})
    if unknown:
        raise InputError(f"{p}: unknown vehicle key(s) {', '.join(unknown)} (known: {', '.join(sorted(_KEYS | {'base'}))})")
    for k, v in data.items():
        if k in _TEXT_KEYS:
            if not isinstance(v, str):
                raise InputError(f"{p}: vehicle key {k} must be a string, got {v!r}")
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{p}: vehicle key {k} must be a finite number, got {v!r}")
    missing = [k for k in require if k not in data]
    if missing and "base" not in data:
        raise InputError(f"{p}: the vehicle file gives no {', '.join(missing)}: add {'them' if len(missing) > 1 else 'it'} "
                         f"(the limits this command binds to: {', '.join(require)}) or name a preset with base = \"...\"")
    base = data.get("base", "px4-multicopter")
    try:
        start = vehicle_preset(base)
        fields: dict[str, Any] = {k: (v if k in _TEXT_KEYS else float(v))
                                  for k, v in data.items() if k not in ("name", "base")}
        return start.derive(name=data.get("name", p.stem), **fields)
    except InputError as exc:
        raise InputError(f"{p}: {exc}") from None
