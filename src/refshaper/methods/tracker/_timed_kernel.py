"""Kernel of the tracker's timed faces: a sample measured earlier than it is used, and the output between samples.

The tracker's default step (:func:`._tracker_kernel.step`) takes a sample as measured at the end of the interval it
closes. :func:`timed_step` separates the two times (``docs/tracker.md``, section 5):

* the **predictor** lives at the time of its last measurement: its estimate ``XR .. XJ`` at that time is kept in
  ``own`` (4, n_axes) between calls; a new measurement corrects it over the *measurement* interval ``dt_meas``
  (the predictor's own ``F(dt)``, noise estimate and gate, :mod:`._predictor_kernel`); ``dt_meas = 0`` is no new
  measurement (a held sample, or an :meth:`advance`): the estimate is not corrected;
* the **law** integrates the output over the *output* interval ``dt_out`` with the estimate predicted from the
  measurement time to the end of that interval, ``lead`` later (the chain's polynomial, ``x0 + lead (x1 + lead
  (x2 / 2 + lead x3 / 6))``); the safety filter decides every step's jerk as always, so the guarantee of section 2
  holds unchanged (nothing of it depends on the estimate).

Both predictors work through ``XR .. XJ`` only (the bank writes its mixture there, ``XJ = 0``), so the prediction
between samples is the same code for both. Rows and slots: :mod:`._tracker_layout`.
"""

from __future__ import annotations


from numba import njit

from ._law_kernel import integrate
from ._tracker_kernel import measure, turn_position
from ._tracker_layout import XA, XJ, XR, XV

__all__ = ["timed_step", "lead_estimate"]


@njit(cache=True, inline="always", _nrt=False)
def lead_estimate(st, own, lead: float) -> None:
    """Write into ``XR .. XJ`` the estimate ``own`` (at its measurement time) predicted ``lead`` seconds on."""
    for j in range(st.shape[1]):
        x0, x1, x2, x3 = own[0, j], own[1, j], own[2, j], own[3, j]
        st[XR, j] = x0 + lead * (x1 + lead * (0.5 * x2 + lead * x3 / 6.0))
        st[XV, j] = x1 + lead * (x2 + 0.5 * lead * x3)
        st[XA, j] = x2 + lead * x3
        st[XJ, j] = x3


@njit(cache=True, _nrt=False)
def timed_step(state, y, dt_meas: float, lead: float, dt_out: float, p, own, obs=None) -> None:
    """One timed update: correct the predictor with ``y`` measured ``dt_meas`` after its previous measurement
    (``dt_meas = 0``: no new measurement), predict it ``lead`` on (to the end of the output interval), integrate the
    output over ``dt_out``.

    ``own`` (4, n_axes) holds the predictor's estimate at its measurement time: read here, written back after the
    correction. ``obs``: the step observer (:mod:`refshaper._kernels.step_observer`), omitted in production."""
    st = state
    na = st.shape[1]
    for j in range(na):  # the predictor's own estimate, at its measurement time
        st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = own[0, j], own[1, j], own[2, j], own[3, j]
    if dt_meas > 0.0:  # the noise estimate's EWMA weight is that of the measurement interval
        measure(st, y, dt_meas, p, False)
        for j in range(na):
            own[0, j], own[1, j], own[2, j], own[3, j] = st[XR, j], st[XV, j], st[XA, j], st[XJ, j]
    lead_estimate(st, own, lead)
    turn_position(st, p)
    if dt_out > 0.0:
        integrate(st, dt_out, p, obs)
