"""A 16-DOF, 20-joint anthropomorphic hand in the layout of the Gifu Hand III (thumb with four
joints, four fingers with four joints whose last two are coupled 1:1), built with
MultibodyPlant's API; the hand of the thesis "Dexterous Manipulation with a Robotic Hand",
Chapter 2.  No open Gifu model exists: lengths are human-hand anthropometry, masses, motors and
gears are stated assumptions (``models/README.md``, section ``gifu_hand``).

* :func:`make_hand_plant`: the simulated hand (discrete SAP plant, couplers, motors with rotor
  inertia, gear ratio and effort limit, collision geometry).
* :func:`hand_model_plant`: the controller's continuous model with the errors of an
  identified model (link masses and centres of mass off by ±10 %).
* :func:`coupling_matrices`: S (v = S v_m) and B (motor torques on their joints).
* :func:`gifu_hand_robot`: the hand as a ``RobotDescription`` (what ``build_hand_world`` and
  every world builder take), its identified model's errors a ``HandModelErrors``.
* ``objects``: the rigid block, the force-sensing plate, the ball and the box.

Example::

    from pydrake.systems.framework import DiagramBuilder
    from mpdrake.models import HandDescription, hand_model_plant, make_hand_plant

    builder = DiagramBuilder()
    sim = make_hand_plant(HandDescription(), time_step=2e-3, builder=builder)
    model = hand_model_plant(HandDescription())   # for compensation and observers
"""

from .description import ACTUATED, COUPLED, FINGERS, JOINTS, HandDescription, coupling_matrices
from .objects import add_ball, add_fixed_bar, add_fixed_block, add_free_box
from .plant import (HandPlant, add_hand, hand_model_plant, link_inertia, make_hand_plant,
                    model_errors)
from .robot import GIFU_TIPS, HandModelErrors, gifu_hand_robot

__all__ = ["ACTUATED", "COUPLED", "FINGERS", "JOINTS", "HandDescription", "coupling_matrices",
           "HandPlant", "add_hand", "hand_model_plant", "make_hand_plant", "model_errors",
           "link_inertia", "GIFU_TIPS", "HandModelErrors", "gifu_hand_robot",
           "add_ball", "add_fixed_bar", "add_fixed_block", "add_free_box"]
