"""Robots the project never modelled, from the robot-description package that the test extra
installs from PyPI (``example-robot-data``: its wheel ships the URDFs and meshes; nothing is
downloaded at run time). Each function returns a loaded ``RobotDescription``.

* ``panda()``: Franka Emika Panda, 7 revolute joints (STL collision meshes, no transmissions;
  the two finger joints, one a mimic of the other, locked open);
* ``ur5()``: Universal Robots UR5, 6 joints (STL collision meshes, welded to the world by the
  file itself);
* ``kinova()``: Kinova Jaco 2 (j2s6s200), 6 joints (COLLADA collision meshes, a material
  defined twice);
* ``allegro()``: Wonik Allegro right hand, 16 joints in 4 fingers (non-physical inertias,
  URDF joint friction Drake ignores).
"""

from __future__ import annotations

import functools
import importlib.metadata
import warnings
from pathlib import Path

from mpdrake.models import RobotLoadWarning, load_robot

PACKAGE = "example-robot-data"


@functools.cache
def share() -> Path:
    """The package's ``share/example-robot-data`` folder (the ``package://`` root)."""
    distribution = importlib.metadata.distribution(PACKAGE)
    urdf = next(f for f in distribution.files if str(f).endswith("panda.urdf"))
    return Path(distribution.locate_file(urdf)).parents[3]


def path(relative: str) -> Path:
    return share() / "robots" / relative


def packages() -> dict:
    return {PACKAGE: share()}


@functools.cache
def panda():
    return load_robot(path("panda_description/urdf/panda.urdf"), package_paths=packages(),
                      locked={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04},
                      tool_frame="panda_hand_tcp",
                      home=(0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8))


@functools.cache
def ur5():
    return load_robot(path("ur_description/urdf/ur5_robot.urdf"), package_paths=packages(),
                      tool_frame="tool0", home=(0.0, -1.2, 1.4, -1.8, -1.57, 0.0))


@functools.cache
def kinova():
    # Home: Kinova's "home position" of the Jaco 2 arms (kinova-ros: 4.80, 2.92, 1.00, 4.20,
    # 1.44, 1.32 rad); the all-zero pose of this file puts its links into each other.
    return load_robot(path("kinova_description/robots/kinova.urdf"), package_paths=packages(),
                      tool_frame="j2s6s200_end_effector",
                      home=(4.80, 2.92, 1.00, 4.20, 1.44, 1.32))


#: The Allegro hand's fingertip frames (the ``*_tip`` links), index, middle, ring, thumb.
ALLEGRO_TIPS = ("link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip")


@functools.cache
def allegro():
    with warnings.catch_warnings():  # its inertias are repaired, as the loader warns
        warnings.simplefilter("ignore", RobotLoadWarning)
        return load_robot(path("allegro_hand_description/urdf/allegro_right_hand.urdf"),
                          package_paths=packages(), tips=ALLEGRO_TIPS)


def lift_demo(robot, duration: float = 1.5, samples: int = 751, swing: float = 0.4,
              lift: float = 0.3):
    """A minimum-jerk joint movement from the robot's home that swings its first joint by
    ``swing`` rad and raises the tool: the two joints whose motion raises the tool most
    (by a finite-difference Jacobian at home) move ``lift`` rad each, signed to go up.
    Returns (t (T,), q (T, n))."""
    import numpy as np
    model = robot.model()
    plant, frame = model.plant, model.tool_frame
    context = plant.CreateDefaultContext()
    home = model.home()

    def height(q):
        plant.SetPositions(context, q)
        return frame.CalcPoseInWorld(context).translation()[2]

    dz = np.array([height(home + 1e-4 * e) - height(home) for e in np.eye(model.n_dof)])
    dz[0] = 0.0  # the swing joint
    delta = np.zeros(model.n_dof)
    delta[0] = swing
    for k in np.argsort(-np.abs(dz))[:2]:
        delta[k] = lift * np.sign(dz[k])
    t = np.linspace(0.0, duration, samples)
    s = t / duration
    return t, home + (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)[:, None] * delta


def tool_error(robot, q, q_desired):
    """The largest distance [m] between the tool centre points at ``q`` and ``q_desired``
    (rows of joint positions), by forward kinematics on the robot's nominal model."""
    import numpy as np
    model = robot.model()
    plant, frame = model.plant, model.tool_frame
    context = plant.CreateDefaultContext()
    out = 0.0
    for a, b in zip(q, q_desired):
        plant.SetPositions(context, a)
        x = frame.CalcPoseInWorld(context).translation()
        plant.SetPositions(context, b)
        out = max(out, float(np.linalg.norm(x - frame.CalcPoseInWorld(context).translation())))
    return out
