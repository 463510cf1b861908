"""The mission's closed loop (``smooth --closed-loop``): the smoothed reference flown by the vehicle's model, a
multicopter by the point-mass multicopter (:mod:`refshaper.vehicles.multicopter`), a fixed-wing vehicle by the
paper's aircraft (1) under the law (37) (:mod:`refshaper.vehicles.closed_loop`); with how far it flew from the path."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import FlightModeError
from ..vehicles.vehicle import Vehicle
from ..vehicles.closed_loop import ClosedLoopResult, simulate, simulate_reference
from ..vehicles.multicopter import MulticopterModel, MulticopterResult
from ..vehicles.multicopter import fly as fly_multicopter
from .limits_check import distance_to_path
from .model import Mission
from .plan import TimedPath
from .shapers import Shaped

__all__ = ["fly", "lead"]


def lead(path: TimedPath) -> np.ndarray:
    """A 0.01 m/s velocity along the first move of ``chi``: the aircraft (1) cannot start at rest (V > 0)."""
    t = np.linspace(0.0, path.duration, 2001)
    x = path.sample(t)
    moved = np.flatnonzero(np.any(np.abs(x - x[0]) > 1e-9, axis=1))
    direction = x[moved[0]] - x[0] if moved.size else np.zeros(3)
    return 0.01 * direction / max(float(np.linalg.norm(direction)), 1e-300)


def _lead_from(chi: np.ndarray) -> np.ndarray:
    moved = np.flatnonzero(np.any(chi != chi[0], axis=1))
    direction = chi[moved[0]] - chi[0] if moved.size else np.zeros(chi.shape[1])
    return 0.01 * direction / max(float(np.linalg.norm(direction)), 1e-300)


def fly(vehicle: Vehicle, shaper: str, shaped: Shaped, dt: float,
        mission: Mission | None) -> tuple[MulticopterResult | ClosedLoopResult, dict[str, Any]]:
    """Fly the reference: the multicopter model, or the paper's aircraft (1) under (37); (result, summary)."""
    t, x, dx, ddx, chi = shaped.t, shaped.position, shaped.velocity, shaped.acceleration, shaped.chi
    res: MulticopterResult | ClosedLoopResult
    if vehicle.kind == "multicopter":
        model = MulticopterModel.from_vehicle(vehicle)
        res = fly_multicopter((x, dx, ddx), dt, model)
        flown, effort, name = res.position, res.effort(), "point-mass multicopter (refshaper.vehicles.multicopter)"
    else:
        try:
            if shaper == "paper":
                assert shaped.gains is not None  # the paper's shaper has its gains
                res = simulate(chi, dt, shaped.gains, x2_0=_lead_from(chi), plant="full")
            else:
                res = simulate_reference((x, dx, ddx), dt, plant="full", on_exit="truncate")
                m = len(res.t)
                if m < len(t):  # an aeroplane cannot stop: it may leave its flight mode where the reference stops
                    if np.linalg.norm(dx[min(m, len(t) - 1)]) > 0.05:
                        raise FlightModeError(res.info["exit_message"])
                    res.info["stopped_with_the_reference"] = float(res.t[-1])
        except FlightModeError as exc:
            raise FlightModeError(f"--closed-loop: the aircraft model (1) of the paper cannot fly this reference: {exc}"
                                  " (hover and vertical legs are outside its flight mode: fly it with a multicopter "
                                  "vehicle)") from None
        u_max = vehicle.overloads()[0]
        flown, name = res.y1, "the paper's aircraft (1) under the law (37) (refshaper.vehicles.closed_loop)"
        effort = {"max_overload_g": float(np.abs(res.u).max()), "overload_max_g": float(u_max),
                  "min_speed": float(res.flight[:, 0].min()), "max_speed": float(res.flight[:, 0].max()),
                  "max_deviation_m": float(np.linalg.norm(res.y1 - res.x1, axis=1).max()),
                  "rms_deviation_m": float(np.sqrt(np.mean(np.sum((res.y1 - res.x1) ** 2, axis=1))))}
    corner = 0.0
    if mission is not None:
        corner = float(distance_to_path(mission.positions, flown).max())
    summary = {"model": name, "max_deviation_m": effort["max_deviation_m"], "rms_deviation_m": effort["rms_deviation_m"],
               "max_corner_deviation_m": corner, "effort": effort}
    return res, summary
