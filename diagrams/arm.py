"""Builders that put a movement primitive in charge of any arm.

``build_dmp_arm``: DMP → desired state and acceleration → Drake's
``InverseDynamicsController`` (on a separate, continuous controller plant) → the discrete
``MultibodyPlant`` arm. ``build_arm`` is the same loop around any reference source. The arm
is a ``RobotDescription`` (``mpdrake.models.load_robot`` for your own, ``lwr4_robot()`` for
the papers' LWR-4): its simulated plant and the controller's model come from it.

Example, a DMP learned on a Panda driving the Panda::

    panda = mp.load_robot(urdf, package_paths=..., locked={"panda_finger_joint1": 0.0,
                                                           "panda_finger_joint2": 0.0})
    arm = mp.build_dmp_arm(mp.fit_dmp(t, Q, "ijspeert2013"), panda)
    arm.simulator().AdvanceTo(2.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from mpdrake.models import RobotDescription, RobotPlant
from mpdrake.systems.dmp.builder import DmpPorts, add_dmp
from mpdrake.systems.dmp.primitive import DmpPrimitive


@dataclass(frozen=True)
class ArmGains:
    """Inverse-dynamics PID gains (per joint, in 1/s², 1/s³, 1/s: IDC multiplies by M(q)).

    Defaults: ω_n = 30 rad/s, critically damped, no integral term.
    """

    kp: float | np.ndarray = 900.0
    kd: float | np.ndarray = 60.0
    ki: float | np.ndarray = 0.0

    def arrays(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for name in ("kp", "ki", "kd"):
            v = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (n,)).copy()
            if np.any(v < 0) or not np.all(np.isfinite(v)):
                raise ValueError(f"gain {name} must be finite and >= 0, got {v}")
            out.append(v)
        return tuple(out)


@dataclass
class ArmDiagram:
    """A built arm diagram and handles to its parts.

    ``state_log`` logs the plant state [q, v]; ``reference_log`` the desired state.
    ``dmp`` is None for the trajectory baseline.
    """

    diagram: Diagram
    plant: MultibodyPlant
    controller_plant: MultibodyPlant
    controller: InverseDynamicsController
    state_log: VectorLogSink
    reference_log: VectorLogSink
    dmp: DmpPorts | object | None = None
    meshcat: Meshcat | None = None
    primitive: DmpPrimitive | None = None
    #: The simulated robot (its description, instance, joints, frames).
    robot: RobotPlant | None = None
    #: Where the arm starts when no primitive says (joint positions), e.g. a ProMP's mean.
    start: np.ndarray | None = None

    def simulator(self, q0: np.ndarray | None = None, v0: np.ndarray | None = None) -> Simulator:
        """A simulator whose arm starts at (q0, v0); default: the primitive's start, at rest."""
        sim = Simulator(self.diagram)
        context = sim.get_mutable_context()
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        if q0 is None and self.primitive is not None:
            q0 = self.primitive.y0
            v0 = self.primitive.ydot0 if v0 is None else v0
        if q0 is None:
            q0 = self.start
        if q0 is not None:
            self.plant.SetPositions(plant_context, np.asarray(q0, dtype=float))
        if v0 is not None:
            self.plant.SetVelocities(plant_context, np.asarray(v0, dtype=float))
        return sim


def check_arm(robot: RobotDescription, n_dof: int | None = None, what: str = "primitive"
              ) -> None:
    """Raise unless ``robot`` is a fully actuated arm (every position an actuated joint, as
    an inverse-dynamics controller needs) with ``n_dof`` joints, naming both numbers."""
    if not isinstance(robot, RobotDescription):
        raise TypeError(f"robot must be a RobotDescription (mpdrake.models.load_robot, "
                        f"lwr4_robot(), ...), got {type(robot).__name__}")
    built = robot.build()
    nq, nv = built.plant.num_positions(), built.plant.num_velocities()
    if nq != built.n_dof or nv != built.n_dof:
        raise ValueError(f"{robot.name} has {nq} positions but {built.n_dof} actuated joints "
                         f"{built.joints}: lock the others (RobotDescription.locked) or "
                         "actuate them to drive it as an arm")
    if n_dof is not None and n_dof != built.n_dof:
        raise ValueError(f"the {what} has {n_dof} DOFs but {robot.name} has {built.n_dof} "
                         f"actuated joints {built.joints}")


def _arm_plants(robot: RobotDescription, time_step: float, meshcat: Meshcat | None,
                builder: DiagramBuilder):
    # The simulated arm and the controller's model come from one description: simulated
    # discrete with its geometry, modelled as a separate continuous plant.
    sim = robot.build(time_step=time_step, builder=builder)
    controller_plant = robot.model().plant
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, sim.scene_graph, meshcat)
    return sim, controller_plant


def _add_controller(builder, plant, controller_plant, gains: ArmGains):
    kp, ki, kd = gains.arrays(plant.num_positions())
    controller = builder.AddNamedSystem(
        "controller",
        InverseDynamicsController(controller_plant, kp, ki, kd, has_reference_acceleration=True))
    builder.Connect(plant.get_state_output_port(), controller.get_input_port_estimated_state())
    builder.Connect(controller.get_output_port_control(), plant.get_actuation_input_port())
    return controller


def build_arm(reference, robot: RobotDescription, *, time_step: float = 1e-3,
              gains: ArmGains = ArmGains(), meshcat: Meshcat | None = None,
              log_period: float = 1e-3, primitive: DmpPrimitive | None = None,
              start=None) -> ArmDiagram:
    """Any reference drives ``robot`` through Drake's ``InverseDynamicsController``.

    ``reference(builder)`` adds the source of the reference to ``builder`` and returns
    ``(block, desired_state_port, desired_acceleration_port)``; ``block`` becomes
    ``ArmDiagram.dmp``. ``build_dmp_arm`` passes a DMP; the benchmarks pass C++ sources.

    Raises:
        ValueError: ``robot`` is not fully actuated, or ``primitive`` has another number of
            DOFs than it has joints.
    """
    check_arm(robot, None if primitive is None else primitive.n_dof)
    builder = DiagramBuilder()
    sim, controller_plant = _arm_plants(robot, time_step, meshcat, builder)
    plant = sim.plant
    controller = _add_controller(builder, plant, controller_plant, gains)
    block, desired_state, acceleration = reference(builder)
    builder.Connect(desired_state, controller.get_input_port_desired_state())
    builder.Connect(acceleration, controller.get_input_port_desired_acceleration())
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, log_period)
    reference_log = LogVectorOutput(desired_state, builder, log_period)
    return ArmDiagram(builder.Build(), plant, controller_plant, controller, state_log,
                      reference_log, block, meshcat, primitive, sim,
                      None if start is None else np.asarray(start, dtype=float))


def build_dmp_arm(primitive: DmpPrimitive, robot: RobotDescription, *,
                  time_step: float = 1e-3, gains: ArmGains = ArmGains(),
                  meshcat: Meshcat | None = None, log_period: float = 1e-3,
                  dmp_time_step: float | None = None) -> ArmDiagram:
    """The DMP drives ``robot`` (its DOFs are the robot's actuated joints, in order; a
    mismatch raises, naming both numbers). The diagram exports the DMP's ``tempo`` input (ν in 1/s: 1/τ or
    Ω) as ``dmp.tempo`` and its goal as ``dmp.goal``; fix them on the diagram context (and
    change them between ``AdvanceTo`` calls) to speed up, slow down or redirect the movement.

    ``dmp_time_step``: the DMP block's ``time_step``, by default the plant's (the fast path:
    one Python call a step); 0 makes it continuous. ``dmp`` of the result is the
    ``DmpPorts`` of ``add_dmp``."""
    def reference(builder):
        ports = add_dmp(builder, primitive, name="dmp",
                        time_step=time_step if dmp_time_step is None else dmp_time_step)
        builder.ExportInput(ports.system.tempo_input, "dmp.tempo")
        builder.ExportInput(ports.system.goal_input, "dmp.goal")
        return ports, ports.desired_state_output, ports.acceleration_output

    return build_arm(reference, robot, time_step=time_step, gains=gains, meshcat=meshcat,
                     log_period=log_period, primitive=primitive)


def build_promp_arm(promp, robot: RobotDescription, *, time_step: float = 1e-3,
                    promp_time_step: float | None = None, gains: ArmGains = ArmGains(),
                    meshcat: Meshcat | None = None, log_period: float = 1e-3) -> ArmDiagram:
    """A ProMP (Paraschos et al. 2013; conditioned or not) drives ``robot``: its mean as
    desired state and acceleration (``ProMPSource``) through Drake's inverse dynamics. The
    diagram exports the block's ``tempo`` input as ``promp.tempo`` (phase rate ν, 1/s;
    unconnected: 1/duration); the arm starts at rest at the mean's start.

    Raises:
        ValueError: the ProMP's number of DOFs is not the robot's, naming both."""
    from mpdrake.systems.promp import add_promp
    check_arm(robot, promp.n_dims, "ProMP")

    def reference(builder):
        block = add_promp(builder, promp, name="promp",
                          time_step=time_step if promp_time_step is None else promp_time_step)
        builder.ExportInput(block.tempo_input, "promp.tempo")
        return block, block.desired_state_output, block.desired_acceleration_output

    return build_arm(reference, robot, time_step=time_step, gains=gains, meshcat=meshcat,
                     log_period=log_period, start=promp.position(0.0)[0])


def build_cpg_arm(cpg, robot: RobotDescription, joints, *, held_positions=None,
                  time_step: float = 1e-3, gains: ArmGains = ArmGains(),
                  meshcat: Meshcat | None = None, log_period: float = 1e-3) -> ArmDiagram:
    """A ``CpgNetwork`` (Oikonomou et al. 2023 eq (6)) drives ``joints`` of ``robot`` (one
    oscillator each, in order), the other joints held at ``held_positions`` (all the
    robot's positions; default its home): θ, θ̇ and the network's own θ̈ as the reference
    of Drake's inverse dynamics (``add_cpg_joints``), so the joint tracks θ without the lag
    of a reference without acceleration. The arm starts at rest at θ(0)."""
    from mpdrake.systems.cpg import add_cpg_joints
    check_arm(robot)
    layout = robot.build()
    held = layout.home() if held_positions is None else np.asarray(held_positions, float)

    def reference(builder):
        block = builder.AddNamedSystem("cpg", cpg)
        ports = add_cpg_joints(builder, block, layout.plant, joints, held_positions=held)
        return block, ports.desired_state, ports.desired_acceleration

    # The start: the held positions with the driven joints at θ(0) of the network's state.
    start = held.copy()
    driven = [layout.plant.GetJointByName(name, layout.instance).position_start()
              for name in ([joints] if isinstance(joints, str) else joints)]
    start[driven] = cpg.position_output.Eval(cpg.CreateDefaultContext())
    return build_arm(reference, robot, time_step=time_step, gains=gains, meshcat=meshcat,
                     log_period=log_period, start=start)
