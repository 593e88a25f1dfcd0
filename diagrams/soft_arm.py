"""The soft-arm world: plant + ``Tendons`` + ``TipTracker`` (``add_soft_arm``), and
``settle`` / ``rest_state`` to start a run from the arm at rest under a motor command."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort

from mpdrake.models.soft_arm import (SoftArmDescription, SoftArmPlant, Tendons, TipTracker,
                                     make_soft_arm_plant)


@dataclass(frozen=True)
class SoftArmPorts:
    """What :func:`add_soft_arm` added: connect a motor-command source to
    ``motor_position_input`` (6, ticks); ``tip_position_output`` is the tracker's reading."""

    arm: SoftArmPlant
    tendons: Tendons
    tracker: TipTracker
    motor_position_input: InputPort
    tip_position_output: OutputPort

    @property
    def plant(self):
        return self.arm.plant


def add_soft_arm(builder: DiagramBuilder,
                 description: SoftArmDescription = SoftArmDescription(), *,
                 time_step: float = 4e-3, random_state: int = 0,
                 tracker_noise: float | None = None) -> SoftArmPorts:
    """The arm (discrete plant), its tendons wired into ``applied_generalized_force`` and the
    tracker on its body poses."""
    arm = make_soft_arm_plant(description, time_step=time_step, builder=builder)
    plant = arm.plant
    tendons = builder.AddSystem(Tendons(arm))
    tendons.set_name("tendons")
    builder.Connect(plant.get_state_output_port(), tendons.plant_state_input)
    builder.Connect(tendons.generalized_force_output, plant.get_applied_generalized_force_input_port())
    tracker = builder.AddSystem(TipTracker(arm, noise=tracker_noise, random_state=random_state,
                                           initial_position=tip_at_rest(arm)))
    tracker.set_name("tracker")
    builder.Connect(plant.get_body_poses_output_port(), tracker.body_poses_input)
    return SoftArmPorts(arm, tendons, tracker, tendons.motor_position_input,
                        tracker.tip_position_output)


def tip_at_rest(arm: SoftArmPlant) -> np.ndarray:
    """The tip of the straight arm at q = 0 (the start of a tracker's output)."""
    context = arm.plant.CreateDefaultContext()
    return arm.plant.CalcRelativeTransform(context, arm.plant.world_frame(),
                                           arm.tip).translation()


def rest_state(description: SoftArmDescription, ticks, *, time_step: float = 4e-3,
               duration: float = 3.0) -> np.ndarray:
    """The arm's state [q; v] after ``duration`` s under the constant command ``ticks``
    (noise-free tracker): the rest a run starts from."""
    builder = DiagramBuilder()
    ports = add_soft_arm(builder, description, time_step=time_step, tracker_noise=0.0)
    diagram = builder.Build()
    sim = Simulator(diagram)
    context = sim.get_mutable_context()
    ports.motor_position_input.FixValue(ports.tendons.GetMyMutableContextFromRoot(context),
                                        np.asarray(ticks, float))
    sim.AdvanceTo(duration)
    return ports.plant.GetPositionsAndVelocities(
        ports.plant.GetMyContextFromRoot(context)).copy()


__all__ = ["SoftArmPorts", "add_soft_arm", "rest_state", "tip_at_rest"]
