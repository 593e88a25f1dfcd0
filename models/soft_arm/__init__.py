"""The two-module tendon-driven soft arm of Oikonomou et al. 2023 as a pseudo-rigid-body
MultibodyPlant: ``SoftArmDescription`` (assumed dimensions, see ``models/README.md``),
``make_soft_arm_plant``, the ``Tendons`` block (lengths, one-sided tensions, −Jᵀ T) and the
``TipTracker`` (the magnetic tracker's noisy tip position)."""

from .description import TICKS_PER_TURN, SoftArmDescription
from .plant import SoftArmPlant, make_soft_arm_plant
from .sensor import TipTracker
from .tendons import Tendons

__all__ = ["SoftArmDescription", "SoftArmPlant", "make_soft_arm_plant", "Tendons",
           "TipTracker", "TICKS_PER_TURN"]
