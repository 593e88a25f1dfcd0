"""Robots: ``load_robot`` reads any URDF, SDFormat or MJCF file into a ``RobotDescription``
that builds the simulated plant and the controller's model (``RobotPlant``); and the robots
and scenes of the five works as descriptions of the same kind: the KUKA LWR-4 and the CMP scene (Deniša et al. 2016), the dual-arm
humanoid (Gams et al. 2015), the soft arm (Oikonomou et al. 2023), Baxter's arm (Fang et al.
2019), the KR AGILUS and the Gifu-type hand (the thesis "Dexterous Manipulation with a
Robotic Hand"), and the functions that load models into Drake.

The same names as ``mpdrake.models``: ``__all__`` is ``mpdrake.models.__all__``, read when
this module is imported, so what the models package adds appears here too."""

from mpdrake import models as _models
from mpdrake.models import *  # noqa: F403  (its __all__)

__all__ = list(_models.__all__)
