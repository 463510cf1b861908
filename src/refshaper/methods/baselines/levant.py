"""Levant's robust exact differentiator of second order (first and second derivatives).

Source: A. Levant, "Higher-order sliding modes, differentiation and output-feedback control",
Int. J. Control 76(9-10), 924-941, 2003. Its recursive second-order differentiator is::

    z0' = v0,  v0 = -lambda2 L^(1/3) |z0 - f|^(2/3) sign(z0 - f) + z1,
    z1' = v1,  v1 = -lambda1 L^(1/2) |z1 - v0|^(1/2) sign(z1 - v0) + z2,
    z2' = -lambda0 L sign(z2 - v1),

with ``L`` a Lipschitz constant of ``f''`` (a bound on ``|f'''|``) and the parameters the paper
recommends for n <= 5, of which n = 2 uses ``(lambda0, lambda1, lambda2) = (1.1, 1.5, 2)``.
We implement its non-recursive (homogeneous) equivalent, the form the discretisations below are
written for::

    z0' = -k2 phi_2(z0 - f) + z1,   z1' = -k1 phi_1(z0 - f) + z2,   z2' = -k0 sign(z0 - f),
    phi_2(s) = |s|^(2/3) sign s,  phi_1(s) = |s|^(1/3) sign s,
    k2 = 2 L^(1/3),  k1 = 2.12 L^(2/3),  k0 = 1.1 L,

where ``2.12 = 1.5 * sqrt(2)`` is ``lambda1 * lambda2^(1/2)`` (substitute v0 of the first line into
the second). These are the same numbers Levant lists for the non-recursive form (2, 2.12, 1.1) in
later papers; we do not use other proposed sets (the brief's "2, 3" are the n = 3, 4 entries of the
same list). ``L`` is the one tunable parameter (``lipschitz``, in m/s^3 for positions).

Discretisation, with step ``tau`` to the time of the new sample ``f_k`` and the prediction
``p = z0 + tau z1 + tau^2/2 z2 - f_k`` (exact for the chain of integrators, the Taylor term of
Livne and Levant, "Proper discretization of homogeneous differentiators", Automatica 50(8), 2007-2014,
2014):

* ``"explicit"``: corrections evaluated at ``sigma = p`` (predict-then-correct explicit form of the
  Livne-Levant homogeneous discrete differentiator)::

      z0+ = z0 + tau z1 + tau^2/2 z2 - tau k2 phi_2(p),  z1+ = z1 + tau z2 - tau k1 phi_1(p),
      z2+ = z2 - tau k0 sign(p).

  Exact on quadratics only in the limit; it chatters with amplitude ~ L tau^(3-i) in z_i.
* ``"implicit"`` (default): the corrections are taken at the *new* error ``sigma = z0+ - f_k`` and
  propagated through the integrator chain as in implicit Euler, following the implicit discretisation
  of sliding-mode schemes (B. Brogliato, A. Polyakov, D. Efimov, IEEE TAC 65(8), 3707-3713, 2020;
  M. R. Mojallizadeh, B. Brogliato et al., "Discrete-time differentiators: design and comparative
  analysis", IJRNC 31(16), 7679-7723, 2021)::

      sigma + tau k2 phi_2(sigma) + tau^2 k1 phi_1(sigma) + tau^3 k0 s = p,  s in Sign(sigma),

  solved exactly: if ``|p| <= tau^3 k0`` then ``sigma = 0`` and ``s = p / (tau^3 k0)`` (the set-valued
  sign); otherwise ``u = |sigma|^(1/3)`` is the unique positive root of the monotone cubic
  ``u^3 + tau k2 u^2 + tau^2 k1 u + tau^3 k0 - |p| = 0`` (Newton from ``|p|^(1/3)``, which converges
  monotonically because the cubic is convex and increasing there). Then
  ``z2+ = z2 - tau k0 s``, ``z1+ = z1 + tau z2 - tau k1 phi_1(sigma) - tau^2 k0 s`` and ``z0+ = f_k + sigma``.
  On a clean quadratic the fixed point has ``sigma = 0`` and the estimates are exact, with no
  discretisation chattering; this is our own derivation in the cited framework (checked in the tests).

Estimates: ``x = z0``, ``dx = z1``, ``ddx = z2``; initial state ``z0 = f(t0)``, ``z1 = z2 = 0``.
"""

from __future__ import annotations

import math
from types import ModuleType
from typing import ClassVar

import numpy as np

from . import _levant_kernel as _kernel
from ..._validation import positive_finite
from ...errors import InputError
from ...contract import KernelEstimator

__all__ = ["LevantDifferentiator", "LEVANT_LAMBDAS", "DISCRETISATIONS"]

#: (lambda2, lambda1 * sqrt(lambda2), lambda0) of Levant (2003) for n = 2, non-recursive form.
LEVANT_LAMBDAS = (2.0, 1.5 * math.sqrt(2.0), 1.1)
#: Discretisations offered; the kernel takes their index.
DISCRETISATIONS = ("explicit", "implicit")
_solve_implicit = _kernel.solve_implicit


class LevantDifferentiator(KernelEstimator):
    """Levant's second-order robust exact differentiator, explicit or implicit discretisation.

    Parameters
    ----------
    lipschitz : float
        ``L``, a bound on the third derivative of the signal (m/s^3 for positions in m).
    discretisation : {"implicit", "explicit"}
        See the module docstring; ``"implicit"`` removes discretisation chattering on clean signals.
    lambdas : tuple of 3 floats
        ``(lambda2, lambda1 sqrt(lambda2), lambda0)`` of the non-recursive form; default Levant (2003).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> est = LevantDifferentiator(lipschitz=1.0).run(t, 0.5 * t**2)  # f'' = 1, f''' = 0 <= L
    >>> abs(float(est.dx[-1, 0]) - float(t[-1])) < 1e-9, abs(float(est.ddx[-1, 0]) - 1.0) < 1e-9
    (True, True)
    """

    name = "levant"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, lipschitz: float, discretisation: str = "implicit",
                 lambdas: tuple[float, float, float] = LEVANT_LAMBDAS) -> None:
        self.lipschitz = positive_finite("lipschitz", lipschitz)
        if discretisation not in DISCRETISATIONS:
            raise InputError(f"discretisation must be one of {DISCRETISATIONS}, got {discretisation!r}")
        self.discretisation = discretisation
        if len(tuple(lambdas)) != 3:
            raise InputError("lambdas must be three positive numbers (lambda2, lambda1 sqrt(lambda2), lambda0)")
        self.lambdas = tuple(positive_finite(f"lambdas[{i}]", v) for i, v in enumerate(lambdas))

    @classmethod
    def example(cls) -> LevantDifferentiator:
        return cls(lipschitz=1.0)

    def params(self) -> np.ndarray:
        big_l = self.lipschitz
        l2, l1, l0 = self.lambdas
        mode = float(DISCRETISATIONS.index(self.discretisation))
        return _kernel.PARAMS.pack(k2=l2 * big_l ** (1.0 / 3.0), k1=l1 * big_l ** (2.0 / 3.0), k0=l0 * big_l, mode=mode)

    def describe(self) -> dict:
        return {"lipschitz": self.lipschitz, "discretisation": self.discretisation}
