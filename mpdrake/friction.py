"""Joint friction of the thesis "Dexterous Manipulation with a Robotic Hand" (Chapter 2),
eq (1): the piecewise model per joint and direction, and its identification (Fig. 2a).

Every public block and function of ``mpdrake.systems.friction``; ``mpdrake.friction.__all__``
lists them."""

from mpdrake.systems import friction as _method
from mpdrake.systems.friction import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
