"""CLF-DM with the WSAQF energy (Khansari-Zadeh & Billard 2014)."""

import copy

import numpy as np
import pytest

from mplearn.baselines import CLFDM
from mplearn.data import load


@pytest.fixture(scope="module")
def jshape():
    demos = load("lasa:JShape_2")
    return demos, CLFDM(n_asymmetric=3, random_state=0).fit(demos)


def _points(demos, n, seed):
    X = np.vstack([demo.x - demo.goal for demo in demos])
    low, high = X.min(axis=0), X.max(axis=0)
    return np.random.default_rng(seed).uniform(low - 0.2 * (high - low), high + 0.2 * (high - low), (n, 2))


def test_energy_is_positive_definite(jshape):
    demos, model = jshape
    x = np.vstack([_points(demos, 500, 1), np.random.default_rng(2).normal(scale=1e-3, size=(50, 2))])
    V, G = model.energy(x, gradient=True)
    assert np.all(V > 0)
    assert np.all(np.sum(G * x, axis=1) > 0)  # grad V vanishes only at the target
    V0, G0 = model.energy(np.zeros((1, 2)), gradient=True)
    assert V0[0] == 0.0 and np.all(G0 == 0.0)
    assert model.P_.shape == (3, 2, 2) and model.mu_.shape == (3, 2)
    for P in [model.P0_, *model.P_]:
        assert np.allclose(P, P.T) and np.all(np.linalg.eigvalsh(P) > 0)


def test_energy_gradient_matches_finite_differences(jshape):
    demos, model = jshape
    x = _points(demos, 40, 3)
    h = 1e-5
    numeric = np.column_stack([(model.energy(x + h * e) - model.energy(x - h * e)) / (2 * h)
                               for e in np.eye(2)])
    assert np.allclose(model.energy(x, gradient=True)[1], numeric, rtol=1e-5, atol=1e-6)


def test_corrected_field_decreases_energy_at_least_by_rho(jshape):
    demos, model = jshape
    x = _points(demos, 1000, 4)
    G = model.energy(x, gradient=True)[1]
    vdot = np.sum(G * model.predict(x), axis=1)
    rho = model.rho(x)
    assert np.all(rho > 0)
    assert np.all(vdot <= -rho + 1e-9 * np.maximum(1.0, np.abs(vdot)))
    assert np.all(model.predict(np.zeros((1, 2))) == 0.0)  # the target is an equilibrium


def test_random_starts_converge(jshape):
    demos, model = jshape
    fast = copy.copy(model)
    fast.rho0 = 100.0  # any rho0 > 0 converges; a larger one converges within the test's budget
    x = _points(demos, 50, 5)
    for _ in range(6000):
        x = x + 0.005 * fast.predict(x)
    assert np.all(np.linalg.norm(x, axis=1) < 1.0)


def test_wsaqf_violates_the_demos_less_than_the_quadratic(jshape):
    demos, model = jshape
    wsaqf, quadratic = model.violation_fraction(demos), model.violation_fraction(demos, "quadratic")
    assert wsaqf < 0.5 * quadratic
    assert model.objective_value_ < model.quadratic_objective_value_


def test_custom_dynamics_and_shapes():
    demos = load("lasa:Angle")
    model = CLFDM(n_asymmetric=1, dynamics=lambda x: -x, random_state=0).fit(demos)
    x = _points(demos, 7, 6)
    assert model.predict(x).shape == (7, 2) and model.predict(np.zeros((0, 2))).shape == (0, 2)
    assert np.allclose(CLFDM(random_state=0).fit(demos).predict(x),
                       CLFDM(random_state=0).fit(demos).predict(x))


@pytest.mark.parametrize("kwargs", [{"n_asymmetric": -1}, {"n_asymmetric": 1.5}, {"w": 0.0}, {"w": 1.0},
                                    {"rho0": 0.0}, {"kappa0": -1.0}, {"subsample": 0}, {"max_iter": 0},
                                    {"epsilon": float("nan")}])
def test_bad_parameters_raise(kwargs):
    with pytest.raises(ValueError):
        CLFDM(**kwargs).fit(load("lasa:Angle"))


def test_bad_inputs_raise(jshape):
    demos, model = jshape
    with pytest.raises(ValueError, match="not fitted"):
        CLFDM().predict(np.zeros((1, 2)))
    with pytest.raises(ValueError, match="shape"):
        model.predict(np.zeros(2))
    with pytest.raises(ValueError, match="shape"):
        model.predict(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        model.predict(np.array([[np.nan, 0.0]]))
    with pytest.raises(TypeError, match="callable"):
        CLFDM(dynamics=3).fit(demos)
    with pytest.raises(ValueError, match="energy"):
        model.violation_fraction(demos, energy="cubic")
    with pytest.raises((TypeError, ValueError)):
        CLFDM().fit([])


def test_a_saved_model_predicts_the_same_and_one_with_user_dynamics_says_why_it_cannot_be_saved(jshape, tmp_path):
    demos, model = jshape
    model.save(tmp_path / "clfdm.npz")
    loaded = CLFDM.load(tmp_path / "clfdm.npz")
    x = _points(demos, 200, 5)
    np.testing.assert_array_equal(loaded.predict(x), model.predict(x))
    np.testing.assert_array_equal(loaded.energy(x), model.energy(x))
    own = CLFDM(n_asymmetric=0, dynamics=lambda u: -u, random_state=0).fit(demos)
    with pytest.raises(ValueError, match="user's dynamics cannot be saved"):
        own.save(tmp_path / "own.npz")
    assert not (tmp_path / "own.npz").exists()                     # nothing half-written
