"""Teleoperation (Fang et al. 2019 Section 2.2): Table 1 mapping, eq (1), the position-mode
baseline, the person's arm and the device."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
from scipy.spatial.transform import Rotation

from mpdrake.diagrams.teleop import baxter_chain
from mpdrake.models.baxter import baxter_home_position
from mpdrake.systems.teleop.controllers import (MappingSystem, PidGains, PositionMode,
                                                VelocityPid, pid_reference)
from mpdrake.systems.teleop.device import ImuErrors, record_device
from mpdrake.systems.teleop.human import SHAPES, HumanArm, minimum_jerk, trace_shape
from mpdrake.systems.teleop.mapping import JointMapping


def _earth_quaternions(chain, q, heading_deg):
    W = Rotation.from_euler("z", heading_deg, degrees=True).as_matrix()
    return np.concatenate([Rotation.from_matrix(W @ R).as_quat(scalar_first=True)
                           for R in chain.segments(q)])


def test_table1_recovers_known_joint_angles():
    chain = baxter_chain()
    q_cal = baxter_home_position()
    heading = 57.0  # the person faces 57° from east; the calibration must remove it
    mapping = JointMapping.calibrated(chain, _earth_quaternions(chain, q_cal, heading), q_cal)
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = q_cal + rng.uniform(-0.6, 0.6, 7)
        q[3] = np.clip(q[3], 0.1, 2.5)
        assert np.allclose(mapping.targets(_earth_quaternions(chain, q, heading)), q,
                           atol=1e-9)
    # A heading error of the upper-arm sensor moves joint 1 (S0, about the vertical) by that
    # much and leaves joints 2-3 alone.
    q = q_cal.copy()
    quats = _earth_quaternions(chain, q, heading)
    R_upper = Rotation.from_quat(quats[:4], scalar_first=True)
    quats[:4] = (Rotation.from_euler("z", 2.0, degrees=True) * R_upper).as_quat(
        scalar_first=True)
    err = mapping.targets(quats) - q
    assert err[0] == pytest.approx(np.radians(2.0), abs=1e-9)  # S0 is the vertical axis
    assert np.allclose(err[1:3], 0.0, atol=1e-9)


def _run_pid(gains, targets, h, measured=None, limit=100.0):
    builder = DiagramBuilder()
    pid = builder.AddSystem(VelocityPid(gains, h, np.full(targets.shape[1], limit)))
    times = np.arange(len(targets)) * h
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
        np.r_[times, times[-1] + h], np.vstack([targets, targets[-1:]]).T)))
    builder.Connect(source.get_output_port(), pid.target_input)
    q = builder.AddSystem(ConstantVectorSource(np.zeros(targets.shape[1]) if measured is None
                                               else measured))
    builder.Connect(q.get_output_port(), pid.measured_input)
    log = LogVectorOutput(pid.velocity_output, builder, h)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(times[-1] + h + 1e-9)
    data = log.FindLog(sim.get_context()).data().T
    # the log at t = k h publishes before that time's update: its sample k + 1 is u(k)
    return data[1:len(targets) + 1]


def test_pid_block_is_equation_1():
    h = 0.01
    rng = np.random.default_rng(4)
    targets = np.cumsum(rng.normal(0, 0.01, (60, 3)), axis=0)
    gains = PidGains(np.array([2.0, 5.0, 20.0]), np.array([0.1, 0.0, 0.3]),
                     np.array([1.0, 3.0, 0.0]), np.array([0.0, 0.05, -0.1]))
    u = _run_pid(gains, targets, h)
    # the difference equation written out independently of pid_reference
    e_prev, total = targets[0], np.zeros(3)
    for k, e in enumerate(targets):
        total = total + e
        expected = gains.kp * e + gains.ki * total + gains.kd * (e - e_prev) + gains.u0
        e_prev = e
        assert np.allclose(u[k], expected, atol=1e-12), k
    assert np.allclose(u, pid_reference(targets, gains), atol=1e-12)
    sampled = PidGains.from_continuous(10.0, 4.0, 0.2, h, n=2)
    assert np.allclose(sampled.ki, 0.04) and np.allclose(sampled.kd, 20.0)


def test_pid_and_mapping_refuse_nan():
    with pytest.raises(ValueError, match="target"):
        _run_pid(PidGains.from_continuous(1.0, 0.0, 0.0, 0.01, n=2),
                 np.array([[0.0, np.nan]] * 3), 0.01)
    chain = baxter_chain()
    q_cal = baxter_home_position()
    mapping = JointMapping.calibrated(chain, _earth_quaternions(chain, q_cal, 0.0), q_cal)
    system = MappingSystem(mapping, 0.01, q_cal)
    context = system.CreateDefaultContext()
    system.quaternion_input.FixValue(context, np.full(12, np.nan))
    simulator = Simulator(system, context)
    with pytest.raises(ValueError, match="device_quaternions"):
        simulator.AdvanceTo(0.02)


def test_position_mode_moves_at_the_safe_speed():
    system = PositionMode(3, 0.01, 0.1, speed=0.75)
    context = system.CreateDefaultContext()
    system.target_input.FixValue(context, [1.0, -0.5, 0.0])
    system.measured_input.FixValue(context, [0.0, 0.0, 0.0])
    Simulator(system, context).AdvanceTo(0.005)
    u = system.velocity_output.Eval(context)
    assert np.allclose(u, [0.75, -0.375, 0.0])  # the largest joint at the safe speed
    system.target_input.FixValue(context, [0.001, 0.0, 0.0])  # not taken before 0.1 s
    Simulator(system, context).AdvanceTo(0.05)
    assert np.allclose(system.velocity_output.Eval(context), [0.75, -0.375, 0.0])
    Simulator(system, context).AdvanceTo(0.105)
    assert np.allclose(system.velocity_output.Eval(context), [0.1, 0.0, 0.0])  # reached in h


def test_person_traces_the_shape_with_a_natural_elbow():
    arm = HumanArm(baxter_chain())
    q_cal = baxter_home_position()
    motion = trace_shape(arm, SHAPES["sshape"], q_cal)
    wrist = np.array([arm.wrist(q) for q in motion.q])
    assert np.abs(wrist - motion.wrist).max() < 1e-9
    assert np.abs(np.diff(motion.q, axis=0)).max() < 0.03  # continuous, < 3 rad/s at 100 Hz
    # the drawing plane is vertical: the wrist stays in it
    assert np.abs((motion.wrist - motion.wrist[0]) @ motion.plane_normal).max() < 1e-12
    assert minimum_jerk(np.array([0.0, 2.0, 4.0]), 4.0).tolist() == [0.0, 0.5, 1.0]


def test_device_noise_has_the_stated_size():
    arm = HumanArm(baxter_chain())
    motion = trace_shape(arm, SHAPES["angle"], baxter_home_position())
    errors = ImuErrors(since_calibration=0.0, drift_deg_per_min=0.0)
    record = record_device(arm, motion, np.random.default_rng(0), errors=errors,
                           heading_deg=20.0)
    clean = record_device(arm, motion, np.random.default_rng(0), errors=ImuErrors.none(),
                          heading_deg=20.0)
    angles = []
    for a, b in zip(record.quaternions, clean.quaternions):
        ra = Rotation.from_quat(a[:4], scalar_first=True)
        rb = Rotation.from_quat(b[:4], scalar_first=True)
        angles.append((ra * rb.inv()).as_rotvec())
    rms = np.degrees(np.sqrt(np.mean(np.square(angles), axis=0)))
    # 0.5° about x and y, 1° about z, AR(1) with 5 ms sampling: about 4 independent draws
    # per correlation time over 5 s, so ±40 %
    assert rms[:2] == pytest.approx([0.5, 0.5], rel=0.4)
    assert rms[2] == pytest.approx(1.0, rel=0.4)
