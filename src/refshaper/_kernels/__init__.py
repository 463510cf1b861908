"""What every kernel shares: the packed stream buffer and the contract's helpers (:mod:`.contract`), layouts
declared once (:mod:`.layout`), sub-steps and the input hold (:mod:`.stepping`), small maths (:mod:`.elementary`,
:mod:`.small_linalg`, :mod:`.vector_math`), counter-based noise (:mod:`.philox`), peaks (:mod:`.peaks`).

A method's own kernel lives beside the module it serves, with a paired name (``methods/baselines/hgo.py`` and
``_hgo_kernel.py``); public modules validate input, call their kernel and wrap its output, and never reach into
another room's kernel. The kernels of the vehicles and the applications that still live here (the UAV model, the
tracking law, the closed loop, the lanes, the stress loops) move beside their modules with them.

The contract of an *estimator kernel* (a method of the registry, :mod:`refshaper.methods`)
---------------------------------------------------------------------------------------------
A module per method exposes, over a float64 state array ``state`` of shape ``(N_STATE, n_axes)`` (one
column per axis or per independent channel; rows named by constants declared once, :mod:`.layout`) and a
float64 parameter vector ``p`` (its slots declared the same way):

``init(state, y, p)``
    Start the state at the first sample ``y`` (n_axes,). Rows the module documents as *presets* (an initial
    speed, say) are set by the caller before and kept.
``step(state, y, dt, p)``
    Advance the state over the interval ``dt > 0`` that ends at the new sample ``y``.
``run(state, intervals, signal, p, out)``
    The batch loop: ``init`` on ``signal[0]``, then ``step`` on ``signal[k]`` over ``intervals[k]``; ``out[:, k]``
    receives rows ``X, DX, DDX`` (0, 1, 2) after each call (``out`` is ``(3, n, n_axes)``, so that each estimate
    is one C-contiguous block with no copy afterwards).
``stream(buf, y, out)``
    One ``step`` over the nominal interval for a streaming face, on a packed buffer (:mod:`.contract`): a
    call from Python unboxes three arrays and nothing else. Returns False, touching nothing, when ``y`` is
    not finite (the face then applies its NaN policy).

After ``init`` or ``step``, rows 0, 1, 2 hold the estimates of the signal and its first two derivatives at
the new sample, and the row named ``HELD`` holds that sample (the NaN policy "hold" of a streaming face
reads it: the last valid value of each axis).

``run`` and ``stream`` are written once, in :mod:`.faces`, and compiled as code of each kernel module
(``run = batch_face(globals())``): numba's on-disk cache then serves them like any function of the module, which
neither a closure made by a factory nor a loop over a passed-in ``step`` would (``docs/architecture.md``, "One face,
compiled per kernel").

Blocks that are not estimators (the UAV model, the tracking law, the closed loop, the limit checks, the
counter-based noise) follow the same habits: pure functions over arrays and scalars, named layouts, no
allocation in the hot loop, ``cache=True``.
"""
