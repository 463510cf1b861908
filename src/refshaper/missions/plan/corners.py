"""Corners: a pass-through corner between two legs cut inside the waypoint's acceptance radius by the arc tangent to
both (PX4's corner speed on it), and the test that the path's direction is continuous at a junction."""

from __future__ import annotations

import math

import numpy as np

from .primitives import _Caps, _Prim
from .timed_path import _ARC, _LINE


def _cut_corners(prims: list[_Prim], caps: _Caps, a_turn: float) -> list[_Prim]:
    """Replace each pass-through corner between two lines by the arc tangent to both at the acceptance radius."""
    out: list[_Prim] = []
    full = [p.length for p in prims]
    for k, p in enumerate(prims):
        out.append(p)
        if not (p.kind == _LINE and p.pass_through and p.allowance > 0 and k + 1 < len(prims)
                and prims[k + 1].kind == _LINE):
            continue
        q = prims[k + 1]
        cosang = float(np.clip(np.dot(p.u, q.u), -1.0, 1.0))
        turn = math.acos(cosang)
        if turn < 1e-6 or turn > math.pi - 1e-3:
            continue
        d = min(p.allowance, 0.5 * full[k], 0.5 * full[k + 1])
        rho = d / math.tan(0.5 * turn)
        corner = p.p0 + p.u * p.length  # the waypoint (p may already be shortened at its start)
        a_pt = corner - d * p.u
        inward = q.u - cosang * p.u
        inward /= np.linalg.norm(inward)
        centre = a_pt + rho * inward
        arc = np.zeros(16)
        arc[0:3], arc[3], arc[4] = centre, rho, 0.0
        arc[6:9], arc[9:12] = -inward, p.u
        prim = _Prim(_ARC, rho * turn, arc=arc, cruise=min(p.cruise, q.cruise), waypoint_end=p.waypoint_end,
                     closest=p.waypoint_end)
        caps.arc(prim, lateral=a_turn)
        p.length -= d
        p.waypoint_end = -1
        q.p0 = corner + d * q.u
        q.length -= d
        out.append(prim)
    return [p for p in out if p.kind != _LINE or p.length >= 1e-9]


def _junction_ok(a: _Prim, b: _Prim) -> bool:
    """The path's direction is continuous where ``a`` meets ``b`` (a turn arc, or straight on)."""
    ta, tb = a.tangent(a.length), b.tangent(0.0)
    return float(np.dot(ta, tb)) > 1.0 - 1e-6
