"""Central pattern generators for periodic movements, MP-D2P (Oikonomou et al. 2023): the CPG
network of Crespi et al. 2008 (their eq (6)), the FFT features that set its rhythm, and the
schedule that switches it while it runs (Oikonomou et al. 2023, Fig. 12C).

Every public block and function of ``mpdrake.systems.cpg``; ``mpdrake.cpg.__all__``
lists them."""

from mpdrake.systems import cpg as _method
from mpdrake.systems.cpg import *  # noqa: F403  (its __all__)
from mpdrake.systems.cpg.schedule import RhythmSchedule
from mpdrake.systems.cpg.from_plan import gains_for, periodic_part

__all__ = [*_method.__all__,
           *(name for name in ("RhythmSchedule", "periodic_part", "gains_for")
             if name not in _method.__all__)]
