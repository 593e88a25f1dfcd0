"""Dynamic movement primitives: discrete (Ijspeert et al. 2013; Deniša et al. 2016), periodic
(Deniša et al. 2016; the thesis "Dexterous Manipulation with a Robotic Hand") and
discrete-periodic with the modified phase (Gams et al. 2015; Ernesti et al. 2012).

Every public block and function of ``mpdrake.systems.dmp``; ``mpdrake.dmp.__all__``
lists them."""

from mpdrake.systems import dmp as _method
from mpdrake.systems.dmp import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
