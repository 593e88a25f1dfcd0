"""Incremental sparse spectrum GP regression (I-SSGPR, Gijsberts and Metta 2013).

Bayesian linear regression on the features φ (``features``): with A = σ_n² I + Σ_k φ_k φ_kᵀ
and b = Σ_k φ_k y_kᵀ (outputs standardised), the weights are W = A⁻¹ b and the prediction
ŷ(x) = Wᵀ φ(x), var = σ_n² (1 + φᵀ A⁻¹ φ). The upper Cholesky factor R (A = RᵀR) is kept
and updated by one rank-one step per sample (their Algorithm 1), O(D²):

    R ← R of the QR factorisation of [R; φᵀ]        (LAPACK dtpqrt: one Householder sweep)
    b ← b + φ yᵀ,    W = R⁻¹ R⁻ᵀ b                   (two triangular solves, LAPACK dtrtrs)

We call LAPACK directly because scipy has no Cholesky update and its solve_triangular
checks cost more than the solve itself at this size. ``fit_batch`` is batch SSGPR on the
same features (the reference the incremental one must reproduce).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dtpqrt, dtrtrs

from mpdrake.common.validation import check_finite, check_positive

from .features import SpectralFeatures


class IssgprState:
    """The learned part: R (2D, 2D) upper triangular, b (2D, m), samples seen; the weights
    W = R⁻¹R⁻ᵀb (2D, m) are solved when first needed after an update (an update is then one
    Householder sweep, the two triangular solves are paid once per prediction burst)."""

    def __init__(self, R: np.ndarray, b: np.ndarray, W: np.ndarray | None = None,
                 count: int = 0) -> None:
        self.R, self.b, self.count = R, b, int(count)
        self._W = W

    @property
    def W(self) -> np.ndarray:
        if self._W is None:
            self._W = _solve(self.R, self.b)
        return self._W

    def invalidate(self) -> None:
        self._W = None

    def __deepcopy__(self, memo):  # Drake clones abstract state by deepcopy
        return self.copy()

    def copy(self) -> "IssgprState":
        return IssgprState(self.R.copy(), self.b.copy(),
                           None if self._W is None else self._W.copy(), self.count)


@dataclass(frozen=True, eq=False)
class Issgpr:
    """The fixed part of an I-SSGPR model of m outputs: features, noise σ_n, and the output
    standardisation (ỹ = (y − output_mean) / output_scale)."""

    features: SpectralFeatures
    noise_std: float
    output_mean: np.ndarray
    output_scale: np.ndarray

    def __post_init__(self) -> None:
        check_positive(self.noise_std, "noise_std")

    @property
    def n_outputs(self) -> int:
        return len(self.output_mean)

    def empty(self) -> IssgprState:
        """The prior: R = σ_n I, b = 0."""
        n = self.features.size
        return IssgprState(self.noise_std * np.eye(n), np.zeros((n, self.n_outputs)),
                           np.zeros((n, self.n_outputs)), 0)

    def update(self, state: IssgprState, x, y) -> IssgprState:
        """Add one sample (x (d,), y (m,)) in place: O(D²). Returns ``state``."""
        phi = self.features(x)
        y = (np.asarray(y, float) - self.output_mean) / self.output_scale
        state.b += phi[:, None] * y
        # dtpqrt overwrites its B argument (with the Householder vectors): phi is used up here
        R, _, _, info = dtpqrt(0, 1, state.R, phi[None, :], overwrite_a=1, overwrite_b=1)
        if info != 0:
            raise ValueError(f"I-SSGPR update: LAPACK dtpqrt failed (info {info})")
        state.R = R
        state.invalidate()
        state.count += 1
        return state

    def update_many(self, state: IssgprState, X, Y) -> IssgprState:
        """``update`` for each row of X (N, d), Y (N, m), in order."""
        X, Y = check_finite(X, "X"), check_finite(Y, "Y")
        for x, y in zip(X, np.atleast_2d(Y.T).T):
            self.update(state, x, y)
        return state

    def predict(self, state: IssgprState, X) -> np.ndarray:
        """Mean prediction (N, m) for X (N, d), or (m,) for one x (d,)."""
        out = self.features(X) @ state.W
        out *= self.output_scale
        out += self.output_mean
        return out

    def predict_std(self, state: IssgprState, X) -> np.ndarray:
        """Predictive standard deviation (N,) of the standardised outputs × output_scale."""
        Phi = np.atleast_2d(self.features(X))
        V, _ = dtrtrs(state.R, Phi.T, trans=1)
        var = self.noise_std ** 2 * (1.0 + (V ** 2).sum(axis=0))
        return np.sqrt(var)[:, None] * self.output_scale


def _solve(R: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A⁻¹ b with A = RᵀR: Rᵀ u = b, then R W = u."""
    u, info1 = dtrtrs(R, b, trans=1)
    W, info2 = dtrtrs(R, u)
    if info1 or info2:
        raise ValueError("I-SSGPR: the Cholesky factor is singular")
    return W


def fit_batch(model: Issgpr, X, Y) -> IssgprState:
    """Batch SSGPR on the same features: A = σ_n² I + ΦᵀΦ factored at once."""
    Phi = model.features(check_finite(X, "X"))
    Yn = (np.atleast_2d(np.asarray(Y, float).T).T - model.output_mean) / model.output_scale
    A = model.noise_std ** 2 * np.eye(Phi.shape[1]) + Phi.T @ Phi
    R = np.linalg.cholesky(A).T
    b = Phi.T @ Yn
    return IssgprState(R, b, _solve(R, b), len(Phi))


__all__ = ["Issgpr", "IssgprState", "fit_batch"]
