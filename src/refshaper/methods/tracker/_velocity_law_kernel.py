"""Kernel of the time-optimal velocity law (issue 19 item 2, ``law="time_optimal"``; the rule :mod:`.velocity_law`,
``docs/tracker.md`` section 3): where the limits bind on the estimate's noise, the chain follows the estimate's
velocity as fast as the jerk limit allows, its position corrected slowly, and the jerk limit does the filtering.

Per integration step ``h`` the velocity target is ``v_t = v^(tau) - w_r (p - r(tau))`` (the estimate extrapolated
back over the interval as the nested law does, within the velocity limits), and the chain's velocity error
``e = v - v_t`` and acceleration ``a`` obey, for a jerk ``j`` held over the step, the exact (zero-order hold) advance
of a double integrator::

    e_(n+1) = e_n + h a_n + h^2 j / 2,      a_(n+1) = a_n + h j.

With ``z = e - h a / 2`` this is exactly Euler's form ``z_(n+1) = z_n + h a_n``, ``a_(n+1) = a_n + h j`` (the
``h^2 j / 2`` terms cancel), the form for which Han's discrete time-optimal synthesis ``fhan`` (Han 2009, "From PID
to active disturbance rejection control", IEEE Trans. Ind. Electron. 56(3), 900-906, eq. (16)) is derived: with
``|j| <= r`` it brings ``(z, a)`` to the origin in the fewest steps and holds it there, without the chatter of the
continuous bang-bang law sampled at ``h``. The acceleration limit is a bound on the second state: the time-optimal
synthesis under it is the bang-bang one saturated there (``j = 0`` along the bound until the braking curve, which
lowers ``|a|``, is met), so the jerk is clipped to keep ``|a + h j| <= A``. The target's acceleration is 0: the law
follows the estimate's velocity, its acceleration is what the jerk limit makes of that (the estimate's acceleration,
as a second target, passes its noise: measured, ``docs/tracker.md`` section 6 item 2). A velocity ramp of slope
``a*`` is then followed with ``a = a*`` and a steady velocity lag of ``a*^2 / (2 J) + |a*| h`` (the velocity braking
``a*`` at ``J`` takes, and one step; ``1.5 h |a*|`` in ``fhan``'s linear zone ``|a*| <= J h``). The jerk is then the nested law's nominal jerk's: the safety filter
(:mod:`._safety_filter_kernel`) decides every step, whatever this law asks.

Where it acts: :func:`acts`; the position rate ``w_r = 1 / TEWMA``: ``docs/tracker.md`` section 3. The hook is
:func:`._law_kernel.integrate`; rows :mod:`._tracker_layout`.
"""

from __future__ import annotations

import math

from numba import njit

from ._band_kernel import band_root, one_term_bound
from ._tracker_layout import BW, C_W0, DA2, DR2, DV2, FADE, FMTOP, JMAX, KW, NBAND, NRESET, TOACT


@njit(cache=True, inline="always", _nrt=False)
def _fsg(x: float, d: float) -> float:
    """``(sign(x + d) - sign(x - d)) / 2``: 1 inside ``|x| < d``, 0 outside (Han's switch)."""
    return 0.5 * ((1.0 if x + d > 0.0 else (-1.0 if x + d < 0.0 else 0.0))
                  - (1.0 if x - d > 0.0 else (-1.0 if x - d < 0.0 else 0.0)))


@njit(cache=True, inline="always", _nrt=False)
def fhan(x1: float, x2: float, r: float, h: float) -> float:
    """Han's discrete time-optimal synthesis (Han 2009, eq. (16)) for ``x1_(n+1) = x1_n + h x2_n``,
    ``x2_(n+1) = x2_n + h u``, ``|u| <= r``: the ``u`` that brings ``(x1, x2)`` to the origin in the fewest steps::

        d = r h^2,  a0 = h x2,  y = x1 + a0,  a1 = sqrt(d (d + 8 |y|)),  a2 = a0 + sign(y) (a1 - d) / 2,
        a = (a0 + y - a2) fsg(y, d) + a2,   u = -r (a / d) fsg(a, d) - r sign(a) (1 - fsg(a, d)).
    """
    d = r * h * h
    a0 = h * x2
    y = x1 + a0
    a1 = math.sqrt(d * (d + 8.0 * abs(y)))
    sy = 1.0 if y > 0.0 else (-1.0 if y < 0.0 else 0.0)
    a2 = a0 + sy * (a1 - d) / 2.0
    fy = _fsg(y, d)
    a = (a0 + y - a2) * fy + a2
    fa = _fsg(a, d)
    sa = 1.0 if a > 0.0 else (-1.0 if a < 0.0 else 0.0)
    return -r * (a / d) * fa - r * sa * (1.0 - fa)


@njit(cache=True, inline="always", _nrt=False)
def velocity_jerk(vel: float, acc: float, vt: float, amax: float, jmax: float, h: float) -> float:
    """The nominal jerk of one step ``h``: ``(v, a)`` to ``(v_t, 0)`` time-optimally with ``|j| <= J`` and
    ``|a| <= A``: ``u = fhan(z, a, J, h)`` on ``z = e - h a / 2``, ``e = v - v_t``, then within ``(+-A - a) / h``
    (the acceleration bound) and ``+-J`` (rounding)."""
    u = fhan(vel - vt - 0.5 * h * acc, acc, jmax, h)
    u = min(max(u, (-amax - acc) / h), (amax - acc) / h)
    return min(max(u, -jmax), jmax)


@njit(cache=True, inline="always", _nrt=False)
def _binds(st, j: int) -> bool:
    """Whether the band rule's root on the increments in ``DR2, DV2, DA2`` is below the limits' own bound ``C_W0``."""
    sa, sv, sr = math.sqrt(st[DA2, j]), math.sqrt(st[DV2, j]), math.sqrt(st[DR2, j])
    w = one_term_bound(sa, sv, sr, st[JMAX, j])
    return math.isfinite(w) and band_root(sa, sv, sr, st[JMAX, j], w) < st[C_W0, j]


@njit(cache=True, _nrt=False)
def acts(st, j: int, band: bool) -> bool:
    """Whether the time-optimal law acts on axis ``j`` this interval (``TOACT``, its last verdict): where the limits
    bind on the estimate's noise, i.e. where the band rule bounds the law's bandwidth below the limits' own
    ``C_W0`` (the estimate's noise asks more jerk than the limit, :mod:`._band_kernel`).

    * While the band rule has no verdict (the Kalman start-up, the bank's first sample): the band rule's root on the
      start-up's own increments (:func:`._predictor_kernel.startup_increments`), held once it binds; not after a
      re-acquisition (``NRESET``: a real step is a position error, not noise: the nested law's braking curves catch
      it).
    * Then: off while the record is clean (the bank's noise member the most likely, ``FMTOP``: the band sets no
      bound), else held once on, and on where the band binds (``BW > 0``, ``KW < C_W0``).
    The verdict is held so that the laws do not alternate where the band's bound sits near ``C_W0`` (the law of one
    interval's nested step at the hand-over kicked the chain by 10-20 m/s on ``linear_autonomous``)."""
    if not band:
        return False
    if st[FADE, j] <= 0.0 or st[NBAND, j] < 2.0:
        if st[NRESET, j] > 0.0:
            return False
        return st[TOACT, j] > 0.0 or _binds(st, j)
    if st[FMTOP, j] > 0.0:
        return False
    return st[TOACT, j] > 0.0 or (st[BW, j] > 0.0 and st[KW, j] < st[C_W0, j])
