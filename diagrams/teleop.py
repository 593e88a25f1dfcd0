"""The teleoperation world of Fang et al. 2019 Section 2.2: the wearable device's readings
→ Table 1 mapping → per-joint velocity-mode PID (eq 1) or the position-mode baseline →
Baxter's joint servos → the arm (``build_teleop``).

The device plays back a ``DeviceRecord`` (a ``TrajectorySource`` of its quaternions held
between samples). The joint servo tracks the velocity command as Baxter's velocity mode
does: its position reference is the command's running integral (a ``DiscreteTimeIntegrator``
at the plant's step), and the plant's SAP PD actuators track [∫u, u] with gravity
compensation (Drake's ``InverseDynamics``) on the actuation input.

The mapping and the controller both update every ``period`` (10 ms) at the same instants, so
the controller acts on the targets of the previous sample: one sample of transport delay, as
between two ROS nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (DiscreteTimeIntegrator, LogVectorOutput, Multiplexer,
                                        TrajectorySource)
from pydrake.trajectories import PiecewisePolynomial

from mpdrake.models.baxter import BAXTER_JOINTS, RIGHT_ARM_MOUNT, BaxterPlant, make_baxter_plant
from mpdrake.systems.teleop.controllers import MappingSystem, PidGains, PositionMode, VelocityPid
from mpdrake.systems.teleop.device import DeviceRecord
from mpdrake.systems.teleop.kinematics import ArmChain, rpy_matrix
from mpdrake.systems.teleop.mapping import JointMapping

__all__ = ["baxter_chain", "TeleopSettings", "TeleopDiagram", "build_teleop"]

VELOCITY_LIMITS = np.array([j.velocity for j in BAXTER_JOINTS])


def baxter_chain() -> ArmChain:
    """The joint-axis chain of Baxter's right arm (its URDF's mount and joint rpy)."""
    return ArmChain(rpy_matrix(RIGHT_ARM_MOUNT[1]), [rpy_matrix(j.rpy) for j in BAXTER_JOINTS])


@dataclass(frozen=True)
class TeleopSettings:
    """The loop's rates and gains (assumed: the paper gives none). Velocity mode: eq (1)
    with kp = 20 1/s, ki = 20 1/s², kd = 0.05 (the continuous gains; ``PidGains``),
    every 10 ms. Position mode: a new IK target every 0.1 s, joints moved at a fixed safe
    0.75 rad/s (Baxter's default joint-position speed ratio 0.3 of its 2.5 rad/s)."""

    period: float = 0.01
    plant_step: float = 1e-3
    kp: float = 20.0
    ki: float = 20.0
    kd: float = 0.05
    ik_period: float = 0.1
    safe_speed: float = 0.75

    def gains(self) -> PidGains:
        return PidGains.from_continuous(self.kp, self.ki, self.kd, self.period)


@dataclass
class TeleopDiagram:
    """A built teleoperation diagram and handles to its parts. It owns the controller's
    model plant (``model``) that gravity compensation reads: keep it while simulating."""

    diagram: Diagram
    arm: BaxterPlant
    state_log: object
    target_log: object
    command_log: object
    integrator: DiscreteTimeIntegrator
    q0: np.ndarray
    model: object = None
    meshcat: Meshcat | None = None

    def simulator(self):
        from pydrake.systems.analysis import Simulator
        sim = Simulator(self.diagram)
        context = sim.get_mutable_context()
        plant = self.arm.plant
        plant.SetPositions(plant.GetMyMutableContextFromRoot(context), self.q0)
        self.integrator.set_integral_value(
            self.integrator.GetMyMutableContextFromRoot(context), self.q0)
        return sim


def build_teleop(record: DeviceRecord, mode: str = "velocity", *,
                 settings: TeleopSettings = TeleopSettings(),
                 meshcat: Meshcat | None = None) -> TeleopDiagram:
    """Device → mapping → ``mode`` ("velocity": eq (1); "position": the baseline) → servo →
    Baxter. The arm starts at rest where the mapping puts the first reading."""
    if mode not in ("velocity", "position"):
        raise ValueError(f"mode must be 'velocity' or 'position', got {mode!r}")
    chain = baxter_chain()
    mapping = JointMapping.calibrated(chain, record.calibration_reading,
                                      record.calibration_posture)
    q0 = mapping.targets(record.quaternions[0])
    builder = DiagramBuilder()
    arm = make_baxter_plant(time_step=settings.plant_step, builder=builder)
    plant = arm.plant
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, arm.scene_graph, meshcat)
    device = builder.AddNamedSystem("device", TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold(record.t - record.t[0], record.quaternions.T)))
    table1 = builder.AddNamedSystem("mapping", MappingSystem(mapping, settings.period, q0))
    builder.Connect(device.get_output_port(), table1.quaternion_input)
    if mode == "velocity":
        controller = VelocityPid(settings.gains(), settings.period, VELOCITY_LIMITS)
    else:
        controller = PositionMode(7, settings.period, settings.ik_period, settings.safe_speed)
    controller = builder.AddNamedSystem(f"{mode}_mode", controller)
    builder.Connect(table1.targets_output, controller.target_input)
    # measured joint positions: the first 7 entries of the arm's state
    demux_q = builder.AddNamedSystem("measured_q", _first(7, of=14))
    builder.Connect(plant.get_state_output_port(arm.arm), demux_q.get_input_port())
    builder.Connect(demux_q.get_output_port(), controller.measured_input)
    integrator = builder.AddNamedSystem("servo_reference",
                                        DiscreteTimeIntegrator(7, settings.plant_step))
    builder.Connect(controller.velocity_output, integrator.get_input_port())
    mux = builder.AddNamedSystem("servo_desired_state", Multiplexer([7, 7]))
    builder.Connect(integrator.get_output_port(), mux.get_input_port(0))
    builder.Connect(controller.velocity_output, mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), plant.get_desired_state_input_port(arm.arm))
    model = make_baxter_plant().plant  # the controller's model (kept alive by the result)
    gravity = builder.AddNamedSystem("gravity_compensation", InverseDynamics(
        model, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
    builder.Connect(plant.get_state_output_port(arm.arm), gravity.get_input_port_estimated_state())
    builder.Connect(gravity.get_output_port_generalized_force(), plant.get_actuation_input_port())
    logs = [LogVectorOutput(port, builder, settings.period) for port in
            (plant.get_state_output_port(arm.arm), table1.targets_output,
             controller.velocity_output)]
    return TeleopDiagram(builder.Build(), arm, *logs, integrator, q0, model, meshcat)


def _first(n: int, of: int):
    """A gain passing the first ``n`` of ``of`` entries (the positions of a state)."""
    from pydrake.systems.primitives import MatrixGain
    return MatrixGain(np.eye(of)[:n])
