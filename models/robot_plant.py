"""Building a :class:`~mpdrake.models.robot.RobotDescription` into a ``MultibodyPlant``.

The steps, each the way Drake supports it (``DESIGN.md``): parse the prepared text (or call
the description's ``add_model``), weld the base, replace each locked joint by a weld at its
position (``RemoveJoint`` + ``WeldFrames``), follow URDF mimic tags with coupler constraints
where the plant can (discrete SAP; a continuous model keeps the follower as a free joint and
``RobotPlant.S`` says how it moves), add one actuator per actuated joint when the file has
none (no ``<transmission>``), with the file's effort limit, set the motors' reflected inertia,
weld payload point masses and attached robots to their frames.
"""

from __future__ import annotations

import contextlib
import logging
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, DiscreteContactApproximation,
                                     MultibodyPlant)
from pydrake.multibody.tree import (Frame, JointActuatorIndex, ModelInstanceIndex,
                                    PrismaticJoint, RevoluteJoint, RotationalInertia,
                                    SpatialInertia)
from pydrake.systems.framework import DiagramBuilder

from mpdrake.common.validation import check_plant_time_step

__all__ = ["RobotPlant", "build_robot_plant"]


@dataclass(frozen=True)
class RobotPlant:
    """What ``RobotDescription.build`` made: the plant and handles to the robot in it."""

    plant: MultibodyPlant
    #: The robot's model instance, and those of its attachments by name.
    instance: ModelInstanceIndex
    scene_graph: SceneGraph | None
    description: object
    #: The actuated joints' names, in actuation order (= the order of every primitive's DOFs).
    joints: tuple[str, ...]
    attachments: dict = field(default_factory=dict)
    #: What this build did (actuators added, mimic joints coupled or left free).
    notes: tuple[str, ...] = ()

    @property
    def n_dof(self) -> int:
        return len(self.joints)

    def joint(self, i: int):
        return self.plant.GetJointByName(self.joints[i], self.instance)

    def frame(self, name: str) -> Frame:
        """A frame of the robot or of one of its attachments, by name."""
        return _find_frame(self.plant, self.description.name, self.instance, self.attachments,
                           name)

    @property
    def tool_frame(self) -> Frame:
        if self.description.tool_frame is None:
            raise ValueError(f"{self.description.name} has no tool_frame: give one to "
                             "load_robot / RobotDescription")
        return self.frame(self.description.tool_frame)

    @property
    def tips(self) -> tuple[Frame, ...]:
        return tuple(self.frame(name) for name in self.description.tips)

    def home(self) -> np.ndarray:
        home = self.description.home
        return np.zeros(self.n_dof) if home is None else np.array(home)

    def position_indices(self) -> np.ndarray:
        """Where each actuated joint's position sits in the plant's q."""
        return np.array([self.joint(i).position_start() for i in range(self.n_dof)])

    def velocity_indices(self) -> np.ndarray:
        return np.array([self.joint(i).velocity_start() for i in range(self.n_dof)])

    @property
    def S(self) -> np.ndarray:
        """v = S v_a: the plant's velocities (nv × n_dof) from the actuated joints' (mimic
        followers move with their leader's column times the multiplier)."""
        plant = self.plant
        S = np.zeros((plant.num_velocities(), self.n_dof))
        for i in range(self.n_dof):
            S[self.joint(i).velocity_start(), i] = 1.0
        for follower, leader, multiplier, _ in self.description.mimic:
            if (plant.HasJointNamed(follower, self.instance) and leader in self.joints
                    and plant.GetJointByName(follower, self.instance).num_velocities() == 1):
                row = plant.GetJointByName(follower, self.instance).velocity_start()
                S[row, self.joints.index(leader)] = multiplier
        return S

    def state_selector(self) -> np.ndarray:
        """[q_a; v_a] = X [q; v]: a ``MatrixGain`` matrix picking the actuated joints' state
        out of the plant's (2 n_dof × (nq + nv))."""
        plant, n = self.plant, self.n_dof
        nq = plant.num_positions()
        X = np.zeros((2 * n, nq + plant.num_velocities()))
        X[np.arange(n), self.position_indices()] = 1.0
        X[n + np.arange(n), nq + self.velocity_indices()] = 1.0
        return X

    def context(self):
        """A default context whose parameters are those the description's ``errors`` give
        the model (the nominal ones without errors)."""
        context = self.plant.CreateDefaultContext()
        errors = self.description.errors
        if errors is not None:
            errors.apply(self.plant, context, bodies=self.perturbed_bodies())
        return context

    def perturbed_bodies(self) -> tuple[str, ...]:
        if self.description.perturbed_bodies is not None:
            return self.description.perturbed_bodies
        plant = self.plant
        return tuple(plant.get_body(b).name() for instance in
                     (self.instance, *self.attachments.values())
                     for b in plant.GetBodyIndices(instance)
                     if plant.get_body(b).default_mass() > 0)


def _find_frame(plant, robot: str, instance, attachments: dict, name: str) -> Frame:
    """The frame ``name`` of the robot's instance or of one of its attachments'."""
    for owner in (instance, *attachments.values()):
        if plant.HasFrameNamed(name, owner):
            return plant.GetFrameByName(name, owner)
    raise ValueError(f"{robot}: no frame {name!r} in the robot or its attachments "
                     f"{sorted(attachments)}")


def _joint_transform(joint, q: float) -> RigidTransform:
    """X_FM of a 1-DOF joint at position q."""
    if isinstance(joint, RevoluteJoint):
        from pydrake.common.eigen_geometry import AngleAxis
        return RigidTransform(AngleAxis(q, joint.revolute_axis()), np.zeros(3))
    if isinstance(joint, PrismaticJoint):
        return RigidTransform(q * np.asarray(joint.translation_axis()))
    raise ValueError(f"joint {joint.name()!r} is a {joint.type_name()} joint: only revolute "
                     "and prismatic joints can be locked")


def _children(plant, instance) -> set:
    return {plant.get_joint(j).child_body().index() for j in plant.GetJointIndices(instance)}


@contextlib.contextmanager
def _parser_messages(notes: list):
    """Drake's parser warnings (unsupported tags, ignored reductions), as notes instead of
    log lines: ``load_robot`` reports them once, later builds of the same text stay quiet."""
    seen: list[str] = []

    class Capture(logging.Filter):
        def filter(self, record) -> bool:
            message = record.getMessage()
            seen.append(message.split("warning: ", 1)[-1])
            return False

    logger = logging.getLogger("drake")
    capture = Capture()
    logger.addFilter(capture)
    try:
        yield
    finally:
        logger.removeFilter(capture)
        notes.extend(f"Drake's parser: {m}" for m in dict.fromkeys(seen))


def _add_instance(d, plant: MultibodyPlant, parser: Parser, parent: Frame, notes: list):
    from .package import add_mpdrake_package
    add_mpdrake_package(parser)
    if d.add_model is not None:
        instance = d.add_model(plant, parser)
    else:
        auto = parser.GetAutoRenaming()
        parser.SetAutoRenaming(True)
        try:
            with _parser_messages(notes):
                instances = parser.AddModelsFromString(d.text, d.file_type)
        except RuntimeError as error:
            message = str(error).splitlines()[0]
            hint = (" — load it with collision='convex' (OBJ copies), 'box' or 'drop'"
                    if "MakeConvexHull" in message else "")
            raise ValueError(f"{d.name}: Drake's parser refused the description: "
                             f"{message}{hint}") from None
        finally:
            parser.SetAutoRenaming(auto)
        if len(instances) != 1:
            raise ValueError(f"{d.name}: the file holds {len(instances)} models; a robot "
                             "description must hold one")
        (instance,) = instances
        if plant.GetModelInstanceName(instance) != d.name:
            if plant.HasModelInstanceNamed(d.name):
                raise ValueError(f"the plant already has a model instance named {d.name!r}")
            plant.RenameModelInstance(instance, d.name)
    _weld_base(d, plant, instance, parent, notes)
    _lock(d, plant, instance)
    return instance


def _weld_base(d, plant, instance, parent: Frame, notes: list) -> None:
    bodies = plant.GetBodyIndices(instance)
    roots = [b for b in bodies if b not in _children(plant, instance)]
    if d.base is not None:
        if not plant.HasFrameNamed(d.base, instance):
            raise ValueError(f"{d.name}: base {d.base!r} is not a frame of the robot")
        base = plant.GetFrameByName(d.base, instance)
    elif roots:
        base = plant.get_body(roots[0]).body_frame()
    else:
        notes.append(f"{d.name}: the file welds its base itself")
        return
    if base.body().index() not in roots:
        if d.base is not None and d.base_pose != (0.0,) * 6:
            raise ValueError(f"{d.name}: base {d.base!r} is already attached by the file; "
                             "a base_pose cannot move it")
        return
    if d.floating:
        notes.append(f"{d.name}: its base {base.name()!r} floats (floating=True)")
        return
    X = RigidTransform(RollPitchYaw(d.base_pose[3:]), d.base_pose[:3])
    plant.WeldFrames(parent, base, X)


def _lock(d, plant, instance) -> None:
    for name, q in d.locked:
        if not plant.HasJointNamed(name, instance):
            raise ValueError(f"{d.name}: cannot lock joint {name!r}: the robot has no such "
                             "joint")
        joint = plant.GetJointByName(name, instance)
        X = _joint_transform(joint, q)
        for actuator in _actuators(plant, instance):
            if actuator.joint().index() == joint.index():
                plant.RemoveJointActuator(actuator)
        parent, child = joint.frame_on_parent(), joint.frame_on_child()
        plant.RemoveJoint(joint)
        plant.WeldFrames(parent, child, X)


def _actuators(plant, instance) -> list:
    """The instance's actuators in actuation order (``GetJointActuatorIndices`` answers only
    after Finalize)."""
    out, found, i = [], 0, 0
    while found < plant.num_actuators():  # indices of removed actuators are holes
        index = JointActuatorIndex(i)
        i += 1
        if plant.has_joint_actuator(index):
            found += 1
            actuator = plant.get_joint_actuator(index)
            if actuator.model_instance() == instance:
                out.append(actuator)
    return out


def _movable(plant, instance) -> list:
    return [plant.get_joint(j) for j in plant.GetJointIndices(instance)
            if plant.get_joint(j).num_velocities() == 1]


def _actuate(d, plant, instance, notes: list) -> tuple[str, ...]:
    followers = {m[0] for m in d.mimic}
    movable = {j.name(): j for j in _movable(plant, instance)}
    existing = _actuators(plant, instance)
    if d.actuated is not None:
        missing = [j for j in d.actuated if j not in movable]
        if missing:
            raise ValueError(f"{d.name}: actuated joints {missing} are not 1-DOF joints of "
                             f"the robot (it has {sorted(movable)})")
        names = list(d.actuated)
    elif existing:
        names = [a.joint().name() for a in existing]
    else:
        names = [n for n in movable if n not in followers]
    limits = dict(d.file_effort)
    limits.update(d.effort_limits)
    unknown = sorted(set(dict(d.effort_limits)) - set(movable))
    if unknown:
        raise ValueError(f"{d.name}: effort_limits name joints {unknown} the robot lacks")
    have = {a.joint().name(): a for a in existing}
    added, unlimited = [], []
    for name in names:
        if name not in have:
            limit = limits.get(name, d.default_effort)
            limit = limit if limit > 0 else d.default_effort
            have[name] = plant.AddJointActuator(f"{name}_actuator", movable[name], limit)
            added.append(name)
            if math.isinf(limit):
                unlimited.append(name)
    if added:
        notes.append(f"{d.name}: the file has no actuators for {len(added)} joints: added, "
                     "with the file's effort limits" if not unlimited else
                     f"{d.name}: added actuators for {len(added)} joints; "
                     f"{len(unlimited)} have no effort limit in the file (unlimited)")
    for name, inertia in d.reflected_inertia:
        if name not in have:
            raise ValueError(f"{d.name}: reflected_inertia names {name!r}, not an actuated "
                             "joint")
        have[name].set_default_rotor_inertia(inertia)
        have[name].set_default_gear_ratio(1.0)
    # Actuation order is actuator order; make it the order of ``names``.
    order = [a.joint().name() for a in _actuators(plant, instance)]
    if order != names:
        raise ValueError(f"{d.name}: the file's actuators {order} are not in the order of "
                         f"actuated={names}; list them in the file's order")
    return tuple(names)


def _couple(d, plant, instance, notes: list) -> None:
    for follower, leader, multiplier, offset in d.mimic:
        if not (plant.HasJointNamed(follower, instance) and plant.HasJointNamed(leader, instance)):
            continue  # one of them was locked
        if plant.time_step() > 0 and plant.get_discrete_contact_approximation() != \
                DiscreteContactApproximation.kTamsi:
            plant.AddCouplerConstraint(plant.GetJointByName(follower, instance),
                                       plant.GetJointByName(leader, instance),
                                       multiplier, offset)
        else:
            notes.append(f"{d.name}: mimic joint {follower!r} is free in a continuous plant "
                         "(RobotPlant.S couples it)")


def _add_payloads(d, plant, instance, frames) -> None:
    for payload in d.payloads:
        if payload.mass <= 0.0:
            continue
        inertia = SpatialInertia.MakeFromCentralInertia(payload.mass, np.zeros(3),
                                                        RotationalInertia(0.0, 0.0, 0.0))
        body = plant.AddRigidBody(payload.name, instance, inertia)
        plant.WeldFrames(frames(payload.frame), body.body_frame(),
                         RigidTransform(np.asarray(payload.offset)))


def build_robot_plant(d, *, time_step: float = 0.0, builder: DiagramBuilder | None = None,
                      plant: MultibodyPlant | None = None, finalize: bool = True):
    """``RobotDescription.build``'s work (module docstring)."""
    notes: list[str] = []
    scene_graph = None
    if plant is None:
        time_step = check_plant_time_step(time_step, "RobotDescription.build")
        if builder is None:
            plant = MultibodyPlant(time_step=time_step)
        else:
            plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
    elif plant.is_finalized():
        raise ValueError("RobotDescription.build(plant=...): the plant is finalized")
    parser = Parser(plant)
    instance = _add_instance(d, plant, parser, plant.world_frame(), notes)
    joints = _actuate(d, plant, instance, notes)
    _couple(d, plant, instance, notes)
    attachments = {}

    def frames(name: str) -> Frame:
        return _find_frame(plant, d.name, instance, attachments, name)

    for attachment in d.attachments:
        child = attachment.robot
        child_instance = _add_instance(child.replace(base_pose=attachment.pose,
                                                     floating=False),
                                       plant, parser, frames(attachment.frame), notes)
        attachments[child.name] = child_instance
        _add_payloads(child, plant, child_instance, frames)
    _add_payloads(d, plant, instance, frames)
    if finalize:
        plant.Finalize()
    return RobotPlant(plant, instance, scene_graph, d, joints, attachments, tuple(notes))
