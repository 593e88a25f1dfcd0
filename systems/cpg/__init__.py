"""Central pattern generators for periodic movements (Oikonomou et al. 2023, MP-D2P): the CPG
network of Crespi et al. 2008 (their eq (6)) and the FFT features that set its rhythm.

- ``network``: the equations, gains, targets, the RK4 step and θ̈ (numpy only);
- ``features``: the dominant oscillation of a periodic signal by FFT → CPG targets;
- ``from_plan``: the periodic part of a planned signal → targets, and gains for a rhythm;
- ``cpg_system``: ``CpgNetwork``, the Drake LeafSystem (θ, θ̇, θ̈ outputs);
- ``schedule``: ``RhythmSchedule``, targets that switch rhythm at given times;
- ``joints``: ``add_cpg_joints``, the oscillators placed on a robot's joints.
"""

from .cpg_system import CpgNetwork
from .features import Oscillation, dominant_oscillation
from .from_plan import gains_for, periodic_part
from .joints import CpgJointPorts, add_cpg_joints
from .network import CpgGains, CpgTargets, locking_rate
from .schedule import RhythmSchedule

__all__ = ["CpgGains", "CpgTargets", "Oscillation", "dominant_oscillation", "locking_rate",
           "gains_for", "periodic_part", "CpgNetwork", "RhythmSchedule", "add_cpg_joints",
           "CpgJointPorts"]
