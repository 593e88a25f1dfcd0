"""Tendon lengths, one-sided tensions and joint torques of the soft arm (pure numpy).

Each tendon k runs at radius r and angle α_k on the cross-section through every segment of the
modules it crosses. A bending pair (θx, θy) of a segment shortens it by the arc law of a
constant-curvature segment (Webster and Jones 2010), exact to first order for a rigid segment:

    ℓ_k(q) = ℓ_k⁰ + Σ_s (−r sin α_k θx,s + r cos α_k θy,s) + Σ_m e_m = ℓ_k⁰ + (J q)_k,

(θx > 0 moves the hanging segment toward +y, θy > 0 toward −x), e_m the extension of module
m. The servo winds ρ·m of cable for m ticks (ρ = 2π r_spool / 32768), so the cable is
stretched by δ = ℓ − ℓ_free(m) = J q + ρ (clip(m, 0, m_max) − m_taut), and pulls only:

    T_k = max(0, k_c δ_k + c_c δ̇_k) if δ_k > 0 else 0,     δ̇ = J v,
    τ = −Jᵀ T                       (the tension does the work −T dℓ).

With the servos still, dE/dt = −c_c δ̇² (taut) or k_c δ δ̇ < 0 (clipped) for the arm plus
the cables' energy ½ k_c max(δ, 0)², so the tendons create no energy.
"""

from __future__ import annotations

import numpy as np


def cable_stretch(J: np.ndarray, q: np.ndarray, ticks: np.ndarray, *, meters_per_tick: float,
                  taut_ticks: float, max_ticks: float) -> np.ndarray:
    """δ (6,) [m]: how far each cable is stretched (negative: slack)."""
    commanded = np.clip(ticks, 0.0, max_ticks)
    return J @ q + meters_per_tick * (commanded - taut_ticks)


def tensions(stretch: np.ndarray, stretch_rate: np.ndarray, *, stiffness: float,
             damping: float) -> np.ndarray:
    """T (6,) [N] >= 0: a taut cable is a spring-damper that only pulls, a slack one is 0."""
    pull = stiffness * stretch + damping * stretch_rate
    return np.where(stretch > 0.0, np.maximum(pull, 0.0), 0.0)


def generalized_force(J: np.ndarray, tension: np.ndarray) -> np.ndarray:
    """τ = −Jᵀ T (nv,): the tensions mapped to the joints."""
    return -(J.T @ tension)


def cable_energy(stretch: np.ndarray, stiffness: float) -> float:
    """Σ ½ k_c max(δ, 0)² [J], the elastic energy stored in the taut cables."""
    taut = np.maximum(stretch, 0.0)
    return float(0.5 * stiffness * taut @ taut)


__all__ = ["cable_stretch", "tensions", "generalized_force", "cable_energy"]
