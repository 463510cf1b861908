"""Vectorisable elementary functions for lane loops (:mod:`refshaper.experiments._lanes_kernel`): exp, log, sin/cos of 2 pi v, tanh.

numba cannot vectorise a loop that calls libm (``math.tanh``, ``math.log``, ...) on this platform: SVML is not
available to it, so such a loop runs one scalar libm call per lane. Everything here is straight-line arithmetic,
integer bit tricks and selects, which LLVM's loop vectoriser turns into AVX2/AVX-512 code.

Accuracy, measured against 120-bit mpmath on random arguments (``tests/test_lanes.py`` checks the bounds against
numpy on a grid):

* ``vexp``: Cody-Waite reduction by ln 2 (fdlibm's split constants), degree-13 Taylor polynomial on
  ``|r| <= ln2 / 2``: <= 1 ulp, for ``|x| <= 700`` (no overflow handling: callers clamp);
* ``vlog``: fdlibm's ``__ieee754_log`` algorithm (its minimax coefficients ``Lg1..Lg7``), written branch-free:
  <= 1 ulp, for normal positive finite ``x``;
* ``vsincos2pi``: ``(sin 2 pi v, cos 2 pi v)`` for ``v`` in [0, 1): exact quadrant reduction of ``4 v``, then
  fdlibm's sin/cos kernels on ``[-pi/4, pi/4]``: absolute error <= 2.2e-16;
* ``tanh_vexp``: ``sign(x) (1 - 2 / (exp(2 |x|) + 1))``, ``|x|`` clamped at 20: absolute error <= 2.5e-16 (its
  relative error grows near 0; the closed loop needs only the absolute error, as every tanh is multiplied by an
  O(1) gain). :func:`refshaper._kernels.elementary.tanh_exp` is the scalar twin (libm ``exp``).

None of these is ``cache=True``: a helper loaded from numba's cache is object code that LLVM cannot inline into
the kernel being compiled, and the lane loop then keeps a call and does not vectorise. A cached kernel carries
them inlined.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

#: numba fastmath flags of the lanes kernel: everything but ``nnan`` and ``ninf``, so NaN tests stay valid.
FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

_jit = njit(error_model="numpy")


@intrinsic
def f64_as_i64(typingctx, x):
    """The bits of a float64 as an int64 (an LLVM bitcast: free and vectorisable)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def i64_as_f64(typingctx, x):
    """The float64 whose bits are an int64 (an LLVM bitcast)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


_LN2_HI = 6.93147180369123816490e-01  # fdlibm's split of ln 2: the high part has 32 trailing zero bits
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e+00
_E2, _E3, _E4, _E5, _E6, _E7 = 1 / 2, 1 / 6, 1 / 24, 1 / 120, 1 / 720, 1 / 5040
_E8, _E9, _E10, _E11, _E12, _E13 = 1 / 40320, 1 / 362880, 1 / 3628800, 1 / 39916800, 1 / 479001600, 1 / 6227020800


@_jit
def vexp(x):
    """exp(x) for ``|x| <= 700``."""
    kf = np.rint(x * _INV_LN2)  # not the 1.5 * 2^52 trick: fastmath's reassociation folds it away
    r = (x - kf * _LN2_HI) - kf * _LN2_LO
    p = _E13
    p = p * r + _E12
    p = p * r + _E11
    p = p * r + _E10
    p = p * r + _E9
    p = p * r + _E8
    p = p * r + _E7
    p = p * r + _E6
    p = p * r + _E5
    p = p * r + _E4
    p = p * r + _E3
    p = p * r + _E2
    p = p * r * r + r  # r + r^2 (1/2 + ...): the small part kept apart from the 1
    scale = i64_as_f64((np.int64(kf) + 1023) << 52)
    return (1.0 + p) * scale


_LG1, _LG2, _LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
_LG4, _LG5, _LG6 = 2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SQRT2 = 1.4142135623730951


@_jit
def vlog(x):
    """log(x) for normal positive finite x."""
    b = f64_as_i64(x)
    k = (b >> 52) - 1023
    m = i64_as_f64((b & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)  # mantissa in [1, 2)
    big = m > _SQRT2
    m = 0.5 * m if big else m  # in [sqrt(1/2), sqrt(2))
    kf = np.float64(k + 1) if big else np.float64(k)
    f = m - 1.0
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    R = t2 + t1
    hfsq = 0.5 * f * f
    return kf * _LN2_HI - ((hfsq - (s * (hfsq + R) + kf * _LN2_LO)) - f)


_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_PIO2_HI = 1.5707963267948966
_PIO2_LO = 6.123233995736766e-17


@_jit
def vsincos2pi(v):
    """(sin 2 pi v, cos 2 pi v) for v in [0, 1): quadrant q = round(4 v), x = (4 v - q) pi/2 in [-pi/4, pi/4]."""
    v4 = 4.0 * v  # exact
    qf = np.rint(v4)
    f = v4 - qf  # exact, in [-0.5, 0.5]
    x = f * _PIO2_HI + f * _PIO2_LO
    z = x * x
    sn = x + x * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    cs = 1.0 - hz + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    q = np.int64(qf)
    # rotate by q quarter turns with bit tests and sign factors: a chain of q == 0, 1, 2 tests becomes a switch,
    # which the vectoriser refuses
    swap = (q & 1) != 0
    sgn_s = 1.0 - 2.0 * np.float64((q >> 1) & 1)
    sgn_c = 1.0 - 2.0 * np.float64(((q + 1) >> 1) & 1)
    return (cs if swap else sn) * sgn_s, (sn if swap else cs) * sgn_c


@_jit
def tanh_vexp(x):
    """tanh through :func:`vexp`: ``1 - 2 / (e^{2|x|} + 1)``, sign restored; ``|x|`` clamped at 20 (tanh = 1 there)."""
    a = min(abs(x), 20.0)
    t = 1.0 - 2.0 / (vexp(2.0 * a) + 1.0)
    return t if x >= 0.0 else -t


@_jit
def tanh_libm(x):
    """libm's tanh (the exact variant of :mod:`refshaper.experiments._lanes_kernel`)."""
    return math.tanh(x)
