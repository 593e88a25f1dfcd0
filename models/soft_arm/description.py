"""The two-module tendon-driven soft arm: its assumed dimensions, stiffness and actuation.

A pseudo-rigid-body stand-in for the I-SUPPORT arm that Oikonomou et al. 2023 use (Section 2;
built after Ansari et al. 2017 and Manti et al. 2016). The controller of the paper never sees
a model of the arm; this description only defines the simulated truth. Where a number is
assumed rather than taken from the paper, the field says so (and ``models/README.md`` lists
each with its source).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TICKS_PER_TURN = 32768  # Oikonomou et al. 2023, Section 5.1: 32,768 ticks a motor turn


@dataclass(frozen=True)
class SoftArmDescription:
    """Geometry, inertia, stiffness and actuation of the simulated arm (SI units, ticks).

    The arm hangs from a base at the world origin along -z: module 1 (proximal), then
    module 2 (distal). Each module is a prismatic extension joint (its base disc) followed
    by ``segments_per_module`` rigid segments, each behind a pair of bending joints (about
    x, then y) with torsional springs; the pneumatic chambers at their fixed pressure push
    the module out, which shifts the rest length of the axial spring by F_p / k_axial.
    """

    segments_per_module: int = 3
    module_length: float = 0.25        # m, assumed (I-SUPPORT modules are ~0.2-0.3 m)
    module_mass: float = 0.30          # kg, assumed (silicone body, chambers, discs)
    module_radius: float = 0.04        # m, assumed outer radius (visuals and inertia)
    disc_mass: float = 0.02            # kg, the module's base disc
    bending_stiffness: float = 1.5     # N m/rad per bending joint, assumed
    bending_damping: float = 0.25      # N m s/rad per bending joint, assumed (silicone is lossy)
    axial_stiffness: float = 600.0     # N/m of a module, assumed
    axial_damping: float = 8.0         # N s/m of a module, assumed
    pneumatic_force: float = 9.0       # N, fixed-pressure extension force of a module, assumed
    axial_range: float = 0.04          # m, extension/contraction limit either way, assumed
    tendon_radius: float = 0.03        # m, routing radius of every tendon, assumed
    distal_tendon_offset: float = math.pi / 3  # rad: the distal three sit between the proximal
    cable_stiffness: float = 4000.0    # N/m of a taut cable (cable + sheath + anchors), assumed
    cable_damping: float = 6.0         # N s/m of a taut cable, assumed
    # From the paper's own conversion, 535 ticks ≈ 2.5 mm of cable (Section 5.1): a spool of
    # radius 2.5e-3 m · 32768 / (535 · 2π) = 24.4 mm.
    spool_radius: float = 2.5e-3 * TICKS_PER_TURN / (535 * 2 * math.pi)
    taut_ticks: float = 1000.0         # ticks at which a cable becomes taut on the straight arm
    max_ticks: float = 14000.0         # servo limit: (14000 - 0) ticks ≈ 65 mm of cable > 50 mm
    tracker_noise: float = 0.5e-3      # m, σ of the magnetic tracker's position, assumed
    tracker_rate: float = 80.0         # Hz, the trakSTAR's default measurement rate

    def __post_init__(self) -> None:
        if int(self.segments_per_module) != self.segments_per_module or \
                self.segments_per_module < 1:
            raise ValueError(f"SoftArmDescription: segments_per_module must be an integer "
                             f">= 1, got {self.segments_per_module}")
        for name in ("module_length", "module_mass", "module_radius", "disc_mass",
                     "bending_stiffness", "axial_stiffness", "axial_range", "tendon_radius",
                     "cable_stiffness", "spool_radius", "max_ticks", "tracker_rate"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"SoftArmDescription: {name} must be finite and > 0, "
                                 f"got {value}")
        for name in ("bending_damping", "axial_damping", "pneumatic_force", "cable_damping",
                     "taut_ticks", "tracker_noise"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"SoftArmDescription: {name} must be finite and >= 0, "
                                 f"got {value}")

    @property
    def n_modules(self) -> int:
        return 2

    @property
    def segment_length(self) -> float:
        return self.module_length / self.segments_per_module

    @property
    def segment_mass(self) -> float:
        return self.module_mass / self.segments_per_module

    @property
    def meters_per_tick(self) -> float:
        """Cable wound on the spool per motor tick, ρ = 2π r / 32768."""
        return 2 * math.pi * self.spool_radius / TICKS_PER_TURN

    def tendon_angles(self) -> np.ndarray:
        """(6,) angles α_k of the tendons on the cross-section: 0, 120, 240° for module 1, then
        60, 180, 300° for module 2 (routed through module 1 between its own tendons)."""
        base = np.arange(3) * 2 * math.pi / 3
        return np.concatenate([base, base + self.distal_tendon_offset])

    def tendon_modules(self) -> np.ndarray:
        """(6,) the module each tendon ends in (0 or 1); a tendon crosses every module up to
        and including its own."""
        return np.array([0, 0, 0, 1, 1, 1])


__all__ = ["SoftArmDescription", "TICKS_PER_TURN"]
