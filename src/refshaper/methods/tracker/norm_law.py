"""The tracker's nested law in vector form, for the horizontal axes under a Euclidean norm.

The per-axis law of :mod:`.law` with each saturation and sigmoid made radial (``sat_X(x) = x min(1, X/|x|)``,
``sigma`` applied to ``|e|`` along ``e/|e|``), so that the law commutes with rotations of the horizontal plane: a
straight leg at any heading is flown exactly as one along an axis, at the full speed limit (kernel
:mod:`._norm_law_kernel`; ``docs/tracker.md``, section 2.1). The rules are the per-axis ones: the same bandwidth
(the slowest horizontal axis' when the predictor's bandwidths differ), braking fractions and authority floor
(checked equal below) and the same jerk feedforward ``JF`` (:func:`._law_kernel.jerk_feedforward`).

With ``law="time_optimal"`` (:mod:`.velocity_law`) the group takes one verdict, on where any horizontal axis' own
verdict is (the norm's jerk limit is shared: noise that asks more than ``J`` of one component asks it of the norm),
and where it is on, the horizontal velocity vector follows the per-axis stage's velocity target (the estimate's
velocity, its position corrected at that law's rate, within the ``V``-disc) as fast as the ``J``-disc allows, the
acceleration within the ``A``-disc: each component the per-axis ``fhan`` at its share of ``J``, the shares bringing
the components to rest together, the per-axis law along any line (``docs/tracker.md``, section 2.1). Python only: the C core has no horizontal norm (``docs/c.md``).
"""

from __future__ import annotations

from . import _norm_law_kernel as _kernel
from .law import AUTH_FLOOR

__all__ = ["AUTH_FLOOR"]

if _kernel.AUTH_FLOOR != AUTH_FLOOR:  # pragma: no cover
    raise ImportError("the vector law's AUTH_FLOOR differs from the per-axis law's: "
                      "change both kernels (_law_kernel.py, _norm_law_kernel.py)")
