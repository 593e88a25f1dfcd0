"""Benchmark-only builders: the same diagrams with their reference played by C++
``TrajectorySource`` blocks instead of mpdrake's Python blocks, so the speed of a diagram
without any Python system is measured in the same run.

The helpers at the end also build these references on older checkouts of mpdrake, whose
builders had other names, so a benchmark can be pointed at one (``--checkout``).
"""

from __future__ import annotations

import inspect

import numpy as np
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from mpdrake.diagrams.arm import ArmGains

try:
    from mpdrake.diagrams.arm import build_arm
except ImportError:  # older checkouts: only their own build_trajectory_arm
    build_arm = None


def build_trajectory_arm(t: np.ndarray, q: np.ndarray, v: np.ndarray, *,
                         time_step: float = 1e-3, gains: ArmGains = ArmGains(),
                         log_period: float = 1e-3):
    """The arm loop of ``build_dmp_arm`` with a C++ reference: a cubic Hermite spline through
    the (t, q, v) samples and its second derivative."""
    if build_arm is None:
        from mpdrake.diagrams.arm import build_trajectory_arm as older
        return older(t, q, v, time_step=time_step, gains=gains, log_period=log_period)
    spline = PiecewisePolynomial.CubicHermite(t, q.T, v.T)

    def reference(builder):
        state = builder.AddNamedSystem("reference", TrajectorySource(spline, 1))
        acceleration = builder.AddNamedSystem("reference_acceleration",
                                              TrajectorySource(spline.derivative(2)))
        return state, state.get_output_port(), acceleration.get_output_port()

    return build_arm(reference, *robot_args(build_arm), time_step=time_step, gains=gains,
                     log_period=log_period)


def robot_args(builder, gripper: bool = False) -> tuple:
    """(the LWR-4,) for a builder that takes the robot; () for older checkouts' builders,
    which always build it."""
    if "robot" not in inspect.signature(builder).parameters:
        return ()
    from mpdrake.models import lwr4_robot
    return (lwr4_robot(gripper=gripper),)


class CppReference:
    """For ``build_cmp_arm(reference=CppReference)``: the DMP block's outputs (open loop,
    nominal tempo and goal) and the TP's torque from C++ TrajectorySources."""

    def __init__(self, builder, dmp, tp, time_step: float):
        self.primitive = dmp
        roll = dmp.rollout(dmp.duration * 2.0, time_step)
        spline = PiecewisePolynomial.CubicHermite(roll.t, roll.position.T, roll.velocity.T)

        def source(name, trajectory, order=0):
            return builder.AddNamedSystem(name, TrajectorySource(trajectory, order)).get_output_port()

        self.desired_state_output = source("reference", spline, 1)
        self.acceleration_output = source("reference_acceleration", spline.derivative(2))
        self.phase_output = source("reference_phase",
                                   PiecewisePolynomial.FirstOrderHold(roll.t, roll.phase.T))
        if tp is not None:
            self.feedforward_torque_output = source(
                "reference_torque",
                PiecewisePolynomial.FirstOrderHold(roll.t, tp.torque(roll.phase).T))
            self.torque_output = self.feedforward_torque_output  # the older builders' name


def build_cmp_arm_cpp(dmp, **kwargs):
    """``build_cmp_arm(dmp, reference=CppReference, **kwargs)``; on older checkouts their
    equivalent ``build_cmp_arm(dmp, cpp_reference=True, **kwargs)``."""
    from mpdrake.diagrams.cmp_arm import build_cmp_arm
    parameters = inspect.signature(build_cmp_arm).parameters
    if "reference" in parameters:
        return build_cmp_arm(dmp, *robot_args(build_cmp_arm, gripper=True),
                             reference=CppReference, **kwargs)
    if "cpp_reference" in parameters:
        return build_cmp_arm(dmp, cpp_reference=True, **kwargs)
    raise TypeError("this build_cmp_arm takes neither reference= nor cpp_reference=")
