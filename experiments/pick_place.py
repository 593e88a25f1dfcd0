"""The pick-and-place task of seed 001 Fig. 1 on the simulated LWR-4: geometry, timing, and the
demonstration (a joint trajectory, as kinesthetic guiding would record it).

The gripper starts at the object on the table (right of the robot), holds still while it
grasps, lifts the object over a 0.15 m arc to the left, sets it down and releases it. The
demonstration is made by inverse kinematics of the tool centre point (the gripper's
``grasp_frame``) along that path, and shipped as ``data/lwr4_pick_place_demo.csv``
(regenerate with ``python -m mpdrake.experiments.pick_place``).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

PICK = np.array([0.50, -0.35, 0.20])  # m, world position of the grasp frame at the pick
PLACE = np.array([0.50, 0.35, 0.20])  # m, … at the place
LIFT = 0.15  # m, height of the arc between them
T_GRASP, T_MOVE, T_ARRIVE, T_RELEASE, T_END = 0.3, 0.5, 3.5, 3.8, 4.0  # s
GRASP_OFFSET = 0.12  # m, grasp frame along +z of the flange (models/cmp_scene/gripper.sdf)
DEMO_FILE = "data/lwr4_pick_place_demo.csv"


def tcp_path(t: np.ndarray) -> np.ndarray:
    """Grasp-frame positions (T, 3): still until T_MOVE, a minimum-jerk transfer with a
    sin² lift to T_ARRIVE, still after."""
    s = np.clip((np.asarray(t) - T_MOVE) / (T_ARRIVE - T_MOVE), 0.0, 1.0)
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    p = PICK + np.outer(blend, PLACE - PICK)
    p[:, 2] += LIFT * np.sin(np.pi * s) ** 2
    return p


def pick_place_demo() -> tuple[np.ndarray, np.ndarray]:
    """The shipped demonstration: (t (T,), q (T, 7)), 4 s at 500 Hz."""
    with resources.files("mpdrake.experiments").joinpath(DEMO_FILE).open() as f:
        data = np.loadtxt(f, delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1:]


def generate_demonstration(rate: float = 500.0, knots: int = 161) -> tuple[np.ndarray, np.ndarray]:
    """Solve IK for the grasp frame along ``tcp_path`` (pointing down), warm-started from the
    previous knot and kept near it, and interpolate the knots with a C² cubic spline."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import FixedOffsetFrame
    from pydrake.solvers import Solve
    from scipy.interpolate import CubicSpline

    from mpdrake.models import add_lwr4

    plant = MultibodyPlant(0.0)
    arm = add_lwr4(plant)
    flange = plant.GetFrameByName("lwr4_tcp", arm)
    tcp = plant.AddFrame(FixedOffsetFrame("tcp", flange, RigidTransform([0, 0, GRASP_OFFSET])))
    plant.Finalize()
    t_knots = np.linspace(0.0, T_END, knots)
    # Elbow up, wrist over the table: a posture the path stays close to (a small pull keeps
    # the redundant joint from drifting towards a limit).
    posture = np.array([0.0, -0.7, 0.0, 1.5, 0.0, -0.9, 0.0])
    q_prev = np.array([-0.6, -0.7, 0.0, 1.5, 0.0, -0.9, 0.0])  # near the pick
    solutions = []
    for p in tcp_path(t_knots):
        ik = InverseKinematics(plant, with_joint_limits=True)
        ik.AddPositionConstraint(tcp, np.zeros(3), plant.world_frame(), p - 1e-6, p + 1e-6)
        # Only the approach axis is fixed (pointing down): the yaw about it is left to the
        # redundancy, which keeps the wrist away from its limits over the 70 cm transfer.
        ik.AddAngleBetweenVectorsConstraint(plant.world_frame(), [0, 0, -1], tcp, [0, 0, 1],
                                            0.0, 1e-6)
        ik.prog().AddQuadraticErrorCost(np.eye(7), q_prev, ik.q())
        ik.prog().AddQuadraticErrorCost(0.01 * np.eye(7), posture, ik.q())
        ik.prog().SetInitialGuess(ik.q(), q_prev)
        result = Solve(ik.prog())
        if not result.is_success():
            raise RuntimeError(f"IK failed at tcp position {p}")
        q_prev = result.GetSolution(ik.q())
        solutions.append(q_prev)
    t = np.arange(0.0, T_END + 0.5 / rate, 1.0 / rate)
    return t, CubicSpline(t_knots, np.array(solutions), bc_type="clamped")(t)


def _write_demonstration(path: Path) -> None:
    t, q = generate_demonstration()
    header = "t," + ",".join(f"q{i}" for i in range(1, 8))
    np.savetxt(path, np.column_stack([t, q]), delimiter=",", header=header, comments="",
               fmt="%.10f")

if __name__ == "__main__":
    _write_demonstration(Path(__file__).parent / DEMO_FILE)
