"""Baxter's right arm on a fixed torso as a Drake ``MultibodyPlant`` (``make_baxter_plant``).

The arm is written as URDF text from the published tables of ``description`` and parsed by
Drake, so joint frames follow the URDF exactly (joint i rotates about +z of its frame, posed
by xyz/rpy in the parent link). The world frame is Baxter's ``base`` (= torso) frame: x
forward, y to the robot's left, z up. The torso and pedestal are visual boxes welded to the
world (they carry no dynamics: the arm is welded at its mount). No collision geometry: the
experiments here do not touch anything.

Each joint gets a SAP PD-controlled actuator (``JointActuator.set_controller_gains``,
discrete plants only) so that a joint servo is the plant's implicit PD on its
``desired_state`` input, with gravity compensation added on the ``actuation`` input.

``baxter_robot()`` is the arm as a ``RobotDescription`` (the URDF text, welded by its torso),
the kind of description every world builder takes; ``make_baxter_plant`` builds from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder

from mpdrake.common.validation import check_plant_time_step

from ..dynamics_errors import DynamicsErrors
from ..robot import RobotDescription
from .description import (BAXTER_JOINTS, BAXTER_LINKS, HAND_OFFSET, RIGHT_ARM_MOUNT,
                          baxter_home_position)

__all__ = ["BAXTER_MODEL_NAME", "BaxterPlant", "SERVO_GAINS", "baxter_urdf",
           "baxter_robot", "make_baxter_plant"]

BAXTER_MODEL_NAME = "baxter"

#: The joint servos' PD gains (N m/rad, N m s/rad): assumed, about 30-50 rad/s of bandwidth on
#: the shoulder/elbow's ~0.5 kg m² and the wrist's ~0.02 kg m² (Baxter's own joint
#: controller gains are not published).
SERVO_GAINS = ((1500.0, 80.0),) * 4 + ((100.0, 4.0),) * 3

_RED, _GREY = "0.5 0.1 0.1 1", "0.25 0.25 0.28 1"


def _v(values) -> str:
    return " ".join(repr(float(x)) for x in values)


def _link(link, color: str) -> str:
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia
    length, radius, z = link.cylinder
    return (f'<link name="{link.name}"><inertial><origin xyz="{_v(link.com)}" rpy="0 0 0"/>'
            f'<mass value="{link.mass!r}"/><inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" '
            f'iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/></inertial>'
            f'<visual><origin xyz="0 0 {z!r}" rpy="0 0 0"/><geometry><cylinder '
            f'length="{length!r}" radius="{radius!r}"/></geometry><material name="c_{link.name}">'
            f'<color rgba="{color}"/></material></visual></link>\n')


def baxter_urdf() -> str:
    """The URDF text of the right arm on its torso (links, joints and visuals)."""
    parts = ['<?xml version="1.0"?>\n<robot name="baxter">\n',
             '<link name="torso"><visual><origin xyz="-0.06 0 0.25" rpy="0 0 0"/><geometry>'
             f'<box size="0.35 0.38 0.75"/></geometry><material name="torso"><color '
             f'rgba="{_GREY}"/></material></visual><visual><origin xyz="-0.04 0 -0.55" '
             'rpy="0 0 0"/><geometry><box size="0.5 0.5 0.7"/></geometry></visual></link>\n',
             '<link name="right_arm_mount"/>\n',
             f'<joint name="right_torso_arm_mount" type="fixed"><parent link="torso"/>'
             f'<child link="right_arm_mount"/><origin xyz="{_v(RIGHT_ARM_MOUNT[0])}" '
             f'rpy="{_v(RIGHT_ARM_MOUNT[1])}"/></joint>\n']
    parent = "right_arm_mount"
    for k, (joint, link) in enumerate(zip(BAXTER_JOINTS, BAXTER_LINKS)):
        parts.append(_link(link, _RED if k % 2 == 0 else _GREY))
        parts.append(
            f'<joint name="{joint.name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{link.name}"/><origin xyz="{_v(joint.xyz)}" rpy="{_v(joint.rpy)}"/>'
            f'<axis xyz="0 0 1"/><limit lower="{joint.lower!r}" upper="{joint.upper!r}" '
            f'velocity="{joint.velocity!r}" effort="{joint.effort!r}"/>'
            f'<dynamics damping="{joint.damping!r}"/></joint>\n'
            f'<transmission type="SimpleTransmission" name="{joint.name}_tr">'
            f'<actuator name="{joint.name}_motor"/><joint name="{joint.name}"/>'
            f'<mechanicalReduction>1</mechanicalReduction></transmission>\n')
        parent = link.name
    hand = BAXTER_LINKS[-1]
    parts.append(_link(hand, _GREY))
    parts.append(f'<joint name="right_hand" type="fixed"><parent link="{parent}"/>'
                 f'<child link="{hand.name}"/><origin xyz="0 0 {HAND_OFFSET!r}" rpy="0 0 0"/>'
                 '</joint>\n</robot>\n')
    return "".join(parts)


def baxter_robot(*, errors: DynamicsErrors | None = None) -> RobotDescription:
    """Baxter's right arm as a ``RobotDescription``: the URDF text of :func:`baxter_urdf`
    (its transmissions give the 7 actuators, with the URDF's effort limits), the torso
    welded at the world origin, tool frame ``right_hand`` (the flange), home
    ``baxter_home_position()``; ``errors``: what the controller's model gets wrong."""
    return RobotDescription(
        name=BAXTER_MODEL_NAME, text=baxter_urdf(), file_type="urdf", base="torso",
        actuated=tuple(j.name for j in BAXTER_JOINTS), tool_frame="right_hand",
        home=tuple(float(q) for q in baxter_home_position()), errors=errors)


@dataclass(frozen=True)
class BaxterPlant:
    """What :func:`make_baxter_plant` built."""

    plant: MultibodyPlant
    arm: ModelInstanceIndex
    #: The hand frame (``right_hand``, the flange), the tool point of the experiments.
    hand: Frame
    scene_graph: SceneGraph | None


def make_baxter_plant(*, time_step: float = 0.0, builder: DiagramBuilder | None = None,
                      servo: bool = True) -> BaxterPlant:
    """Baxter's right arm welded at its torso mount, the torso at the world origin.

    ``time_step`` 0: a continuous plant (a controller's model, e.g. for gravity compensation
    or differential IK); > 0: the simulated (discrete, SAP) arm, whose actuators are PD
    servos with ``SERVO_GAINS`` when ``servo`` (drive them through
    ``plant.get_desired_state_input_port(arm)``). ``builder``: add the plant with a
    ``SceneGraph`` (for visualisation); None makes a stand-alone plant."""
    time_step = check_plant_time_step(time_step, "make_baxter_plant")
    built = baxter_robot().build(time_step=time_step, builder=builder, finalize=False)
    plant, arm, scene_graph = built.plant, built.instance, built.scene_graph
    if time_step > 0:  # the PD-controlled actuators are SAP's
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    if servo and time_step > 0:
        for joint, (p, d) in zip(BAXTER_JOINTS, SERVO_GAINS):
            actuator = plant.GetJointActuatorByName(f"{joint.name}_motor", arm)
            actuator.set_controller_gains(PdControllerGains(p=p, d=d))
    plant.Finalize()
    return BaxterPlant(plant, arm, plant.GetFrameByName("right_hand", arm), scene_graph)


def hand_position(plant: MultibodyPlant, context, q: np.ndarray) -> np.ndarray:
    """The hand frame's origin in the world at joint positions q (sets q on ``context``)."""
    plant.SetPositions(context, q)
    return plant.GetFrameByName("right_hand").CalcPoseInWorld(context).translation()
