"""What both soft-arm experiments share (Oikonomou et al. 2023): the demonstration plan at
full and quick size, recording the library, and the two offline-trained I-SSGPR modules."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.diagrams.soft_arm_demos import Demonstration, record_directed_demonstrations
from mpdrake.models.soft_arm import SoftArmDescription
from mpdrake.systems.promp.directed import DirectedDemoPlan
from mpdrake.systems.promp.library import PrimitiveLibrary, learn_library
from mpdrake.systems.ssgpr.hyper import train_issgpr
from mpdrake.systems.ssgpr.issgpr import Issgpr, IssgprState

from . import summary as report

OIKONOMOU_2023 = report.Paper(
    "P. Oikonomou, A. Dometios, M. Khamassi, C. Tzafestas", 2023,
    "Zero-shot model-free learning of periodic movements for a bio-inspired soft-robotic arm",
    "Frontiers in Robotics and AI")
# Section 5.1: "ten trigonometric basis functions" — read as 10 random frequencies, each a
# cos/sin pair, i.e. 20 features (Gijsberts and Metta's D counts frequencies).
N_FREQUENCIES = 10
N_BASIS = 10  # ProMP basis functions per dimension (the paper does not say; Paraschos-style)
PRETENSION_N = 3.0  # N on every cable at the straight rest, assumed


def demo_plan(description: SoftArmDescription, quick: bool) -> DirectedDemoPlan:
    pretension = description.taut_ticks + PRETENSION_N / (
        description.cable_stiffness * description.meters_per_tick)
    if quick:
        return DirectedDemoPlan(tuple(description.tendon_angles()), pretension, n_lines=3,
                                n_demos=3, duration=3.0, hold=0.5, settle=1.0)
    return DirectedDemoPlan(tuple(description.tendon_angles()), pretension, n_lines=4,
                            n_demos=5, duration=3.0, hold=1.0, settle=2.0)


@dataclass(frozen=True, eq=False)
class SoftArmKnowledge:
    """The planner's knowledge base: the library and the offline-trained I-SSGPR modules
    (z: (x, y) ↦ z; ik: (x, y, z) ↦ six motor positions), and the data they came from."""

    description: SoftArmDescription
    plan: DirectedDemoPlan
    demos: tuple[Demonstration, ...]
    library: PrimitiveLibrary
    z_model: Issgpr
    z_state: IssgprState
    ik_model: Issgpr
    ik_state: IssgprState

    def dataset(self) -> tuple[np.ndarray, np.ndarray]:
        """D_pod: every recorded (tip (N, 3), ticks (N, 6)) pair."""
        return (np.vstack([d.tip for d in self.demos]), np.vstack([d.ticks for d in self.demos]))

    def z_of(self, xy) -> np.ndarray:
        """A feasible z for each (x, y) (the first I-SSGPR module)."""
        xy = np.atleast_2d(xy)
        return self.z_model.predict(self.z_state, xy[:, :2])[:, 0]


def learn_knowledge(quick: bool, *, random_state: int = 0, show_progress: bool = False,
                    description: SoftArmDescription = SoftArmDescription()) -> SoftArmKnowledge:
    """Record the directed demonstrations, learn the library, train both I-SSGPR modules
    offline (hyperparameters by marginal likelihood on the same data)."""
    plan = demo_plan(description, quick)
    demos = record_directed_demonstrations(description, plan, random_state=random_state,
                                           show_progress=show_progress)
    library = learn_library(demos, n_basis=N_BASIS, info={
        "paper": "Oikonomou et al. 2023", "directions": "x+, x-, y+, y-",
        "lines": plan.n_lines, "demos_per_primitive": plan.n_demos,
        "d_ref_s": plan.duration, "task": "tip x, y, z [m]", "actuation": "6 motors [ticks]"})
    tip, ticks = (np.vstack([d.tip for d in demos]), np.vstack([d.ticks for d in demos]))
    z_model, z_state = train_issgpr(tip[:, :2], tip[:, 2:], n_frequencies=N_FREQUENCIES,
                                    random_state=random_state)
    ik_model, ik_state = train_issgpr(tip, ticks, n_frequencies=N_FREQUENCIES,
                                      random_state=random_state + 1)
    return SoftArmKnowledge(description, plan, tuple(demos), library, z_model, z_state,
                            ik_model, ik_state)


__all__ = ["OIKONOMOU_2023", "SoftArmKnowledge", "learn_knowledge", "demo_plan",
           "N_FREQUENCIES", "N_BASIS"]
