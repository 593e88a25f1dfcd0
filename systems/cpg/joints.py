"""Placing a CPG's oscillators on a robot's joints: ``add_cpg_joints`` maps the n outputs of a
``CpgNetwork`` (θ, θ̇, θ̈) into a ``MultibodyPlant``'s desired state [q; v] and desired
acceleration v̇, through Drake's C++ blocks, so any plant can be driven by a CPG (through
``InverseDynamicsController`` with ``has_reference_acceleration=True``, or a PD-controlled
actuator's desired-state port).

Oscillator i drives joint ``joints[i]`` (a one-degree-of-freedom joint: revolute or
prismatic); every other position is held at ``held_positions`` with zero velocity and
acceleration. The maps are constant: with S_q (n_q × n), S_v (n_v × n) the selections of the
driven joints' entries (``Joint.position_start()``, ``velocity_start()``) and q_h the held
positions with the driven entries zeroed,

    [q; v]_d = [S_q 0; 0 S_v] [θ; θ̇] + [q_h; 0],      v̇_d = S_v θ̈.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import AffineSystem, MatrixGain, Multiplexer

from mpdrake.common.validation import check_finite

from .cpg_system import CpgNetwork


@dataclass
class CpgJointPorts:
    """What ``add_cpg_joints`` added: the ports to connect to a controller of the plant (or of
    its ``model_instance``) and the indices (in that state) of the driven joints."""

    desired_state: OutputPort         # [q; v] (n_q + n_v)
    desired_acceleration: OutputPort  # v̇ (n_v)
    position_indices: np.ndarray      # (n,) entry of q driven by oscillator i
    velocity_indices: np.ndarray      # (n,) entry of v (and v̇) driven by oscillator i


def add_cpg_joints(builder: DiagramBuilder, cpg: CpgNetwork, plant, joints, *,
                   model_instance=None, held_positions=None, name: str = "cpg_joints"
                   ) -> CpgJointPorts:
    """Add the blocks that turn ``cpg``'s outputs into ``plant``'s desired state and
    acceleration; ``cpg`` must already be in ``builder``.

    ``plant``: a finalized ``MultibodyPlant`` (the controller's model is fine: only its
    layout is read). ``joints``: n joint names, one per oscillator, in the oscillators'
    order. ``model_instance``: look the joints up in it and produce that instance's
    state [q_i; v_i] and v̇_i instead of the whole plant's. ``held_positions``: the positions
    (n_q, of the plant or the instance) of everything the CPG does not drive; default the
    plant's default positions (a floating body's default pose included).

    Three C++ blocks, named ``{name}.…``: a ``Multiplexer`` of θ and θ̇, an ``AffineSystem``
    (the gain and the held positions in one block, rather than a ``MatrixGain``, an ``Adder``
    and a ``ConstantVectorSource``) and a ``MatrixGain`` for v̇.
    """
    if not isinstance(cpg, CpgNetwork):
        raise TypeError(f"add_cpg_joints takes a CpgNetwork, got {type(cpg).__name__}")
    if not plant.is_finalized():
        raise ValueError("add_cpg_joints needs a finalized MultibodyPlant (call Finalize())")
    joints = [joints] if isinstance(joints, str) else list(joints)
    if len(joints) != cpg.n:
        raise ValueError(f"the CPG has {cpg.n} oscillators but {len(joints)} joint name(s) were "
                         f"given ({joints}): one joint per oscillator")
    if len(set(joints)) != len(joints):
        raise ValueError(f"each joint may be driven by one oscillator only, got {joints}")

    # Full-plant index of each entry of the target state (the plant's, or the instance's).
    nq, nv = plant.num_positions(), plant.num_velocities()
    if model_instance is None:
        q_of, v_of = np.arange(nq), np.arange(nv)
        default = plant.GetDefaultPositions()
    else:
        q_of = np.rint(plant.GetPositionsFromArray(model_instance, np.arange(nq, dtype=float))
                       ).astype(int)
        v_of = np.rint(plant.GetVelocitiesFromArray(model_instance, np.arange(nv, dtype=float))
                       ).astype(int)
        default = plant.GetDefaultPositions(model_instance)
    driven = _driven_joints(plant, joints, model_instance)
    position_indices = np.array([_local(q_of, j.position_start()) for j in driven], dtype=int)
    velocity_indices = np.array([_local(v_of, j.velocity_start()) for j in driven], dtype=int)

    m_q, m_v, n = q_of.size, v_of.size, cpg.n
    held = np.array(default if held_positions is None else
                    check_finite(held_positions, "add_cpg_joints held_positions", (m_q,)))
    held[position_indices] = 0.0  # the driven entries come from the CPG alone
    D = np.zeros((m_q + m_v, 2 * n))
    D[position_indices, np.arange(n)] = 1.0
    D[m_q + velocity_indices, n + np.arange(n)] = 1.0
    S_v = np.zeros((m_v, n))
    S_v[velocity_indices, np.arange(n)] = 1.0

    mux = builder.AddNamedSystem(f"{name}.position_velocity", Multiplexer([n, n]))
    builder.Connect(cpg.position_output, mux.get_input_port(0))
    builder.Connect(cpg.velocity_output, mux.get_input_port(1))
    state = builder.AddNamedSystem(f"{name}.desired_state", AffineSystem(
        np.zeros((0, 0)), np.zeros((0, 2 * n)), np.zeros(0), np.zeros((m_q + m_v, 0)), D,
        np.concatenate([held, np.zeros(m_v)])))
    builder.Connect(mux.get_output_port(0), state.get_input_port())
    acceleration = builder.AddNamedSystem(f"{name}.desired_acceleration", MatrixGain(S_v))
    builder.Connect(cpg.acceleration_output, acceleration.get_input_port())
    return CpgJointPorts(state.get_output_port(), acceleration.get_output_port(),
                         position_indices, velocity_indices)


def _driven_joints(plant, names, model_instance) -> list:
    """The joints named, each checked to have one position and one velocity."""
    out = []
    for joint_name in names:
        found = plant.HasJointNamed(joint_name) if model_instance is None else \
            plant.HasJointNamed(joint_name, model_instance)
        if not found:
            where = "the plant" if model_instance is None else \
                f"model instance {plant.GetModelInstanceName(model_instance)!r}"
            known = [plant.get_joint(i).name() for i in plant.GetJointIndices(
                *(() if model_instance is None else (model_instance,)))
                if plant.get_joint(i).num_velocities() == 1]
            raise ValueError(f"no joint named {joint_name!r} in {where}; its one-DOF joints "
                             f"are {known}")
        joint = plant.GetJointByName(joint_name) if model_instance is None else \
            plant.GetJointByName(joint_name, model_instance)
        if joint.num_positions() != 1 or joint.num_velocities() != 1:
            raise ValueError(f"joint {joint_name!r} is a {joint.type_name()} joint with "
                             f"{joint.num_positions()} positions and {joint.num_velocities()} "
                             f"velocities; an oscillator drives a one-DOF (revolute or "
                             f"prismatic) joint")
        out.append(joint)
    return out


def _local(full_indices: np.ndarray, start: int) -> int:
    return int(np.flatnonzero(full_indices == start)[0])


__all__ = ["CpgJointPorts", "add_cpg_joints"]
