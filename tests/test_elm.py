import numpy as np
import pytest

from mplearn.elm import ELMRegressor, HiddenLayer, OnlineReadout, draw_hidden_layer, ridge_readout


def data(n=300, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-40, 40, size=(n, 2))
    T = np.c_[np.sin(X[:, 0] / 25) * X[:, 1] / 10, np.cos(X[:, 1] / 30)]
    return X, T


def test_hidden_layer_follows_the_initialisation_options():
    layer = draw_hidden_layer(3, 500, input_scaling=2.0, slope=(0.5, 1.5), bias_range=(-1, 1),
                              input_low=[-10, 0, 5], input_high=[10, 4, 5], random_state=3)
    assert layer.weights.shape == (500, 3)
    assert np.all(np.abs(layer.weights) <= 2.0) and np.abs(layer.weights).max() > 1.9
    assert np.all((layer.slopes >= 0.5) & (layer.slopes <= 1.5))
    assert np.all(np.abs(layer.biases) <= 1.0)
    assert np.allclose(layer.input_center, [0, 2, 5]) and np.allclose(layer.input_gain, [0.1, 0.5, 1])
    same = draw_hidden_layer(3, 500, input_scaling=2.0, slope=(0.5, 1.5), random_state=3)
    assert np.array_equal(same.weights, layer.weights)
    states = layer.states(np.array([[10.0, 4.0, 5.0], [-1e4, 1e4, 0.0]]))
    assert np.all((states >= 0) & (states <= 1))
    with pytest.raises(ValueError, match="n_hidden must be a positive integer"):
        draw_hidden_layer(2, 0)
    with pytest.raises(ValueError, match=r"inputs must have shape \(n_samples, 3\)"):
        layer.states(np.zeros((4, 2)))


def test_jacobian_matches_finite_differences():
    X, T = data()
    model = ELMRegressor(n_hidden=50, epsilon=1e-3, random_state=1).fit(X, T)
    points = X[:7]
    step = 1e-5
    numeric = np.stack([(model.predict(points + step * e) - model.predict(points - step * e)) / (2 * step)
                        for e in np.eye(2)], axis=-1)
    assert np.allclose(model.jacobian(points), numeric, rtol=1e-5, atol=1e-8)
    layer_numeric = np.stack([(model.layer_.states(points + step * e) - model.layer_.states(points - step * e))
                              / (2 * step) for e in np.eye(2)], axis=-1)
    assert np.allclose(model.layer_.jacobian(points), layer_numeric, rtol=1e-5, atol=1e-10)


def test_concatenated_layers_put_their_states_side_by_side():
    a = draw_hidden_layer(2, 5, input_low=[-1.0, 0.0], input_high=[1.0, 4.0], random_state=0)
    b = draw_hidden_layer(2, 3, input_low=[-1.0, 0.0], input_high=[1.0, 4.0], random_state=1)
    both = HiddenLayer.concatenate([a, b])
    x = np.random.default_rng(2).uniform(-1, 4, (7, 2))
    assert both.n_hidden == 8
    assert np.array_equal(both.states(x), np.hstack([a.states(x), b.states(x)]))
    assert np.array_equal(both.jacobian(x), np.concatenate([a.jacobian(x), b.jacobian(x)], axis=1))
    with pytest.raises(ValueError, match="share n_inputs"):
        HiddenLayer.concatenate([a, draw_hidden_layer(2, 3, random_state=1)])
    with pytest.raises(ValueError, match="at least one"):
        HiddenLayer.concatenate([])


def test_ridge_readout_solves_the_normal_equations():
    X, T = data()
    H = draw_hidden_layer(2, 80, input_low=[-40, -40], input_high=[40, 40], random_state=0).states(X)
    W = ridge_readout(H, T, 1e-3)
    residual_gradient = H.T @ (H @ W - T) + 1e-3 * W
    assert np.max(np.abs(residual_gradient)) < 1e-8 * np.max(np.abs(H.T @ T))
    # the thesis's epsilon = 1e-8: compare with an independent least-squares solver
    augmented = np.vstack([H, np.sqrt(1e-8) * np.eye(80)])
    reference = np.linalg.lstsq(augmented, np.vstack([T, np.zeros((80, 2))]), rcond=None)[0]
    W = ridge_readout(H, T, 1e-8)
    assert np.linalg.norm(W - reference) / np.linalg.norm(reference) < 1e-6
    with pytest.raises(ValueError, match="epsilon"):
        ridge_readout(H, T, 0.0)


@pytest.mark.parametrize("epsilon", [1e-8, 1e-2])
def test_os_elm_in_chunks_equals_batch_ridge(epsilon):
    X, T = data(n=600)
    H = draw_hidden_layer(2, 100, input_low=[-40, -40], input_high=[40, 40], random_state=2).states(X)
    batch = ridge_readout(H, T, epsilon)
    online = OnlineReadout(100, 2, epsilon)
    for chunk in np.array_split(np.arange(600), [20, 150, 151, 400]):  # first chunk smaller than R
        online.update(H[chunk], T[chunk])
    relative_error = np.linalg.norm(online.W - batch) / np.linalg.norm(batch)
    assert relative_error < 1e-8
    assert online.n_seen == 600
    # P is the regularised inverse correlation matrix of Eq. (5.11)
    gram = H.T @ H + epsilon * np.eye(100)
    assert np.allclose(online.P @ gram, np.eye(100), atol=1e-6 if epsilon > 1e-4 else 1e-1)


def test_regressor_learns_and_refines_online():
    X, T = data(n=800)
    model = ELMRegressor(n_hidden=150, epsilon=1e-6, random_state=0).fit(X[:400], T[:400])
    first = model.predict(X[400:])
    model.partial_fit(X[400:], T[400:])
    refined_error = np.sqrt(np.mean((model.predict(X[400:]) - T[400:]) ** 2))
    assert refined_error < np.sqrt(np.mean((first - T[400:]) ** 2))
    batch = ridge_readout(model.layer_.states(X), T, 1e-6)   # both chunks at once, same layer
    assert np.allclose(batch, model.coef_, rtol=1e-6, atol=1e-9)
    assert refined_error < 0.1 * np.std(T)


def test_regressor_save_load_round_trip(tmp_path):
    X, T = data()
    model = ELMRegressor(n_hidden=30, slope=(0.5, 2.0), random_state=4).fit(X, T)
    model.save(tmp_path / "elm.npz")
    loaded = ELMRegressor.load(tmp_path / "elm.npz")
    assert np.array_equal(loaded.predict(X), model.predict(X))
    loaded.partial_fit(X[:10], T[:10])
    model.partial_fit(X[:10], T[:10])
    assert np.allclose(loaded.coef_, model.coef_)


def test_unfitted_and_corrupt_models_fail_clearly(tmp_path):
    with pytest.raises(ValueError, match="not fitted"):
        ELMRegressor().predict(np.zeros((1, 2)))
    (tmp_path / "junk.npz").write_bytes(b"junk")
    with pytest.raises(ValueError, match="not an mplearn model file"):
        ELMRegressor.load(tmp_path / "junk.npz")
    np.savez(tmp_path / "foreign.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not an mplearn model file"):
        ELMRegressor.load(tmp_path / "foreign.npz")
