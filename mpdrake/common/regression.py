"""Linear regression onto kernel features: global ridge least squares and locally weighted
regression (LWR). Pure numpy/scipy, all output dimensions at once."""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from .validation import check_finite


def ridge(features: np.ndarray, targets: np.ndarray, regularization: float = 1e-9) -> np.ndarray:
    """W minimising ‖Φ W − F‖² + λ ‖W‖², Φ (T, K), F (T, n) → W (K, n).

    λ = ``regularization`` × mean(diag ΦᵀΦ), so the default is scale free; solved by Cholesky
    of the K×K normal matrix, shared by all n outputs.
    """
    regularization = float(regularization)
    if not 0 <= regularization < np.inf:
        raise ValueError(f"regularization must be finite and >= 0, got {regularization}")
    check_finite(targets, "regression targets")
    gram = features.T @ features
    lam = regularization * max(np.trace(gram) / gram.shape[0], np.finfo(float).tiny)
    gram[np.diag_indices_from(gram)] += lam
    return cho_solve(cho_factor(gram, lower=True, check_finite=False), features.T @ targets,
                     check_finite=False)


def locally_weighted(activations: np.ndarray, regressor: np.ndarray, targets: np.ndarray
                     ) -> np.ndarray:
    """Per-kernel weighted least squares, Fang et al. 2019, eqs (10)-(11).

    w_i = sᵀ Γ_i f / sᵀ Γ_i s, with Γ_i = diag(ψ_i(t)) the raw activations (T, K), s the
    regressor ξ(t) (T,) and f the targets (T, n) → W (K, n).
    """
    num = activations.T @ (regressor[:, None] * targets)
    den = activations.T @ (regressor**2)
    return num / np.maximum(den, np.finfo(float).tiny)[:, None]
