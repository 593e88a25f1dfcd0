"""The hand's description: a 16-DOF, 20-joint hand in the layout of the Gifu Hand III
(``HandDescription``; the numbers and their sources are in ``models/README.md``, section
``gifu_hand``), and the map between its 20 joints and 16 motors (``coupling_matrices``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Thumb first, then the four fingers, as the thesis indexes them (its Fig. 4).
FINGERS = ("thumb", "index", "middle", "ring", "little")

#: Motor (actuated DOF) names in actuation order: thumb j1-j4, then j1-j3 of each finger.
#: A finger's j4 (distal) is driven by its j3 motor through a 1:1 linkage (coupler).
ACTUATED = tuple(f"{f}_j{i}" for f in FINGERS for i in ((1, 2, 3, 4) if f == "thumb"
                                                         else (1, 2, 3)))

#: All 20 joints in the order they are added to the plant.
JOINTS = tuple(f"{f}_j{i}" for f in FINGERS for i in (1, 2, 3, 4))

#: Follower joint → leader joint of the 1:1 couplers (the fingers' last two joints).
COUPLED = {f"{f}_j4": f"{f}_j3" for f in FINGERS[1:]}


@dataclass(frozen=True)
class HandDescription:
    """Every number of the hand (SI units; lengths in m, masses in kg, angles in rad).

    Link lengths are fractions of a hand length ``hand_length`` (wrist crease to the middle
    fingertip) from human-hand anthropometry (Buchholz, Armstrong and Goldstein 1992), as the
    Gifu Hand III is built to human-hand size; the masses, motor and gear are assumptions of
    the order of small built-in servo fingers (no open Gifu model exists).
    """

    hand_length: float = 0.19
    palm_length: float = 0.100          # x: wrist side to the finger bases
    palm_width: float = 0.085           # y
    palm_thickness: float = 0.025       # z
    palm_mass: float = 0.55
    #: Phalanx lengths (proximal, middle, distal) as fractions of hand_length per finger;
    #: the thumb's entries are metacarpal, proximal, distal.
    phalanx_fractions: tuple = ((0.251, 0.196, 0.158), (0.245, 0.143, 0.097),
                                (0.266, 0.170, 0.108), (0.244, 0.165, 0.107),
                                (0.204, 0.117, 0.093))
    #: Masses of the abduction link and the three phalanges (the proximal phalanx carries
    #: motors in a built-in-servo hand, so it is the heaviest).
    link_masses: tuple = (0.010, 0.045, 0.030, 0.015)
    link_radius: float = 0.008          # capsule radius of every phalanx
    #: Finger bases on the palm's distal edge, y of index, middle, ring, little.
    finger_base_y: tuple = (0.030, 0.010, -0.010, -0.030)
    #: The thumb stands on the palm's face at (x, y), opposed: its long axis leans
    #: ``thumb_tilt`` from the palm's normal towards the thumb side (+y), and its flexion
    #: curls it towards the fingers (+x), against them.
    thumb_base: tuple = (-0.020, 0.010)
    thumb_tilt: float = math.radians(20.0)
    #: Motor: rotor inertia [kg m²] and gear ratio; reflected inertia ρ² I_m per joint.
    rotor_inertia: float = 6.0e-8
    gear_ratio: float = 200.0
    #: Motor rating: the joint torque limit = ρ η τ_motor (continuous torque 2.1 mN·m,
    #: gear efficiency 0.7, ρ = 200 → 0.294 N·m).
    motor_torque: float = 2.1e-3
    gear_efficiency: float = 0.7
    #: Joint limits (lower, upper): abduction/roll j1 and the flexion joints j2-j4.
    abduction_limits: tuple = (math.radians(-15), math.radians(15))
    thumb_roll_limits: tuple = (math.radians(-10), math.radians(100))
    flexion_limits: tuple = (math.radians(-10), math.radians(100))
    #: The palm's pose in the world: origin, and roll about world x (π: palm facing down).
    palm_position: tuple = (0.0, 0.0, 0.30)
    palm_roll: float = math.pi

    def __post_init__(self) -> None:
        for name in ("hand_length", "palm_length", "palm_width", "palm_thickness",
                     "palm_mass", "link_radius", "rotor_inertia", "gear_ratio",
                     "motor_torque", "gear_efficiency"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"HandDescription.{name} must be a finite number > 0, "
                                 f"got {value!r}")
        if len(self.phalanx_fractions) != 5 or len(self.finger_base_y) != 4:
            raise ValueError("HandDescription: phalanx_fractions needs 5 rows (thumb, "
                             "index, middle, ring, little), finger_base_y 4 entries")
        if len(self.link_masses) != 4 or min(self.link_masses) <= 0:
            raise ValueError("HandDescription.link_masses needs 4 masses > 0")

    @property
    def effort_limit(self) -> float:
        """The joint torque limit of every motor [N·m]: ρ η τ_motor."""
        return self.gear_ratio * self.gear_efficiency * self.motor_torque

    @property
    def reflected_inertia(self) -> float:
        """J_r of the thesis' eqs (2), (6)-(9): the rotor seen at the joint, ρ² I_m."""
        return self.gear_ratio ** 2 * self.rotor_inertia

    def phalanx_lengths(self, finger: str) -> tuple[float, float, float]:
        row = self.phalanx_fractions[FINGERS.index(finger)]
        return tuple(self.hand_length * f for f in row)


def coupling_matrices(plant, hand_instance=None) -> tuple[np.ndarray, np.ndarray]:
    """(S, B), both nv × 16 for a plant holding the hand (in actuation order).

    S maps motor velocities to generalized velocities, v = S v_m (a coupled j4 moves with
    its j3), so the dynamics seen by the motors are Sᵀ M S, Sᵀ g, … .  B places a motor
    torque on its own joint's coordinate (the plant's actuation matrix), so Sᵀ B = I.
    """
    nv = plant.num_velocities()
    S = np.zeros((nv, len(ACTUATED)))
    B = np.zeros((nv, len(ACTUATED)))
    index = {name: i for i, name in enumerate(ACTUATED)}
    for name in JOINTS:
        joint = plant.GetJointByName(name) if hand_instance is None else \
            plant.GetJointByName(name, hand_instance)
        motor = index.get(name, index.get(COUPLED.get(name, "")))
        S[joint.velocity_start(), motor] = 1.0
        if name in index:
            B[joint.velocity_start(), motor] = 1.0
    return S, B
