"""Skills learned from teleoperation (Fang et al. 2019, Sections 3.2 and 4.3): the
rotation-invariant DMP of eqs (8)-(13), the skill library and its file, DTW distance and the
similarity of Algorithm 1.

Every public block and function of ``mpdrake.systems.skills``; ``mpdrake.skills.__all__``
lists them."""

from mpdrake.systems import skills as _method
from mpdrake.systems.skills import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
