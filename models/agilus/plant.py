"""The KR 6 R900 sixx as a MultibodyPlant built with the plant's API (``make_agilus_plant``):
six revolute joints with KUKA's kinematics and limits, position-controlled by SAP's implicit
PD on every actuator (the KUKA controller's servo), gravity compensated by the same plant."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.geometry import Cylinder, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (FixedOffsetFrame, Frame, ModelInstanceIndex,
                                    PdControllerGains, RevoluteJoint, RigidBody,
                                    RotationalInertia, SpatialInertia)
from pydrake.systems.framework import DiagramBuilder

from mpdrake.common.validation import check_plant_time_step

from ..robot import RobotDescription
from .description import AXES, JOINTS, LINK_SHAPES, ORIGINS, AgilusDescription

_ORANGE, _GREY = [0.95, 0.45, 0.05, 1.0], [0.3, 0.3, 0.32, 1.0]
# A cylinder's axis is its z; these turn z onto the named axis of the link frame.
_AXIS_ROTATION = {"x": RotationMatrix.MakeYRotation(np.pi / 2),
                  "y": RotationMatrix.MakeXRotation(np.pi / 2), "z": RotationMatrix()}


@dataclass(frozen=True)
class AgilusPlant:
    """What :func:`make_agilus_plant` built."""

    plant: MultibodyPlant
    #: The ``SceneGraph`` the plant is registered with, or None without a builder.
    scene_graph: SceneGraph | None
    arm: ModelInstanceIndex
    #: KUKA's $FLANGE: at the end of link 6, z out of the flange, x along the robot's at home.
    flange: Frame
    description: AgilusDescription
    #: What ``add_payload`` returned (e.g. a hand and objects mounted on the flange), or None.
    payload: object = None

    @property
    def joints(self) -> list[RevoluteJoint]:
        return [self.plant.GetJointByName(name, self.arm) for name in JOINTS]


def _cylinder_inertia(mass: float, radius: float, length: float, axis: str, com
                      ) -> SpatialInertia:
    axial, transverse = mass * radius ** 2 / 2, mass * (3 * radius ** 2 + length ** 2) / 12
    moments = {"x": (axial, transverse, transverse), "y": (transverse, axial, transverse),
               "z": (transverse, transverse, axial)}[axis]
    return SpatialInertia.MakeFromCentralInertia(mass, np.asarray(com, float),
                                                 RotationalInertia(*moments))


def add_agilus(plant: MultibodyPlant, description: AgilusDescription = AgilusDescription(),
               *, X_WB: RigidTransform | None = None, name: str = "agilus"
               ) -> tuple[ModelInstanceIndex, Frame]:
    """Add the arm (base welded at ``X_WB``, default the world origin) to ``plant`` before
    ``Finalize``; returns its model instance and its flange frame. Each joint has an actuator
    with the servo's PD gains (used by SAP when the plant is discrete and its
    ``desired_state`` input is connected), effort limits and position and velocity limits."""
    arm = plant.AddModelInstance(name)
    base = plant.AddRigidBody("base", arm, SpatialInertia.MakeFromCentralInertia(
        description.base_mass, [0.0, 0.0, 0.15], RotationalInertia(0.3, 0.3, 0.2)))
    plant.WeldFrames(plant.world_frame(), base.body_frame(),
                     RigidTransform() if X_WB is None else X_WB)
    geometry = plant.geometry_source_is_registered()
    if geometry:
        plant.RegisterVisualGeometry(base, RigidTransform([0, 0, 0.1]), Cylinder(0.12, 0.2),
                                     "base_visual", np.array(_GREY))
    kp, kd = description.servo_gains
    lower, upper = description.position_limits
    speeds = description.velocity_limits
    parent: RigidBody = base
    for i, joint_name in enumerate(JOINTS):
        com, axis, length = LINK_SHAPES[i]
        body = plant.AddRigidBody(f"link_{i + 1}", arm, _cylinder_inertia(
            description.masses[i], description.radii[i], length, axis, com))
        if geometry:
            X_BG = RigidTransform(_AXIS_ROTATION[axis], com)
            plant.RegisterVisualGeometry(body, X_BG, Cylinder(description.radii[i], length),
                                         f"link_{i + 1}_visual", np.array(_ORANGE))
        frame = plant.AddFrame(FixedOffsetFrame(f"{joint_name}_parent", parent.body_frame(),
                                                RigidTransform(ORIGINS[i])))
        joint = plant.AddJoint(RevoluteJoint(joint_name, frame, body.body_frame(), AXES[i],
                                             description.joint_damping))
        joint.set_position_limits([lower[i]], [upper[i]])
        joint.set_velocity_limits([-speeds[i]], [speeds[i]])
        joint.set_default_angle(description.home[i])
        actuator = plant.AddJointActuator(joint_name, joint, description.effort_limits[i])
        actuator.set_controller_gains(PdControllerGains(p=kp[i], d=kd[i]))
        parent = body
    flange = plant.AddFrame(FixedOffsetFrame(
        "flange", parent.body_frame(), RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2),
                                                      [0.0, 0.0, 0.0])))
    return arm, flange


def _add_agilus_model(description: AgilusDescription, plant, parser) -> ModelInstanceIndex:
    return add_agilus(plant, description)[0]


def agilus_robot(description: AgilusDescription = AgilusDescription()) -> RobotDescription:
    """The KR AGILUS as a :class:`~mpdrake.models.robot.RobotDescription` (built in code by
    ``add_agilus``, which welds its base and gives every actuator the servo's PD gains),
    its tool frame KUKA's $FLANGE, home ``description.home``."""
    return RobotDescription(name="agilus",
                            add_model=functools.partial(_add_agilus_model, description),
                            actuated=JOINTS, tool_frame="flange",
                            home=tuple(description.home))


def make_agilus_plant(description: AgilusDescription = AgilusDescription(), *,
                      time_step: float = 1e-3, builder: DiagramBuilder | None = None,
                      add_payload: Callable | None = None, load: SpatialInertia | None = None
                      ) -> AgilusPlant:
    """The arm in a finalized plant: with ``builder``, registered with a SceneGraph in
    it (for visualisation and contact); without, a bare plant (a controller's model).
    ``time_step`` > 0 (SAP, the default 1 ms) is what the servo's implicit PD needs.

    ``add_payload(plant, flange, scene_graph)``, called before ``Finalize``, mounts what the
    arm carries (a hand, objects); its return value is kept as ``payload``. ``load``: a
    rigid load welded to the flange instead (KUKA's load data: mass, centre of mass and
    inertia about it in the flange frame), for a controller's model of the loaded arm."""
    time_step = check_plant_time_step(time_step, "make_agilus_plant")
    built = agilus_robot(description).build(time_step=time_step, builder=builder,
                                            finalize=False)
    plant, scene_graph, arm = built.plant, built.scene_graph, built.instance
    flange = plant.GetFrameByName("flange", arm)
    payload = None
    if load is not None:
        body = plant.AddRigidBody("load", arm, load)
        plant.WeldFrames(flange, body.body_frame(), RigidTransform())
    if add_payload is not None:
        payload = add_payload(plant, flange, scene_graph)
    plant.Finalize()
    return AgilusPlant(plant, scene_graph, arm, flange, description, payload)
