"""Forward kinematics of one frame of a MultibodyPlant over a trajectory of joint positions."""

from __future__ import annotations

import numpy as np


def frame_positions(plant, frame, q, context=None, instance=None) -> np.ndarray:
    """(T, n) joint positions → (T, 3) positions of ``frame``'s origin in the world.

    ``q`` holds all of the plant's positions, or those of model ``instance``; ``context`` (a
    context of ``plant``, modified: its positions are left at the last row) defaults to a new
    default context."""
    if context is None:
        context = plant.CreateDefaultContext()
    out = np.empty((len(q), 3))
    for k, qk in enumerate(q):
        if instance is None:
            plant.SetPositions(context, qk)
        else:
            plant.SetPositions(context, instance, qk)
        out[k] = frame.CalcPoseInWorld(context).translation()
    return out


__all__ = ["frame_positions"]
