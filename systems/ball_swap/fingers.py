"""The hand's fixed policy for ball swapping (the Dexterous Manipulation thesis, Sec. 4.1):
sines on the finger joints about a "basic convex" home posture.

    f_i(t) = A_i sin(2π ω t + φ_i)                                     (Sec. 4.1)
    φ_{0,3,6,9} = 0, φ_{1,2} = 0.2π, φ_{4,5} = 0.6π, φ_{7,8} = π, φ_{10,11} = 1.4π
    A_{0,3,6,9} = 0, A_{1,4,7,10} = 30, A_{2,5,8,11} = 20,  ω = 0.25 Hz

Indices 0-11 are the four fingers' three motors (index, middle, ring, little; each j1 yaw,
j2 and j3 pitch, j4 coupled to j3), the thumb still. The thesis gives no unit for A: degrees
(30 rad would be meaningless). The home posture is ours (the thesis names it only): fingers'
j2 45°, j3 30° (so that with the sines no finger opens flatter than 15°
and the cup never opens), the thumb rolled 90° and flexed 100° out of the palm, below its face.

The functions take the hand's motor joint names in its actuation order (``motors``, e.g.
``mpdrake.models.gifu_hand.ACTUATED``), so the method holds no robot model: any hand whose
motors are named ``thumb_j1``…``thumb_j4`` and ``<finger>_j1``…``_j3`` fits.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

OMEGA = 0.25   # Hz
PHASES = np.pi * np.array([0, 0.2, 0.2, 0, 0.6, 0.6, 0, 1.0, 1.0, 0, 1.4, 1.4])
AMPLITUDES_DEG = np.array([0, 30, 20, 0, 30, 20, 0, 30, 20, 0, 30, 20], float)
#: The 12 finger motors in the order of PHASES and AMPLITUDES_DEG.
FINGER_MOTORS = tuple(f"{f}_j{j}" for f in ("index", "middle", "ring", "little")
                      for j in (1, 2, 3))
HOME_DEG = {"thumb_j1": 20.0, "thumb_j2": 40.0, "thumb_j3": 60.0, "thumb_j4": 15.0,
            **{f"{f}_j{j}": v for f in ("index", "middle", "ring", "little")
               for j, v in ((1, 0.0), (2, 45.0), (3, 30.0))}}


def _check_motors(motors: Sequence[str]) -> tuple[str, ...]:
    motors = tuple(motors)
    unknown = [name for name in motors if name not in HOME_DEG]
    missing = [name for name in FINGER_MOTORS if name not in motors]
    if unknown or missing or len(set(motors)) != len(motors):
        raise ValueError(f"motors must name the hand's motors once each among {sorted(HOME_DEG)}"
                         f" (unknown: {unknown}, missing fingers: {missing}), got {motors}")
    return motors


def finger_columns(motors: Sequence[str]) -> np.ndarray:
    """The columns of the 12 finger motors (FINGER_MOTORS' order) among ``motors``."""
    motors = _check_motors(motors)
    return np.array([motors.index(name) for name in FINGER_MOTORS])


def hand_home(motors: Sequence[str]) -> np.ndarray:
    """The basic convex posture: the motor angles (rad) in the order of ``motors``."""
    return np.radians([HOME_DEG[name] for name in _check_motors(motors)])


def finger_sines(t, omega: float = OMEGA, *, motors: Sequence[str],
                 home: np.ndarray | None = None,
                 paused: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The motors' angles and velocities (T × len(motors) each) at times ``t``: home plus
    f_i(τ) on the 12 finger motors, τ the hand's own clock. ``motors``: the hand's motor
    joint names in its actuation order. ``paused`` (T booleans) stops that clock (the
    replays' resets: "the hand is paused"), so τ = ∫ (1 − paused) dt."""
    motors = tuple(motors)
    columns = finger_columns(motors)
    t = np.asarray(t, float).ravel()
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise ValueError("t must be finite and non-decreasing")
    if not (np.isfinite(omega) and omega > 0):
        raise ValueError(f"omega must be > 0 Hz, got {omega}")
    running = np.ones_like(t) if paused is None else 1.0 - np.asarray(paused, float).ravel()
    if running.shape != t.shape:
        raise ValueError("paused must have one entry per time")
    tau = np.concatenate([[0.0], np.cumsum(np.diff(t) * running[1:])]) + t[0] * running[0]
    home = hand_home(motors) if home is None else np.asarray(home, float)
    if home.shape != (len(motors),):
        raise ValueError(f"home must have one angle per motor ({len(motors)}), "
                         f"got shape {home.shape}")
    q = np.tile(home, (t.size, 1))
    v = np.zeros_like(q)
    A = np.radians(AMPLITUDES_DEG)
    arg = 2 * np.pi * omega * tau[:, None] + PHASES
    q[:, columns] += A * np.sin(arg)
    v[:, columns] = A * 2 * np.pi * omega * np.cos(arg) * running[:, None]
    return q, v
