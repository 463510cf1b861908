"""
Follow a leader heard at 4 Hz, its messages 0.2 s old, from a 100 Hz control loop
=================================================================================

A leader (another vehicle, a person with a phone, a ground station) flies a 20 m circle at 5 m/s and sends its
position at 4 Hz; each message is stamped with the time it was measured and arrives 0.2 s later. The follower's
loop runs at 100 Hz: on every tick it passes ``refshaper.Tracker`` the last message it heard with its stamp
(``measured_at``); a repeated stamp is the same message, so the tracker predicts between messages and compensates
the latency instead of following the staircase. The reference stays within the vehicle's limits at every step.

Run: ``python examples/follow_leader.py``
"""

import numpy as np

import refshaper as rs
from _common import SMALL, out_dir

LIMITS = rs.Limits(v_max=8.0, accel_max=3.0, jerk_max=4.0)  # the follower: m/s, m/s^2, m/s^3 per axis
PERIOD, LATENCY, LOOP = 0.25, 0.2, 0.01                      # 4 Hz messages, 0.2 s old, a 100 Hz loop
DURATION = 14.0 if SMALL else 40.0
RADIUS, SPEED = 20.0, 5.0


def leader(t):
    w = SPEED / RADIUS
    return np.array([RADIUS * np.cos(w * t), RADIUS * np.sin(w * t)])


def main():
    tracker = rs.Tracker(LIMITS, dt=LOOP, sample_period=PERIOD)
    staircase = rs.Tracker(LIMITS, dt=LOOP)        # the same messages taken as fresh samples on every tick
    log = []
    for k in range(int(round(DURATION / LOOP)) + 1):
        t = k * LOOP
        stamp = max(np.floor((t - LATENCY) / PERIOD + 1e-9), 0.0) * PERIOD  # the last message heard by now
        message = leader(stamp)
        x, dx, ddx = tracker.update(message, t=t, measured_at=min(stamp, t))
        x_old, _, _ = staircase.update(message)
        log.append((t, *x, *dx, *ddx, *x_old, *leader(t)))
    log = np.array(log)
    after = log[:, 0] >= 10.0
    err = np.linalg.norm(log[after, 1:3] - log[after, 9:11], axis=1)
    err_old = np.linalg.norm(log[after, 7:9] - log[after, 9:11], axis=1)
    print(f"RMS position error after 10 s: {np.sqrt(np.mean(err ** 2)):.3f} m with the stamps, "
          f"{np.sqrt(np.mean(err_old ** 2)):.2f} m taking each held message as a fresh sample")
    print(f"reference: |v| <= {np.abs(log[:, 3:5]).max():.3f} m/s (limit {LIMITS.v_max}), "
          f"|a| <= {np.abs(log[:, 5:7]).max():.3f} m/s^2 (limit {LIMITS.accel_max})")
    path = out_dir() / "follow_leader.csv"
    np.savetxt(path, log, delimiter=",", comments="",
               header="t,x_0,x_1,dx_0,dx_1,ddx_0,ddx_1,held_x_0,held_x_1,leader_0,leader_1")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
