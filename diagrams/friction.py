"""Joint friction of the simulated robot ("truth"), built from Drake's C++ blocks.

MultibodyPlant has joint damping but no dry friction, so the friction torque is a system that
feeds ``applied_generalized_force``:

    τ_friction = −b q̇ − sat(F_c q̇ / v_s, ±F_c)

viscous b plus Coulomb F_c, the Coulomb part made continuous by a linear ramp over
|q̇| < v_s (a stiff sign function would make the explicit 1 kHz loop chatter). Gains and a
saturation are enough, so it costs no Python per step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, MatrixGain, Saturation


@dataclass(frozen=True)
class JointFriction:
    """Per-joint viscous b (N·m·s/rad) and Coulomb F_c (N·m), smoothing velocity v_s (rad/s).

    Defaults are assumptions of the order reported for the LWR-4 (about 1-2 N·m of Coulomb
    friction on the large joints, less on the wrist), not identified values.
    """

    viscous: tuple = (0.6, 0.6, 0.4, 0.4, 0.2, 0.2, 0.1)
    coulomb: tuple = (1.5, 1.5, 1.0, 1.0, 0.5, 0.5, 0.3)
    smoothing_velocity: float = 0.02

    def __post_init__(self) -> None:
        if len(self.viscous) != len(self.coulomb):
            raise ValueError("viscous and coulomb need one entry per joint each")
        if min(self.viscous) < 0 or min(self.coulomb) < 0 or not self.smoothing_velocity > 0:
            raise ValueError("friction coefficients must be >= 0 and smoothing_velocity > 0")


def add_joint_friction(builder: DiagramBuilder, plant: MultibodyPlant, friction: JointFriction,
                       model_instance=None, *, connect: bool = True) -> Adder:
    """Connect τ_friction(q̇) to ``plant``'s applied generalized force input, for the joints of
    ``model_instance`` (default: every velocity of the plant); other DOFs get zero.
    ``connect=False`` leaves the returned Adder's output (the whole plant's generalized
    force) for the caller to sum with other forces before the plant's input."""
    nq, nv = plant.num_positions(), plant.num_velocities()
    if model_instance is None:
        rows = np.arange(nv)
    else:
        indices = [plant.get_joint(j).velocity_start()
                   for j in plant.GetJointIndices(model_instance)
                   if plant.get_joint(j).num_velocities() == 1]
        rows = np.asarray(indices, dtype=int)
    if len(friction.viscous) != rows.size:
        raise ValueError(f"friction has {len(friction.viscous)} joints, the model {rows.size}")
    # G maps the full state [q, v] to a full generalized force with −c on the chosen joints.
    def gain(coefficients):
        g = np.zeros((nv, nq + nv))
        g[rows, nq + rows] = -np.asarray(coefficients, dtype=float)
        return g
    fc = np.zeros(nv)
    fc[rows] = friction.coulomb
    viscous = builder.AddNamedSystem("friction_viscous", MatrixGain(gain(friction.viscous)))
    ramp = builder.AddNamedSystem(
        "friction_coulomb_ramp",
        MatrixGain(gain(np.asarray(friction.coulomb) / friction.smoothing_velocity)))
    coulomb = builder.AddNamedSystem("friction_coulomb", Saturation(-fc, fc))
    total = builder.AddNamedSystem("friction", Adder(2, nv))
    builder.Connect(plant.get_state_output_port(), viscous.get_input_port())
    builder.Connect(plant.get_state_output_port(), ramp.get_input_port())
    builder.Connect(ramp.get_output_port(), coulomb.get_input_port())
    builder.Connect(viscous.get_output_port(), total.get_input_port(0))
    builder.Connect(coulomb.get_output_port(), total.get_input_port(1))
    if connect:
        builder.Connect(total.get_output_port(),
                        plant.get_applied_generalized_force_input_port())
    return total


def add_piecewise_friction(builder: DiagramBuilder, plant: MultibodyPlant, friction,
                           B: np.ndarray, *, connect: bool = True) -> MatrixGain:
    """The hand's truth friction: eq (1) of the thesis "Dexterous Manipulation with a Robotic
    Hand" per motor, ``friction`` a ``mpdrake.systems.friction.PiecewiseFriction`` (its
    ``torque``: offsets ramped over |θ̇| < band, the truth plant's stiction band), acting
    as −B T_fr(Bᵀ v) on the plant (B: nv × n, motor torques onto their joints).

    Only gains and saturations (no Python per step):

        T_fr = sat(λ1/band · θ̇, 0, λ1) + sat(λ3/band · θ̇, −λ3, 0)
               + λ2 max(θ̇, 0) + λ4 min(θ̇, 0),      θ̇ = Bᵀ v.

    Returns the generalized-force gain (output nv); with ``connect`` it feeds
    ``applied_generalized_force``, otherwise the caller sums it with other forces first.
    The summed motor-side T_fr is the output of the system named ``friction_torque``."""
    nq, nv = plant.num_positions(), plant.num_velocities()
    B = np.asarray(B, dtype=float)
    if B.shape != (nv, friction.num_joints):
        raise ValueError(f"B must be {nv} x {friction.num_joints}, got {B.shape}")
    select = np.hstack([np.zeros((B.shape[1], nq)), B.T])   # state [q, v] → θ̇ of the motors
    l1, l2, l3, l4 = friction.arrays()
    big = np.full(friction.num_joints, 1e9)
    total = builder.AddNamedSystem("friction_torque", Adder(4, friction.num_joints))

    def chain(name, gain, low, high, post=None, port=0):
        g = builder.AddNamedSystem(f"friction_{name}_gain", MatrixGain(gain))
        s = builder.AddNamedSystem(f"friction_{name}", Saturation(low, high))
        builder.Connect(plant.get_state_output_port(), g.get_input_port())
        builder.Connect(g.get_output_port(), s.get_input_port())
        last = s
        if post is not None:
            last = builder.AddNamedSystem(f"friction_{name}_viscous", MatrixGain(np.diag(post)))
            builder.Connect(s.get_output_port(), last.get_input_port())
        builder.Connect(last.get_output_port(), total.get_input_port(port))

    chain("offset_positive", np.diag(l1 / friction.band) @ select, 0 * l1, l1, port=0)
    chain("offset_negative", np.diag(l3 / friction.band) @ select, -l3, 0 * l3, port=1)
    chain("speed_positive", select, 0 * big, big, post=l2, port=2)
    chain("speed_negative", select, -big, 0 * big, post=l4, port=3)
    generalized = builder.AddNamedSystem("friction", MatrixGain(-B))
    builder.Connect(total.get_output_port(), generalized.get_input_port())
    if connect:
        builder.Connect(generalized.get_output_port(),
                        plant.get_applied_generalized_force_input_port())
    return generalized
