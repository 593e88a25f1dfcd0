"""From two tracked markers to the arm's Cartesian target (the Dexterous Manipulation thesis,
Sec. 3.3): numpy only.

At t0 the offsets between the base marker (on a table) and the hand marker (on the back of
the demonstrator's hand) are captured:

    P_offset = P_h(t0) − P_b(t0),        Q_offset = Q_h(t0) / Q_b(t0)

and in every later frame

    P_target = P_h − P_b − P_offset,     Q_target = (Q_h / Q_b) / Q_offset

"/" the right division, A / B = A B⁻¹. Q_target becomes ZYX Euler angles E (x, y, z angles
in [−π, π], [−π/2, π/2], [−π, π]: R = Rz(E_z) Ry(E_y) Rx(E_x), Drake's RollPitchYaw), and
both are turned from the camera's frame into the robot's by the fixed rotation

    R = [[0, 0, −1], [0, 1, 0], [1, 0, 0]],    P_target ← R P_target,   E_target ← R E_target.

Rotating the Euler-angle vector by R is what the thesis prints; it is exact for rotations
about one camera axis and a first-order approximation otherwise, which is why the arm's
Cartesian state is expressed the same way: its rotation since the start, as ZYX angles
(``pose_state``). Quaternions are arrays [w, x, y, z].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.common.quaternion import quaternion_conjugate, quaternion_multiply
from mpdrake.common.validation import check_finite

CAMERA_TO_ROBOT = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def _quaternion(q, name: str) -> np.ndarray:
    q = check_finite(q, name, (4,))
    norm = np.linalg.norm(q)
    if not 0.5 < norm < 2.0:
        raise ValueError(f"{name} must be a unit quaternion [w, x, y, z], got norm {norm:.3g}")
    return q / norm


def right_divide(a, b) -> np.ndarray:
    """a / b = a b⁻¹ (unit quaternions: b⁻¹ is b's conjugate)."""
    return quaternion_multiply(a, quaternion_conjugate(b))


def rotation_matrix(q) -> np.ndarray:
    """The rotation matrix of a unit quaternion [w, x, y, z]."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def zyx_euler(R) -> np.ndarray:
    """ZYX Euler angles [E_x, E_y, E_z] of a rotation matrix, R = Rz(E_z) Ry(E_y) Rx(E_x),
    E_y in [−π/2, π/2] (the same convention as Drake's RollPitchYaw)."""
    R = np.asarray(R, float)
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


@dataclass(frozen=True)
class MarkerOffsets:
    """P_offset and Q_offset, captured from the first frame of a demonstration."""

    position: np.ndarray
    rotation: np.ndarray

    @classmethod
    def capture(cls, base_position, base_rotation, hand_position, hand_rotation
                ) -> "MarkerOffsets":
        P_b = check_finite(base_position, "base marker position", (3,))
        P_h = check_finite(hand_position, "hand marker position", (3,))
        Q_b = _quaternion(base_rotation, "base marker rotation")
        Q_h = _quaternion(hand_rotation, "hand marker rotation")
        return cls(P_h - P_b, right_divide(Q_h, Q_b))

    def target(self, base_position, base_rotation, hand_position, hand_rotation,
               camera_to_robot: np.ndarray = CAMERA_TO_ROBOT) -> np.ndarray:
        """[P_target; E_target] (6) in the robot's frame: the hand's motion since t0."""
        P_b = check_finite(base_position, "base marker position", (3,))
        P_h = check_finite(hand_position, "hand marker position", (3,))
        Q_b = _quaternion(base_rotation, "base marker rotation")
        Q_h = _quaternion(hand_rotation, "hand marker rotation")
        P = P_h - P_b - self.position
        Q = right_divide(right_divide(Q_h, Q_b), self.rotation)
        E = zyx_euler(rotation_matrix(Q))
        return np.concatenate([camera_to_robot @ P, camera_to_robot @ E])


def pose_state(position, R_WF, R_WF_start) -> np.ndarray:
    """The arm's Cartesian state in the target's terms: [flange position; ZYX angles of its
    rotation since the start, R_WF R_WF_startᵀ] (6)."""
    return np.concatenate([np.asarray(position, float),
                           zyx_euler(np.asarray(R_WF) @ np.asarray(R_WF_start).T)])
