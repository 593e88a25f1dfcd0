"""I-SSGPR: the rank-one Cholesky updates reproduce batch SSGPR on the same features, the
model converges to a known function, hyperparameters by marginal likelihood help."""

import numpy as np
import pytest

from mpdrake.systems.ssgpr import (Issgpr, draw_features, fit_batch,
                                   negative_log_marginal_likelihood, train_issgpr)


def known(X):
    return np.c_[np.sin(2 * X[:, 0]) * np.cos(X[:, 1]), 0.5 * X[:, 0] ** 2 - X[:, 1]]


def test_incremental_updates_equal_batch_ssgpr_on_the_same_features():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (300, 2))
    Y = known(X) + 0.01 * rng.standard_normal((300, 2))
    feats = draw_features(10, X, [0.7, 0.9], 1.3, rng)
    model = Issgpr(feats, 0.05, Y.mean(axis=0), Y.std(axis=0))
    state = model.empty()
    for x, y in zip(X, Y):  # one sample at a time, as online
        model.update(state, x, y)
    batch = fit_batch(model, X, Y)
    np.testing.assert_allclose(np.abs(state.R.T @ state.R), np.abs(batch.R.T @ batch.R),
                               atol=1e-9)
    np.testing.assert_allclose(state.W, batch.W, rtol=1e-7, atol=1e-9)
    Xq = rng.uniform(-1, 1, (20, 2))
    np.testing.assert_allclose(model.predict(state, Xq), model.predict(batch, Xq), atol=1e-9)
    # closed form of the posterior mean: Φ* (ΦᵀΦ + σ²I)⁻¹ Φᵀ ỹ
    Phi = feats(X)
    W = np.linalg.solve(Phi.T @ Phi + 0.05 ** 2 * np.eye(20), Phi.T @ ((Y - Y.mean(0)) / Y.std(0)))
    np.testing.assert_allclose(state.W, W, rtol=1e-6, atol=1e-8)
    assert state.count == 300


def test_converges_to_a_known_function_and_the_error_falls_with_data():
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 1, (1500, 2))
    Y = known(X) + 0.01 * rng.standard_normal(X.shape)
    model, _ = train_issgpr(X[:200], Y[:200], n_frequencies=20, random_state=2)
    Xt = rng.uniform(-0.9, 0.9, (200, 2))
    errors, state = [], model.empty()
    for chunk in np.array_split(np.arange(1500), 5):
        model.update_many(state, X[chunk], Y[chunk])
        errors.append(np.abs(model.predict(state, Xt) - known(Xt)).mean())
    assert errors[-1] < 0.03 * np.abs(known(Xt)).mean() + 0.01
    assert errors[-1] <= errors[0]
    std = model.predict_std(state, Xt)
    assert std.shape == (200, 2) and (std > 0).all()


def test_hyperparameters_by_marginal_likelihood_beat_the_initial_guess():
    rng = np.random.default_rng(3)
    X = rng.uniform(-3, 3, (400, 1))
    Y = np.sin(3 * X[:, :1]) + 0.05 * rng.standard_normal((400, 1))
    tuned, s_t = train_issgpr(X, Y, n_frequencies=10, random_state=0)
    plain, s_p = train_issgpr(X, Y, n_frequencies=10, random_state=0, optimise=False)
    assert negative_log_marginal_likelihood(tuned, X, Y) < \
        negative_log_marginal_likelihood(plain, X, Y)
    assert np.abs(tuned.predict(s_t, X) - Y).mean() < np.abs(plain.predict(s_p, X) - Y).mean()


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="finite"):
        train_issgpr(np.array([[0.0], [np.nan]]), np.zeros(2))
    with pytest.raises(ValueError, match="noise_std"):
        Issgpr(draw_features(2, np.zeros((3, 1)), [1.0], 1.0), 0.0, np.zeros(1), np.ones(1))
