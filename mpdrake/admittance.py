"""The admittance loop of the thesis "Dexterous Manipulation with a Robotic Hand", Fig. 7.

Every public block and function of ``mpdrake.systems.admittance``; ``mpdrake.admittance.__all__``
lists them."""

from mpdrake.systems import admittance as _method
from mpdrake.systems.admittance import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
