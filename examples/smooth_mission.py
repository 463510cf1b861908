"""
Smooth a mission into a flyable reference and plot it
=====================================================

Give a QGroundControl ``.plan``, a ``.waypoints`` file or a CSV of waypoints (``x,y,z`` in metres, East-North-Up);
with no argument a small survey-like mission is built here. The reference keeps within the default vehicle's limits
(PX4's default multicopter: the tracking generator on the mission planned within its limits); the plots are the library's own (``refshaper.missions.mission_plots``), and the result converts to a
pandas DataFrame for your own analysis (needs ``pip install "refshaper[data]"``).

Run: ``python examples/smooth_mission.py [MISSION]``
"""

import sys

import matplotlib

matplotlib.use("Agg")  # files only; drop this line to see the figures in a window (and add plt.show())
import matplotlib.pyplot as plt  # noqa: E402

from _common import SMALL, out_dir  # noqa: E402
from refshaper.missions import Mission, Waypoint, read_file as load_input, smooth_mission  # noqa: E402
from refshaper.missions.mission_plots import plot_path3d, plot_timeseries  # noqa: E402


def demo_mission() -> Mission:
    """A lawnmower pattern at 20 m, in the paper's axes (L, H, Z) = (North, Up, East)."""
    rows = 2 if SMALL else 5
    points = [(0.0, 0.0, 0.0)]                                  # take off from the origin ...
    for i in range(rows):                                       # ... then rows 10 m apart, alternating direction
        ends = [(0.0, 20.0, 10.0 * i), (40.0, 20.0, 10.0 * i)]
        points += ends if i % 2 == 0 else ends[::-1]
    return Mission(tuple(Waypoint(p) for p in points), source="demo lawnmower")


def main():
    mission = load_input(sys.argv[1]) if len(sys.argv) > 1 else demo_mission()
    result = smooth_mission(mission)
    r = result.limits_check
    worst = ", ".join(f"{c['name']} {c['worst']:.2f} of {c['limit']:g}" for c in r.checks)  # the worst axis of each
    print(f"{r.source}: {r.n_samples} samples; {worst} (m/s, m/s^2, m/s^3); "
          f"largest corner deviation {r.max_corner_deviation_m:.2f} m")
    out = out_dir()
    for name, draw in (("mission_path3d.png", plot_path3d), ("mission_timeseries.png", plot_timeseries)):
        fig = draw(result)
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
    try:
        df = result.to_dataframe()          # columns of reference.csv: t, chi_L.., x_L.., dx_L.., ddx_L.., dddx_L.., held
        print(df[["t", "x_L", "x_H", "x_Z", "dx_L"]].describe().loc[["min", "max"]])
    except ImportError as exc:
        print(f"(no DataFrame: {exc})")
    print(f"wrote {out / 'mission_path3d.png'} and {out / 'mission_timeseries.png'}")


if __name__ == "__main__":
    main()
