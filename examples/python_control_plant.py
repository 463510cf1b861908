"""
Wrap the generator in python-control and fly a plant with it
============================================================

``refshaper.interop.as_iosystem`` makes the sigmoid generator a ``control.NonlinearIOSystem`` with the inputs
``chi[i]`` and the outputs ``x[i]``, ``dx[i]``, ``ddx[i]``; here it is interconnected with a double-integrator plant
under a PD law with acceleration feed-forward, and the whole loop is simulated by ``control.input_output_response``.
Needs ``pip install "refshaper[control]"``.

Run: ``python examples/python_control_plant.py``
"""

import control as ct
import numpy as np

import refshaper as rs
from _common import SMALL
from refshaper import interop

DT = 0.01
KP, KD = 4.0, 4.0


def plant(n: int):
    """p'' = a with a = ddx + KP (x - p) + KD (dx - v): the inputs are the generator's outputs."""

    def update(t, state, u, params):
        p, v = state[:n], state[n:]
        x, dx, ddx = u[:n], u[n:2 * n], u[2 * n:]
        return np.concatenate([v, ddx + KP * (x - p) + KD * (dx - v)])

    names = lambda q: [f"{q}[{i}]" for i in range(n)]  # noqa: E731
    return ct.nlsys(update, lambda t, state, u, params: state[:n], inputs=names("x") + names("dx") + names("ddx"),
                    outputs=names("p"), states=names("pos") + names("vel"), name="plant")


def main():
    bounds = rs.Bounds(v_max=4.0, overload_max=2.0, overload_rate_max=800.0, ref_speed_max=2.0)
    gen = interop.as_iosystem(rs.SigmoidGenerator(rs.synthesize(bounds)), n_axes=2, name="shaper")  # continuous
    loop = ct.interconnect([gen, plant(2)], inplist=["shaper.chi"], outlist=["shaper.x", "plant.p"],
                           connections=[[f"plant.{q}", f"shaper.{q}"] for q in ("x", "dx", "ddx")])
    t = np.arange(0.0, 5.0 if SMALL else 25.0, DT)
    chi = np.vstack([np.minimum(2.0 * t, 20.0), np.where(t > 2.0, 5.0, 0.0)])   # a ramp and a step
    x0 = np.concatenate([interop.initial_state(gen, chi[:, 0]), chi[:, 0], np.zeros(2)])
    resp = ct.input_output_response(loop, t, chi, x0, solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10})
    x, p = resp.outputs[:2], resp.outputs[2:]
    print(f"loop: {loop.nstates} states, inputs {loop.input_labels}")
    print(f"largest plant error against the reference: {np.abs(p - x).max():.4f} m")
    print(f"reference speed at most {np.abs(np.gradient(x, t, axis=1)).max():.3f} m/s (V_bar {bounds.v_max} m/s)")
    try:
        print(resp.to_pandas().tail(3))           # python-control's own DataFrame (needs pandas)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
