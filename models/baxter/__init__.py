"""Baxter's right arm (Rethink Robotics) from its published URDF tables: ``description``
(the numbers and their sources), ``plant`` (``make_baxter_plant``)."""

from . import description, plant
from .description import *  # noqa: F403
from .plant import *  # noqa: F403
from .plant import hand_position

__all__ = [*description.__all__, *plant.__all__, "hand_position"]
