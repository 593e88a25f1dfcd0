"""The DMP transformation system as a Drake LeafSystem."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .dmp import DmpPrimitive


class DmpTransformation(LeafSystem):
    """N-DOF DMP transformation system (seed 000 eqs (1)-(3), seed 001 eqs (10)-(11), (19)-(20)):

        ż = ν (α_z (β_z (g − y) − z) + f(phase)),     ẏ = ν z + u,

    with tempo ν = 1/τ (discrete) or Ω (periodic, DP), the primitive's forcing term f (see
    ``mpdrake.systems.dmp``), and the coupling term u of seed 000 eq (3).

    State: continuous [y, z] (2N), initially [y0, ẏ0/ν].
    Parameters (numeric, per context): goal g (N) and start y0 (N, used by the (g − y0) scaling).
    Inputs:
      ``phase``    (1 or 2) from a canonical system — required;
      ``tempo``    (1) ν — optional, default the primitive's nominal tempo;
      ``goal``     (N) — optional, overrides the goal parameter while connected;
      ``coupling`` (N) u added to ẏ — optional, default 0.
    Outputs:
      ``position`` y, ``velocity`` ẏ = ν z + u, ``acceleration`` ÿ = ν ż (u̇ and ν̇ are not
      known to the block and are left out), ``desired_state`` [y, ẏ] (2N) for Drake's
      controllers, ``forcing`` f.
    """

    def __init__(self, primitive: DmpPrimitive) -> None:
        super().__init__()
        self.primitive = primitive
        n, form = primitive.n_dof, primitive.formulation
        self._n = n
        self._alpha_z, self._beta_z = form.alpha_z, form.beta_z
        x0 = np.concatenate([primitive.y0, primitive.ydot0 / primitive.tempo])
        self.DeclareContinuousState(BasicVector(x0))
        self._goal_index = self.DeclareNumericParameter(BasicVector(primitive.goal))
        self._start_index = self.DeclareNumericParameter(BasicVector(primitive.y0))

        self.phase_input = self.DeclareVectorInputPort("phase", form.phase_dim)
        self.tempo_input = self.DeclareVectorInputPort("tempo", 1)
        self.goal_input = self.DeclareVectorInputPort("goal", n)
        self.coupling_input = self.DeclareVectorInputPort("coupling", n)

        xc = {self.xc_ticket()}
        vel_deps = xc | {self.tempo_input.ticket(), self.coupling_input.ticket()}
        self.position_output = self.DeclareVectorOutputPort(
            "position", n, self._calc_position, prerequisites_of_calc=xc)
        self.velocity_output = self.DeclareVectorOutputPort(
            "velocity", n, self._calc_velocity, prerequisites_of_calc=vel_deps)
        self.acceleration_output = self.DeclareVectorOutputPort(
            "acceleration", n, self._calc_acceleration)
        self.desired_state_output = self.DeclareVectorOutputPort(
            "desired_state", 2 * n, self._calc_desired_state, prerequisites_of_calc=vel_deps)
        self.forcing_output = self.DeclareVectorOutputPort("forcing", n, self._calc_forcing)

    # --- context helpers ---------------------------------------------------------------------
    def set_goal(self, context, goal) -> None:
        """Change the goal parameter (used while the ``goal`` input is not connected)."""
        context.get_mutable_numeric_parameter(self._goal_index).SetFromVector(
            np.asarray(goal, dtype=float).reshape(self._n))

    def set_start(self, context, y0, ydot0=None) -> None:
        """Restart from y0 (and ẏ0, default 0) at the nominal tempo: sets state and y0."""
        y0 = np.asarray(y0, dtype=float).reshape(self._n)
        ydot0 = np.zeros(self._n) if ydot0 is None else np.asarray(ydot0, float).reshape(self._n)
        context.get_mutable_numeric_parameter(self._start_index).SetFromVector(y0)
        context.SetContinuousState(np.concatenate([y0, ydot0 / self.primitive.tempo]))

    def goal(self, context) -> np.ndarray:
        if self.goal_input.HasValue(context):
            return self.goal_input.Eval(context)
        return context.get_numeric_parameter(self._goal_index).get_value()

    # --- the equations -----------------------------------------------------------------------
    def _tempo(self, context) -> float:
        if not self.tempo_input.HasValue(context):
            return self.primitive.tempo
        nu = self.tempo_input.Eval(context)[0]
        if not (np.isfinite(nu) and nu > 0):
            raise ValueError(f"DmpTransformation input 'tempo' must be finite and > 0, got {nu}")
        return nu

    def _coupling(self, context) -> np.ndarray | float:
        return self.coupling_input.Eval(context) if self.coupling_input.HasValue(context) else 0.0

    def _forcing(self, context, goal: np.ndarray) -> np.ndarray:
        phase = self.phase_input.Eval(context)
        p = self.primitive
        features = p.basis.normalized(phase[None, :]) * p.phase_scale(phase)
        scale = 1.0
        if p.formulation.scale == "goal":
            scale = goal - context.get_numeric_parameter(self._start_index).get_value()
        return (features @ p.weights)[0] * scale

    def _zdot(self, context, x: np.ndarray, nu: float) -> np.ndarray:
        y, z = x[: self._n], x[self._n:]
        g = self.goal(context)
        return nu * (self._alpha_z * (self._beta_z * (g - y) - z) + self._forcing(context, g))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        x = context.get_continuous_state_vector().CopyToVector()
        nu = self._tempo(context)
        ydot = nu * x[self._n:] + self._coupling(context)
        derivatives.get_mutable_vector().SetFromVector(
            np.concatenate([ydot, self._zdot(context, x, nu)]))

    def _calc_position(self, context, output) -> None:
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[: self._n])

    def _velocity(self, context) -> np.ndarray:
        z = context.get_continuous_state_vector().CopyToVector()[self._n:]
        return self._tempo(context) * z + self._coupling(context)

    def _calc_velocity(self, context, output) -> None:
        output.SetFromVector(self._velocity(context))

    def _calc_acceleration(self, context, output) -> None:
        x = context.get_continuous_state_vector().CopyToVector()
        nu = self._tempo(context)
        output.SetFromVector(nu * self._zdot(context, x, nu))

    def _calc_desired_state(self, context, output) -> None:
        y = context.get_continuous_state_vector().CopyToVector()[: self._n]
        output.SetFromVector(np.concatenate([y, self._velocity(context)]))

    def _calc_forcing(self, context, output) -> None:
        output.SetFromVector(self._forcing(context, self.goal(context)))
