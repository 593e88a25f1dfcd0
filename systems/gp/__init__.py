"""Gaussian-process regression (Rasmussen & Williams 2006) as Deniša et al. 2016 use it to
generalise compliant movement primitives over task queries, eqs (36)-(39). Pure numpy/scipy.

- ``process``: ``GaussianProcess``, many outputs over one query, each with its own
  hyperparameters; query normalisation and the ``ExtrapolationWarning``;
- ``likelihood``: the log marginal likelihood of eq (39), its analytic gradient and the
  hyperparameter search (``HyperparameterBounds``).
"""

from .likelihood import (HyperparameterBounds, fit_hyperparameters, log_marginal_likelihood,
                         squared_distances)
from .process import ExtrapolationWarning, GaussianProcess

__all__ = ["GaussianProcess", "ExtrapolationWarning", "HyperparameterBounds",
           "log_marginal_likelihood", "squared_distances", "fit_hyperparameters"]
