"""Geodetic (WGS-84 latitude, longitude, altitude) to the local (L, H, Z) = (North, Up, East) frame.

The local frame is East-North-Up about the home position (``pymap3d.geodetic2enu``), reordered into the
paper's axes: ``L = North``, ``H = Up``, ``Z = East``. This is right-handed (North x Up = East), and with
the flight-path angle ``Psi`` measured from North, positive towards West (counter-clockwise seen from
above, the usual sense in the trajectory frame of (1)), it matches ``dZ/dt = -V cos(theta) sin(Psi)``.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError

__all__ = ["check_latlon", "to_local", "ned_to_local"]


def check_latlon(lat: float, lon: float, *, where: str) -> tuple[float, float]:
    """Return ``(lat, lon)`` as floats, or raise :class:`InputError` naming ``where`` if not valid degrees."""
    try:
        la, lo = float(lat), float(lon)
    except (TypeError, ValueError):
        raise InputError(f"{where}: latitude/longitude must be numbers, got {lat!r}, {lon!r}") from None
    if not (math.isfinite(la) and math.isfinite(lo)):
        raise InputError(f"{where}: latitude/longitude is not finite ({la!r}, {lo!r})")
    if not (-90.0 <= la <= 90.0) or not (-180.0 <= lo <= 180.0):
        raise InputError(f"{where}: latitude {la!r} / longitude {lo!r} out of range (|lat| <= 90, |lon| <= 180)")
    return la, lo


def to_local(lat: float, lon: float, alt_amsl: float, home: tuple[float, float, float]) -> np.ndarray:
    """Position ``(L, H, Z)`` in metres of a geodetic point relative to ``home = (lat0, lon0, alt0_amsl)``.

    Examples
    --------
    >>> p = to_local(47.0 + 1e-3, 8.0, 500.0, (47.0, 8.0, 490.0))
    >>> [round(float(v), 1) for v in p]   # ~111 m North, 10 m up, 0 m East
    [111.2, 10.0, 0.0]
    """
    import pymap3d

    e, n, u = pymap3d.geodetic2enu(lat, lon, alt_amsl, home[0], home[1], home[2])
    return np.array([float(n), float(u), float(e)])


def ned_to_local(ned) -> np.ndarray:
    """PX4 local NED positions or velocities (n, 3) to ``(L, H, Z)`` = (North, Up, East) = (x, -z, y)."""
    a = np.asarray(ned, dtype=np.float64)
    return np.stack([a[..., 0], -a[..., 2], a[..., 1]], axis=-1)
