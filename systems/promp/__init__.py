"""Probabilistic movement primitives (Paraschos et al. 2013) and the primitive library of
Oikonomou et al. 2023: fitting (``fit_promp``), conditioning on positions and velocities
(``ProMP.condition``), sampling, and the versioned library file (``save_library``)."""

from .basis import basis, basis_derivative
from .fit import fit_promp
from .io import load_library, save_library
from .directed import DirectedDemoPlan, session_schedule
from .library import DIRECTIONS, Primitive, PrimitiveLibrary, learn_library
from .promp import ProMP, condition_gaussian

__all__ = ["ProMP", "condition_gaussian", "fit_promp", "basis", "basis_derivative",
           "DIRECTIONS", "Primitive", "PrimitiveLibrary", "learn_library", "save_library",
           "load_library", "DirectedDemoPlan", "session_schedule"]
