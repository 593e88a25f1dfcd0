"""mpdrake: movement primitives as Drake systems.

``import mpdrake as mp`` gives what a first program needs::

    t, Y = mp.reach_demo()                         # a demonstration: times (T,), joints (T, 7)
    dmp = mp.fit_dmp(t, Y, "ijspeert2013")         # learn a DMP (mp.PRESETS lists formulations)
    arm = mp.build_dmp_arm(dmp)                    # the DMP drives a simulated LWR-4 arm
    mp.save_primitive(dmp, "reach.json")

The methods live in ``mpdrake.systems.<method>`` (``dmp``, ``cmp``), the robots in
``mpdrake.models``, complete worlds in ``mpdrake.diagrams``, the papers' experiments in
``mpdrake.experiments`` (``mpdrake reproduce NAME`` on the command line), and ``Sweep`` runs
many independent simulations on every core or on a Dask cluster.
"""

__version__ = "0.1.0"

from mpdrake.diagrams.arm import ArmDiagram, ArmGains, build_arm, build_dmp_arm
from mpdrake.diagrams.cmp_arm import (PAPER_MODEL, UNMODELLED_HAND, CmpArm, ControllerModel,
                                      World, build_cmp_arm)
from mpdrake.diagrams.describe import connections
from mpdrake.demonstrations import discrete_periodic_demo, periodic_demo, reach_demo
from mpdrake.models import Lwr4Description, make_lwr4_plant
from mpdrake.sweep import RunFailure, Stage, Sweep, SweepError, run_sweep
from mpdrake.systems.cmp import (CompliantImpedanceController, CompliantMovementPrimitive,
                                 Schedule, TorquePrimitive, TorquePrimitiveSource, fit_cmp,
                                 fit_torque_primitive, learn_cmp, load_cmp, run_schedule,
                                 save_cmp)
from mpdrake.systems.dmp import (PRESETS, CanonicalSystem, DiscretePeriodicPhase, DiscretePhase,
                                 Dmp, DmpFormulation, DmpPorts, DmpPrimitive, PeriodicPhase,
                                 add_dmp, fit_dmp, formulation, load_primitive, save_primitive)

__all__ = [
    "__version__",
    # DMPs
    "fit_dmp", "formulation", "PRESETS", "DmpFormulation", "DmpPrimitive", "DiscretePhase",
    "PeriodicPhase", "DiscretePeriodicPhase", "Dmp", "CanonicalSystem", "add_dmp", "DmpPorts",
    "save_primitive", "load_primitive",
    # compliant movement primitives
    "TorquePrimitive", "CompliantMovementPrimitive", "fit_torque_primitive", "fit_cmp",
    "learn_cmp", "Schedule", "run_schedule", "TorquePrimitiveSource",
    "CompliantImpedanceController", "save_cmp", "load_cmp",
    # robots and worlds
    "make_lwr4_plant", "Lwr4Description", "build_arm", "build_dmp_arm", "ArmDiagram", "ArmGains",
    "build_cmp_arm", "CmpArm", "World", "ControllerModel", "PAPER_MODEL", "UNMODELLED_HAND",
    "connections",
    # demonstrations
    "reach_demo", "periodic_demo", "discrete_periodic_demo",
    # sweeps of independent runs
    "Sweep", "Stage", "run_sweep", "SweepError", "RunFailure",
]
