"""
Stream a noisy setpoint source through the tracking generator inside a control loop
===================================================================================

A ground station sends position setpoints at 50 Hz with 0.3 m of noise and a few dropped (NaN) samples; the
vehicle's loop feeds each one to ``refshaper.Tracker`` as it arrives and gets back a reference position, velocity
and acceleration within the vehicle's limits, which a PD law with acceleration feed-forward makes a double
integrator (the vehicle) follow.

Run: ``python examples/stream_tracker_loop.py``
"""

import numpy as np

import refshaper as rs
from _common import SMALL, out_dir

DT = 0.02                                       # 50 Hz setpoints
DURATION = 4.0 if SMALL else 30.0
LIMITS = rs.Limits(v_max=3.0, accel_max=2.0, jerk_max=5.0)   # m/s, m/s^2, m/s^3 on every axis
KP, KD = 6.0, 5.0                               # the vehicle's position loop


def setpoints(rng):
    """The source: a square path in the horizontal plane, sent with noise and dropouts."""
    corners = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], dtype=float)
    for k in range(int(DURATION / DT)):
        t = k * DT
        leg = min(int(t // 6.0), 3)
        s = min((t - 6.0 * leg) / 6.0, 1.0)
        p = corners[leg] + s * (corners[leg + 1] - corners[leg])
        sample = p + rng.normal(0.0, 0.3, 2)
        if rng.random() < 0.02:
            sample[:] = np.nan                  # a dropped message
        yield t, sample


def main():
    rng = np.random.default_rng(1)
    tracker = rs.Tracker(LIMITS, dt=DT, nan_policy="hold")
    pos, vel = np.zeros(2), np.zeros(2)         # the vehicle
    log = []
    for t, sample in setpoints(rng):
        x, dx, ddx = tracker.update(sample)     # the reference at this sample, within LIMITS
        acc = ddx + KP * (x - pos) + KD * (dx - vel)
        pos, vel = pos + DT * vel + 0.5 * DT**2 * acc, vel + DT * acc
        log.append((t, *x, *dx, *ddx, *pos))
    log = np.array(log)
    print(f"{len(log)} setpoints, {tracker.held_count} dropped and held")
    print(f"reference: |v| <= {np.abs(log[:, 3:5]).max():.3f} m/s (limit {LIMITS.v_max}), "
          f"|a| <= {np.abs(log[:, 5:7]).max():.3f} m/s^2 (limit {LIMITS.accel_max})")
    print(f"vehicle: largest distance to the reference {np.abs(log[:, 7:9] - log[:, 1:3]).max():.3f} m")
    path = out_dir() / "tracker_loop.csv"
    np.savetxt(path, log, delimiter=",", header="t,x_0,x_1,dx_0,dx_1,ddx_0,ddx_1,pos_0,pos_1", comments="")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
