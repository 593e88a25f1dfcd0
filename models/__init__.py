"""Robot and scene models shipped with mpdrake, and the functions that load them into Drake.

The folder holding this file is a ROS-style package named ``mpdrake`` (see ``package.xml``),
so models are addressed as ``package://mpdrake/<name>/<name>.sdf`` once
:func:`add_mpdrake_package` has registered it with a parser's package map.  Each module does
one thing; every public name is re-exported here:

* ``package``: where the model files are (``MODELS_DIR``, ``model_path``, ``model_url``,
  ``add_mpdrake_package``);
* ``lwr4``: the KUKA LWR-4 arm (``add_lwr4``, ``lwr4_home_position``) and
  ``make_lwr4_plant``, which builds the simulated plant and the controller's model plant
  from one ``Lwr4Description``;
* ``dynamics_errors``: the errors of an identified model (``DynamicsErrors``: link masses
  and centres of mass of the controller's model off by a reproducible draw);
* ``cmp_scene``: the world of the compliant-movement-primitive experiments (gripper, table,
  payload, soft obstacle; ``add_gripper`` and the functions after it);
* ``cmp_platform``: a box on the CMP table whose top is a raised place (``Platform``,
  ``add_platform``; the goal heights of Deniša et al. 2016 Table II);
* ``handle_table``: the height-adjustable table with a crank handle of the periodic CMP
  experiment (``HandleTableDescription``, ``add_handle_table``, ``grip_handle``, the crank's
  friction ``CrankLoad`` and the camera's height estimate ``MeasuredHeight``);
* ``agilus``: the KUKA KR 6 R900 sixx (KR AGILUS) 6-DOF arm, position-controlled
  (``AgilusDescription``, ``make_agilus_plant``, ``add_agilus``);
* ``gifu_hand``: the 16-DOF, 20-joint hand in the layout of the Gifu Hand III
  (``HandDescription``, ``make_hand_plant``, ``hand_model_plant``, ``coupling_matrices``,
  the joint names ``ACTUATED``, ``JOINTS``, ``COUPLED``, ``FINGERS`` and the objects);
* ``baxter``: Baxter's right arm on a fixed torso from Rethink Robotics' published URDF
  tables (``make_baxter_plant``, ``baxter_home_position``, ``BAXTER_JOINTS``, ...);
* ``humanoid``: the dual-arm humanoid upper body holding a box on two bushings
  (``HumanoidDescription``, ``make_dual_arm_plant``, ``arm_model_plant``, ``HOME``) and the
  hands' force sensors (``HandForceSensor``, ``add_hand_force_sensors``);
* ``soft_arm``: the two-module tendon-driven soft arm of Oikonomou et al. 2023
  (``SoftArmDescription``, ``make_soft_arm_plant``, ``Tendons``, ``TipTracker``).

* ``robot`` / ``robot_plant``: any robot from a URDF, SDFormat or MJCF file
  (``load_robot``) as a ``RobotDescription`` that builds the simulated plant and the
  controller's model (``RobotPlant``); the papers' robots are descriptions of the same kind
  (``lwr4_robot`` …). ``description_file`` and ``meshes`` make real files parse.

Model sources and assumptions are documented in ``README.md``.

Example::

    from pydrake.systems.framework import DiagramBuilder
    from mpdrake.models import Lwr4Description, lwr4_home_position, make_lwr4_plant

    arm = Lwr4Description()
    builder = DiagramBuilder()
    sim = make_lwr4_plant(arm, time_step=1e-3, builder=builder)  # the simulated arm
    model = make_lwr4_plant(arm).plant                           # the controller's model
    sim.plant.SetDefaultPositions(sim.arm, lwr4_home_position())
"""

from __future__ import annotations

from . import (agilus, baxter, cmp_platform, cmp_scene, dynamics_errors, gifu_hand,
               handle_table, humanoid, lwr4, meshes, package, robot, robot_plant, soft_arm)
from .agilus import *  # noqa: F403  (each module's __all__ lists its public names)
from .baxter import *  # noqa: F403
from .cmp_scene import *  # noqa: F403
from .cmp_platform import *  # noqa: F403
from .dynamics_errors import *  # noqa: F403
from .gifu_hand import *  # noqa: F403
from .handle_table import *  # noqa: F403
from .humanoid import *  # noqa: F403
from .lwr4 import *  # noqa: F403
from .package import *  # noqa: F403
from .robot import *  # noqa: F403
from .robot_plant import *  # noqa: F403
from .soft_arm import *  # noqa: F403

__all__ = [*robot.__all__, *robot_plant.__all__, *package.__all__, *lwr4.__all__, *cmp_scene.__all__, *dynamics_errors.__all__,
           *handle_table.__all__,
           *humanoid.__all__, *cmp_platform.__all__, *soft_arm.__all__, *agilus.__all__,
           *gifu_hand.__all__, *baxter.__all__]
