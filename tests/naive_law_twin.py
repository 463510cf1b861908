"""The tracker's nested law and safety filter written from ``docs/tracker.md`` (sections 2 and 3), not from the kernel.

Plain Python, one axis, one integration step at a time, from the equations as the document states them:

* section 3: ``v_cmd = clip(v^ - c1(e1), v_lo, v_hi)``, ``c1(e) = m1 sigma(k1 e)`` capped by
  ``sqrt(u^2 + 2 b1 |e|) - u``, ``u = b1^2 / (2 J)``; ``a_cmd = clip(a^ - c2(v - v_cmd), -A, A)``,
  ``c2(e) = A sigma(k2 e)`` capped by ``sqrt(2 b2 |e|)``; ``j_n = clip(j^ - J sigma(k3 (a - a_cmd)), -J, J)``,
  ``sigma(x) = tanh(x / 2)``; ``b1 = beta1 max(A - |a^|, 0.1 A)``, ``b2 = beta2 max(J - |j^|, 0.1 J)`` (order 3:
  ``|j^| = 0.5 J``); ``k1 = 2 omega / (3 m1)``, ``k2 = 2 omega / A``, ``k3 = 6 omega / J``, ``m1 = max(v_hi, -v_lo)``,
  ``omega = min(4 J / A, 1 / (3 h))`` (with the caller's feedforward there is no predictor bandwidth to respect);
  the target is the sample's ``(r, v^, a^, j^)`` extrapolated back over the interval it closes;
* section 2: the set ``S`` by ``b(v, a)`` with the rounding margin ``4 eps (|v_hi| + |v_lo|) (|a| / (J h) + 2)``;
  the filter keeps ``j_n`` (clipped, ``j_b`` when not finite) if its step ends in ``S`` with the velocity within its
  limits inside the step, else takes the feasible jerk nearest ``j_n`` on the segment toward the braking jerk
  ``j_b = -sign(a) min(J, |a| / h)`` — here by plain bisection to the last bit, where the kernel clips analytically
  first (a different computation of the same point);
* the exact advance of a constant-jerk step.

Differences from the kernel are expected only at the level of rounding (``math.tanh`` against the kernel's
``tanh_exp``, the bisection's last bits): the test compares with tolerances of that size.
"""

from __future__ import annotations

import math

EPS = 2.220446049250313e-16
BETA1, BETA2, FLOOR, OMEGA_PER_JERK_TIME = 0.5, 0.7, 0.1, 4.0   # section 3's table of rules


def sigma(x: float) -> float:
    return math.tanh(x / 2.0)


def b(v: float, a: float, J: float, hmax: float) -> float:
    """Section 2: where braking from ``(v, a)`` takes the velocity, ``v + sign(a) (a^2/2J + min(|a| h/2, J h^2/8))``."""
    if a == 0.0:
        return v
    return v + math.copysign(a * a / (2.0 * J) + min(abs(a) * hmax / 2.0, J * hmax * hmax / 8.0), a)


def feasible(v, a, j, lim, h, hmax) -> bool:
    """Section 2: the step of jerk ``j`` ends in ``S`` (with the margin) and keeps the velocity within its limits."""
    vlo, vhi, A, J = lim
    a1 = a + j * h
    v1 = v + a * h + j * h * h / 2.0
    margin = 4.0 * EPS * (abs(vhi) + abs(vlo)) * (abs(a1) / (J * h) + 2.0)
    if abs(j) > J or abs(a1) > A or not vlo <= v1 <= vhi:
        return False
    if not vlo + margin <= b(v1, a1, J, hmax) <= vhi - margin:
        return False
    if a * a1 < 0.0 and not vlo <= v - a * a / (2.0 * j) <= vhi:  # the extremum inside the step
        return False
    return True


def braking_jerk(a: float, J: float, h: float) -> float:
    return -math.copysign(min(J, abs(a) / h), a) if a != 0.0 else 0.0


def filtered(v, a, jn, lim, h, hmax) -> float:
    """Section 2's filter: ``j_n`` if feasible, else the feasible point nearest it on the segment to ``j_b``."""
    J = lim[3]
    jb = braking_jerk(a, J, h)
    if not math.isfinite(jn):
        return jb
    jn = max(-J, min(J, jn))
    if feasible(v, a, jn, lim, h, hmax):
        return jn
    lo, hi = 0.0, 1.0  # fraction of the way from jn to jb: infeasible at lo, feasible at hi (jb is)
    for _ in range(200):
        mid = (lo + hi) / 2.0
        if mid in (lo, hi):
            break
        if feasible(v, a, (1.0 - mid) * jn + mid * jb, lim, h, hmax):
            hi = mid
        else:
            lo = mid
    return jb if hi == 1.0 else (1.0 - hi) * jn + hi * jb


def nominal_jerk(state, target, tau, lim, h, order=4) -> float:
    """Section 3's nested law at ``tau`` (<= 0) after the sample whose target is ``target = (r, v^, a^, j^)``."""
    p, v, a = state
    vlo, vhi, A, J = lim
    r0, r1, r2, r3 = target
    r = r0 + r1 * tau + r2 * tau * tau / 2.0 + r3 * tau ** 3 / 6.0
    vh = max(vlo, min(vhi, r1 + r2 * tau + r3 * tau * tau / 2.0))
    ah = max(-A, min(A, r2 + r3 * tau))
    jh = max(-J, min(J, r3))
    omega = min(OMEGA_PER_JERK_TIME * J / A, 1.0 / (3.0 * h))
    m1 = max(vhi, -vlo)
    k1, k2, k3 = 2.0 * omega / (3.0 * m1), 2.0 * omega / A, 6.0 * omega / J
    b1 = BETA1 * max(A - min(abs(r2 + r3 * tau), A), FLOOR * A)
    taken = 0.5 * J if order == 3 else min(abs(r3), J)
    b2 = BETA2 * max(J - taken, FLOOR * J)
    e1 = p - r
    u = b1 * b1 / (2.0 * J)
    cap1 = math.sqrt(u * u + 2.0 * b1 * abs(e1)) - u
    c1 = max(-cap1, min(cap1, m1 * sigma(k1 * e1)))
    v_cmd = max(vlo, min(vhi, vh - c1))
    e2 = v - v_cmd
    cap2 = math.sqrt(2.0 * b2 * abs(e2))
    c2 = max(-cap2, min(cap2, A * sigma(k2 * e2)))
    a_cmd = max(-A, min(A, ah - c2))
    return max(-J, min(J, jh - J * sigma(k3 * (a - a_cmd))))


def advance(state, j, h):
    """The exact advance of a constant-jerk step."""
    p, v, a = state
    return p + v * h + a * h * h / 2.0 + j * h ** 3 / 6.0, v + a * h + j * h * h / 2.0, a + j * h


def step(state, target, tau, lim, h, hmax, order=4):
    """One integration step: ``(jerk, new state)``."""
    j = filtered(state[1], state[2], nominal_jerk(state, target, tau, lim, h, order), lim, h, hmax)
    return j, advance(state, j, h)
