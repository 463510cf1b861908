"""The estimator contract: what every generator, filter and baseline is, and what every one of them returns.

==================  ==============================================================================================
``estimator.py``    :class:`Estimator` (the two faces), :class:`KernelEstimator` (a compiled method's batch face)
``stream.py``       :class:`Stream`, :class:`KernelStream` (the streaming face and its rules)
``series.py``       :class:`Series` (the one result type), :class:`Estimate` (one sample)
``nan_policy.py``   ``nan_policy`` "raise" / "hold", for a sample or a signal
``wrappers.py``     :class:`NanHold`: the NaN policy for any estimator
``integrators.py``  sub-steps, the stability check, the interval of a timed update
``channels.py``     the channel blocks of the parallel batch faces
==================  ==============================================================================================

The compiled side of the contract (the packed stream buffer, ``record`` / ``emit``) is
:mod:`refshaper._kernels.contract`. This package's namespace re-exports the public names of its modules (what
``refshaper.estimator`` held in 0.2, which still imports, with a deprecation warning).
"""

from __future__ import annotations

from .estimator import Estimator, KernelEstimator, as_samples, intervals_of
from .nan_policy import NanPolicy, check_finite, check_nan_policy, fill_nonfinite, forward_fill
from .series import Estimate, Series
from .stream import KernelMethod, KernelStream, Stream, check_out, legacy_order
from .wrappers import NanHold

__all__ = ["Estimator", "KernelEstimator", "Stream", "KernelStream", "KernelMethod", "Estimate", "Series", "NanHold",
           "NanPolicy", "as_samples", "intervals_of", "check_nan_policy", "check_finite", "fill_nonfinite",
           "forward_fill", "check_out", "legacy_order"]


def __getattr__(name: str):
    if name == "EstimateSeries":  # the 0.1 name of Series (refshaper.estimator.EstimateSeries)
        import warnings

        warnings.warn("refshaper.estimator.EstimateSeries is deprecated since 0.2.0: use refshaper.Series",
                      DeprecationWarning, stacklevel=2)
        return Series
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
