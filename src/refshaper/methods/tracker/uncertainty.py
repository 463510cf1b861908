"""The tracker's uncertainty: the standard deviation of what the user reads, the output, not only of the estimate.

The bank predictor (:mod:`.bank`) has a posterior for the target: given the samples, the truth ``z`` (position,
velocity, acceleration of the target at the row's time) is ``N(e, s^2)`` per derivative, ``e`` the mixture's
estimate (rows ``XR .. XA``), ``s`` its standard deviation (rows ``XSD .. ASD``: each member's steady variance plus
the members' spread and, at the bank's edge, the fastest member's lag, ``docs/tracker.md`` section 4). The output ``o`` (the chain's ``P, V, A``) is not ``e``: it is
the jerk-limited chain that follows ``e`` and lags it where the limits or the law's bandwidth bind. Its error
``o - z`` given the data is then ``N(o - e, s^2)``, whose mean square is::

    E[(o - z)^2 | data] = (o - e)^2 + s^2,        so   sd_out = sqrt((o - e)^2 + s^2)

per axis and derivative: the RMS error of the output under the predictor's own posterior, exact in that model,
computed per sample from rows the kernel already writes (the formula costs nothing in the kernel; the primed
posterior it is taken about after a hand-over does, below).
Under that model the truth lies within ``o +- 2 sd_out`` with probability at least 0.954 (0.954 where ``o = e``,
towards 1 where the bias ``|o - e|`` dominates ``s``): the interval is slightly conservative where the output lags,
exact where it follows. Measured calibration: ``docs/tracker.md`` section 4 (the uncertainty paragraph), block
``calibration`` (``benchmarks/tracker_calibration.py``).

After the bank's hand-over the posterior is the *primed* one (``docs/tracker.md`` s.4, "The hand-over primed"): the
members' mixture under weights that also hold the start-up's samples (its shadow bank's likelihoods), mean ``e'``
(the state rows ``PM`` hold ``e' - e``) and std ``s'`` (``PS``); the output's sd is then ``sqrt((o - e')^2 + s'^2)``
and the estimate's own ``sqrt((e - e')^2 + s'^2)`` (``XSD .. ASD``), until the start-up's likelihoods are forgotten
(``PM`` NaN: the formula above).

The angle axes' position difference is taken the short way (the output is wrapped to ``(-pi, pi]``, the estimate is
continuous).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import _uncertainty_kernel

__all__ = ["output_std", "std_fields", "wrap_mask"]


def output_std(out: NDArray[np.float64], estimate: NDArray[np.float64], std: NDArray[np.float64],
               wrap_axes=()) -> NDArray[np.float64]:
    """The output's standard deviation ``sqrt((o - e)^2 + s^2)`` (module docstring; kernel
    :func:`._uncertainty_kernel.rows_std`).

    Parameters
    ----------
    out : numpy.ndarray, shape (3, n_axes) or (3, n_samples, n_axes)
        The output's ``x, dx, ddx`` (rows), per sample and axis.
    estimate, std : numpy.ndarray, same shape
        The predictor's estimate of the target at the output's time and its standard deviation.
    wrap_axes : sequence of int
        Angle axes: their position difference is taken the short way (within ``pi``).

    Returns
    -------
    numpy.ndarray
        Same shape: the standard deviation of each output value's error.

    Examples
    --------
    >>> import numpy as np
    >>> o, e, s = np.array([[1.0], [2.0], [0.0]]), np.array([[1.0], [2.3], [0.4]]), np.array([[0.1], [0.4], [0.3]])
    >>> output_std(o, e, s).round(6).ravel().tolist()
    [0.1, 0.5, 0.5]
    """
    o = np.asarray(out, dtype=np.float64)
    shape = o.shape
    rows = lambda a: np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(3, -1, shape[-1]))  # noqa: E731
    res = np.empty((3, int(np.prod(shape[1:-1], dtype=int)), shape[-1]))
    _uncertainty_kernel.rows_std(rows(o), rows(estimate), rows(std), wrap_mask(wrap_axes), res)
    return res.reshape(shape)


def wrap_mask(wrap_axes) -> int:
    """The angle axes as the kernel's bit mask (bit ``j`` for axis ``j``)."""
    return int(sum(1 << int(j) for j in set(wrap_axes)))


def std_fields(out: NDArray[np.float64], extra: NDArray[np.float64], wrap_axes, info: dict) -> dict:
    """The batch faces' uncertainty: from the kernel's recorded rows ``extra`` (:data:`._tracker_kernel.EXTRA_ROWS`:
    the estimate ``XR, XV, XA``, its std ``XSD, VSD, ASD``, the bank's bandwidth ``WMIX``, the primed posterior's
    mean less the estimate ``PM`` and its std ``PS``, NaN where none runs) and the output ``out`` (3, n, n_axes), the Series fields
    ``x_std, dx_std, ddx_std`` (the output's, :func:`output_std`, about the primed posterior where it runs);
    ``info`` gets the predictor's own estimate (``"predictor_estimate"``), its own std (``"predictor_std"``) and
    bandwidth (``"predictor_bandwidth"``)."""
    info["predictor_estimate"] = {"x": extra[0], "dx": extra[1], "ddx": extra[2]}
    info["predictor_std"] = {"x": extra[3], "dx": extra[4], "ddx": extra[5]}
    info["predictor_bandwidth"] = extra[6]
    off = np.isnan(extra[7:10])
    mean = np.where(off, extra[0:3], extra[0:3] + extra[7:10])
    sd = output_std(out, mean, np.where(off, extra[3:6], extra[10:13]), wrap_axes)
    return {"x_std": sd[0], "dx_std": sd[1], "ddx_std": sd[2]}
