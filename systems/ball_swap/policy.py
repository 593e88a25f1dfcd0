"""The autonomous ball-swapping policy (the Dexterous Manipulation thesis, Secs. 4.3-4.4):
the chosen cycle's joint angles → linear PCA → a rhythmic DMP on the first component(s) →
inverse PCA back to the joints, played beside the finger sines.

The DMP is the library's ``ball_swapping_rhythmic`` preset (``mpdrake.systems.dmp``): the
standard rhythmic DMP (Ijspeert et al. 2013),

    τ ż = α_z (β_z (g − y) − z) + f(φ),   τ ẏ = z,   τ φ̇ = 1,
    f(φ) = Σ ψ_i w_i / Σ ψ_i,   ψ_i = exp(h_i (cos(φ − c_i) − 1)),

α_z = 50, β_z = 12.5, c_i = 2πi/N, h_i = 1, τ = 4/2π (the 4 s period), N = 25 (not given),
weights by LWR. The thesis prints eq (11) as a second-order system in y with τ ÿ on the left
(one τ short of the standard τ² ÿ) and eq (13) with ψ_i = exp(−h_i cos(φ − c_i)), whose
maximum is opposite its centre; both read as typos of the standard form above.

Speed-up: the tempo factor k multiplies the DMP's tempo (1/τ) and the fingers' ω together,
so the arm and the hand stay in phase (the thesis does not say how it sped up the hand).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.systems.dmp import fit_dmp, formulation
from mpdrake.systems.dmp.primitive import DmpPrimitive

from .fingers import OMEGA, finger_sines
from .pca import JointPca, fit_pca

PERIOD = 1.0 / OMEGA


@dataclass(frozen=True, eq=False)
class SwapPolicy:
    """The learned arm motion (PCA + a DMP on ``components`` of them) and the finger sines."""

    pca: JointPca
    primitive: DmpPrimitive
    components: int

    @property
    def share(self) -> float:
        """The variance share of the components the policy uses."""
        return float(np.sum(self.pca.share[:self.components]))

    def arm(self, duration: float, tempo: float = 1.0, dt: float = 4e-3
            ) -> tuple[np.ndarray, np.ndarray]:
        """(t, Q): the joint angles (T × 6) of ``duration`` s at tempo factor ``tempo``,
        from the DMP's start (the cycle's first sample)."""
        if not (np.isfinite(tempo) and tempo > 0):
            raise ValueError(f"tempo must be > 0, got {tempo}")
        rollout = self.primitive.rollout(duration, dt, tempo=self.primitive.tempo * tempo)
        return rollout.t, self.pca.reconstruct(rollout.position)

    def hand(self, t, tempo: float = 1.0, paused=None, *, motors
             ) -> tuple[np.ndarray, np.ndarray]:
        """The motors' (q, v) at times t: the finger sines at ω · ``tempo`` (``motors``: the
        hand's motor joint names in its actuation order, as ``finger_sines``)."""
        return finger_sines(t, OMEGA * tempo, motors=motors, paused=paused)


def fit_policy(t, Q, components: int = 1, n_kernels: int | None = None,
               method: str = "ridge") -> SwapPolicy:
    """The policy from one cycle (t from 0 over one period, Q: T × 6 joint angles): PCA of Q,
    the rhythmic DMP by LWR on the first ``components`` of it at Ω = 2π / 4 s."""
    t, Q = np.asarray(t, float), np.asarray(Q, float)
    pca = fit_pca(Q)
    Z = pca.project(Q, components)
    form = formulation("ball_swapping_rhythmic") if n_kernels is None else \
        formulation("ball_swapping_rhythmic", n_kernels=int(n_kernels))
    primitive = fit_dmp(t - t[0], Z, form, method=method, omega=2 * np.pi / PERIOD)
    return SwapPolicy(pca, primitive, int(components))
