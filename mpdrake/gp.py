"""Gaussian-process regression of many outputs over one query (Rasmussen and Williams 2006),
as Deniša et al. 2016 use it to generalise compliant movement primitives, eqs (36)-(39).

Every public block and function of ``mpdrake.systems.gp``; ``mpdrake.gp.__all__``
lists them."""

from mpdrake.systems import gp as _method
from mpdrake.systems.gp import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
