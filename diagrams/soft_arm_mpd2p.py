"""MP-D2P on the soft arm (Oikonomou et al. 2023, Secs. 4-5, Fig. 8): a periodic xy path (an
ellipse) → the ProMP plan of its points → the dominant oscillation of the plan's actuation
(an FFT over one period) → CPG targets → the CPG driving the arm; and the ellipse features of
the executed tip path.

An ellipse has the paper's five features (Table 2; x is the reference):

    x(φ) = X_x + A_x cos φ,   y(φ) = X_y + A_y cos(φ + φ_yx),   φ = ω t.

``plan_ellipse`` composes the ProMPs of a ``SoftArmKnowledge`` through ``n`` points a period
(``systems.composition``: the LP of eqs (1)-(3), blending (4), the actuation through the
inverse model), ``plan_to_targets`` turns the middle period of its actuation into
``CpgTargets`` (``systems.cpg.from_plan.periodic_part``), ``execute_cpg`` runs them
(``build_soft_arm_cpg``), ``tip_features`` measures the executed ellipse by an FFT.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.systems.composition.plan import ComposedPlan, actuation_plan, task_plan
from mpdrake.systems.composition.scores import path_distance
from mpdrake.systems.composition.segmentation import periodic_phases
from mpdrake.systems.cpg import CpgTargets, dominant_oscillation
from mpdrake.systems.cpg.from_plan import gains_for, periodic_part
from mpdrake.systems.cpg.network import wrap

from .soft_arm_cpg import build_soft_arm_cpg
from .soft_arm_knowledge import SoftArmKnowledge


@dataclass(frozen=True)
class Ellipse:
    """x = X_x + A_x cos(ω t), y = X_y + A_y cos(ω t + φ_yx) in the xy plane (the paper's five
    features, Table 2: x is the reference)."""

    offset: tuple[float, float]
    amplitude: tuple[float, float]
    phase_bias: float

    def at(self, phase) -> np.ndarray:
        """(N, 2) points at phases φ (N,)."""
        phase = np.asarray(phase, float)
        return np.c_[self.offset[0] + self.amplitude[0] * np.cos(phase),
                     self.offset[1] + self.amplitude[1] * np.cos(phase + self.phase_bias)]

    def velocity(self, phase, omega: float) -> np.ndarray:
        """(N, 2) velocities at phases φ (N,) when φ = ω t."""
        phase = np.asarray(phase, float)
        return omega * np.c_[-self.amplitude[0] * np.sin(phase),
                             -self.amplitude[1] * np.sin(phase + self.phase_bias)]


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


def plan_ellipse(knowledge: SoftArmKnowledge, ellipse: Ellipse, n: int, *, period: float,
                 settle: float, periods: int = 3) -> EllipsePlan:
    """The ProMP composition of ``periods`` periods of ``ellipse`` (offline, no execution):
    the points every 2π/n (``periodic_phases``) at times settle + lead + φ/ω (ω = 2π/period),
    z from the knowledge's z module; it starts and ends at the corner on the library's border
    (its largest x) at the first point's y, reached in lead = max(1, 2 d / |v_0|) s (d the
    corner's distance from the first point, v_0 its velocity); the actuation from the
    inverse model's motor positions of the points and corners.

    Raises:
        ValueError: ``n`` or ``periods`` below 1, ``period`` not > 0 or ``settle`` < 0.
    """
    if int(n) != n or n < 1 or int(periods) != periods or periods < 1:
        raise ValueError(f"n and periods must be whole numbers >= 1, got {n!r}, {periods!r}")
    if not (period > 0 and settle >= 0):
        raise ValueError(f"period must be > 0 and settle >= 0 (s), got {period!r}, {settle!r}")
    omega = 2 * np.pi / period
    phase = np.r_[np.concatenate([periodic_phases(n) + 2 * np.pi * k for k in range(periods)]),
                  2 * np.pi * periods]
    xy, velocity = ellipse.at(phase), ellipse.velocity(phase, omega)
    lo, hi = knowledge.library.bounds()
    corner_xy = np.array([hi[0], xy[0, 1]])
    speed = float(np.linalg.norm(velocity[0]))
    lead = max(1.0, 2 * np.linalg.norm(xy[0] - corner_xy) / max(speed, 1e-9))
    times = settle + lead + phase / omega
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


def execute_cpg(knowledge: SoftArmKnowledge, schedule, duration: float, *,
                random_state: int = 0) -> dict[str, np.ndarray]:
    """The arm under the CPG from rest (``knowledge.rest_ticks()``) for ``duration`` s;
    ``schedule``: [(t, CpgTargets), …] from t = 0; gains from the first rhythm
    (``gains_for``). Returns the world's logs (``SoftArmCpgWorld.run``)."""
    if not schedule:
        raise ValueError("execute_cpg needs at least one rhythm in the schedule")
    gains = gains_for(schedule[0][1])
    world = build_soft_arm_cpg(knowledge.description, schedule, gains, knowledge.rest_ticks())
    return world.run(duration, random_state=random_state)


def tip_features(t, tip, start: float, period: float, periods: int) -> Ellipse:
    """The executed ellipse's five features: an FFT of the tip's x and y over ``periods``
    whole periods from ``start`` (``dominant_oscillation``), the phase bias wrapped to
    (−π, π]."""
    osc = dominant_oscillation(t, tip[:, :2], start=start, period=period, periods=periods)
    return Ellipse(tuple(osc.offset), tuple(osc.amplitude),
                   float(wrap(osc.phase[1] - osc.phase[0])))


def ellipse_path_error(t, tip, ellipse: Ellipse, start: float, period: float) -> float:
    """Mean distance of the tip over one period from ``start`` to the desired ellipse
    (``path_distance`` to a dense sampling of it, 2000 points)."""
    window = (t >= start) & (t < start + period)
    if not window.any():
        raise ValueError(f"no tip samples in [{start}, {start + period}) s")
    dense = ellipse.at(np.linspace(0, 2 * np.pi, 2000, endpoint=False))
    return path_distance(tip[window, :2], dense)


__all__ = ["Ellipse", "EllipsePlan", "plan_ellipse", "plan_to_targets", "execute_cpg",
           "tip_features", "ellipse_path_error"]
