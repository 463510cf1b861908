"""The paper's sigmoid generator (Antipov et al. 2022, (30)/(40)), one concept a file; the reference of the package.

======================  ==========================================================================================
``generator.py``        :func:`~.generator.generate` (batch), :class:`~.generator.GeneratorStream` (streaming),
                        :class:`~.generator.SigmoidGenerator` (the estimator contract); kernel
                        ``_generator_kernel.py``
``generator_batch.py``  :func:`~.generator_batch.generate_many`: many signals in parallel
``gains.py``            the gains ``Gains`` of (30), the paper's sets (39), (43)
``synthesis.py``        the gains from the limits, (32)-(36)
``sigmoid.py``          the sigmoid of Section 3.1
``steady_state.py``     closed-form steady states (24)
``bounds.py``           the design limits (14), (17)
``constraints.py``      the constraint checks of a run (29), (31), (18)
======================  ==========================================================================================

This package's namespace is empty on purpose: ``import refshaper`` imports :mod:`.sigmoid` (NumPy only) and must not
load the kernel. The public names are in ``refshaper`` (``refshaper.generate``, ``refshaper.Gains``, ...).
"""
