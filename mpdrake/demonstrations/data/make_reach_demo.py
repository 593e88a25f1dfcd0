"""Writes lwr4_reach_demo.csv, the demonstration shipped with mpdrake (run from this folder).

A smooth, human-like reaching movement of the LWR-4 in joint space, 2 s at 500 Hz: a
minimum-jerk transfer between two configurations plus a bell-shaped detour per joint (the
"lift over an obstacle" a demonstrator adds), so the DMP has a shape to learn beyond a
straight line. Deterministic: running it again writes the same file.
"""

import numpy as np

DURATION, RATE = 2.0, 500
START = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])
END = np.array([0.9, 0.2, -0.3, -1.6, 0.4, 0.9, 0.5])
DETOUR = np.array([0.15, -0.35, 0.2, 0.45, -0.25, 0.3, -0.2])  # rad, peak of the bump


def reach(t: np.ndarray) -> np.ndarray:
    s = t / DURATION
    min_jerk = 10 * s**3 - 15 * s**4 + 6 * s**5
    bump = (np.sin(np.pi * s) ** 2) * np.sin(np.pi * s * 0.8 + 0.3) / np.sin(0.7 * np.pi)
    return START + np.outer(min_jerk, END - START) + np.outer(bump, DETOUR)


if __name__ == "__main__":
    t = np.linspace(0.0, DURATION, int(DURATION * RATE) + 1)
    header = "t," + ",".join(f"q{i}" for i in range(1, 8))
    np.savetxt("lwr4_reach_demo.csv", np.column_stack([t, reach(t)]), delimiter=",",
               header=header, comments="", fmt="%.10f")
