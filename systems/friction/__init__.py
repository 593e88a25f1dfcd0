"""Joint friction of the thesis "Dexterous Manipulation with a Robotic Hand" (Chapter 2),
eq (1): per joint and per direction of motion an offset (stiction) plus a viscous slope,

    T_fr(θ̇) = λ1 + λ2 θ̇   (θ̇ > 0),      T_fr(θ̇) = −λ3 + λ4 θ̇   (θ̇ < 0),

the torque a motor must add to move the joint (the friction acting on the joint is −T_fr).
``PiecewiseFriction`` holds λ1…λ4 per joint and evaluates eq (1); ``fit_piecewise_friction``
identifies them from (velocity, friction torque) samples recorded during ramp inputs, as the
thesis' Fig. 2a; ``ramp_reference`` makes those ramps.  Pure numpy: the truth plant's friction
block is ``mpdrake.diagrams.friction.add_piecewise_friction``.
"""

from .identify import fit_piecewise_friction, ramp_reference
from .model import PiecewiseFriction, hand_truth_friction

__all__ = ["PiecewiseFriction", "hand_truth_friction", "fit_piecewise_friction",
           "ramp_reference"]
