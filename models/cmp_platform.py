"""A platform on the CMP table: a rigid box whose top is the place of a raised goal.

Deniša et al. 2016 Sec. V-C (Table II, Fig. 7) set the object down at goal heights 0-224 mm
above the pick; in the simulated world the object is set down on a ``Platform`` standing on
the table under the place, its top ``height`` above the table's top face. Built in code (the
height changes per run), with the table's contact properties (rigid hydroelastic, friction
0.5; the payload is the compliant side). Plain numbers, so it travels in a sweep's spec.

Example::

    from mpdrake.models import Platform, add_platform

    add_platform(plant, Platform(center=(0.5, 0.35), base=0.135, height=0.09))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.tree import ModelInstanceIndex, SpatialInertia

__all__ = ["Platform", "add_platform", "PLATFORM_FOOTPRINT", "PLATFORM_FRICTION"]

#: (x, y) edge lengths of the platform [m]: larger than the 0.06 m payload by a margin for
#: the placement error, smaller than the 0.7 m between the pick and the place.
PLATFORM_FOOTPRINT = (0.2, 0.2)
#: Coulomb friction of its top, the table's (``cmp_scene/table.sdf``).
PLATFORM_FRICTION = 0.5


@dataclass(frozen=True)
class Platform:
    """A box standing on the table: ``center`` (x, y) m of its footprint in the world,
    ``base`` the world height of the table's top face [m] (its bottom), ``height`` its height
    [m] above it, ``footprint`` its (x, y) edge lengths [m].

    Raises:
        ValueError: a number not finite, ``height`` or a footprint edge not > 0.
    """

    center: tuple = (0.0, 0.0)
    base: float = 0.0
    height: float = 0.1
    footprint: tuple = PLATFORM_FOOTPRINT

    def __post_init__(self) -> None:
        center = tuple(float(c) for c in self.center)
        footprint = tuple(float(c) for c in self.footprint)
        if len(center) != 2 or len(footprint) != 2 or not all(map(math.isfinite, center)):
            raise ValueError(f"Platform: center and footprint need 2 finite numbers each, got "
                             f"{self.center!r}, {self.footprint!r}")
        if not math.isfinite(self.base):
            raise ValueError(f"Platform: base must be finite, got {self.base!r}")
        for name, value in (("height", self.height), ("footprint", min(footprint))):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"Platform: {name} must be finite and > 0, got {value!r}")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "footprint", footprint)
        object.__setattr__(self, "base", float(self.base))
        object.__setattr__(self, "height", float(self.height))

    @property
    def top(self) -> float:
        """World height of the top face [m]."""
        return self.base + self.height


def add_platform(plant, platform: Platform) -> ModelInstanceIndex:
    """Add ``platform`` (model instance and body ``platform``), welded to the world, to a
    plant registered with a ``SceneGraph``, before ``Finalize()``.

    Raises:
        TypeError: ``platform`` is not a ``Platform``.
        ValueError: plant finalized, without a SceneGraph, or a ``platform`` exists already.
    """
    from pydrake.geometry import (AddContactMaterial, AddRigidHydroelasticProperties, Box,
                                  ProximityProperties)
    from pydrake.multibody.plant import CoulombFriction

    if not isinstance(platform, Platform):
        raise TypeError(f"add_platform(): platform must be a Platform, "
                        f"got {type(platform).__name__}")
    if plant.is_finalized():
        raise ValueError("add_platform(): the plant is finalized; add models before Finalize()")
    if not plant.geometry_source_is_registered():
        raise ValueError("add_platform(): the plant has no SceneGraph; build it with "
                         "AddMultibodyPlantSceneGraph (make_lwr4_plant(..., builder=...))")
    if plant.HasModelInstanceNamed("platform"):
        raise ValueError("add_platform(): the plant already has a model instance 'platform'")
    size = (*platform.footprint, platform.height)
    instance = plant.AddModelInstance("platform")
    body = plant.AddRigidBody("platform", instance, SpatialInertia.SolidBoxWithMass(5.0, *size))
    center = (*platform.center, platform.base + platform.height / 2)
    plant.WeldFrames(plant.world_frame(), body.body_frame(), RigidTransform(center))
    box = Box(*size)
    properties = ProximityProperties()
    AddRigidHydroelasticProperties(properties)  # as the table: the payload is compliant
    AddContactMaterial(properties, friction=CoulombFriction(PLATFORM_FRICTION, PLATFORM_FRICTION))
    plant.RegisterCollisionGeometry(body, RigidTransform(), box, "platform_collision", properties)
    plant.RegisterVisualGeometry(body, RigidTransform(), box, "platform_visual",
                                 np.array([0.45, 0.45, 0.5, 1.0]))
    return instance
