"""The KR AGILUS under the thesis' RSI loop (the Dexterous Manipulation thesis, Sec. 3.5):
Algorithm 1's relative PD in joint mode (autonomous execution, replays, the delay test) or in
Cartesian mode (teleoperation), around KUKA's position servo.

    joint mode:      goal ─► RelativePdController ─► desired_state ─► plant (SAP PD servo)
                           ▲ measured = q                                 │
                           └──────────────────────────────────────────────┘
    Cartesian mode:  goal ─► RelativePdController ─► CommandPose ─► DifferentialInverse-
                           ▲ measured = FlangeState    KinematicsIntegrator ─► desired state
                           └──────────────────────────── (the robot's own IK) ─► plant

Gravity is compensated by Drake's ``InverseDynamics`` (gravity mode) on the plant's own model
(KUKA's servo holds its own weight); every block but the RSI controller and the two small
Cartesian conversions is Drake's C++.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.multibody.inverse_kinematics import (DifferentialInverseKinematicsIntegrator,
                                                  DifferentialInverseKinematicsParameters)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import (LogVectorOutput, MatrixGain,
                                        StateInterpolatorWithDiscreteDerivative, VectorLogSink)

from mpdrake.models.agilus import AgilusDescription, AgilusPlant, make_agilus_plant
from mpdrake.systems.tracker_teleop.cartesian import CommandPose, FlangeState
from mpdrake.systems.tracker_teleop.controller import RSI_CYCLE, RelativePdController
from mpdrake.systems.tracker_teleop.mapping import pose_state
from mpdrake.systems.tracker_teleop.relative_pd import (CARTESIAN_GAINS, JOINT_GAINS,
                                                        RelativePdGains)

from .logs import collect_logs

MODES = ("joint", "cartesian")


@dataclass(frozen=True, eq=False)
class AgilusRsi:
    """What :func:`build_agilus_rsi` built; ``run`` simulates it."""

    diagram: Diagram
    robot: AgilusPlant
    controller: RelativePdController
    mode: str
    logs: dict[str, VectorLogSink]
    home_state: np.ndarray   # the measured state at home (joint angles or flange pose)
    #: Cartesian mode: the robot's IK (Drake's DifferentialInverseKinematicsIntegrator)
    ik: DifferentialInverseKinematicsIntegrator | None = None

    def initialize(self, context) -> None:
        """Start a run from home in ``context`` (the diagram's): the robot's IK integrates
        from the arm's home (its own default is q = 0)."""
        if self.ik is not None:
            self.ik.SetPositions(self.ik.GetMyMutableContextFromRoot(context),
                                 self.robot.description.home)

    def run(self, duration: float) -> dict[str, np.ndarray]:
        """Simulate from home for ``duration`` s; the logs at the RSI cycle: ``t``, ``goal``,
        ``command``, ``measured`` (T × 6), ``state`` ([q; v] of the arm, T × 12)."""
        simulator = Simulator(self.diagram)
        self.initialize(simulator.get_mutable_context())
        simulator.AdvanceTo(float(duration))
        return collect_logs(self.logs, simulator.get_context())


def home_flange_pose(robot: AgilusPlant):
    """The flange's pose at the description's home."""
    context = robot.plant.CreateDefaultContext()
    return robot.plant.CalcRelativeTransform(context, robot.plant.world_frame(), robot.flange)


def build_agilus_rsi(goal: OutputPort | None = None, *, builder: DiagramBuilder | None = None,
                     mode: str = "joint", gains: RelativePdGains | None = None,
                     description: AgilusDescription = AgilusDescription(),
                     cycle: float = RSI_CYCLE, time_step: float = 1e-3,
                     add_payload: Callable | None = None, load: SpatialInertia | None = None,
                     extend: Callable | None = None) -> AgilusRsi:
    """The arm at home under Algorithm 1 in ``mode`` (default gains: the thesis' for it).

    ``goal``: an output port (6) of a system already in ``builder``: joint angles in joint
    mode, [flange position; ZYX angles of its rotation since home] in Cartesian mode (e.g.
    ``TrackerTarget.goal_output``). The logs are taken every ``cycle``.

    A payload (``add_payload(plant, flange, scene_graph)``, see ``make_agilus_plant``) is
    simulated in the same plant; the servo's gravity compensation then uses a model of the
    arm carrying ``load`` (KUKA's load data for the payload, a rigid body at the flange;
    None: the payload's weight is left to the servo). ``extend(builder, robot)``, called
    before the diagram is built, connects the payload's own systems and may return more
    logs ({name: VectorLogSink}) for ``run``.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    if (builder is None) != (goal is None):
        raise ValueError("pass goal together with the builder that holds its system")
    builder = builder or DiagramBuilder()
    gains = gains or (JOINT_GAINS if mode == "joint" else CARTESIAN_GAINS)
    robot = make_agilus_plant(description, time_step=time_step, builder=builder,
                              add_payload=add_payload)
    plant, arm = robot.plant, robot.arm
    # Gravity of the arm (and its load data): the plant itself for the bare arm, a model of
    # the loaded arm when the plant carries more than the arm.
    if add_payload is None:
        gravity = builder.AddSystem(InverseDynamics(
            plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
    else:
        # the diagram owns the model plant (InverseDynamics only keeps a reference to it)
        model = builder.AddSystem(make_agilus_plant(description, time_step=0.0,
                                                    load=load).plant)
        model.set_name("gravity_model")
        gravity = builder.AddSystem(InverseDynamics(
            model, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
    builder.Connect(plant.get_state_output_port(arm), gravity.get_input_port_estimated_state())
    builder.Connect(gravity.get_output_port_generalized_force(),
                    plant.get_actuation_input_port(arm))
    q_home = np.asarray(description.home, float)
    X_home = home_flange_pose(robot)
    ik = None
    if mode == "joint":
        home_state = q_home
        measured = builder.AddSystem(MatrixGain(np.hstack([np.eye(6), np.zeros((6, 6))])))
        builder.Connect(plant.get_state_output_port(arm), measured.get_input_port())
        controller = builder.AddSystem(RelativePdController(gains, q_home, cycle=cycle))
        builder.Connect(measured.get_output_port(), controller.measured_input)
        builder.Connect(controller.desired_state_output, plant.get_desired_state_input_port(arm))
    else:
        home_state = pose_state(X_home.translation(), X_home.rotation().matrix(),
                                X_home.rotation().matrix())
        measured = builder.AddSystem(FlangeState(plant, robot.flange, X_home.rotation()))
        builder.Connect(plant.get_body_poses_output_port(), measured.body_poses_input)
        controller = builder.AddSystem(RelativePdController(gains, home_state, cycle=cycle))
        builder.Connect(measured.measured_output, controller.measured_input)
        pose = builder.AddSystem(CommandPose(X_home.rotation()))
        builder.Connect(controller.command_output, pose.command_input)
        # KUKA's controller turns the Cartesian command into joint targets with its own
        # kinematics: Drake's differential IK on a model of the arm, within the joint limits.
        model = make_agilus_plant(description)
        params = DifferentialInverseKinematicsParameters(6, 6)
        lower, upper = description.position_limits
        params.set_joint_position_limits((lower, upper))
        params.set_joint_velocity_limits((-description.velocity_limits,
                                          description.velocity_limits))
        ik = builder.AddSystem(DifferentialInverseKinematicsIntegrator(
            model.plant, model.plant.world_frame(), model.flange, cycle, params))
        builder.Connect(pose.pose_output, ik.GetInputPort("X_AE_desired"))
        interpolate = builder.AddSystem(StateInterpolatorWithDiscreteDerivative(
            6, cycle, suppress_initial_transient=True))
        builder.Connect(ik.GetOutputPort("joint_positions"), interpolate.get_input_port())
        builder.Connect(interpolate.get_output_port(), plant.get_desired_state_input_port(arm))
        measured.set_name("flange_state")
        ik.set_name("robot_ik")
    if goal is not None:
        builder.Connect(goal, controller.goal_input)
    controller.set_name("rsi_relative_pd")
    source = measured.get_output_port() if mode == "joint" else measured.measured_output
    logs = {"command": LogVectorOutput(controller.command_output, builder, cycle),
            "measured": LogVectorOutput(source, builder, cycle),
            "state": LogVectorOutput(plant.get_state_output_port(arm), builder, cycle)}
    if goal is not None:
        logs["goal"] = LogVectorOutput(goal, builder, cycle)
    if extend is not None:
        logs.update(extend(builder, robot) or {})
    return AgilusRsi(builder.Build(), robot, controller, mode, logs, home_state,
                     ik if mode == "cartesian" else None)

