"""Coupling of two movement primitives learned by iterative learning control (Gams, Ude and
Morimoto 2015): the feedback errors of eqs (5), (6), (8), (9), the coupling-term source of
eqs (7), (17) and the ILC update of eq (7).

Every public block and function of ``mpdrake.systems.coupling``; ``mpdrake.coupling.__all__``
lists them."""

from mpdrake.systems import coupling as _method
from mpdrake.systems.coupling import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
