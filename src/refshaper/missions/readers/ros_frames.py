"""ROS frames and the missions' axes: East-North-Up (REP 103) or North-East-Down (a frame named ``*_ned``, the MAVROS
convention) to and from ``(L, H, Z) = (North, Up, East)``; the yaw of a quaternion and the rotation by one (what
:mod:`refshaper.missions.readers.rosbag` reads and :mod:`refshaper.missions.rosbag_out` writes)."""

from __future__ import annotations

import numpy as np

__all__ = ["enu_to_local", "local_to_enu", "yaw_of", "heading_of_yaw", "yaw_of_heading"]


def enu_to_local(a: np.ndarray, frame: str = "ENU") -> np.ndarray:
    """(n, 3) coordinates of an ENU (or NED) frame in the missions' (L, H, Z) = (North, Up, East).

    >>> enu_to_local([[1.0, 2.0, 3.0]]).tolist(), enu_to_local([[1.0, 2.0, 3.0]], "NED").tolist()
    ([[2.0, 3.0, 1.0]], [[1.0, -3.0, 2.0]])
    """
    a = np.asarray(a, dtype=np.float64)
    if frame == "NED":
        return np.column_stack([a[:, 0], -a[:, 2], a[:, 1]])
    return np.column_stack([a[:, 1], a[:, 2], a[:, 0]])


def local_to_enu(a: np.ndarray, frame: str = "ENU") -> np.ndarray:
    """(n, 3) coordinates in (L, H, Z) back in the ENU (or NED) frame: the inverse of :func:`enu_to_local`."""
    a = np.asarray(a, dtype=np.float64)
    if frame == "NED":
        return np.column_stack([a[:, 0], a[:, 2], -a[:, 1]])
    return np.column_stack([a[:, 2], a[:, 0], a[:, 1]])


def yaw_of(q: np.ndarray) -> np.ndarray:
    """Yaw (rad) of unit quaternions ``(x, y, z, w)`` (n, 4): the rotation about the frame's z axis, Z-Y-X
    convention, ``atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))``.

    >>> float(yaw_of(np.array([[0.0, 0.0, np.sin(0.25), np.cos(0.25)]]))[0])  # a rotation of 0.5 rad about z
    0.5
    """
    x, y, z, w = q.T
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def heading_of_yaw(yaw, frame: str = "ENU") -> np.ndarray:
    """The heading (rad from North towards East, in (-pi, pi]) of a frame's yaw: ``pi/2 - yaw`` in ENU (yaw from
    East towards North), the yaw itself in NED.

    >>> heading_of_yaw([0.0, np.pi / 2]).tolist(), heading_of_yaw([0.5], "NED").tolist()
    ([1.5707963267948966, 0.0], [0.5])
    """
    y = np.asarray(yaw, dtype=np.float64)
    h = y if frame == "NED" else np.pi / 2 - y
    w = np.remainder(h + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def yaw_of_heading(heading, frame: str = "ENU") -> np.ndarray:
    """A frame's yaw of a heading: the inverse of :func:`heading_of_yaw` (wrapped to (-pi, pi])."""
    return heading_of_yaw(heading, frame)  # pi/2 - (pi/2 - y) = y: the map is its own inverse


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (n, 3) by unit quaternions ``q`` (n, 4) ``(x, y, z, w)``: ``v' = v + 2 u x (u x v + w v)``."""
    u, w = q[:, :3], q[:, 3:4]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)
