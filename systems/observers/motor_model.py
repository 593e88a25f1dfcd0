"""A controller's model plant seen from the motors: v = S v_m (couplers), so the motors see
M_m = Sᵀ M S, Sᵀ(C v), Sᵀ g and J S.  The plant Context lives in a cache entry of the block
that uses it, following the block's motor-state input [θ; θ̇] (2 n_m)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import CacheEntry, InputPort, LeafSystem

from mpdrake.common.plant_context import declare_plant_context_cache


def check_coupling(plant, S: np.ndarray, owner: str) -> np.ndarray:
    S = np.asarray(S, dtype=float)
    if S.ndim != 2 or S.shape[0] != plant.num_velocities() or \
            plant.num_positions() != plant.num_velocities():
        raise ValueError(f"{owner}: S must be nv x n_motors for a plant with revolute joints "
                         f"only (nq = nv = {plant.num_velocities()}), got {S.shape}")
    return S


def declare_motor_context_cache(system: LeafSystem, plant, S: np.ndarray,
                                state_input: InputPort, owner: str) -> CacheEntry:
    """A cache entry holding a Context of ``plant`` at q = S θ, v = S θ̇ for the motor state
    [θ; θ̇] on ``state_input`` (or q = S θ alone when the input has n entries); NaN or inf
    on it raises ValueError naming ``owner``."""
    n = S.shape[1]
    positions_only = state_input.size() == n
    def state_map(x):
        return S @ x if positions_only else np.concatenate([S @ x[:n], S @ x[n:]])
    return declare_plant_context_cache(system, plant, state_input, owner,
                                       state_map=state_map, positions_only=positions_only)


def check_vector_input(port: InputPort, context, owner: str) -> np.ndarray:
    value = port.Eval(context)
    if not np.all(np.isfinite(value)):
        raise ValueError(f"{owner} input '{port.get_name()}' must be finite, got NaN/inf at "
                         f"{np.flatnonzero(~np.isfinite(value)).tolist()}")
    return value
