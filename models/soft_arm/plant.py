"""The soft arm as a MultibodyPlant (``make_soft_arm_plant``) and its tendon Jacobian ∂ℓ/∂q.

The controller of Oikonomou et al. 2023 is model-free, so unlike the rigid arms there is no
controller's model plant: this builds only the simulated truth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Cylinder, SceneGraph, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import (FixedOffsetFrame, Frame, ModelInstanceIndex,
                                    PrismaticJoint, PrismaticSpring, RevoluteJoint,
                                    RevoluteSpring, RotationalInertia,
                                    SpatialInertia)
from pydrake.systems.framework import DiagramBuilder

from mpdrake.common.validation import check_plant_time_step

from .description import SoftArmDescription


@dataclass(frozen=True)
class SoftArmPlant:
    """What :func:`make_soft_arm_plant` built."""

    plant: MultibodyPlant
    scene_graph: SceneGraph | None
    arm: ModelInstanceIndex
    #: The frame at the tip of the distal module (where the tracker's probe sits).
    tip: Frame
    #: (6, nv) ∂ℓ/∂q = ∂ℓ/∂v: constant, since the lengths are linear in q (tendon_math).
    tendon_jacobian: np.ndarray
    description: SoftArmDescription


def _cylinder_inertia(mass: float, length: float, radius: float) -> SpatialInertia:
    """A solid cylinder hanging along −z from the body origin."""
    transverse = mass * (3 * radius ** 2 + length ** 2) / 12
    return SpatialInertia.MakeFromCentralInertia(
        mass, [0.0, 0.0, -length / 2], RotationalInertia(transverse, transverse,
                                                         mass * radius ** 2 / 2))


def make_soft_arm_plant(description: SoftArmDescription = SoftArmDescription(), *,
                        time_step: float = 4e-3,
                        builder: DiagramBuilder | None = None) -> SoftArmPlant:
    """Build (and finalize) the two-module arm; with ``builder`` it is registered with a
    SceneGraph (visuals only: the arm touches nothing). The default plant is discrete (the
    cheap choice here: joint springs and damping are then integrated implicitly by SAP)."""
    d = description
    time_step = check_plant_time_step(time_step, "make_soft_arm_plant")
    if builder is not None:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
    else:
        plant, scene_graph = MultibodyPlant(time_step), None
    arm = plant.AddModelInstance("soft_arm")
    world = plant.world_frame()
    parent: Frame = world
    offset = RigidTransform()
    L, tiny = d.segment_length, SpatialInertia.MakeFromCentralInertia(
        1e-4, [0, 0, 0], RotationalInertia(1e-8, 1e-8, 1e-8))
    rows: list[tuple[str, int, object]] = []  # (kind, module, joint)
    for m in range(d.n_modules):
        top = plant.AddFrame(FixedOffsetFrame(f"module{m}_top", parent, offset, arm))
        disc = plant.AddRigidBody(f"module{m}_disc", arm, _cylinder_inertia(
            d.disc_mass, 0.005, d.module_radius))
        ext = plant.AddJoint(PrismaticJoint(f"module{m}_extension", top, disc.body_frame(),
                                            [0.0, 0.0, -1.0], -d.axial_range, d.axial_range,
                                            d.axial_damping))
        # The chambers' fixed pressure pushes with F_p: the spring's rest is F_p / k further out.
        plant.AddForceElement(PrismaticSpring(ext, d.pneumatic_force / d.axial_stiffness,
                                              d.axial_stiffness))
        rows.append(("extension", m, ext))
        previous: Frame = disc.body_frame()
        for s in range(d.segments_per_module):
            name = f"module{m}_segment{s}"
            gimbal = plant.AddRigidBody(f"{name}_gimbal", arm, tiny)
            bx = plant.AddJoint(RevoluteJoint(f"{name}_bend_x", previous, gimbal.body_frame(),
                                              [1.0, 0.0, 0.0], d.bending_damping))
            body = plant.AddRigidBody(name, arm, _cylinder_inertia(
                d.segment_mass, L, d.module_radius))
            by = plant.AddJoint(RevoluteJoint(f"{name}_bend_y", gimbal.body_frame(),
                                              body.body_frame(), [0.0, 1.0, 0.0],
                                              d.bending_damping))
            for joint in (bx, by):
                plant.AddForceElement(RevoluteSpring(joint, 0.0, d.bending_stiffness))
            rows += [("bend_x", m, bx), ("bend_y", m, by)]
            if scene_graph is not None:
                shade = [0.85, 0.55 + 0.1 * m, 0.35, 0.9]
                plant.RegisterVisualGeometry(body, RigidTransform([0, 0, -L / 2]),
                                             Cylinder(0.9 * d.module_radius, 0.95 * L),
                                             f"{name}_visual", np.array(shade))
            previous = plant.AddFrame(FixedOffsetFrame(f"{name}_end", body.body_frame(),
                                                       RigidTransform([0, 0, -L]), arm))
        parent, offset = previous, RigidTransform()
    tip = previous
    if scene_graph is not None:
        plant.RegisterVisualGeometry(tip.body(), tip.GetFixedPoseInBodyFrame(), Sphere(0.01),
                                     "tip_visual", np.array([0.2, 0.3, 0.9, 1.0]))
    plant.Finalize()
    return SoftArmPlant(plant, scene_graph, arm, tip, _tendon_jacobian(plant, d, rows), d)


def _tendon_jacobian(plant: MultibodyPlant, d: SoftArmDescription, rows) -> np.ndarray:
    """∂ℓ/∂q (6, nv) of tendon_math's length law, in the plant's velocity order."""
    alpha, ends = d.tendon_angles(), d.tendon_modules()
    J = np.zeros((6, plant.num_velocities()))
    for kind, module, joint in rows:
        crosses = ends >= module  # a tendon runs through every module up to its own
        column = {"extension": np.ones(6), "bend_x": -d.tendon_radius * np.sin(alpha),
                  "bend_y": d.tendon_radius * np.cos(alpha)}[kind]
        J[:, joint.velocity_start()] = np.where(crosses, column, 0.0)
    return J


__all__ = ["SoftArmPlant", "make_soft_arm_plant"]
