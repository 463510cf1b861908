"""A point-mass multicopter in closed loop: a thrust vector with tilt and thrust limits, optional drag and response
lag, and a tracking controller flying a reference ``(x, dx, ddx)``.

The paper's aircraft (1) cannot hover or climb vertically (its flight mode needs ``V > 0``); this model can, so
multicopter missions fly in closed loop (``refshaper smooth --closed-loop``). Axes ``(L, H, Z)`` = (North, Up,
East). Per unit mass, with the specific thrust ``f`` (m/s^2):

    dp/dt = v,    dv/dt = f - g e_H - drag v,    df/dt = (f_cmd - f) / response_time

The controller is PX4's cascade in acceleration form: the velocity set point ``dr + kp (r - p)`` and the
acceleration ``ddr + kv (v_sp - v)``, the reference's velocity and acceleration fed forward, the drag compensated;
the thrust asked, ``a_cmd + g e_H + drag v``, is limited as PX4 limits it (vertical thrust first, then the tilt
``tilt_max`` and the largest thrust). Kernel: :mod:`refshaper.vehicles._multicopter_kernel`. :func:`fly` flies a
reference (``simulate`` in 0.2, the name the paper's closed loop :func:`refshaper.simulate` keeps).

Examples
--------
>>> import numpy as np
>>> from refshaper import Limits, track
>>> from refshaper.vehicles.multicopter import MulticopterModel, fly
>>> t = np.arange(0.0, 12.0, 0.01)
>>> target = np.column_stack([np.minimum(t, 5.0), np.minimum(t, 5.0), 0 * t])   # 5 m north, 5 m up
>>> ref = track(Limits(5.0, 3.0, 4.0), target, dt=0.01)
>>> res = fly(ref, 0.01, MulticopterModel())
>>> bool(res.deviation.max() < 0.2), bool(res.tilt_deg.max() < 45.0)
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _multicopter_kernel as _kernel
from .._validation import positive_finite, signal_2d, vector
from ..constants import GRAVITY
from ..errors import FlightModeError, InputError
from ..contract.integrators import check_stable, method_code, substeps

__all__ = ["MulticopterModel", "MulticopterResult", "fly", "PX4_GAINS"]

#: PX4's multicopter position and velocity gains (MPC_XY_P 0.95, MPC_Z_P 1.0; MPC_XY_VEL_P_ACC 1.8,
#: MPC_Z_VEL_P_ACC 4.0: the defaults of the PX4 SITL log in ``docs/missions.md``), per axis (North, Up, East).
PX4_GAINS = {"kp": (0.95, 1.0, 0.95), "kv": (1.8, 4.0, 1.8)}


@dataclass(frozen=True)
class MulticopterModel:
    """Limits and gains of the point-mass multicopter (defaults: PX4's, see ``docs/missions.md``).

    Parameters
    ----------
    tilt_max : float
        Largest tilt of the thrust from the vertical, degrees (MPC_TILTMAX_AIR 45).
    thrust_max, thrust_min : float
        Largest and smallest thrust in g (MPC_THR_MAX / MPC_THR_HOVER = 2, MPC_THR_MIN / MPC_THR_HOVER = 0.24).
    drag : float
        Linear drag coefficient, 1/s (0: none).
    response_time : float
        Time constant of the thrust vector's response to its command, s (0: instant). The default 0.15 s is
        ArduCopter's attitude input time constant ATC_INPUT_TC, an order of magnitude for a small multicopter.
    kp, kv : sequence of 3 float
        Position (1/s) and velocity (1/s) gains per axis (North, Up, East).
    gravity : float
        m/s^2.
    """

    tilt_max: float = 45.0
    thrust_max: float = 2.0
    thrust_min: float = 0.24
    drag: float = 0.0
    response_time: float = 0.15
    kp: tuple[float, float, float] = PX4_GAINS["kp"]
    kv: tuple[float, float, float] = PX4_GAINS["kv"]
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        tilt = positive_finite("MulticopterModel.tilt_max", self.tilt_max)
        if not tilt < 90.0:
            raise InputError(f"MulticopterModel.tilt_max = {tilt:g} degrees must be below 90")
        object.__setattr__(self, "tilt_max", tilt)
        for name in ("thrust_max", "gravity"):
            object.__setattr__(self, name, positive_finite(f"MulticopterModel.{name}", getattr(self, name)))
        for name in ("thrust_min", "drag", "response_time"):
            v = getattr(self, name)
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise InputError(f"MulticopterModel.{name} must be a number, got {v!r}") from None
            if not (math.isfinite(v) and v >= 0.0):
                raise InputError(f"MulticopterModel.{name} must be a finite number >= 0, got {v!r}")
            object.__setattr__(self, name, v)
        if not self.thrust_min < 1.0 < self.thrust_max:
            raise InputError(f"MulticopterModel: thrust_min = {self.thrust_min:g} g and thrust_max = "
                             f"{self.thrust_max:g} g must bracket the weight (thrust_min < 1 < thrust_max)")
        for name in ("kp", "kv"):
            g = vector(f"MulticopterModel.{name}", getattr(self, name), 3)
            if np.any(g <= 0):
                raise InputError(f"MulticopterModel.{name} must be > 0 on every axis, got {g.tolist()}")
            object.__setattr__(self, name, tuple(float(x) for x in g))

    @classmethod
    def from_vehicle(cls, vehicle: Any) -> MulticopterModel:
        """The model of a :class:`refshaper.vehicles.vehicle.Vehicle` (its tilt, thrust, drag and response time)."""
        return cls(tilt_max=vehicle.tilt_max, thrust_max=vehicle.thrust_max, thrust_min=vehicle.thrust_min,
                   drag=vehicle.drag, response_time=vehicle.response_time)

    def params(self) -> np.ndarray:
        """The kernel's parameter vector (:mod:`refshaper.vehicles._multicopter_kernel`)."""
        K = _kernel
        p = np.zeros(K.N_PARAMS)
        g = self.gravity
        p[K.G], p[K.TILT] = g, math.radians(self.tilt_max)
        p[K.FMIN], p[K.FMAX] = self.thrust_min * g, self.thrust_max * g
        p[K.DRAG], p[K.TAU] = self.drag, self.response_time
        p[K.KP:K.KP + 3], p[K.KV:K.KV + 3] = self.kp, self.kv
        return p

    def eigenvalues(self) -> np.ndarray:
        """Poles of the linear closed loop per axis (``tau s^3 + s^2 + kv s + kv kp`` with drag compensated)."""
        out = []
        for kp, kv in zip(self.kp, self.kv):
            coeffs = [self.response_time, 1.0, kv, kv * kp] if self.response_time > 0 else [1.0, kv, kv * kp]
            out += list(np.roots(coeffs))
        return np.array(out + ([-self.drag] if self.drag > 0 else []))


@dataclass(frozen=True)
class MulticopterResult:
    """A closed-loop run: arrays of shape (n, 3) in (L, H, Z), row k at ``t[k]``.

    ``reference`` is ``(x, dx, ddx)`` flown, ``position``/``velocity`` the model's, ``thrust`` the applied specific
    thrust (m/s^2), ``thrust_command`` the controller's before the limits; ``tilt_deg`` and ``thrust_g`` (n,) the
    tilt and the thrust in g; ``limited`` (n,) where a limit cut the command.
    """

    t: np.ndarray
    reference: tuple[np.ndarray, np.ndarray, np.ndarray]
    position: np.ndarray
    velocity: np.ndarray
    thrust: np.ndarray
    thrust_command: np.ndarray
    tilt_deg: np.ndarray
    thrust_g: np.ndarray
    limited: np.ndarray
    model: MulticopterModel
    info: dict = field(default_factory=dict)

    @property
    def y1(self) -> np.ndarray:
        """The flown position (the name of :class:`refshaper.closed_loop.ClosedLoopResult`)."""
        return self.position

    @property
    def deviation(self) -> np.ndarray:
        """``|position - x|`` (n,), m."""
        return np.linalg.norm(self.position - self.reference[0], axis=1)

    def effort(self) -> dict[str, float]:
        """The controller's effort against the model's limits: largest tilt, largest and smallest thrust (g), the
        share of samples where a limit cut the command, and the worst deviation from the reference."""
        m = self.model
        return {"max_tilt_deg": float(self.tilt_deg.max()), "tilt_max_deg": m.tilt_max,
                "max_thrust_g": float(self.thrust_g.max()), "thrust_max_g": m.thrust_max,
                "min_thrust_g": float(self.thrust_g.min()), "thrust_min_g": m.thrust_min,
                "limited_share": float(self.limited.mean()), "max_deviation_m": float(self.deviation.max()),
                "rms_deviation_m": float(np.sqrt(np.mean(self.deviation**2)))}


def fly(reference, dt: float, model: MulticopterModel | None = None, *, position0=None, velocity0=None,
        method: str = "rk4", step: float | None = None) -> MulticopterResult:
    """Fly a reference with the point-mass multicopter under its tracking controller.

    Parameters
    ----------
    reference : Series or tuple of three arrays
        ``x, dx, ddx`` of shape (n_samples, 3), row k at ``k dt`` (a :class:`refshaper.Series` works as it is).
    dt : float
        Sample period of the reference, s (it moves linearly between samples).
    model : MulticopterModel, optional
        Default: PX4's limits and gains.
    position0, velocity0 : array_like, optional
        Initial state (default: the reference's first sample, at rest, hovering).
    method : {"rk4", "euler"}
    step : float, optional
        Largest integration step (default 1e-3 s, at most ``dt``).

    Returns
    -------
    MulticopterResult

    Raises
    ------
    InputError, StabilityError, FlightModeError
        A bad reference or model, a step too large for the loop, a state that stopped being finite.
    """
    model = MulticopterModel() if model is None else model
    if not isinstance(model, MulticopterModel):
        raise InputError(f"model must be a refshaper.multicopter.MulticopterModel, got {type(model).__name__}")
    x, dx, ddx = (reference.x, reference.dx, reference.ddx) if hasattr(reference, "ddx") else reference
    if x is None or dx is None or ddx is None:
        raise InputError("the reference needs x, dx and ddx (the controller feeds the velocity and acceleration forward)")
    dt = positive_finite("dt", dt)
    ref = np.ascontiguousarray(np.stack([signal_2d(name, v, n_axes=3) for name, v in (("x", x), ("dx", dx),
                                                                                        ("ddx", ddx))]))
    n = ref.shape[1]
    code = method_code(method)
    step = min(1e-3, dt) if step is None else positive_finite("step", step)
    n_sub, h = substeps(dt, step)
    check_stable(h, model.eigenvalues(), method, what="the multicopter's closed loop")
    K = _kernel
    s = np.zeros(K.N_STATE)
    s[K.P:K.P + 3] = ref[0, 0] if position0 is None else vector("position0", position0, 3)
    s[K.V:K.V + 3] = 0.0 if velocity0 is None else vector("velocity0", velocity0, 3)
    s[K.F + K.UP] = model.gravity  # hovering
    out = np.empty((K.N_GROUPS, n, 3))
    m = K.run(s, ref, model.params(), n_sub, h, code == 1, out)
    if m < n:
        raise FlightModeError(f"the multicopter's state stopped being finite at t = {m * dt:.4g} s")
    return MulticopterResult(t=dt * np.arange(n), reference=(ref[0], ref[1], ref[2]), position=out[K.R_P],
                             velocity=out[K.R_V], thrust=out[K.R_F], thrust_command=out[K.R_FDES],
                             tilt_deg=np.degrees(out[K.R_EFFORT, :, 0]), thrust_g=out[K.R_EFFORT, :, 1] / model.gravity,
                             limited=out[K.R_EFFORT, :, 2] > 0.5, model=model,
                             info={"method": method, "step": h, "dt": dt})


def __getattr__(name: str):
    if name == "simulate":  # the name of 0.2: one simulate, the paper's closed loop (refshaper.simulate)
        import warnings

        warnings.warn("refshaper.multicopter.simulate is deprecated since 0.3.0: use "
                      "refshaper.vehicles.multicopter.fly", DeprecationWarning, stacklevel=2)
        return fly
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
