"""Human-in-the-loop ball swapping (the thesis "Dexterous Manipulation with a Robotic Hand",
Ch. 4), the numpy side: the hand's finger sines (``fingers``), the swap criterion
(``detector``), cycle cutting, replay loops and the flattest-acceleration choice (``cycles``),
linear PCA (``pca``), the autonomous policy from a rhythmic DMP (``policy``), the simulated
demonstrator and its learning (``demonstrator``) and its tracker block
(``demonstrator_system``). The worlds and runs are in ``mpdrake.diagrams.ball_swap_world``
and ``mpdrake.diagrams.ball_swap``."""

from .cycles import acceleration_cost, cut_cycles, flattest, looped
from .demonstrator import Learner, Rhythm, trial_score
from .demonstrator_system import DemonstratorTracker
from .detector import PalmZone, cycle_swaps, kept, pair_net_turn, pair_turn, swapped, traded
from .fingers import OMEGA, finger_columns, finger_sines, hand_home
from .pca import JointPca, fit_pca
from .policy import SwapPolicy, fit_policy

__all__ = ["OMEGA", "finger_sines", "finger_columns", "hand_home", "PalmZone", "kept",
           "swapped", "traded", "cycle_swaps", "pair_turn", "pair_net_turn", "cut_cycles",
           "acceleration_cost", "flattest", "looped", "JointPca", "fit_pca", "SwapPolicy",
           "fit_policy", "Rhythm", "Learner", "trial_score", "DemonstratorTracker"]
