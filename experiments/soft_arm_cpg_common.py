"""What the MP-D2P experiments share (Oikonomou et al. 2023, Sec. 4-5): the ellipses of their
Table 2 placed in our arm's workspace, the ProMP plan of an ellipse and its periodic part,
the CPG targets from it (ProMP plan → FFT → CPG), a CPG execution, and the ellipse features
of a tip path."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.diagrams.soft_arm_cpg import build_soft_arm_cpg
from mpdrake.systems.composition.plan import ComposedPlan, actuation_plan, task_plan
from mpdrake.systems.composition.segmentation import periodic_phases
from mpdrake.systems.cpg import CpgTargets, dominant_oscillation
from mpdrake.systems.cpg.from_plan import gains_for, periodic_part
from mpdrake.systems.cpg.network import wrap

from .soft_arm_common import PRETENSION_N, SoftArmKnowledge
from .soft_arm_ellipse import RADIUS, SETTLE, primitive_speed


@dataclass(frozen=True)
class Ellipse:
    """x = X_x + A_x cos(ω t), y = X_y + A_y cos(ω t + φ_yx) in the xy plane (the paper's five
    features, Table 2: x is the reference)."""

    offset: tuple[float, float]
    amplitude: tuple[float, float]
    phase_bias: float

    def at(self, phase) -> np.ndarray:
        phase = np.asarray(phase, float)
        return np.c_[self.offset[0] + self.amplitude[0] * np.cos(phase),
                     self.offset[1] + self.amplitude[1] * np.cos(phase + self.phase_bias)]

    def velocity(self, phase, omega: float) -> np.ndarray:
        phase = np.asarray(phase, float)
        return omega * np.c_[-self.amplitude[0] * np.sin(phase),
                             -self.amplitude[1] * np.sin(phase + self.phase_bias)]


# Table 2's desired trajectories (m, rad), in the paper's robot frame.
PAPER_TABLE2 = {1: ((0.508, -0.315), (0.080, 0.080), 1.571),
                2: ((0.508, -0.365), (0.100, 0.054), 1.571),
                3: ((0.508, -0.326), (0.088, 0.090), 2.151)}
# ... and what the paper executed (12 points; trajectory 1 also with 4 and 8)
PAPER_EXECUTED = {(1, 4): ((0.511, -0.305), (0.111, 0.107), 1.607),
                  (1, 8): ((0.510, -0.306), (0.100, 0.097), 1.608),
                  (1, 12): ((0.511, -0.304), (0.098, 0.094), 1.596),
                  (2, 12): ((0.508, -0.357), (0.122, 0.066), 1.436),
                  (3, 12): ((0.511, -0.313), (0.108, 0.104), 2.124)}


def table2_ellipses(knowledge: SoftArmKnowledge) -> dict[int, Ellipse]:
    """Table 2's three ellipses moved into our workspace: trajectory 1's centre at the centre
    of the primitives' grid (where ``soft-arm-ellipse`` puts its circle), the others at the
    same offsets from it as in the paper; amplitudes and phase biases as printed."""
    lo, hi = knowledge.library.bounds()
    centre = 0.5 * (lo + hi)
    reference = np.array(PAPER_TABLE2[1][0])
    return {k: Ellipse(tuple(centre + np.array(offset) - reference), amplitude, phase)
            for k, (offset, amplitude, phase) in PAPER_TABLE2.items()}


def ellipse_period(knowledge: SoftArmKnowledge) -> float:
    """One period for every ellipse: the 8 cm circle's at the library's mean speed (as
    ``soft-arm-ellipse``), so a switch between ellipses keeps the frequency."""
    return 2 * np.pi * RADIUS / primitive_speed(knowledge)


@dataclass(frozen=True, eq=False)
class EllipsePlan:
    """The ProMP-based plan of ``periods`` periods of an ellipse through ``n`` points a
    period, in task and actuation space; ``window`` is the start of its middle period (the
    periodic part, away from the transitions from and to the border)."""

    ellipse: Ellipse
    n: int
    period: float
    times: np.ndarray
    task: ComposedPlan
    actuation: ComposedPlan
    window: float


def plan_ellipse(knowledge: SoftArmKnowledge, ellipse: Ellipse, n: int, *, periods: int = 3
                 ) -> EllipsePlan:
    """The ProMP composition (``soft-arm-ellipse``'s machinery, offline, no execution): the
    points every 2π/n, the start and end corner on the border nearest the first point, the
    actuation from the inverse model's motor positions of the points."""
    period = ellipse_period(knowledge)
    omega = 2 * np.pi / period
    phase = np.r_[np.concatenate([periodic_phases(n) + 2 * np.pi * k for k in range(periods)]),
                  2 * np.pi * periods]
    xy, velocity = ellipse.at(phase), ellipse.velocity(phase, omega)
    lo, hi = knowledge.library.bounds()
    corner_xy = np.array([hi[0], xy[0, 1]])
    speed = float(np.linalg.norm(velocity[0]))
    lead = max(1.0, 2 * np.linalg.norm(xy[0] - corner_xy) / max(speed, 1e-9))
    times = SETTLE + lead + phase / omega
    positions = np.c_[xy, knowledge.z_of(xy)]
    corner = np.r_[corner_xy, knowledge.z_of(corner_xy)]
    task = task_plan(knowledge.library, times, positions, velocity, corner, corner, lead=lead)
    predict = lambda p: knowledge.ik_model.predict(knowledge.ik_state, p)  # noqa: E731
    actuation = actuation_plan(knowledge.library, task, [predict(p.position) for p in
                                                         task.points],
                               predict(task.start[1]), predict(task.end[1]))
    window = float(times[0] + (periods // 2) * period)
    return EllipsePlan(ellipse, n, period, times, task, actuation, window)


def plan_to_targets(plan: EllipsePlan) -> CpgTargets:
    """ProMP plan → FFT → CPG: the dominant oscillation of the actuation over the middle
    period, phases relative to motor 0."""
    return periodic_part(lambda t: plan.actuation(t), plan.window, plan.period).targets()


def rest_ticks(knowledge: SoftArmKnowledge) -> np.ndarray:
    """The straight arm's motor positions under the demonstrations' pretension."""
    d = knowledge.description
    return np.full(6, d.taut_ticks + PRETENSION_N / (d.cable_stiffness * d.meters_per_tick))


def execute_cpg(knowledge: SoftArmKnowledge, schedule, duration: float, *,
                random_state: int = 0) -> dict[str, np.ndarray]:
    """The arm under the CPG from rest for ``duration`` s; gains from the first rhythm."""
    gains = gains_for(schedule[0][1])
    world = build_soft_arm_cpg(knowledge.description, schedule, gains, rest_ticks(knowledge))
    return world.run(duration, random_state=random_state)


def tip_features(t, tip, start: float, period: float, periods: int) -> Ellipse:
    """The executed ellipse's five features: an FFT of the tip's x and y over ``periods``
    whole periods from ``start``."""
    osc = dominant_oscillation(t, tip[:, :2], start=start, period=period, periods=periods)
    return Ellipse(tuple(osc.offset), tuple(osc.amplitude),
                   float(wrap(osc.phase[1] - osc.phase[0])))


def ellipse_path_error(t, tip, ellipse: Ellipse, start: float, period: float) -> float:
    """Mean distance of the tip over one period from ``start`` to the desired ellipse (its
    closest point; a dense sampling of the ellipse)."""
    from .soft_arm_metrics import path_distance
    window = (t >= start) & (t < start + period)
    dense = ellipse.at(np.linspace(0, 2 * np.pi, 2000, endpoint=False))
    return path_distance(tip[window, :2], dense)


__all__ = ["Ellipse", "PAPER_TABLE2", "PAPER_EXECUTED", "table2_ellipses", "ellipse_period",
           "EllipsePlan", "plan_ellipse", "plan_to_targets", "rest_ticks", "execute_cpg",
           "tip_features", "ellipse_path_error"]
