"""Phase laws (canonical systems) of the DMP family: one object per kind, pure numpy.

Notation used throughout mpdrake: every phase and transformation system runs at a *tempo*
ν in 1/s. For discrete primitives ν = 1/τ (τ is the time constant of Deniša et al. 2016,
eqs (10), (14), and Fang et al. 2019, eq (5)); for periodic and discrete-periodic primitives
ν = Ω, the frequency (Gams et al. 2015, eqs (1)-(2), (10); Deniša et al. 2016, eqs (19)-(21)).
Doubling τ, or halving Ω, halves ν and plays the same path at half speed.

- ``DiscretePhase``: τ ṡ = −α_s s, s(0) = 1           Deniša et al. 2016 eq (14), Fang et al. 2019 eq (6)
- ``PeriodicPhase``: φ̇ = Ω                            Deniša et al. 2016 eq (21)
- ``DiscretePeriodicPhase``: φ̇ = Ω,                   Gams et al. 2015 eqs (10)-(11)
                              ṙ = Ω η (µ^α − r^α) r^β
  Gams et al. 2015 added the factor Ω to the r equation so that the whole phase, and hence
  the DP-DMP, scales in time with one parameter; the original of Ernesti et al. 2012 has
  ṙ = η (µ^α − r^α) r^β and is kept (``tempo_in_r=False``) for the paper's comparison.

Each law owns its rate, its exact step over h seconds, its closed form (or a 1e-12
reference) from an initial phase, and how a demonstration is laid on it (``timing``), so
that nothing outside this module switches on the kind of a primitive.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.integrate import solve_ivp

from mpdrake.common.validation import check_positive


@dataclass(frozen=True)
class Timing:
    """How a demonstration lies on a phase law: tempo ν, initial phase, duration (the
    discrete part T_d of a DP-DMP) and the samples whose time-average is the periodic goal
    (None: the goal is the last sample)."""

    tempo: float
    phase0: np.ndarray
    duration: float
    periodic_samples: np.ndarray | None


class PhaseLaw(ABC):
    """Interface of the phase laws. ``dim`` is the phase's size, ``names`` its components."""

    kind: ClassVar[str]
    dim: ClassVar[int] = 1
    names: ClassVar[tuple[str, ...]]
    rhythmic: ClassVar[bool] = True  # runs at a frequency Ω (False: at 1/τ)

    @abstractmethod
    def rate(self, phase: np.ndarray, tempo: float) -> np.ndarray:
        """d phase / dt at tempo ν."""

    def step(self, phase: np.ndarray, tempo: float, h: float) -> np.ndarray:
        """The phase h seconds later at constant tempo (exact)."""
        return self.steps(phase, tempo, h, 1)[1]

    @abstractmethod
    def steps(self, phase: np.ndarray, tempo: float, h: float, count: int) -> np.ndarray:
        """``phase`` and the ``count`` phases after it, h apart → (count + 1, dim); bit for bit
        what repeating ``step`` gives, so a discrete canonical system and a block that looks
        ahead with this agree exactly."""

    @abstractmethod
    def at(self, t: np.ndarray, phase0: np.ndarray, tempo: float) -> np.ndarray:
        """Phase at times t ≥ 0 from ``phase0`` at t = 0, shape (T, dim)."""

    @abstractmethod
    def timing(self, tt: np.ndarray, tempo: float | None, discrete_duration: float | None
               ) -> Timing:
        """Lay a demonstration sampled at tt (from 0) on this law; ``tempo`` is the
        demonstration's frequency for periodic laws (None for the discrete law)."""


@dataclass(frozen=True)
class DiscretePhase(PhaseLaw):
    """τ ṡ = −α_s s: s(t) = s0 exp(−α_s ν t), ν = 1/τ; the demonstration spans s from 1 to
    exp(−α_s) over its duration τ."""

    alpha_s: float
    kind: ClassVar[str] = "discrete"
    names: ClassVar[tuple[str, ...]] = ("s",)
    rhythmic: ClassVar[bool] = False

    def __post_init__(self) -> None:
        if not 0 < self.alpha_s < np.inf:
            raise ValueError(f"a discrete phase needs a finite alpha_s > 0, got {self.alpha_s}")

    def ratio(self, tempo: float, h: float) -> float:
        """s(t + h)/s(t)."""
        return float(np.exp(-self.alpha_s * tempo * h))

    def rate(self, phase, tempo):
        return -self.alpha_s * tempo * np.asarray(phase, dtype=float)

    def steps(self, phase, tempo, h, count):
        s0 = float(np.asarray(phase, dtype=float).reshape(-1)[0])
        return np.cumprod(np.r_[s0, np.full(count, self.ratio(tempo, h))])[:, None]

    def at(self, t, phase0, tempo):
        s0 = float(np.asarray(phase0, dtype=float).reshape(-1)[0])
        return (s0 * np.exp(-self.alpha_s * tempo * np.asarray(t, dtype=float)))[:, None]

    def timing(self, tt, tempo, discrete_duration):
        return Timing(1.0 / tt[-1], np.array([1.0]), float(tt[-1]), None)


@dataclass(frozen=True)
class PeriodicPhase(PhaseLaw):
    """φ̇ = Ω: φ(t) = φ0 + Ω t (not wrapped; every basis uses cos/sin of φ)."""

    kind: ClassVar[str] = "periodic"
    names: ClassVar[tuple[str, ...]] = ("phi",)

    def rate(self, phase, tempo):
        return np.array([float(tempo)])

    def steps(self, phase, tempo, h, count):
        phi0 = float(np.asarray(phase, dtype=float).reshape(-1)[0])
        return np.cumsum(np.r_[phi0, np.full(count, tempo * h)])[:, None]

    def at(self, t, phase0, tempo):
        phi0 = float(np.asarray(phase0, dtype=float).reshape(-1)[0])
        return (phi0 + tempo * np.asarray(t, dtype=float))[:, None]

    def timing(self, tt, tempo, discrete_duration):
        return Timing(tempo, np.array([0.0]), float(tt[-1]), np.ones(tt.size, dtype=bool))


# Bounds the work of one coarse DP phase step (a 10 s step at Ω = 4π needs ~2500).
_MAX_SUBSTEPS = 100_000


@dataclass(frozen=True)
class DiscretePeriodicPhase(PhaseLaw):
    """The DP phase (r, φ) of Gams et al. 2015, eqs (10)-(11), (15)-(16).

    Defaults are the paper's: η = 6, α = 1/6, β = 0.001, µ = 1, µ1 = 1.2µ, µ2 = 1.4µ.
    ``tempo_in_r`` selects the paper's modified system (True) or Ernesti et al.'s original.
    """

    eta: float = 6.0
    alpha: float = 1.0 / 6.0
    beta: float = 0.001
    mu: float = 1.0
    mu1_ratio: float = 1.2
    mu2_ratio: float = 1.4
    tempo_in_r: bool = True
    kind: ClassVar[str] = "discrete_periodic"
    dim: ClassVar[int] = 2
    names: ClassVar[tuple[str, ...]] = ("r", "phi")

    def __post_init__(self) -> None:
        for name in ("eta", "alpha", "beta", "mu"):
            if not 0 < getattr(self, name) < np.inf:
                raise ValueError(f"DP phase parameter {name} must be finite and > 0, "
                                 f"got {getattr(self, name)}")
        if not 1.0 < self.mu1_ratio < self.mu2_ratio:
            raise ValueError(
                f"DP phase needs 1 < mu1_ratio < mu2_ratio, got {self.mu1_ratio}, {self.mu2_ratio}"
            )

    @property
    def mu1(self) -> float:
        """Radius of the discrete→periodic transition phase (µ1, 0)."""
        return self.mu1_ratio * self.mu

    @property
    def mu2(self) -> float:
        """Radius above which only the discrete kernels are active."""
        return self.mu2_ratio * self.mu

    def r_rate(self, r, omega: float):
        """ṙ of eq (11) (or its original without Ω); r is clipped at 0, where ṙ = 0."""
        gain = self.eta * (omega if self.tempo_in_r else 1.0)
        r = max(r, 0.0)  # a scalar, or solve_ivp's 1-element array
        return gain * (self.mu**self.alpha - r**self.alpha) * r**self.beta

    def rate(self, phase, tempo):
        phase = np.asarray(phase, dtype=float).reshape(2)
        return np.array([self.r_rate(phase[0], tempo), tempo])

    def _rk4(self, r: float, omega: float, h: float) -> float:
        # The r equation has no closed form: classical RK4, whose local error at h = 1 ms and
        # Ω = 4π is below 1e-12 (it matches the ``radius`` reference). A coarse step (a slow
        # controller, or a large Ω) is split into substeps with |λ| h_sub ≤ 0.05 for the local
        # rate λ = ∂ṙ/∂r, far inside RK4's stability bound (2.78): one RK4 step of 0.3 s at
        # Ω = 4π overshoots r = µ and oscillates or turns r negative.
        needed = abs(self._r_slope(r, omega)) * h / 0.05
        if not needed <= _MAX_SUBSTEPS:
            raise ValueError(f"a DP phase step of {h:g} s at Ω = {omega:g} needs {needed:.3g} RK4 "
                             f"substeps (more than {_MAX_SUBSTEPS}): use a smaller time_step")
        count = max(1, int(np.ceil(needed)))
        h_sub = h / count
        for _ in range(count):
            k1 = self.r_rate(r, omega)
            k2 = self.r_rate(r + 0.5 * h_sub * k1, omega)
            k3 = self.r_rate(r + 0.5 * h_sub * k2, omega)
            k4 = self.r_rate(r + h_sub * k3, omega)
            r = float(r + h_sub * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0)
        return r

    def _r_slope(self, r: float, omega: float) -> float:
        """∂ṙ/∂r of eq (11) at r (at least at µ, where the slope is set by the gain alone)."""
        gain = self.eta * (omega if self.tempo_in_r else 1.0)
        r = max(r, self.mu)  # below µ the slope grows without bound as r → 0; ṙ > 0 there
        return gain * (-self.alpha * r**(self.alpha + self.beta - 1.0)
                       + self.beta * (self.mu**self.alpha - r**self.alpha) * r**(self.beta - 1.0))

    def steps(self, phase, tempo, h, count):
        out = np.empty((count + 1, 2))
        out[0] = np.asarray(phase, dtype=float).reshape(2)
        for k in range(count):
            out[k + 1] = (self._rk4(out[k, 0], tempo, h), out[k, 1] + tempo * h)
        return out

    def radius(self, times: np.ndarray, r0: float, omega: float) -> np.ndarray:
        """r(t) of eq (11) from r(times[0]) = r0, at ``times`` (increasing or decreasing),
        integrated to 1e-12 with an 8th-order Runge-Kutta method: the reference for the
        Drake simulation."""
        times = np.asarray(times, dtype=float)
        if times.size == 1 or times[0] == times[-1]:
            return np.full(times.shape, float(r0))
        sol = solve_ivp(lambda _t, r: self.r_rate(r, omega), (times[0], times[-1]), [float(r0)],
                        method="DOP853", t_eval=times, rtol=1e-12, atol=1e-12)
        if not sol.success:  # pragma: no cover - the ODE is smooth and monotone
            raise RuntimeError(f"DP phase integration failed: {sol.message}")
        return sol.y[0]

    def at(self, t, phase0, tempo):
        t = np.asarray(t, dtype=float)
        r0, phi0 = np.asarray(phase0, dtype=float).reshape(2)
        r = self.radius(t, r0, tempo)
        return np.column_stack([r, phi0 + tempo * (t - t[0])])

    def initial_phase(self, discrete_duration: float, omega: float) -> np.ndarray:
        """(r_init, φ_init): eqs (10)-(11) integrated backwards for T_d from (µ1, 0).

        Gams et al. 2015, Section IV: the discrete movement ends at the transition phase
        (µ1, 0); its start is where the canonical system was T_d seconds earlier.
        """
        discrete_duration = check_positive(discrete_duration, "discrete duration T_d (s)")
        r_init = self.radius(np.array([discrete_duration, 0.0]), self.mu1, omega)[-1]
        return np.array([float(r_init), float(-omega * discrete_duration)])

    def timing(self, tt, tempo, discrete_duration):
        if discrete_duration is None:
            raise ValueError("a discrete-periodic fit needs discrete_duration (T_d, seconds)")
        duration = check_positive(discrete_duration, "discrete_duration")
        if tt[-1] - duration < 2.0 * np.pi / tempo * (1 - 1e-9):
            raise ValueError(
                f"the demonstration must contain at least one full period (2π/Ω = "
                f"{2 * np.pi / tempo:.4g} s) after the discrete part (T_d = {duration:.4g} s); "
                f"it lasts {tt[-1]:.4g} s"
            )
        return Timing(tempo, self.initial_phase(duration, tempo), duration, tt >= duration)


__all__ = ["PhaseLaw", "DiscretePhase", "PeriodicPhase", "DiscretePeriodicPhase", "Timing"]
