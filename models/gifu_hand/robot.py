"""The Gifu-Hand-III-layout hand as a :class:`~mpdrake.models.robot.RobotDescription`, the
kind of description every world builder takes (``gifu_hand_robot``), and the errors of its
identified model as a ``DynamicsErrors`` (``HandModelErrors``), so the sensorless hand of the
thesis "Dexterous Manipulation with a Robotic Hand" runs through the same path as a hand
loaded from a file.

The description adds the hand with :func:`~mpdrake.models.gifu_hand.plant.add_hand` (palm,
20 joints, 16 motors with rotor inertia, gear ratio and effort limit, collision geometry with
the hand's self-contact filtered, and in a discrete plant the fingers' j4 = j3 linkages as SAP
coupler constraints), as ``make_hand_plant`` and ``hand_model_plant`` do, number for number.
The linkages are not declared as the description's ``mimic`` joints: the robot builder in
pydrake 1.51 cannot couple them yet (``robot_plant._couple`` asks the plant
``is_discrete()``, which pydrake lacks), so a controller reads them from ``COUPLED``
(``build_hand_world(..., couplers=COUPLED)``; ``RobotPlant.S`` alone leaves the j4 free).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
from pydrake.multibody.plant import DiscreteContactApproximation

from ..dynamics_errors import DynamicsErrors
from ..robot import RobotDescription
from .description import ACTUATED, FINGERS, HandDescription
from .plant import add_hand, link_inertia, model_errors

__all__ = ["HandModelErrors", "gifu_hand_robot", "GIFU_TIPS", "GIFU_HAND_MODEL_NAME",
           "LINK_BODIES"]

GIFU_HAND_MODEL_NAME = "gifu_hand"
#: The fingertip frames (the distal capsules' end-sphere centres), in FINGERS order.
GIFU_TIPS = tuple(f"{f}_link4_end" for f in FINGERS)
#: The links whose identified parameters are off, in the order their errors are drawn.
LINK_BODIES = tuple(f"{f}_link{i + 1}" for f in FINGERS for i in range(4))


@dataclasses.dataclass(frozen=True)
class HandModelErrors(DynamicsErrors):
    """The hand's identified-model errors (``plant.model_errors``): per link a mass factor
    1 + δ and one centre-of-mass factor 1 + δ' for all three coordinates, δ, δ' uniform in
    ±``mass`` (= ``com``: the hand draws both from one bound), drawn in FINGERS × link order
    from ``numpy.random.default_rng(random_state)``; the link's unit inertia about its origin
    is kept (``plant.link_inertia``). Applied to a context, the parameters equal those
    ``hand_model_plant(hand, mass_error=mass)`` builds into its plant, bit for bit.

    Raises:
        ValueError: ``mass`` and ``com`` differ (plus ``DynamicsErrors``' checks).
    """

    hand: HandDescription = HandDescription()

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.mass != self.com:
            raise ValueError(f"HandModelErrors: the hand's errors use one bound for masses "
                             f"and centres of mass, got mass={self.mass}, com={self.com}")
        if not isinstance(self.hand, HandDescription):
            raise TypeError(f"HandModelErrors.hand must be a HandDescription, "
                            f"got {type(self.hand).__name__}")

    def _scales(self) -> dict[str, tuple[float, float]]:
        return model_errors(self.mass, self.random_state) if self.mass > 0 else {}

    def factors(self, bodies: tuple[str, ...] | None = None
                ) -> dict[str, tuple[float, np.ndarray]]:
        """{link: (mass factor, COM factors (3,))} for the hand's links (``bodies``: a
        subset of ``LINK_BODIES`` to keep; the draw order is always the hand's)."""
        scales = self._scales()
        keep = LINK_BODIES if bodies is None else tuple(bodies)
        return {name: (float(m), np.full(3, c)) for name, (m, c) in
                ((name, scales.get(name, (1.0, 1.0))) for name in LINK_BODIES) if name in keep}

    def apply(self, plant, context, bodies: tuple[str, ...] | None = None
              ) -> dict[str, tuple[float, np.ndarray]]:
        """Set every hand link's perturbed inertia in ``context`` (the formula the built
        plants use, so the values are those of ``hand_model_plant``)."""
        factors = self.factors(bodies)
        scales = self._scales()
        for name in factors:
            if not plant.HasBodyNamed(name):
                continue
            finger, link = name.rsplit("_link", 1)
            m, c = scales.get(name, (1.0, 1.0))
            plant.GetBodyByName(name).SetSpatialInertiaInBodyFrame(
                context, link_inertia(self.hand, finger, int(link) - 1, m, c))
        return factors


def _add_gifu_hand(description: HandDescription, plant, parser):
    # A discrete plant gets the couplers and SAP (as make_hand_plant); the controller's
    # continuous model has neither (as hand_model_plant): S couples it.
    discrete = plant.time_step() > 0
    if discrete:
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    instance, _, _ = add_hand(plant, description, scene_graph=parser.scene_graph(),
                              couplers=discrete)
    return instance


def gifu_hand_robot(description: HandDescription = HandDescription(), *,
                    mass_error: float = 0.10, random_state: int = 0) -> RobotDescription:
    """The hand of ``description`` as a ``RobotDescription`` named ``gifu_hand``: the palm
    welded by ``add_hand`` at ``description.palm_position`` (palm down), the 16 motors
    ``ACTUATED`` (reflected inertia ρ² I_m and effort limit ρ η τ_motor on the actuators),
    the j4 = j3 couplers in a discrete plant (``COUPLED``: give them to a controller, see the
    module's docstring), fingertips ``GIFU_TIPS``, home at 0, the palm as
    tool frame; ``mass_error`` > 0: the controller's model errs as
    ``HandModelErrors(mass_error, mass_error, random_state)`` (the thesis' identified
    model; ``build_hand_world`` reads it), 0: the exact model."""
    if not isinstance(description, HandDescription):
        raise TypeError("gifu_hand_robot(): description must be a HandDescription, "
                        f"got {type(description).__name__}")
    errors = (HandModelErrors(mass_error, mass_error, random_state, description)
              if mass_error > 0 else None)
    return RobotDescription(
        name=GIFU_HAND_MODEL_NAME, add_model=functools.partial(_add_gifu_hand, description),
        actuated=ACTUATED, tool_frame="palm", tips=GIFU_TIPS, home=(0.0,) * len(ACTUATED),
        errors=errors, perturbed_bodies=LINK_BODIES)
