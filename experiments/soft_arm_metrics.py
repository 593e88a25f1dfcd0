"""Scores of an executed soft-arm path (Oikonomou et al. 2023, Table 1): at every conditioning
point, the position error e_p, the velocity direction error and the ratio |v_exec| / |v_des|
at the point's time step; and the mean distance between the planned and the executed paths."""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter
from scipy.spatial import cKDTree


def executed_velocity(t: np.ndarray, xy: np.ndarray, window: float = 0.15) -> np.ndarray:
    """(T, 2) velocity of the tracker's samples: a Savitzky-Golay derivative (quadratic over
    ``window`` s), so the tracker's noise is not differentiated raw."""
    dt = float(np.median(np.diff(t)))
    n = max(5, int(round(window / dt)) | 1)
    return savgol_filter(xy, n, 2, deriv=1, delta=dt, axis=0)


def point_errors(t, xy, times, positions, velocities) -> dict[str, np.ndarray]:
    """e_p [m], direction error [deg] and speed ratio at each point (times (N,))."""
    at = np.column_stack([np.interp(times, t, xy[:, k]) for k in range(2)])
    v = executed_velocity(t, xy)
    v_at = np.column_stack([np.interp(times, t, v[:, k]) for k in range(2)])
    desired = np.asarray(velocities, float)[:, :2]
    cos = (v_at * desired).sum(axis=1) / (np.linalg.norm(v_at, axis=1) *
                                          np.linalg.norm(desired, axis=1) + 1e-300)
    return {"position": np.linalg.norm(at - np.asarray(positions)[:, :2], axis=1),
            "direction_deg": np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))),
            "speed_ratio": np.linalg.norm(v_at, axis=1) / np.linalg.norm(desired, axis=1)}


def path_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Mean distance between two sampled paths (N, 2), (M, 2): the average of the mean
    nearest-sample distances both ways (a symmetric, time-free path distance)."""
    return 0.5 * float(cKDTree(b).query(a)[0].mean() + cKDTree(a).query(b)[0].mean())


__all__ = ["executed_velocity", "point_errors", "path_distance"]
