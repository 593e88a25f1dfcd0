"""Errors of an identified dynamic model: the controller's LWR-4 (and gripper) model with link
masses and centres of mass a few per cent off, as every identified model is.

A controller's ``f_dynamic`` (Deniša et al. 2016 eq (2)) is the robot's identified model, not
the robot: Gaz, Flacco and De Luca 2014 reverse-engineered the LWR-4's own model and found
its parameters to differ from CAD and from each other's identifications by this order. The
simulated robot ("truth") keeps the nominal parameters of ``lwr4.sdf`` and ``gripper.sdf``;
the controller's model gets them perturbed, once, by a reproducible draw:

    m' = m (1 + δ_m),   c'_k = c_k (1 + δ_k)   (k = x, y, z in the body frame),
    I'_cm = I_cm m'/m   (the rotational inertia about the centre of mass keeps its shape),

δ uniform in ±``mass`` and ±``com``, drawn from ``numpy.random.default_rng(random_state)``
in a fixed body order (links 1-7, then the gripper), so a model with or without the gripper
gets the same link errors. The perturbed parameters live in a plant ``Context``
(``context(plant)``), which Drake's ``InverseDynamics`` accepts as the model's parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

__all__ = ["DynamicsErrors", "PERTURBED_BODIES"]

#: The bodies whose identified parameters are off, in the order their errors are drawn.
PERTURBED_BODIES = tuple(f"lwr4_link{i}" for i in range(1, 8)) + ("gripper_body",)


@dataclass(frozen=True)
class DynamicsErrors:
    """Relative error bounds of the identified masses and centre-of-mass coordinates, and
    the random state of their one draw (same numbers → same model, in every process).

    Raises:
        ValueError: a bound is negative, not finite or >= 1 (a mass must stay positive).
        TypeError: ``random_state`` is not an int.
    """

    mass: float = 0.10
    com: float = 0.10
    random_state: int = 0

    def __post_init__(self) -> None:
        for name in ("mass", "com"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 <= value < 1):
                raise ValueError(f"DynamicsErrors.{name} must be a relative bound in [0, 1), "
                                 f"got {value!r}")
        if isinstance(self.random_state, bool) or not isinstance(self.random_state, int):
            raise TypeError("DynamicsErrors.random_state must be an int, "
                            f"got {type(self.random_state).__name__}")

    def factors(self, bodies: tuple[str, ...] | None = None
                ) -> dict[str, tuple[float, np.ndarray]]:
        """{body name: (mass factor 1 + δ_m, COM factors 1 + δ (3,))} for every body of
        ``bodies`` (default ``PERTURBED_BODIES``, the LWR-4's), drawn in that order."""
        rng = np.random.default_rng(self.random_state)
        out = {}
        for name in PERTURBED_BODIES if bodies is None else bodies:
            mass = 1.0 + rng.uniform(-self.mass, self.mass)
            com = 1.0 + rng.uniform(-self.com, self.com, size=3)
            out[name] = (float(mass), com)
        return out

    def apply(self, plant, context, bodies: tuple[str, ...] | None = None
              ) -> dict[str, tuple[float, np.ndarray]]:
        """Set the perturbed inertia of every perturbed body ``plant`` has in ``context``
        (from the plant's default, nominal parameters); returns the factors applied.
        ``bodies``: the bodies to perturb, in draw order (default ``PERTURBED_BODIES``)."""
        applied = {}
        for name, (mass_factor, com_factor) in self.factors(bodies).items():
            if not plant.HasBodyNamed(name):
                continue
            body = plant.GetBodyByName(name)
            nominal = body.default_spatial_inertia()
            mass, com = nominal.get_mass(), nominal.get_com()
            central = nominal.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
            scaled = central * mass_factor
            inertia = RotationalInertia(scaled[0, 0], scaled[1, 1], scaled[2, 2],
                                        scaled[0, 1], scaled[0, 2], scaled[1, 2])
            body.SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(
                mass * mass_factor, com * com_factor, inertia))
            applied[name] = (mass_factor, com_factor)
        return applied

    def context(self, plant, bodies: tuple[str, ...] | None = None):
        """A new default context of the finalized ``plant`` with the perturbed parameters."""
        context = plant.CreateDefaultContext()
        self.apply(plant, context, bodies)
        return context
