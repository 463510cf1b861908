"""refshaper inside python-control (``refshaper.interop``): each system simulated by python-control agrees with
refshaper's own simulation, alone and interconnected with a plant, in continuous and discrete time.

* discrete (``dt > 0``): python-control calls the same compiled kernel step as the streaming face, so the outputs
  agree to rounding (1e-12), for the sigmoid generator, the low-pass filter and the tracking generator;
* continuous (``dt=None``): python-control integrates the method's differential equation with
  ``scipy.integrate.solve_ivp`` (RK45 at ``rtol=1e-10``); refshaper's own batch face integrates it with RK4 at a
  1e-4 s step (error ~1e-13 here). They agree to the integrator's tolerance (1e-6 of the signal's scale).

The plant of the interconnected tests is a double integrator per axis, ``p' = v, v' = a``, whose acceleration comes
from a PD law tracking the method's output with its acceleration fed forward, ``a = ddx + kp (x - p) + kd (dx - v)``.
"""

from __future__ import annotations

import numpy as np
import pytest

ct = pytest.importorskip("control", reason="python-control is not installed (pip install 'refshaper[control]')")

import refshaper as rs  # noqa: E402
from refshaper import interop  # noqa: E402
from refshaper.errors import InputError  # noqa: E402

KP, KD = 4.0, 4.0  # PD law of the plant: a critically damped pair of poles at -2 1/s
DT = 0.01
T_END = 6.0
RTOL_IVP = dict(rtol=1e-10, atol=1e-12)


def _input(t: np.ndarray, n_axes: int) -> np.ndarray:
    """(n, n_axes): a ramp with a corner on axis 0, a slow sine on axis 1, a constant on axis 2."""
    cols = [np.minimum(2.0 * t, 6.0), 1.5 * np.sin(0.8 * t), np.full_like(t, 3.0)]
    return np.column_stack(cols[:n_axes])


def _plant(n: int, *, dt: float | None):
    """The double integrator with the PD law, inputs the method's outputs, outputs the position ``p[i]``."""

    def upd(t, x, u, params):
        p, v = x[:n], x[n:]
        r, dr, ddr = u[:n], u[n:2 * n], u[2 * n:]
        a = ddr + KP * (r - p) + KD * (dr - v)
        if dt is None:
            return np.concatenate([v, a])
        return np.concatenate([p + dt * v + 0.5 * dt * dt * a, v + dt * a])  # exact for a held acceleration

    def out(t, x, u, params):
        return x[:n]

    names = lambda q: [f"{q}[{i}]" for i in range(n)]  # noqa: E731
    return ct.nlsys(upd, out, inputs=names("x") + names("dx") + names("ddx"), outputs=names("p"),
                    states=names("pos") + names("vel"), dt=0 if dt is None else dt, name="plant")


def _own_plant(t: np.ndarray, x, dx, ddx, *, p0, v0, dt: float | None) -> np.ndarray:
    """refshaper's side of the interconnection: the plant started at ``(p0, v0)``, driven by the method's own
    outputs (held over a sample in discrete time, linear between samples in continuous time, as python-control)."""
    n = x.shape[1]
    if dt is not None:
        p, v = np.array(p0, dtype=float), np.array(v0, dtype=float)
        out = np.empty_like(x)
        for k in range(len(t)):
            out[k] = p
            a = ddx[k] + KP * (x[k] - p) + KD * (dx[k] - v)
            p, v = p + dt * v + 0.5 * dt * dt * a, v + dt * a
        return out
    from scipy.signal import lsim

    # the plant is linear: its exact solution for inputs linear between samples (lsim's first-order hold) on the
    # uniform grid t; an adaptive solver on these inputs, kinked at every sample, took a minute under load
    i, z = np.eye(n), np.zeros((n, n))
    a, b = np.block([[z, i], [-KP * i, -KD * i]]), np.block([[z, z, z], [KP * i, KD * i, i]])
    _, y, _ = lsim((a, b, np.hstack([i, z]), np.zeros((n, 3 * n))), np.hstack([x, dx, ddx]), t,
                   X0=np.concatenate([p0, v0]))
    return np.reshape(y, (len(t), n))


def _simulate_alone(system, t, chi):
    r = ct.input_output_response(system, t, chi.T, interop.initial_state(system, chi[0]),
                                 solve_ivp_kwargs=RTOL_IVP if system.dt == 0 else None)
    return r.outputs.reshape(-1, len(t))


def _simulate_with_plant(system, t, chi, n):
    plant = _plant(n, dt=None if system.dt == 0 else system.dt)
    loop = ct.interconnect([system, plant], inplist=[f"{system.name}.chi"], outlist=["plant.p"],
                           connections=[[f"plant.{q}", f"{system.name}.{q}"] for q in ("x", "dx", "ddx")],
                           dt=system.dt)
    x0 = interop.initial_state(system, chi[0])
    # the plant starts at rest on chi(0)
    r = ct.input_output_response(loop, t, chi.T, np.concatenate([x0, chi[0], np.zeros(n)]),
                                 solve_ivp_kwargs=RTOL_IVP if system.dt == 0 else None)
    assert loop.nstates == system.nstates + 2 * n
    return r.outputs.reshape(n, len(t)).T


# --- discrete: the kernel's own step, to rounding ------------------------------------------------------
def _discrete_method(name: str):
    return {
        "generator": lambda: rs.SigmoidGenerator(rs.PAPER_GAINS_39),
        "lowpass": lambda: rs.FirstOrderLowPass(rs.FilterConstant(cutoff=5.0)),
        "tracker": lambda: rs.TrackingGenerator(rs.Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0), dt=DT),
    }[name]()


def _own_stream(method, chi):
    st = method.stream(dt=DT)
    rows = [st.update(s) for s in chi]
    stack = lambda i: None if rows[0][i] is None else np.vstack([r[i] for r in rows])  # noqa: E731
    return stack(0), stack(1), stack(2)


@pytest.mark.parametrize("name", ["generator", "lowpass", "tracker"])
def test_discrete_system_alone_is_the_streaming_face(name):
    method = _discrete_method(name)
    t = np.arange(0.0, T_END, DT)
    chi = _input(t, 3)
    sys = interop.as_iosystem(method, n_axes=3, dt=DT)
    assert sys.dt == DT and sys.input_labels == ["chi[0]", "chi[1]", "chi[2]"]
    y = _simulate_alone(sys, t, chi)
    own = [a for a in _own_stream(method, chi) if a is not None]
    assert len(own) * 3 == y.shape[0]
    for i, a in enumerate(own):
        np.testing.assert_allclose(y[3 * i:3 * i + 3].T, a, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["generator", "tracker"])
def test_discrete_system_with_a_plant_agrees_with_refshaper_driving_the_plant(name):
    method = _discrete_method(name)
    t = np.arange(0.0, T_END, DT)
    chi = _input(t, 2)
    sys = interop.as_iosystem(method, n_axes=2, dt=DT, name="shaper")
    p = _simulate_with_plant(sys, t, chi, 2)
    x, dx, ddx = _own_stream(method, chi)
    p_own = _own_plant(t, x, dx, ddx, p0=chi[0], v0=np.zeros(2), dt=DT)
    np.testing.assert_allclose(p, p_own, rtol=0, atol=1e-9)
    assert np.abs(p[-1] - x[-1]).max() < 0.05  # and the plant tracks the reference


# --- continuous: solve_ivp against refshaper's RK4, to the integrator's tolerance -----------------------
def _own_generator(t, chi):
    res = rs.generate(rs.PAPER_GAINS_39, chi, DT, method="rk4", step=1e-4, hold="linear")
    return res.x, res.dx, res.ddx


def test_continuous_generator_alone_agrees_with_its_rk4_batch_face():
    t = np.arange(0.0, T_END, DT)
    chi = _input(t, 3)
    sys = interop.as_iosystem(rs.SigmoidGenerator(rs.PAPER_GAINS_39), n_axes=3)
    assert sys.isctime() and sys.output_labels[3] == "dx[0]"
    y = _simulate_alone(sys, t, chi)
    x, dx, ddx = _own_generator(t, chi)
    scale = np.abs(chi).max()
    np.testing.assert_allclose(y[0:3].T, x, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(y[3:6].T, dx, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(y[6:9].T, ddx, rtol=0, atol=1e-5 * scale)


def test_continuous_generator_with_a_plant_agrees_with_refshaper_driving_the_plant():
    t = np.arange(0.0, T_END, DT)
    chi = _input(t, 2)
    sys = interop.as_iosystem(rs.SigmoidGenerator(rs.PAPER_GAINS_39), n_axes=2, name="shaper")
    p = _simulate_with_plant(sys, t, chi, 2)
    # refshaper's own outputs on a 1e-4 s grid (python-control's input, linear between samples, sampled finely),
    # so that interpolating them for the plant adds no more than ~1e-8
    fine = np.linspace(0.0, t[-1], 100 * (len(t) - 1) + 1)
    chi_fine = np.column_stack([np.interp(fine, t, chi[:, j]) for j in range(2)])
    res = rs.generate(rs.PAPER_GAINS_39, chi_fine, fine[1], method="rk4", step=1e-4, hold="linear")
    p_own = _own_plant(fine, res.x, res.dx, res.ddx, p0=chi[0], v0=np.zeros(2), dt=None)[::100]
    np.testing.assert_allclose(p, p_own, rtol=0, atol=1e-6 * np.abs(chi).max())
    assert np.abs(p[-1] - res.x[-1]).max() < 0.05


def test_continuous_lowpass_step_response_agrees_with_the_exact_filter():
    # a constant input: the filter's held input and python-control's interpolated one coincide
    t = np.arange(0.0, 2.0, DT)
    T = 0.2
    est = rs.FirstOrderLowPass(rs.FilterConstant(time_constant=T), tau0=np.zeros(2))
    sys = interop.as_iosystem(est, n_axes=2)
    assert sys.output_labels == ["x[0]", "x[1]"]
    chi = np.tile([1.0, -3.0], (len(t), 1))
    y = _simulate_alone(sys, t, chi)
    own = rs.lowpass(chi, DT, time_constant=T, tau0=0.0)
    np.testing.assert_allclose(y.T, own, rtol=0, atol=1e-8)
    np.testing.assert_allclose(own[:, 0], 1.0 - np.exp(-t / T), rtol=0, atol=1e-12)  # closed form


def test_continuous_lowpass_in_front_of_the_generator_and_a_plant():
    """The pre-filter (44) of Experiment 2 as its own system in front of the generator, then the plant."""
    t = np.arange(0.0, T_END, DT)
    chi = np.tile([2.0, -1.0], (len(t), 1))  # a step at t = 0 on a filter started at 0
    flt = interop.as_iosystem(rs.FirstOrderLowPass(rs.FilterConstant(cutoff=5.0), tau0=np.zeros(2)), n_axes=2,
                              name="flt")
    gen = interop.as_iosystem(rs.SigmoidGenerator(rs.PAPER_GAINS_39), n_axes=2, name="gen")
    chain = ct.interconnect([flt, gen], connections=[["gen.chi", "flt.x"]], inplist=["flt.chi"],
                            outlist=["gen.x", "gen.dx", "gen.ddx"], name="shaper")
    x0 = np.concatenate([np.zeros(2), interop.initial_state(gen, [0.0, 0.0])])
    r = ct.input_output_response(chain, t, chi.T, x0, solve_ivp_kwargs=RTOL_IVP)
    # refshaper's own: the exact filter (a constant input) on a 1e-4 s grid, then the generator on its output
    h = 1e-4
    every = int(round(DT / h))
    fine = np.arange(0.0, (len(t) - 1) * every + 1) * h
    tau = rs.lowpass(np.tile([2.0, -1.0], (len(fine), 1)), h, cutoff=5.0, tau0=0.0)
    own = rs.generate(rs.PAPER_GAINS_39, tau, h, x1_0=[0.0, 0.0], method="rk4", step=h, hold="linear")
    np.testing.assert_allclose(r.outputs[0:2].T, own.x[::every], rtol=0, atol=1e-6 * 2.0)
    np.testing.assert_allclose(r.outputs[2:4].T, own.dx[::every], rtol=0, atol=1e-6 * 2.0)


# --- what is refused -------------------------------------------------------------------------------------
def test_tracking_generator_needs_a_sample_period():
    est = rs.TrackingGenerator(rs.Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0), dt=DT)
    with pytest.raises(InputError, match="discrete-time only.*pass dt > 0"):
        interop.as_iosystem(est)
    sys = interop.as_iosystem(est, n_axes=1, dt=DT)
    assert sys.output_labels == ["x[0]", "dx[0]", "ddx[0]"]


def test_refused_inputs():
    with pytest.raises(InputError, match="supports SigmoidGenerator"):
        interop.as_iosystem(object())
    with pytest.raises(InputError, match="without prefilter"):
        interop.as_iosystem(rs.SigmoidGenerator(rs.PAPER_GAINS_39, prefilter=rs.FilterConstant(cutoff=5.0)))
    with pytest.raises(InputError, match="n_axes"):
        interop.as_iosystem(rs.SigmoidGenerator(rs.PAPER_GAINS_39), n_axes=0)
    with pytest.raises(InputError, match="as_iosystem"):
        interop.initial_state(ct.nlsys(None, lambda t, x, u, p: u, inputs=1, outputs=1), [0.0])
