"""Probabilistic movement primitives (Paraschos et al. 2013) and the primitive library learned
from directed demonstrations (Oikonomou et al. 2023, Sections 3.1-3.2).

Every public block and function of ``mpdrake.systems.promp``; ``mpdrake.promp.__all__``
lists them."""

from mpdrake.systems import promp as _method
from mpdrake.systems.promp import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
