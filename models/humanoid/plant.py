"""The humanoid as a MultibodyPlant: torso, two arms, hands and the box on its two bushings
(``make_dual_arm_plant``), and one arm alone as a controller's model (``arm_model_plant``)."""

from __future__ import annotations

import functools

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, Capsule, CollisionFilterDeclaration, SceneGraph, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, CoulombFriction,
                                     MultibodyPlant)
from pydrake.multibody.tree import (FixedOffsetFrame, Frame, LinearBushingRollPitchYaw,
                                    ModelInstanceIndex, RevoluteJoint, RigidBody,
                                    RotationalInertia, SpatialInertia)
from pydrake.systems.framework import DiagramBuilder

from mpdrake.common.validation import check_plant_time_step

from ..robot import RobotDescription

from .description import (ARM_JOINTS, CB_I_HEIGHT, SIDES, _R_W_RIGHT_PALM_HOME,
                          HumanoidDescription, _axis, _check_side, _mirror, _palm_in_hand,
                          _shoulder_in_torso, box_pose_at_home, home_positions,
                          wrist_rotation)

@dataclass(frozen=True)
class DualArmPlant:
    """What :func:`make_dual_arm_plant` built: the plant and handles to its parts."""

    plant: MultibodyPlant
    #: The ``SceneGraph`` the plant is registered with, or None without a builder.
    scene_graph: SceneGraph | None
    torso: ModelInstanceIndex
    right_arm: ModelInstanceIndex
    left_arm: ModelInstanceIndex
    #: The box's model instance, or None with ``description.box`` False.
    box: ModelInstanceIndex | None
    right_palm: Frame
    left_palm: Frame
    #: (right, left) hand-box bushings, frame A = palm, frame C = handle; () without a box.
    bushings: tuple[LinearBushingRollPitchYaw, ...]
    description: HumanoidDescription

    def arm(self, side: str) -> ModelInstanceIndex:
        """The model instance of the ``"right"`` or ``"left"`` arm."""
        _check_side(side)
        return self.right_arm if side == "right" else self.left_arm

    def palm(self, side: str) -> Frame:
        """The palm frame of the ``"right"`` or ``"left"`` hand."""
        _check_side(side)
        return self.right_palm if side == "right" else self.left_palm


_GREY, _ORANGE, _DARK, _BROWN = ([0.6, 0.6, 0.65, 1.0], [0.9, 0.55, 0.2, 1.0],
                                 [0.25, 0.25, 0.3, 1.0], [0.6, 0.4, 0.2, 1.0])
_FRICTION = CoulombFriction(0.5, 0.5)


def _add_geometry(plant: MultibodyPlant, body: RigidBody, X_BG: RigidTransform, shape,
                  color, *, collision: bool = True, name: str | None = None) -> None:
    if not plant.geometry_source_is_registered():
        return
    name = body.name() if name is None else name
    plant.RegisterVisualGeometry(body, X_BG, shape, f"{name}_visual", np.array(color))
    if collision:
        plant.RegisterCollisionGeometry(body, X_BG, shape, f"{name}_collision", _FRICTION)


def _segment_inertia(mass: float, length: float, com: float, gyration: float,
                     radius: float) -> SpatialInertia:
    """A segment hanging along -z from its proximal joint at the body origin.

    Transverse moments m (ρ L)² from the table's radius of gyration ρ·L; the axial moment
    of a solid cylinder, m r²/2 (the tables give only the transverse radius).
    """
    transverse = mass * (gyration * length) ** 2
    axial = mass * radius ** 2 / 2
    return SpatialInertia.MakeFromCentralInertia(
        mass, [0.0, 0.0, -com * length], RotationalInertia(transverse, transverse, axial))


def _add_torso(plant: MultibodyPlant, d: HumanoidDescription) -> tuple[ModelInstanceIndex,
                                                                        RigidBody]:
    torso = plant.AddModelInstance("torso")
    size = [d.torso_depth, d.shoulder_width - 2 * d.upper_arm_radius, d.trunk_length]
    body = plant.AddRigidBody("torso", torso, SpatialInertia.SolidBoxWithMass(
        d.torso_mass, *size).Shift([0.0, 0.0, -d.trunk_length / 2]))
    plant.WeldFrames(plant.world_frame(), body.body_frame(),
                     RigidTransform([0.0, 0.0, d.hip_height]))
    _add_geometry(plant, body, RigidTransform([0.0, 0.0, d.trunk_length / 2]), Box(*size),
                  _GREY)
    head = 0.065 * CB_I_HEIGHT  # a head of 0.13 H (Drillis and Contini 1966); visual only
    _add_geometry(plant, body, RigidTransform([0.0, 0.0, d.trunk_length + 0.06 + head]),
                  Sphere(head), _GREY, collision=False,
                  name="head")
    return torso, body


def _add_arm(plant: MultibodyPlant, d: HumanoidDescription, side: str,
             torso: RigidBody) -> tuple[ModelInstanceIndex, Frame, list[RigidBody]]:
    """Add one arm: two massless gimbal links, upper arm, forearm, hand, palm frame."""
    instance = plant.AddModelInstance(f"{side}_arm")
    shoulder = plant.AddFrame(FixedOffsetFrame(
        f"{side}_shoulder", torso.body_frame(), RigidTransform(_shoulder_in_torso(d, side))))
    limits = dict(zip(ARM_JOINTS, d.joint_limits()))

    # Bodies along the chain; body frames sit on the proximal joint, aligned with the world
    # at q = 0.  The shoulder's three axes meet, so the first two links carry no mass.
    massless = SpatialInertia.Zero()
    links = [
        plant.AddRigidBody(f"{side}_shoulder_sfe_link", instance, massless),
        plant.AddRigidBody(f"{side}_shoulder_saa_link", instance, massless),
        plant.AddRigidBody(f"{side}_upper_arm", instance, _segment_inertia(
            d.upper_arm_mass, d.upper_arm_length, d.upper_arm_com, d.upper_arm_gyration,
            d.upper_arm_radius)),
        plant.AddRigidBody(f"{side}_forearm", instance, _segment_inertia(
            d.forearm_mass, d.forearm_length, d.forearm_com, d.forearm_gyration,
            d.forearm_radius)),
    ]
    parents = [shoulder, links[0].body_frame(), links[1].body_frame(),
               plant.AddFrame(FixedOffsetFrame(f"{side}_elbow", links[2].body_frame(),
                                               RigidTransform([0.0, 0.0,
                                                               -d.upper_arm_length])))]
    for joint, parent, child in zip(ARM_JOINTS, parents, links):
        lower, upper = limits[joint]
        added = plant.AddJoint(RevoluteJoint(f"{side}_{joint}", parent, child.body_frame(),
                                             _axis(side, joint), lower, upper))
        plant.AddJointActuator(f"{side}_{joint}", added)

    # The hand: a uniform plate from the wrist along its x, palm face at +z.
    hand = plant.AddRigidBody(f"{side}_hand", instance, SpatialInertia.SolidBoxWithMass(
        d.hand_mass, d.hand_length, d.hand_breadth, d.hand_thickness).Shift(
            [-d.hand_length / 2, 0.0, 0.0]))
    wrist = RigidTransform(wrist_rotation(d, side), [0.0, 0.0, -d.forearm_length])
    plant.WeldFrames(links[3].body_frame(), hand.body_frame(), wrist)
    palm = plant.AddFrame(FixedOffsetFrame(f"{side}_palm", hand.body_frame(),
                                           RigidTransform(_palm_in_hand(d))))

    upper_arm, forearm = links[2], links[3]
    _add_geometry(plant, upper_arm, RigidTransform([0.0, 0.0, -d.upper_arm_length / 2]),
                  Capsule(d.upper_arm_radius, d.upper_arm_length), _ORANGE)
    _add_geometry(plant, forearm, RigidTransform([0.0, 0.0, -d.forearm_length / 2]),
                  Capsule(d.forearm_radius, d.forearm_length), _ORANGE)
    _add_geometry(plant, hand, RigidTransform([d.hand_length / 2, 0.0, 0.0]),
                  Box(d.hand_length, d.hand_breadth, d.hand_thickness), _DARK)

    for joint, angle in zip(ARM_JOINTS, home_positions(d)):
        plant.GetJointByName(f"{side}_{joint}", instance).set_default_angle(angle)
    return instance, palm, [upper_arm, forearm, hand]


def _add_box(plant: MultibodyPlant, d: HumanoidDescription, palms: dict[str, Frame]
             ) -> tuple[ModelInstanceIndex, RigidBody, tuple[LinearBushingRollPitchYaw, ...]]:
    instance = plant.AddModelInstance("box")
    body = plant.AddRigidBody("box", instance, SpatialInertia.SolidBoxWithMass(
        d.box_mass, d.box_depth, d.box_width, d.box_height))
    _add_geometry(plant, body, RigidTransform(), Box(d.box_depth, d.box_width, d.box_height),
                  _BROWN)
    plant.SetDefaultFloatingBaseBodyPose(body, box_pose_at_home(d))
    bushings = []
    for side in SIDES:
        S = _mirror(side)
        # The handle is the palm's partner: the centre of the side face, z into the box,
        # x forward, so that it coincides with the palm frame at HOME.
        handle = plant.AddFrame(FixedOffsetFrame(
            f"box_{side}_handle", body.body_frame(),
            RigidTransform(RotationMatrix(S @ _R_W_RIGHT_PALM_HOME @ S),
                           S @ [0.0, -d.box_width / 2, 0.0])))
        bushings.append(plant.AddForceElement(LinearBushingRollPitchYaw(
            palms[side], handle,
            [d.bushing_torque_stiffness] * 3, [d.bushing_torque_damping] * 3,
            [d.bushing_force_stiffness] * 3, [d.bushing_force_damping] * 3)))
    return instance, body, tuple(bushings)


def _exclude_collisions(plant: MultibodyPlant, scene_graph: SceneGraph,
                        torso: RigidBody, arms: dict[str, list[RigidBody]],
                        box: RigidBody | None) -> None:
    """Filter the contacts the model does not mean: an arm with itself and the torso (the
    shoulder sits inside the trunk's block), and the box with the arms (the bushings are
    the grip).  Left arm against right arm, and the box against the torso, still collide."""
    manager = scene_graph.collision_filter_manager()
    for side in SIDES:
        manager.Apply(CollisionFilterDeclaration().ExcludeWithin(
            plant.CollectRegisteredGeometries([torso, *arms[side]])))
    if box is not None:
        arm_bodies = [body for side in SIDES for body in arms[side]]
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(
            plant.CollectRegisteredGeometries([box]),
            plant.CollectRegisteredGeometries(arm_bodies)))


def make_dual_arm_plant(description: HumanoidDescription = HumanoidDescription(), *,
                        time_step: float = 1e-3, builder: DiagramBuilder | None = None,
                        finalize: bool = True) -> DualArmPlant:
    """Build the humanoid upper body, and the box held by both hands, as one plant.

    Added in this order: torso (welded at hip height), right arm, left arm, box and its two
    bushings (right, left).  Default positions are :func:`home_positions` for both arms
    and :func:`box_pose_at_home` for the box, so a default context starts with the box
    held and the bushings relaxed.

    Args:
        description: every length, mass, limit and constant of the model.
        time_step: > 0 [s] for a discrete plant (the simulated world, 1 kHz by default), 0
            for a continuous one.
        builder: a ``DiagramBuilder`` to add the plant to together with a new
            ``SceneGraph`` (geometry and contact registered, unwanted contacts filtered);
            None makes a stand-alone plant without geometry.
        finalize: finalize the plant.  Pass False to add more first, then call
            ``plant.Finalize()`` yourself.

    Returns:
        :class:`DualArmPlant`.

    Raises:
        TypeError: ``description`` is not a :class:`HumanoidDescription`, or ``time_step``
            is not a real number.
        ValueError: ``time_step`` is negative or not finite.
    """
    if not isinstance(description, HumanoidDescription):
        raise TypeError("make_dual_arm_plant(): description must be a HumanoidDescription, "
                        f"got {type(description).__name__}")
    time_step = check_plant_time_step(time_step, "make_dual_arm_plant")
    if builder is None:
        plant, scene_graph = MultibodyPlant(time_step=time_step), None
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
    torso, torso_body = _add_torso(plant, description)
    instances, palms, segments = {}, {}, {}
    for side in SIDES:
        instances[side], palms[side], segments[side] = _add_arm(
            plant, description, side, torso_body)
    box = box_body = None
    bushings: tuple[LinearBushingRollPitchYaw, ...] = ()
    if description.box:
        box, box_body, bushings = _add_box(plant, description, palms)
    if scene_graph is not None:
        _exclude_collisions(plant, scene_graph, torso_body, segments, box_body)
    if finalize:
        plant.Finalize()
    return DualArmPlant(plant, scene_graph, torso, instances["right"], instances["left"], box,
                        palms["right"], palms["left"], bushings, description)


def arm_model_plant(description: HumanoidDescription = HumanoidDescription(),
                    side: str = "right") -> MultibodyPlant:
    """A controller's model of one arm: torso (welded) and that arm, no box, continuous.

    Its 4 positions are the arm's, in the order of :data:`ARM_JOINTS`, so it serves
    ``InverseDynamicsController(model, kp, ki, kd, ...)`` for that arm of
    :func:`make_dual_arm_plant`'s plant, whose bodies it repeats exactly.  The held box is
    not in the model: its weight reaches the arm as a disturbance through the bushing.

    Raises:
        TypeError: ``description`` is not a :class:`HumanoidDescription`.
        ValueError: ``side`` is neither ``"right"`` nor ``"left"``.
    """
    return humanoid_arm_robot(description, side).build().plant


def _add_torso_and_arm(d: HumanoidDescription, side: str, plant, parser) -> ModelInstanceIndex:
    _, torso_body = _add_torso(plant, d)
    return _add_arm(plant, d, side, torso_body)[0]


def humanoid_arm_robot(description: HumanoidDescription = HumanoidDescription(),
                       side: str = "right") -> RobotDescription:
    """One arm of the humanoid on its welded torso as a
    :class:`~mpdrake.models.robot.RobotDescription` (built in code; its 4 actuated joints in
    the order of :data:`ARM_JOINTS`, tool frame the palm): what :func:`arm_model_plant`
    builds, and what any arm builder of the library takes.

    Raises:
        TypeError: ``description`` is not a :class:`HumanoidDescription`.
        ValueError: ``side`` is neither ``"right"`` nor ``"left"``.
    """
    if not isinstance(description, HumanoidDescription):
        raise TypeError("humanoid_arm_robot(): description must be a HumanoidDescription, "
                        f"got {type(description).__name__}")
    _check_side(side)
    return RobotDescription(name=f"{side}_arm",
                            add_model=functools.partial(_add_torso_and_arm, description, side),
                            tool_frame=f"{side}_palm",
                            home=tuple(home_positions(description)))


# --- force "sensor" --------------------------------------------------------------------------
