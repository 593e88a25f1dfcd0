"""The objects of the hand experiments: rigid blocks and force-sensing plates (welded boxes),
a ball and a box (free bodies).  Add them to the simulated plant before ``Finalize``."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.tree import SpatialInertia

from .plant import FINGER_FRICTION


def _register(plant, body, shape, color) -> None:
    if plant.geometry_source_is_registered():
        plant.RegisterVisualGeometry(body, RigidTransform(), shape, f"{body.name()}_visual",
                                     np.array(color))
        plant.RegisterCollisionGeometry(body, RigidTransform(), shape,
                                        f"{body.name()}_collision", FINGER_FRICTION)


def add_fixed_block(plant, name: str, size, center) -> object:
    """A rigid box of ``size`` (x, y, z) welded to the world at ``center``: the unexpected
    obstacle, or a force plate (its contact force, read from the contact results, is the
    force sensor's reading)."""
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia.SolidBoxWithMass(
        1.0, *size))
    plant.WeldFrames(plant.world_frame(), body.body_frame(), RigidTransform(list(center)))
    _register(plant, body, Box(*size), [0.55, 0.35, 0.2, 1.0])
    return body


def add_ball(plant, radius: float = 0.035, mass: float = 0.10, name: str = "ball"):
    """A solid ball, free (default: 70 mm, 100 g, a plastic ball as in the thesis' Fig. 5a)."""
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia.SolidSphereWithMass(mass, radius))
    _register(plant, body, Sphere(radius), [0.9, 0.2, 0.2, 1.0])
    return body


def add_free_box(plant, size=(0.05, 0.06, 0.05), mass: float = 0.08, name: str = "box"):
    """A light free box (default 50 × 60 × 50 mm, 80 g: a carton box as in Fig. 5b)."""
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia.SolidBoxWithMass(mass, *size))
    _register(plant, body, Box(*size), [0.8, 0.7, 0.4, 1.0])
    return body


def add_fixed_bar(plant, name: str, radius: float, length: float, center) -> object:
    """A rigid cylinder along the world's y axis (across the fingers), welded at ``center``:
    an object the closing fingers wrap around and are stopped by."""
    from pydrake.geometry import Cylinder
    from pydrake.math import RotationMatrix
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia.SolidCylinderWithMass(
        1.0, radius, length, [0.0, 1.0, 0.0]))
    plant.WeldFrames(plant.world_frame(), body.body_frame(), RigidTransform(list(center)))
    if plant.geometry_source_is_registered():
        X = RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2), [0.0, 0.0, 0.0])
        plant.RegisterVisualGeometry(body, X, Cylinder(radius, length), f"{name}_visual",
                                     np.array([0.55, 0.35, 0.2, 1.0]))
        plant.RegisterCollisionGeometry(body, X, Cylinder(radius, length),
                                        f"{name}_collision", FINGER_FRICTION)
    return body
