"""Central pattern generators for periodic movements (Oikonomou et al. 2023, MP-D2P): the CPG
network of Crespi et al. 2008 (their eq (6)) and the FFT features that set its rhythm.

- ``network``: the equations, gains, targets and the RK4 step (numpy only);
- ``features``: the dominant oscillation of a periodic signal by FFT → CPG targets;
- ``cpg_system``: ``CpgNetwork``, the Drake LeafSystem.
"""

from .cpg_system import CpgNetwork
from .features import Oscillation, dominant_oscillation
from .network import CpgGains, CpgTargets, locking_rate

__all__ = ["CpgGains", "CpgTargets", "Oscillation", "dominant_oscillation", "locking_rate",
           "CpgNetwork"]

