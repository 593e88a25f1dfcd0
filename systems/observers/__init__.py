"""Sensorless joint-torque and fingertip-force estimation (thesis "Dexterous Manipulation with a
Robotic Hand", Chapter 2):

* ``DynamicsCompensation``: eq (5)'s feedforward T_gr + T_cc + T_fr from a model plant;
* ``DobParameters`` / ``DisturbanceObserver``: the per-joint disturbance observer of
  eqs (7)-(9) with the rotor inertia J_r and cut-off g;
* ``MomentumObserver``: the generalized-momentum residual (De Luca and Mattone 2003), the
  acceleration-free alternative with the whole model;
* ``FingertipForce`` / ``fingertip_forces``: eq (10), F_tip = J⁻ᵀ T_ext (pseudo-inverse when
  J is not square).
"""

from .compensation import DynamicsCompensation
from .dob import DobParameters, dob_update
from .dob_system import DisturbanceObserver
from .fingertip import FingertipForce, fingertip_forces
from .momentum_system import MomentumObserver

__all__ = ["DynamicsCompensation", "DobParameters", "dob_update",
           "DisturbanceObserver", "MomentumObserver", "FingertipForce", "fingertip_forces"]
