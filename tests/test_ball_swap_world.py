"""The ball-swapping world (the Dexterous Manipulation thesis, Ch. 4, Fig. 14): the hand on
the KR AGILUS flange with two balls in one SAP plant, and what the hand alone does."""

from __future__ import annotations

import numpy as np
import pytest

from mpdrake.diagrams.agilus import build_agilus_rsi
from mpdrake.diagrams.ball_swap_world import (BALL_RADIUS, X_FLANGE_PALM, build_ball_swap_world,
                                             hand_reference, joint_goal)
from mpdrake.models.agilus import AgilusDescription
from mpdrake.systems.ball_swap import detector, fingers

HOME = AgilusDescription().home


def _world(t, Q, paused=None):
    q, v = fingers.finger_sines(t, paused=paused)
    return build_ball_swap_world(joint_goal(t, Q), hand_reference(t, q, v))


def test_hand_is_mounted_palm_up_on_the_flange():
    t = np.array([0.0, 1.0])
    world = _world(t, np.tile(HOME, (2, 1)))
    plant = world.rsi.robot.plant
    # arm 6 + hand 20 + two free balls 2 × 6
    assert plant.num_velocities() == 6 + 20 + 12
    context = plant.CreateDefaultContext()
    X_WF = plant.CalcRelativeTransform(context, plant.world_frame(), world.rsi.robot.flange)
    X_WP = plant.EvalBodyPoseInWorld(context, world.payload.palm)
    np.testing.assert_allclose(X_WP.GetAsMatrix4(), (X_WF @ X_FLANGE_PALM).GetAsMatrix4(),
                               atol=1e-12)
    # at home the palm faces up and its fingers point away from the arm (+x)
    np.testing.assert_allclose(X_WP.rotation().col(2), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(X_WP.rotation().col(0), [1, 0, 0], atol=1e-12)
    assert plant.time_step() == pytest.approx(1e-3)


def test_bare_arm_keeps_its_plant():
    rsi = build_agilus_rsi()
    assert rsi.robot.plant.num_velocities() == 6 and rsi.robot.payload is None


def test_rejects_steps_over_a_millisecond():
    t = np.array([0.0, 1.0])
    q, v = fingers.finger_sines(t)
    with pytest.raises(ValueError, match="1 ms"):
        build_ball_swap_world(joint_goal(t, np.tile(HOME, (2, 1))), hand_reference(t, q, v),
                              time_step=2e-3)


def test_the_hand_alone_does_not_swap():
    # the still arm (joint goal = home), the finger sines of Sec. 4.1 for one 4 s cycle:
    # the balls stay in the hand and do not trade places (the thesis: "the hand alone
    # completely fails to perform the task")
    t = np.arange(0.0, 4.6, 0.004)
    world = _world(t, np.tile(HOME, (t.size, 1)))
    logs = world.run(4.5)
    balls = logs["balls"]
    assert detector.kept(balls)
    assert detector.cycle_swaps(logs["t"], balls, 0.5, 4.0, 1) == [False]
    # the balls rest on the palm (their centres a radius above its face, within 3 mm)
    assert np.all(np.abs(balls[-1, [2, 5]] - (0.0125 + BALL_RADIUS)) < 3e-3)
    # the servo holds the arm at home under the hand's weight (gravity compensated with the
    # hand's load data): within 0.1°
    assert np.max(np.abs(logs["state"][-1, :6] - HOME)) < np.radians(0.1)


def test_a_scripted_rhythmic_palm_motion_swaps():
    # the world can swap: the scripted rocking of the palm (found before the demonstrator)
    # swaps the balls in the second cycle, with both balls kept in the hand
    from mpdrake.diagrams.ball_swap import scripted_run
    logs = scripted_run(9.0)
    assert detector.kept(logs["balls"])
    assert detector.cycle_swaps(logs["t"], logs["balls"], 5.0, 4.0, 1) == [True]


def test_a_short_swap_attempt_with_the_learned_policy():
    # one 4 s cycle of the scripted motion → PCA → DMP on the first component → inverse
    # PCA: the policy (arm by the DMP, fingers by the sines) swaps in its judged cycle
    from mpdrake.diagrams.ball_swap import policy_run, scripted_palm_motion
    from mpdrake.systems.ball_swap import cycles
    from mpdrake.systems.ball_swap.policy import fit_policy
    t = np.arange(0.0, 8.0 + 1e-9, 0.004)
    t_c, Q_c = cycles.cut_cycles(t, scripted_palm_motion(t))[1]
    policy = fit_policy(t_c, Q_c, 1)
    assert policy.share > 0.99      # one joint rocks: one component
    run = policy_run(policy, 1)
    assert run["swaps"] == [True]
