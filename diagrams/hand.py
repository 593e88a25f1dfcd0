"""The sensorless hand of the thesis "Dexterous Manipulation with a Robotic Hand", Chapter 2,
as one Diagram: the simulated hand (truth friction of eq (1), couplers, motors, objects), the
compensation of eq (5) from the controller's model, a disturbance observer per joint
(eqs (7)-(9)), the momentum observer beside it, the fingertip forces of eq (10), and either a
PD controller or the admittance loop of Fig. 7.  Everything runs at the controller's 500 Hz:
the plant is discrete (SAP) with the same 2 ms step, so its state output is sampled at
500 Hz and every block reads it once per step.

    reference ─► PD | AdmittanceLoop ─► T_inp ─(+)─► saturation (motor rating) ─► plant
                        ▲                      ▲ T_fr + T_gr + T_cc (eq 5)    │
                        └── T̂_ext ◄── DoB ◄── T_i = applied − compensation ◄─┘ θ̇, τ
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (Adder, ConstantVectorSource, Demultiplexer, Gain,
                                        LogVectorOutput, MatrixGain, Saturation,
                                        TrajectorySource)
from pydrake.trajectories import PiecewisePolynomial

from mpdrake.models.gifu_hand import (ACTUATED, FINGERS, HandDescription, HandPlant,
                                      coupling_matrices, hand_model_plant, make_hand_plant)
from mpdrake.systems.admittance import AdmittanceLoop, AdmittanceParameters
from mpdrake.systems.friction import PiecewiseFriction, hand_truth_friction
from mpdrake.systems.observers import (DisturbanceObserver, DobParameters,
                                       DynamicsCompensation, FingertipForce, MomentumObserver)

from .contact_force import GripperContactForce
from .friction import add_piecewise_friction

TIME_STEP = 2e-3          # s: 500 Hz controller (thesis Sec. 2.2.1), plant step alike
KP, KD = 1.0, 0.08        # N·m/rad, N·m·s/rad: the PD loop (ζ ≈ 0.8 on J_r + link)
DOB_CUTOFF = 100.0        # rad/s: g of eq (7) (time constant 10 ms; assumed)
#: Motor columns of each finger (thumb j1-j4, then j1-j3 per finger), for eq (10).
FINGER_COLUMNS = tuple(tuple(i for i, name in enumerate(ACTUATED) if name.startswith(f + "_"))
                       for f in FINGERS)


@dataclass(frozen=True)
class HandWorldOptions:
    """What a hand diagram contains.  ``admittance`` None: the PD controller (Drake's C++
    ``PidController``) only.  ``compensation_friction`` None: no friction compensation;
    ``compensate`` False: no compensation at all (T_cmd = T_inp)."""

    reference: PiecewisePolynomial
    admittance: AdmittanceParameters | None = None
    truth_friction: PiecewiseFriction | None = field(default_factory=hand_truth_friction)
    compensation_friction: PiecewiseFriction | None = None
    compensate: bool = True
    dob_cutoff: float = DOB_CUTOFF
    momentum_observer: bool = True
    kp: float = KP
    kd: float = KD
    mass_error: float = 0.10
    #: Called with the simulated plant before Finalize; returns a dict of named bodies.
    add_objects: Callable | None = None
    #: Desired contact torque τ_d (16) of the admittance loop, constant (None: 0).
    desired_torque: np.ndarray | None = None
    log: bool = True
    #: The fingertip forces of eq (10) (a Python block evaluated when read, e.g. logged).
    fingertip: bool = True


@dataclass
class HandWorld:
    """What :func:`build_hand_world` built.  ``systems``: "dob", "controller", and where
    present "compensation", "momentum", "fingertip", "plate_sensors"; ``logs``: "state"
    (motor [θ; θ̇]), "reference", "torque" (applied), "dob", and where present "momentum",
    "tip_force", "offset" (θc) and one per force plate ("<name>_plate")."""

    diagram: Diagram
    sim: HandPlant
    model: HandPlant
    objects: dict
    systems: dict
    logs: dict


def _motor_selection(plant) -> np.ndarray:
    """[θ; θ̇] of the motors from the plant's state [q; v] (2n × (nq + nv))."""
    nq, nv = plant.num_positions(), plant.num_velocities()
    X = np.zeros((2 * len(ACTUATED), nq + nv))
    for i, name in enumerate(ACTUATED):
        joint = plant.GetJointByName(name)
        X[i, joint.position_start()] = 1.0
        X[len(ACTUATED) + i, nq + joint.velocity_start()] = 1.0
    return X


def build_hand_world(options: HandWorldOptions,
                     description: HandDescription = HandDescription()) -> HandWorld:
    """The simulated hand (``make_hand_plant``; ``options.add_objects`` adds objects before
    Finalize), its truth friction, the controller's model (``hand_model_plant`` with
    ``options.mass_error``) and the loop of the module's docstring, all at 2 ms."""
    n = len(ACTUATED)
    builder = DiagramBuilder()
    sim = make_hand_plant(description, time_step=TIME_STEP, builder=builder, finalize=False)
    plant = sim.plant
    objects = options.add_objects(plant) if options.add_objects is not None else {}
    plant.Finalize()
    S, B = coupling_matrices(plant, sim.hand)
    sim = HandPlant(plant, sim.scene_graph, sim.hand, sim.tips, S, B, description)
    model = hand_model_plant(description, mass_error=options.mass_error)
    add = builder.AddNamedSystem
    systems = {}

    motor = add("motor_state", MatrixGain(_motor_selection(plant)))
    builder.Connect(plant.get_state_output_port(), motor.get_input_port())
    split = add("motor_split", Demultiplexer([n, n]))
    builder.Connect(motor.get_output_port(), split.get_input_port())
    reference = add("reference", TrajectorySource(options.reference, 1))

    if options.truth_friction is not None:
        add_piecewise_friction(builder, plant, options.truth_friction, B)

    dob = add("disturbance_observer", DisturbanceObserver(DobParameters(
        (description.reflected_inertia,) * n, options.dob_cutoff, TIME_STEP)))
    builder.Connect(split.get_output_port(1), dob.velocity_input)
    systems["dob"] = dob

    if options.admittance is None:
        controller = add("pd", PidController(np.full(n, options.kp), np.zeros(n),
                                             np.full(n, options.kd)))
        builder.Connect(motor.get_output_port(), controller.get_input_port_estimated_state())
        builder.Connect(reference.get_output_port(),
                        controller.get_input_port_desired_state())
        command = controller.get_output_port_control()
    else:
        controller = add("admittance", AdmittanceLoop(options.admittance))
        builder.Connect(motor.get_output_port(), controller.state_input)
        builder.Connect(reference.get_output_port(), controller.desired_state_input)
        builder.Connect(dob.external_torque_output, controller.external_torque_input)
        if options.desired_torque is not None:
            tau_d = add("desired_torque", ConstantVectorSource(
                np.asarray(options.desired_torque, dtype=float)))
            builder.Connect(tau_d.get_output_port(), controller.desired_torque_input)
        command = controller.torque_output
    systems["controller"] = controller

    limit = np.full(n, description.effort_limit)
    saturation = add("motor_drive", Saturation(-limit, limit))
    # The motor torques as the plant applied them (its net actuation, a motor-current
    # measurement): the observers read these.  The command evaluated at an observer's update
    # is not the torque of the plant's step: it differs by kp·h·θ̇ref (a ramp at 1 rad/s
    # reads 2 mN·m of phantom torque at kp = 1 N·m/rad, h = 2 ms).
    # (In actuation order, which is ACTUATED.)
    applied = plant.get_net_actuation_output_port()
    if options.compensate:
        compensation = add("compensation", DynamicsCompensation(
            model.plant, model.S, options.compensation_friction))
        builder.Connect(motor.get_output_port(), compensation.state_input)
        total = add("command", Adder(2, n))
        builder.Connect(command, total.get_input_port(0))
        builder.Connect(compensation.compensation_output, total.get_input_port(1))
        builder.Connect(total.get_output_port(), saturation.get_input_port())
        # T_i of the observer: what the motor applied minus the compensation.
        negated = add("negated_compensation", Gain(-1.0, n))
        builder.Connect(compensation.compensation_output, negated.get_input_port())
        observed = add("observed_torque", Adder(2, n))
        builder.Connect(applied, observed.get_input_port(0))
        builder.Connect(negated.get_output_port(), observed.get_input_port(1))
        builder.Connect(observed.get_output_port(), dob.torque_input)
        systems["compensation"] = compensation
    else:
        builder.Connect(command, saturation.get_input_port())
        builder.Connect(applied, dob.torque_input)
    builder.Connect(saturation.get_output_port(), plant.get_actuation_input_port())

    if options.momentum_observer:
        momentum = add("momentum_observer", MomentumObserver(
            model.plant, model.S, options.dob_cutoff, TIME_STEP,
            options.compensation_friction))
        builder.Connect(motor.get_output_port(), momentum.state_input)
        builder.Connect(applied, momentum.torque_input)
        systems["momentum"] = momentum
    if options.fingertip:
        tips = add("fingertip_force", FingertipForce(model.plant, model.S, model.tips,
                                                     FINGER_COLUMNS))
        builder.Connect(split.get_output_port(0), tips.position_input)
        builder.Connect(dob.external_torque_output, tips.external_torque_input)
        systems["fingertip"] = tips

    logs = {}
    if options.log:
        logs["state"] = LogVectorOutput(motor.get_output_port(), builder, TIME_STEP)
        logs["reference"] = LogVectorOutput(reference.get_output_port(), builder, TIME_STEP)
        logs["torque"] = LogVectorOutput(applied, builder, TIME_STEP)
        logs["dob"] = LogVectorOutput(dob.external_torque_output, builder, TIME_STEP)
        if options.fingertip:
            logs["tip_force"] = LogVectorOutput(tips.force_output, builder, TIME_STEP)
        if options.momentum_observer:
            logs["momentum"] = LogVectorOutput(momentum.external_torque_output, builder,
                                               TIME_STEP)
        if options.admittance is not None:
            logs["offset"] = LogVectorOutput(controller.admittance_offset_output, builder,
                                             TIME_STEP)
    systems["plate_sensors"] = _add_object_sensors(builder, plant, objects, logs, options.log)
    return HandWorld(builder.Build(), sim, model, objects, systems, logs)


def _add_object_sensors(builder, plant, objects, logs, log) -> dict:
    """A ``GripperContactForce`` on every welded plate named ``*_plate`` (the force sensor)."""
    sensors = {}
    for name, body in objects.items():
        if name.endswith("_plate"):
            sensor = builder.AddNamedSystem(f"{name}_sensor",
                                            GripperContactForce(plant, (body.name(),)))
            builder.Connect(plant.get_contact_results_output_port(),
                            sensor.contact_results_input)
            sensors[name] = sensor
            if log:
                logs[name] = LogVectorOutput(sensor.force_output, builder, TIME_STEP)
    return sensors


def closing_reference(start, end, duration: float, hold: float) -> PiecewisePolynomial:
    """θref(t): minimum-jerk from ``start`` to ``end`` (16 motor angles) over ``duration``,
    then held for ``hold`` s (a cubic spline through dense knots, with its derivative)."""
    t = np.linspace(0.0, duration, 41)
    s = t / duration
    shape = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    q = np.asarray(start)[:, None] + (np.asarray(end) - np.asarray(start))[:, None] * shape
    t = np.append(t, duration + hold)
    q = np.hstack([q, q[:, -1:]])
    return PiecewisePolynomial.CubicShapePreserving(t, q, zero_end_point_derivatives=True)


def initialize(world: HandWorld, simulator, positions=None) -> None:
    """Set the hand to motor angles ``positions`` (default: the reference at t = 0) at rest
    and start the momentum observer there (the disturbance observer starts at rest, 0)."""
    context = simulator.get_mutable_context()
    plant = world.sim.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    if positions is None:
        positions = world.diagram.GetSubsystemByName("reference").get_output_port().Eval(
            world.diagram.GetSubsystemByName("reference").GetMyContextFromRoot(context))[
            :len(ACTUATED)]
    # The hand's own positions, in its joints' order (that of the model plant, hand only).
    plant.SetPositions(plant_context, world.sim.hand, world.model.S @ np.asarray(positions))
    if "momentum" in world.systems:
        m = world.systems["momentum"]
        m.initialize(m.GetMyMutableContextFromRoot(context))
