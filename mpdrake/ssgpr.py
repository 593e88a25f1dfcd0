"""Incremental sparse spectrum Gaussian-process regression (I-SSGPR, Gijsberts and Metta
2013), the online inverse model of Oikonomou et al. 2023.

Every public block and function of ``mpdrake.systems.ssgpr``; ``mpdrake.ssgpr.__all__``
lists them."""

from mpdrake.systems import ssgpr as _method
from mpdrake.systems.ssgpr import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
