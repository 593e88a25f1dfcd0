"""Incremental sparse spectrum Gaussian-process regression (I-SSGPR, Gijsberts and Metta
2013): random Fourier features, rank-one Cholesky updates in O(D²) per sample, batch SSGPR
on the same features, hyperparameters by marginal likelihood."""

from .features import SpectralFeatures, draw_features
from .hyper import negative_log_marginal_likelihood, train_issgpr
from .issgpr import Issgpr, IssgprState, fit_batch

__all__ = ["SpectralFeatures", "draw_features", "Issgpr", "IssgprState", "fit_batch",
           "train_issgpr", "negative_log_marginal_likelihood"]
