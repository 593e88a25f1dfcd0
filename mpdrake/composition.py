"""Composition of ProMPs along a desired path (Oikonomou et al. 2023, Sections 3.4-3.5):
segmentation, the LP of eqs (1)-(3), blending (4), replanning (5) and the ``ProMPPlanner``
block.

Every public block and function of ``mpdrake.systems.composition``; ``mpdrake.composition.__all__``
lists them."""

from mpdrake.systems import composition as _method
from mpdrake.systems.composition import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
