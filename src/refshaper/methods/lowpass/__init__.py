"""The low-pass filters of the paper, (44) and (46), one concept a file.

====================  ==============================================================================================
``filters.py``        :func:`~.filters.lowpass` (batch), :class:`~.filters.LowPassStream` (streaming),
                      :class:`~.filters.FirstOrderLowPass` (the estimator contract), :class:`~.filters.FilterConstant`;
                      kernel ``_filters_kernel.py``
``filters_batch.py``  :func:`~.filters_batch.lowpass_many`: many signals in parallel
``prefiltered.py``    :class:`~.prefiltered.Prefiltered`: any estimator driven by the filtered samples
====================  ==============================================================================================

The public names are in ``refshaper`` (``refshaper.lowpass``, ``refshaper.FilterConstant``, ...).
"""
