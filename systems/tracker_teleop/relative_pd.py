"""The relative PD control of the Dexterous Manipulation thesis' Algorithm 1 (numpy only).

KUKA's RSI in relative mode adds, every cycle, the correction it receives to the robot's
commanded position (joint angles or the flange's Cartesian pose). The thesis' server sends

    e_t = g − s
    Δ_t = K_p e_t − K_d (e_t − e_{t−1})
    Δ_t ← 0.7 Δ_t + 0.3 Δ_{t−1}          (teleoperation only: the exponential filter)
    command_t = command_{t−1} + Δ_t

with the gains per control cycle of Algorithm 1 (``JOINT_GAINS``, ``CARTESIAN_GAINS``). The
D term's sign is the printed one: it slightly opposes the damping a PD usually adds, and at
K_d/K_p ≤ 1/8 it changes little. With the robot reaching its command within a cycle, the loop
is a first-order lag of time constant h (1 − K_d) / K_p for a cycle h: 133 ms for the joint
gains at RSI's 4 ms cycle, the "about 120 ms of delay" the thesis measures
(``predicted_lag``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.common.validation import check_finite, check_positive

FILTER_NEW, FILTER_OLD = 0.7, 0.3


@dataclass(frozen=True)
class RelativePdGains:
    """K_p, K_d (6 each, per control cycle) and whether the exponential filter is on."""

    kp: np.ndarray
    kd: np.ndarray
    filtered: bool = False

    def __post_init__(self) -> None:
        kp = check_finite(self.kp, "kp", (6,))
        kd = check_finite(self.kd, "kd", (6,))
        if np.any(kp <= 0) or np.any(kp >= 1) or np.any(kd < 0):
            raise ValueError(f"kp must lie in (0, 1) per cycle and kd >= 0, got {kp} and {kd}")
        for name, value in (("kp", kp), ("kd", kd)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def predicted_lag(self, cycle: float) -> np.ndarray:
        """The loop's time constant h (1 − K_d) / K_p per axis (s), for a robot that reaches
        its command within the cycle h."""
        return check_positive(cycle, "cycle") * (1 - self.kd) / self.kp


#: Algorithm 1, joint mode (autonomous execution and replays: no filter).
JOINT_GAINS = RelativePdGains(0.03 * np.ones(6), 0.0005 * np.array([1, 1, 2, 2, 2, 2.0]))
#: Algorithm 1, Cartesian mode (teleoperation: with the filter); [x, y, z, E_x, E_y, E_z].
CARTESIAN_GAINS = RelativePdGains(0.04 * np.array([1, 1, 1, 0.8, 0.8, 0.8]),
                                  0.005 * np.array([1, 1, 2, 1.5, 1.5, 1.5]), filtered=True)


def state_size() -> int:
    """[command (6), e_{t−1} (6), Δ_{t−1} (6)]."""
    return 18


def initial_state(command) -> np.ndarray:
    """At rest on ``command`` (the home state: s_ref = s, g = s, so e_{t−1} = 0)."""
    return np.concatenate([check_finite(command, "command", (6,)), np.zeros(12)])


def step(state: np.ndarray, goal: np.ndarray, measured: np.ndarray, gains: RelativePdGains
         ) -> np.ndarray:
    """One control cycle of Algorithm 1: the next [command, e_t, Δ_t]."""
    command, e_prev, delta_prev = state[:6], state[6:12], state[12:18]
    e = goal - measured
    delta = gains.kp * e - gains.kd * (e - e_prev)
    if gains.filtered:
        delta = FILTER_NEW * delta + FILTER_OLD * delta_prev
    return np.concatenate([command + delta, e, delta])
