"""Linear PCA in joint space (the Dexterous Manipulation thesis, Sec. 4.3): the chosen cycle's
joint angles Y (T × 6) are mean-shifted and decomposed by the SVD (numpy; a few lines, so no
learning library in library code),

    Y − ȳ = U Σ Vᵀ,   Z = (Y − ȳ) V  (the trajectory in component space, Fig. 17 right),
    share_k = σ_k² / Σ_j σ_j²           (the thesis: 99.2 % for the first component),
    Y ≈ ȳ + Z_{:, :k} V_{:, :k}ᵀ        (inverse PCA with the first k components).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class JointPca:
    """Mean ȳ (d), components V (d × d, columns by falling variance, each signed so its
    largest entry is positive) and the variance share of each component."""

    mean: np.ndarray
    components: np.ndarray
    share: np.ndarray

    def project(self, Y, k: int | None = None) -> np.ndarray:
        """Z (T × k): Y in the first ``k`` components (all by default)."""
        Y = _checked(Y, self.mean.size)
        V = self.components if k is None else self.components[:, :self._k(k)]
        return (Y - self.mean) @ V

    def reconstruct(self, Z) -> np.ndarray:
        """Inverse PCA: ȳ + Z V_kᵀ for Z of T × k (k = Z's columns)."""
        Z = np.atleast_2d(np.asarray(Z, float))
        if Z.ndim != 2 or not 1 <= Z.shape[1] <= self.mean.size:
            raise ValueError(f"Z must be T × k with 1 <= k <= {self.mean.size}, got {Z.shape}")
        return self.mean + Z @ self.components[:, :Z.shape[1]].T

    def _k(self, k: int) -> int:
        if not 1 <= int(k) <= self.mean.size:
            raise ValueError(f"k must be in 1..{self.mean.size}, got {k}")
        return int(k)


def _checked(Y, d: int | None = None) -> np.ndarray:
    Y = np.asarray(Y, float)
    if Y.ndim != 2 or Y.shape[0] < 2 or (d is not None and Y.shape[1] != d):
        raise ValueError(f"Y must be T × {d or 'd'} with T >= 2, got {Y.shape}")
    if not np.all(np.isfinite(Y)):
        raise ValueError("Y holds NaN or inf")
    return Y


def fit_pca(Y) -> JointPca:
    """PCA of the rows of Y (T × d)."""
    Y = _checked(Y)
    mean = Y.mean(axis=0)
    _, s, Vt = np.linalg.svd(Y - mean, full_matrices=True)
    sigma2 = np.zeros(Y.shape[1])
    sigma2[:s.size] = s ** 2
    V = Vt.T.copy()
    signs = np.sign(V[np.argmax(np.abs(V), axis=0), np.arange(V.shape[1])])
    V *= np.where(signs == 0, 1.0, signs)
    total = sigma2.sum()
    share = sigma2 / total if total > 0 else np.eye(Y.shape[1])[0]
    return JointPca(mean, V, share)
