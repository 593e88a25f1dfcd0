"""Sensorless joint-torque and fingertip-force estimation (the thesis "Dexterous Manipulation
with a Robotic Hand", Chapter 2): the compensation of eq (5), the disturbance observer of
eqs (7)-(9), the momentum observer (De Luca and Mattone 2003) and the fingertip forces of
eq (10).

Every public block and function of ``mpdrake.systems.observers``; ``mpdrake.observers.__all__``
lists them."""

from mpdrake.systems import observers as _method
from mpdrake.systems.observers import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
