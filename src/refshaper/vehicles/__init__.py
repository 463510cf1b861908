"""The vehicles a reference is flown by, and the vehicle a mission is planned for.

One concept a module, each kernel beside it under a paired name: :mod:`.plant` (the paper's UAV model (1) and its
canonical form (6), on :mod:`._plant_kernel`), :mod:`.controller` (the paper's UAV control laws (9)/(37)/(47), on
:mod:`._controller_kernel`; not the tracking generator, which is a method), :mod:`.closed_loop` (filters, generator,
law and UAV integrated together, :func:`~refshaper.vehicles.closed_loop.simulate`, on :mod:`._closed_loop_kernel`)
:mod:`.vehicle` (the vehicle a mission is planned for: named presets or a TOML file of limits, :class:`~refshaper.vehicles.vehicle.Vehicle`)
and :mod:`.multicopter` (the point-mass multicopter under PX4's cascade flying a given reference,
:func:`~refshaper.vehicles.multicopter.fly`, on :mod:`._multicopter_kernel`).

``simulate`` is one function: the paper's closed loop (``refshaper.simulate``). A vehicle *flies* a reference that
is given (:func:`~refshaper.vehicles.multicopter.fly`, :func:`~refshaper.vehicles.closed_loop.simulate_reference`).
"""
