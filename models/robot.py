"""Any robot as one frozen description that builds both the simulated plant and the
controller's model: :func:`load_robot` reads a URDF, SDFormat or MJCF file, and the papers'
robots (``lwr4_robot`` …) are descriptions of the same kind.

A :class:`RobotDescription` says which file (or which function adds the model), where its base
is welded, which joints are actuated and which are locked, how collision meshes and
non-physical inertias are handled, what payloads and hands are attached to which frames, and
what the controller's model gets wrong (``DynamicsErrors``). ``description.build(...)``
makes the simulated plant (discrete, with geometry) or, with no builder, a continuous plant
for a controller; ``description.model()`` the controller's model with its parameter errors in
a context. Both come from the same source and differ only where the description says so.

Example::

    import mpdrake as mp
    arm = mp.load_robot("panda.urdf", package_paths={"example-robot-data": share},
                        locked={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0},
                        tool_frame="panda_hand_tcp")
    print(arm.n_dof, arm.joints, arm.notes)        # 7, ('panda_joint1', ...), what was done
    builder = DiagramBuilder()
    sim = arm.build(time_step=1e-3, builder=builder)   # RobotPlant: plant, instance, ...
    model = arm.model()                                # the controller's model
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping

from .description_file import COLLISION_POLICIES, INERTIA_POLICIES, prepare_file
from .dynamics_errors import DynamicsErrors

__all__ = ["RobotDescription", "Payload", "Attachment", "RobotLoadWarning", "load_robot"]


class RobotLoadWarning(UserWarning):
    """The loader changed the robot's physics (an inertia repaired, a mass added, actuators
    added without an effort limit): ``RobotDescription.notes`` says what."""


def _pose(value) -> tuple[float, ...]:
    """A pose as (x, y, z, roll, pitch, yaw) [m, rad] from a RigidTransform or 3/6 numbers."""
    if hasattr(value, "translation") and hasattr(value, "rotation"):
        from pydrake.math import RollPitchYaw
        rpy = RollPitchYaw(value.rotation()).vector()
        values = (*value.translation(), *rpy)
    else:
        values = tuple(float(v) for v in value)
        if len(values) == 3:
            values = (*values, 0.0, 0.0, 0.0)
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"a pose is a RigidTransform or 3 or 6 finite numbers "
                         f"(x, y, z[, roll, pitch, yaw]), got {value!r}")
    return tuple(float(v) for v in values)


def _named_values(value, what: str) -> tuple[tuple[str, float], ...]:
    if value is None:
        return ()
    items = value.items() if isinstance(value, Mapping) else value
    out = []
    for name, number in items:
        number = float(number)
        if not math.isfinite(number):
            raise ValueError(f"{what} of {name!r} must be finite, got {number}")
        out.append((str(name), number))
    return tuple(out)


@dataclass(frozen=True)
class Payload:
    """A point mass [kg] welded to a robot's ``frame`` at ``offset`` [m] in that frame (a
    held object, or the model of one: M_task of Deniša et al. 2016)."""

    mass: float
    frame: str
    offset: tuple = (0.0, 0.0, 0.0)
    name: str = "payload_point_mass"

    def __post_init__(self) -> None:
        mass = float(self.mass)
        if not math.isfinite(mass) or mass < 0.0:
            raise ValueError(f"Payload.mass must be finite and >= 0 kg, got {self.mass}")
        offset = tuple(float(v) for v in self.offset)
        if len(offset) != 3 or not all(math.isfinite(v) for v in offset):
            raise ValueError(f"Payload.offset must be 3 finite numbers [m], got {self.offset}")
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "offset", offset)


@dataclass(frozen=True)
class Attachment:
    """Another robot (a hand, a gripper, a tool) welded by its base to ``frame`` of the
    robot it is attached to, at ``pose`` (RigidTransform or x, y, z[, r, p, y])."""

    robot: "RobotDescription"
    frame: str
    pose: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not isinstance(self.robot, RobotDescription):
            raise TypeError(f"Attachment.robot must be a RobotDescription, "
                            f"got {type(self.robot).__name__}")
        object.__setattr__(self, "pose", _pose(self.pose))


@dataclass(frozen=True)
class RobotDescription:
    """One robot, from which every plant of it is built (module docstring).

    Attributes:
        name: the model instance's name.
        text, file_type: the prepared description (``load_robot`` makes them); or
        add_model: ``add_model(plant, parser) -> ModelInstanceIndex`` for a model built in
            code (the papers' hand, the KR AGILUS); exactly one of ``text``/``add_model``.
        base: the frame welded to the world (or to the parent's frame for an attachment);
            None: the model's root body. ``floating`` keeps the base free instead.
        base_pose: X_WB of the weld, as (x, y, z, roll, pitch, yaw).
        actuated: the actuated joints in order (None: every 1-DOF joint that is neither
            locked nor a mimic follower, in the file's order).
        locked: (joint, position) pairs: each joint replaced by a weld at that position.
        effort_limits: (joint, N·m or N) pairs that override the file's; joints given none
            get ``default_effort`` (inf: unlimited, which the loader warns about).
        reflected_inertia: (joint, kg·m²) pairs, the motors' reflected inertia
            (Drake's rotor inertia with gear ratio 1).
        tool_frame: the frame a task-space method follows (a tool centre point, a palm).
        tips: fingertip frames of a hand, in finger order.
        home: joint positions of ``actuated`` to start from (None: all zero).
        payloads, attachments: point masses and robots welded to frames.
        errors: what the controller's model gets wrong (None: the nominal parameters).
        perturbed_bodies: the bodies ``errors`` perturbs, in draw order (None: every body
            of the robot and its attachments, in the plant's order).
        mimic, file_friction, file_effort: what ``load_robot`` took from the file.
        notes: what the loader did to the file, one sentence each.
    """

    name: str
    text: str | None = None
    file_type: str | None = None
    add_model: Callable | None = None
    base: str | None = None
    base_pose: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    floating: bool = False
    actuated: tuple[str, ...] | None = None
    locked: tuple = ()
    effort_limits: tuple = ()
    default_effort: float = math.inf
    reflected_inertia: tuple = ()
    tool_frame: str | None = None
    tips: tuple[str, ...] = ()
    home: tuple[float, ...] | None = None
    payloads: tuple[Payload, ...] = ()
    attachments: tuple[Attachment, ...] = ()
    errors: DynamicsErrors | None = None
    perturbed_bodies: tuple[str, ...] | None = None
    mimic: tuple = ()
    file_friction: tuple = ()
    file_effort: tuple = ()
    notes: tuple[str, ...] = ()
    packages: tuple = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("RobotDescription.name must be a non-empty string")
        if (self.text is None) == (self.add_model is None):
            raise ValueError("a RobotDescription needs exactly one of text (a parsed file) "
                             "and add_model (a function adding the model)")
        if self.text is not None and self.file_type not in ("urdf", "sdf", "xml"):
            raise ValueError(f"file_type must be 'urdf', 'sdf' or 'xml', got {self.file_type!r}")
        object.__setattr__(self, "base_pose", _pose(self.base_pose))
        object.__setattr__(self, "locked", _named_values(self.locked, "a locked position"))
        object.__setattr__(self, "effort_limits", _named_values(self.effort_limits,
                                                                "an effort limit"))
        object.__setattr__(self, "reflected_inertia", _named_values(self.reflected_inertia,
                                                                    "a reflected inertia"))
        if self.actuated is not None:
            object.__setattr__(self, "actuated", tuple(str(j) for j in self.actuated))
            locked = {name for name, _ in self.locked} & set(self.actuated)
            if locked:
                raise ValueError(f"joints {sorted(locked)} are both actuated and locked")
        if self.home is not None:
            home = tuple(float(v) for v in self.home)
            if not all(math.isfinite(v) for v in home):
                raise ValueError(f"home must be finite joint positions, got {self.home}")
            if self.actuated is not None and len(home) != len(self.actuated):
                raise ValueError(f"home has {len(home)} positions for {len(self.actuated)} "
                                 "actuated joints")
            object.__setattr__(self, "home", home)
        for name in ("payloads", "attachments", "tips"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if self.errors is not None and not isinstance(self.errors, DynamicsErrors):
            raise TypeError(f"errors must be a DynamicsErrors or None, "
                            f"got {type(self.errors).__name__}")
        if not (self.default_effort > 0):
            raise ValueError(f"default_effort must be > 0, got {self.default_effort}")

    # --- variants: a description is immutable; these return new ones ---------------------
    def replace(self, **changes) -> "RobotDescription":
        """This description with ``changes`` (dataclasses.replace)."""
        return dataclasses.replace(self, **changes)

    def with_payload(self, mass: float, frame: str | None = None, offset=(0.0, 0.0, 0.0),
                     name: str = "payload_point_mass") -> "RobotDescription":
        """Add a point mass at ``frame`` (default: the tool frame)."""
        frame = frame or self.tool_frame
        if frame is None:
            raise ValueError(f"{self.name}: with_payload() needs a frame (the description "
                             "has no tool_frame)")
        return self.replace(payloads=(*self.payloads, Payload(mass, frame, offset, name)))

    def attach(self, robot: "RobotDescription", frame: str, pose=(0.0, 0.0, 0.0)
               ) -> "RobotDescription":
        """Weld ``robot`` (e.g. a hand) by its base to ``frame`` of this robot."""
        return self.replace(attachments=(*self.attachments, Attachment(robot, frame, pose)))

    # --- plants -----------------------------------------------------------------------------
    def build(self, *, time_step: float = 0.0, builder=None, plant=None, finalize: bool = True):
        """The robot's plant: discrete (``time_step`` > 0) or continuous; with geometry when
        ``builder`` is given (a new ``SceneGraph``); into an existing unfinalized ``plant``
        when given. Returns a :class:`~mpdrake.models.robot_plant.RobotPlant`."""
        from .robot_plant import build_robot_plant
        return build_robot_plant(self, time_step=time_step, builder=builder, plant=plant,
                                 finalize=finalize)

    def model(self, *, payloads: tuple[Payload, ...] | None = None):
        """The controller's model: a continuous plant without geometry (with ``payloads``
        instead of the description's when given), its ``context`` holding the parameters
        as ``errors`` perturbs them."""
        description = self if payloads is None else self.replace(payloads=tuple(payloads))
        return description.build()

    @property
    def n_dof(self) -> int:
        """The number of actuated joints (built once to count when ``actuated`` is None)."""
        return len(self.joints)

    @property
    def joints(self) -> tuple[str, ...]:
        """The actuated joints, in order."""
        if self.actuated is not None:
            return self.actuated
        return self.build().joints


def load_robot(path: str | os.PathLike, *, name: str | None = None,
               package_paths: Mapping[str, str | os.PathLike] | None = None,
               base: str | None = None, base_pose=(0.0, 0.0, 0.0), floating: bool = False,
               actuated=None, locked=None, effort_limits=None, default_effort: float = math.inf,
               reflected_inertia=None, collision: str = "convex", inertia: str = "repair",
               tool_frame: str | None = None, tips=(), home=None,
               errors: DynamicsErrors | None = None) -> RobotDescription:
    """A robot from a URDF, SDFormat or MJCF file (``package_paths``: name → folder for
    ``package://`` URIs). ``collision``: "convex" | "box" | "drop" | "keep" and ``inertia``:
    "repair" | "strict" say how to treat meshes Drake cannot hull and non-physical inertias
    (``models.description_file``); the other arguments are :class:`RobotDescription`'s.

    The file is read and built once here, so every problem shows now: the returned
    description's ``notes`` say what the loader did, and a :class:`RobotLoadWarning` is
    issued when that changed the physics.

    Raises:
        FileNotFoundError: no such file, or a mesh it names is missing.
        ValueError: a bad policy or argument, an unknown package, a joint named in
            ``actuated``/``locked``/``effort_limits`` the robot does not have, a base that
            is not a frame of it, a floating base asked to act as an arm, or a non-physical
            inertia with ``inertia="strict"``.
    """
    if collision not in COLLISION_POLICIES:
        raise ValueError(f"collision must be one of {COLLISION_POLICIES}, got {collision!r}")
    if inertia not in INERTIA_POLICIES:
        raise ValueError(f"inertia must be one of {INERTIA_POLICIES}, got {inertia!r}")
    packages = {str(k): Path(v) for k, v in (package_paths or {}).items()}
    prepared = prepare_file(path, packages=packages, collision=collision, inertia=inertia)
    description = RobotDescription(
        name=name or Path(path).stem, text=prepared.text, file_type=prepared.file_type,
        base=base, base_pose=base_pose, floating=floating,
        actuated=None if actuated is None else tuple(actuated), locked=locked or (),
        effort_limits=effort_limits or (), default_effort=default_effort,
        reflected_inertia=reflected_inertia or (), tool_frame=tool_frame, tips=tuple(tips),
        home=home, errors=errors,
        mimic=tuple((k, *v) for k, v in prepared.mimic.items()),
        file_friction=tuple(prepared.friction.items()),
        file_effort=tuple(prepared.effort.items()), notes=prepared.notes,
        packages=tuple((k, str(v)) for k, v in packages.items()))
    from pydrake.systems.framework import DiagramBuilder
    # Built once with geometry and once as a model, so every error shows now, by name.
    description.build(time_step=1e-3, builder=DiagramBuilder())
    built = description.build()
    notes = (*description.notes, *built.notes)
    description = description.replace(notes=notes, actuated=built.joints)
    physics = [n for n in notes if "raised to" in n or "had no mass" in n or "unlimited" in n]
    if physics:
        warnings.warn(f"load_robot({Path(path).name}): " + "; ".join(physics),
                      RobotLoadWarning, stacklevel=2)
    return description
