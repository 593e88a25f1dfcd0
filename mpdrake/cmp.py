"""Compliant movement primitives (Deniša, Gams, Ude and Petrič 2016): a DMP plus a torque
primitive executed by low-gain impedance control, learned by the high-gain protocol of
eq (24) and generalised over task queries by Gaussian processes (Section IV).

Every public block and function of ``mpdrake.systems.cmp``; ``mpdrake.cmp.__all__``
lists them."""

from mpdrake.systems import cmp as _method
from mpdrake.systems.cmp import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
