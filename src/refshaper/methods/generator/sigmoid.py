"""The sigmoid corrective action of the paper (Section 3.1).

The paper defines sigma(x) = -th(-x/2) = tanh(x/2), so that

    m * sigma(k x) = m (1 - exp(-k x)) / (1 + exp(-k x)),

and its derivative has the recursive form

    m * sigma'(k x) = 0.5 m k (1 - sigma^2(k x)),   0 < m sigma'(k x) <= 0.5 m k.

The kernels evaluate it inline (``math.tanh(0.5 * x)``); these public functions accept arrays.
"""

from __future__ import annotations

import numpy as np

__all__ = ["sigmoid", "sigmoid_derivative", "LINEAR_ZONE"]

#: Division point between the "conditionally linear" and "conditionally constant" parts of sigma,
#: sigma(+-2.2) ~ +-0.8, eq. (19).
LINEAR_ZONE = 2.2


def sigmoid(x, m: float = 1.0, k: float = 1.0):
    """Scaled sigmoid ``m * sigma(k * x)`` with ``sigma(x) = tanh(x / 2)`` (Section 3.1).

    Parameters
    ----------
    x : array_like
        Argument.
    m : float, optional
        Amplitude: ``|m sigma(k x)| < m``.
    k : float, optional
        Slope factor: the slope at zero is ``0.5 m k``.

    Returns
    -------
    numpy.ndarray or float

    Examples
    --------
    >>> float(sigmoid(2.2))  # eq. (19): sigma(2.2) ~ 0.8
    0.80049902...
    >>> bool(np.isclose(sigmoid(1.0, m=4.0, k=2.0), 4.0 * (1 - np.exp(-2.0)) / (1 + np.exp(-2.0)), rtol=1e-15))
    True
    """
    return m * np.tanh(0.5 * k * np.asarray(x, dtype=float))


def sigmoid_derivative(x, m: float = 1.0, k: float = 1.0):
    """Derivative with respect to ``x`` of ``m * sigma(k x)``: ``0.5 m k (1 - sigma^2(k x))``.

    Examples
    --------
    >>> float(sigmoid_derivative(0.0, m=4.0, k=4.0))  # the largest slope, 0.5 m k
    8.0
    """
    s = np.tanh(0.5 * k * np.asarray(x, dtype=float))
    return 0.5 * m * k * (1.0 - s * s)
