"""Adding a DMP (canonical system + transformation system) to a DiagramBuilder."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.framework import DiagramBuilder

from mpdrake.systems.canonical_systems import (DiscreteCanonicalSystem,
                                               DiscretePeriodicCanonicalSystem,
                                               PeriodicCanonicalSystem, _CanonicalSystem)
from mpdrake.systems.dmp import DmpPrimitive
from mpdrake.systems.dmp_transformation import DmpTransformation


def make_canonical_system(primitive: DmpPrimitive) -> _CanonicalSystem:
    """The canonical system a primitive was learned with, at its nominal tempo and phase0."""
    form, phase0 = primitive.formulation, primitive.phase0
    if form.kind == "discrete":
        return DiscreteCanonicalSystem(form.alpha_s, tau=primitive.tau, s0=phase0[0])
    if form.kind == "periodic":
        return PeriodicCanonicalSystem(primitive.tempo, phi0=phase0[0])
    return DiscretePeriodicCanonicalSystem(primitive.tempo, phase0[0], phase0[1], form.dp_phase)


@dataclass
class DmpHandles:
    """The systems ``add_dmp`` added; connect a tempo command to ``canonical.command_input``
    (``tau`` or ``omega``), a goal to ``transformation.goal_input``, a coupling term to
    ``transformation.coupling_input``, and read ``transformation.desired_state_output``."""

    canonical: _CanonicalSystem
    transformation: DmpTransformation


def add_dmp(builder: DiagramBuilder, primitive: DmpPrimitive, name: str = "dmp",
            canonical: _CanonicalSystem | None = None) -> DmpHandles:
    """Add ``primitive`` as a canonical system (``{name}_phase``) driving its transformation
    system (``{name}``). Pass ``canonical`` to share an existing phase (e.g. with a torque
    primitive, or between the DOF groups of one movement)."""
    if canonical is None:
        canonical = builder.AddNamedSystem(f"{name}_phase", make_canonical_system(primitive))
    transformation = builder.AddNamedSystem(name, DmpTransformation(primitive))
    builder.Connect(canonical.phase_output, transformation.phase_input)
    builder.Connect(canonical.tempo_output, transformation.tempo_input)
    return DmpHandles(canonical, transformation)
