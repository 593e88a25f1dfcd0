"""Dynamic movement primitives: discrete (Ijspeert et al. 2013, Deniša et al. 2016),
periodic (Deniša et al. 2016; the Dexterous Manipulation thesis) and discrete-periodic
(Gams et al. 2015).

- ``phase``: the phase laws (canonical systems), one object per kind;
- ``bases``: the kernels of the forcing terms;
- ``formulation``: the papers' formulations (``PRESETS``) and their constants;
- ``transformation``: the transformation system's equations, exact step and response;
- ``primitive``: learned primitives and their exact numpy rollout;
- ``fit``: learning a primitive from a demonstration; ``io``: its file format;
- ``dmp_system``, ``canonical_system``: the Drake LeafSystems; ``builder``: ``add_dmp``.
"""

from .bases import DiscretePeriodicBasis, GaussianBasis, VonMisesBasis
from .builder import DmpPorts, add_dmp
from .canonical_system import CanonicalSystem
from .dmp_system import Dmp
from .demonstration import (SmoothedDemonstration, finite_differences, gcv_smoothing,
                            smoothing_spline)
from .fit import estimate_derivatives, estimate_period, fit_dmp
from .formulation import PRESETS, DmpFormulation, formulation
from .io import load_primitive, primitive_from_dict, primitive_to_dict, save_primitive
from .phase import DiscretePeriodicPhase, DiscretePhase, PeriodicPhase, PhaseLaw, Timing
from .primitive import DmpPrimitive, DmpTrajectory
from .reproduction import ReproductionWarning, reproduction_error
from .transformation import Discretization, TransformationFilter, TransformationSystem

__all__ = ["Dmp", "CanonicalSystem", "DmpPorts", "add_dmp", "fit_dmp", "estimate_derivatives",
           "estimate_period", "PRESETS", "DmpFormulation", "formulation", "load_primitive",
           "save_primitive", "DiscretePhase", "PeriodicPhase", "DiscretePeriodicPhase",
           "DmpPrimitive", "DmpTrajectory", "TransformationSystem", "GaussianBasis",
           "VonMisesBasis", "DiscretePeriodicBasis", "SmoothedDemonstration", "smoothing_spline",
           "gcv_smoothing", "finite_differences", "primitive_to_dict", "primitive_from_dict",
           "PhaseLaw", "Timing", "ReproductionWarning", "reproduction_error", "Discretization",
           "TransformationFilter"]
