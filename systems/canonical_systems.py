"""Canonical systems of the DMP family as Drake LeafSystems.

Every canonical system has
- input ``tau`` (discrete) or ``omega`` (periodic, discrete-periodic): optional, size 1; when
  it is not connected the nominal value given at construction is used. Changing it while the
  diagram runs changes the speed of every primitive that shares this phase;
- output ``phase`` (size 1: s or φ; size 2: (r, φ)) and output ``tempo`` (size 1: ν = 1/τ or
  Ω), which a ``DmpTransformation`` or a torque primitive takes, so that one signal sets the
  tempo of the whole movement primitive.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .phase import DiscretePeriodicPhaseParams


def _checked_rate(value: float, name: str) -> float:
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"input '{name}' must be finite and > 0, got {value}")
    return float(value)


class _CanonicalSystem(LeafSystem):
    """Shared ports: an optional size-1 tempo command and the ``phase``/``tempo`` outputs."""

    def __init__(self, phase0: np.ndarray, command: str, nominal: float) -> None:
        super().__init__()
        self._command_name = command
        self._nominal = _checked_rate(nominal, command)
        phase0 = np.asarray(phase0, dtype=float).reshape(-1)
        state = self.DeclareContinuousState(BasicVector(phase0))
        self.command_input = self.DeclareVectorInputPort(command, 1)
        self.phase_output = self.DeclareStateOutputPort("phase", state)
        self.tempo_output = self.DeclareVectorOutputPort(
            "tempo", 1, self._calc_tempo,
            prerequisites_of_calc={self.command_input.ticket()})

    def command(self, context) -> float:
        """The commanded τ or Ω (nominal if the input is not connected)."""
        if not self.command_input.HasValue(context):
            return self._nominal
        return _checked_rate(self.command_input.Eval(context)[0], self._command_name)

    def tempo(self, context) -> float:
        """ν in 1/s: Ω, or 1/τ for the discrete phase."""
        return self.command(context)

    def _calc_tempo(self, context, output) -> None:
        output.SetAtIndex(0, self.tempo(context))

    def set_phase(self, context, phase) -> None:
        """Set the phase state of ``context`` (e.g. to restart a movement)."""
        context.SetContinuousState(np.asarray(phase, dtype=float).reshape(-1))


class DiscreteCanonicalSystem(_CanonicalSystem):
    """Discrete phase τ ṡ = −α_s s (seed 001 eq (14), seed 003 eq (6)); s(0) = s0 = 1.

    Input ``tau`` (s, optional, default ``tau``); outputs ``phase`` = [s], ``tempo`` = [1/τ].
    Closed form at constant τ: s(t) = s0 exp(−α_s t/τ).
    """

    def __init__(self, alpha_s: float = 2.0, tau: float = 1.0, s0: float = 1.0) -> None:
        super().__init__(np.array([s0]), "tau", tau)
        self.alpha_s = _checked_rate(alpha_s, "alpha_s")

    def tempo(self, context) -> float:
        return 1.0 / self.command(context)

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        s = context.get_continuous_state_vector().GetAtIndex(0)
        derivatives.get_mutable_vector().SetAtIndex(0, -self.alpha_s * s * self.tempo(context))


class PeriodicCanonicalSystem(_CanonicalSystem):
    """Periodic phase φ̇ = Ω (seed 001 eq (21), seed 004 eq (12)).

    Input ``omega`` (rad/s, optional, default ``omega``); outputs ``phase`` = [φ] (not
    wrapped), ``tempo`` = [Ω].
    """

    def __init__(self, omega: float, phi0: float = 0.0) -> None:
        super().__init__(np.array([phi0]), "omega", omega)

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        derivatives.get_mutable_vector().SetAtIndex(0, self.tempo(context))


class DiscretePeriodicCanonicalSystem(_CanonicalSystem):
    """Discrete-periodic phase of seed 000 eqs (10)-(11):

        φ̇ = Ω,    ṙ = Ω η (µ^α − r^α) r^β     (``params.tempo_in_r``, seed 000's change)
                  ṙ = η (µ^α − r^α) r^β       (Ernesti et al., the original)

    with η = 6, α = 1/6, β = 0.001, µ = 1 by default. Input ``omega`` (optional); outputs
    ``phase`` = [r, φ], ``tempo`` = [Ω]. Start it at the back-integrated initial phase
    (``phase.dp_initial_phase``), which a fitted primitive stores as ``phase0``.
    """

    def __init__(self, omega: float, r0: float, phi0: float,
                 params: DiscretePeriodicPhaseParams = DiscretePeriodicPhaseParams()) -> None:
        if not r0 > 0:
            raise ValueError(f"the DP phase radius r0 must be > 0, got {r0}")
        super().__init__(np.array([r0, phi0]), "omega", omega)
        self.params = params

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        r = context.get_continuous_state_vector().GetAtIndex(0)
        omega = self.tempo(context)
        out = derivatives.get_mutable_vector()
        out.SetAtIndex(0, self.params.r_rate(max(r, 0.0), omega))
        out.SetAtIndex(1, omega)
