"""SEDS (Khansari-Zadeh & Billard 2011): stability by construction, accuracy, gradients, IO."""

import json

import numpy as np
import pytest

from mplearn import Trajectory
from mplearn.baselines import SEDS, SEDSParameters, seds_objective
from mplearn.data import load
from mplearn.stable import (
    evaluate_field,
    integrate_field,
    stability_ratio,
    trajectory_error,
    velocity_error,
    workspace_box,
)


def workspace(demos):
    box = workspace_box(np.vstack([demo.x for demo in demos]))
    return box.low, box.high


@pytest.fixture(scope="module")
def angle():
    return load("lasa:Angle")


@pytest.fixture(scope="module")
def angle_model(angle):
    return SEDS(random_state=0).fit(angle)


def curved_3d_demos():
    """Three curved 3-D reaching movements to the origin (mm, seconds)."""
    t = np.linspace(0.0, 2.0, 300)
    s = 10 * (t / 2) ** 3 - 15 * (t / 2) ** 4 + 6 * (t / 2) ** 5  # minimum-jerk phase
    demos = []
    for start in ([60.0, 10.0, 20.0], [55.0, -15.0, 30.0], [65.0, 0.0, 10.0]):
        start = np.array(start)
        x = np.outer(1 - s, start) + np.outer(np.sin(np.pi * s), [0.0, 25.0, 15.0])
        demos.append(Trajectory(t, x))
    return demos


def assert_seds_conditions(model):
    d = model.n_dims_
    symmetric = model.A_ + np.swapaxes(model.A_, 1, 2)
    assert np.linalg.eigvalsh(symmetric).max() < 0.0                       # A_k + A_k^T < 0
    offsets = model.means_[:, :d] - model.target_
    b = model.means_[:, d:] - np.einsum("kij,kj->ki", model.A_, offsets)
    assert np.allclose(b, 0.0, atol=1e-12 * np.abs(model.means_).max())    # b_k = 0
    assert np.linalg.eigvalsh(model.covariances_).min() > 0.0                # Sigma_k > 0
    cross = model.covariances_[:, d:, :d]
    A_from_sigma = cross @ np.linalg.inv(model.covariances_[:, :d, :d])
    assert np.allclose(A_from_sigma, model.A_, rtol=1e-8, atol=1e-10)       # A = S^vx (S^x)^-1
    assert np.isclose(model.priors_.sum(), 1.0) and np.all(model.priors_ > 0)
    assert np.allclose(model.predict(model.target_), 0.0, atol=1e-12)       # f(x*) = 0


def test_learned_model_meets_the_seds_stability_conditions_exactly(angle_model):
    assert_seds_conditions(angle_model)
    assert angle_model.n_iter_ <= angle_model.max_iter and angle_model.n_constraints_ == 5 * 2


def test_default_fit_converges_before_the_cap_and_the_thesis_reading_stops_at_it(angle_model, angle):
    assert angle_model.converged_ and angle_model.n_iter_ < angle_model.max_iter
    capped = SEDS(n_restarts=1, max_iter=40, tol=1e-9, random_state=0).fit(angle)
    assert not capped.converged_ and capped.n_iter_ == 40
    assert_seds_conditions(capped)
    # a looser tol stops earlier, on a higher objective
    single, loose = (SEDS(n_restarts=1, tol=tol, random_state=0).fit(angle) for tol in (1e-6, 1e-4))
    assert single.converged_ and loose.converged_ and loose.n_iter_ < single.n_iter_
    assert loose.objective_value_ > single.objective_value_


def test_restarts_keep_the_lowest_objective_and_the_first_is_the_plain_fit(angle):
    restarted = SEDS(select="objective", random_state=0).fit(angle)
    objectives = restarted.restart_objectives_
    assert objectives.shape == (3,) and np.ptp(objectives) > 0          # really different starts
    assert restarted.objective_value_ == objectives.min()
    single = SEDS(n_restarts=1, random_state=0).fit(angle)
    assert np.isclose(single.objective_value_, objectives[0], rtol=1e-12)
    assert single.restart_objectives_.shape == (1,)
    assert_seds_conditions(restarted)


def test_default_keeps_the_restart_that_reproduces_the_demos_best(angle_model, angle):
    from mplearn.baselines._seds import _restart_seeds
    from mplearn.stable import reproduce

    def reproduction_error(model):
        return trajectory_error(reproduce(model.predict, angle, tolerance=0.0), angle)
    singles = [SEDS(n_restarts=1, random_state=seed).fit(angle) for seed in _restart_seeds(0, 3)]
    errors = [reproduction_error(model) for model in singles]
    assert np.isclose(reproduction_error(angle_model), min(errors), rtol=1e-9)
    kept = int(np.argmin(errors))
    assert np.isclose(angle_model.objective_value_, singles[kept].objective_value_, rtol=1e-12)
    # arrays have no demonstrations to reproduce: the lowest objective is kept
    X = np.vstack([demo.x for demo in angle]) - angle_model.target_
    V = np.vstack([demo.v for demo in angle])
    arrays = SEDS(random_state=0, max_iter=60).fit(X[::10], V[::10])
    assert arrays.objective_value_ == arrays.restart_objectives_.min()


def test_diagonal_initialisation_is_the_toolbox_start_and_stays_stable(angle):
    from sklearn.mixture import GaussianMixture

    from mplearn.baselines._seds import _project_initial
    rng = np.random.default_rng(0)
    X = rng.normal(size=(200, 2))
    V = -X @ np.array([[1.0, 0.8], [-0.3, 0.5]]).T + 0.1 * rng.normal(size=(200, 2))
    gmm = GaussianMixture(3, random_state=0).fit(np.hstack([X, V]))
    _, _, P, M, S_upper, _ = _project_initial(gmm, X, V, 0.05, "diagonal")
    assert np.all(S_upper == 0.0)                                   # no skew part: A_k diagonal
    assert np.allclose(M, np.tril(np.triu(M)))                      # M_k diagonal
    covariance = np.linalg.inv(P @ np.swapaxes(P, 1, 2))
    assert np.allclose(covariance, np.einsum("ki,ij->kij", np.diagonal(covariance, axis1=1, axis2=2), np.eye(2)))
    model = SEDS(init="diagonal", n_restarts=1, max_iter=100, random_state=0).fit(angle)
    assert_seds_conditions(model)


def test_bounds_hold_only_the_log_diagonals_of_the_precision_factors():
    for likelihood in (False, True):
        layout = SEDSParameters(3, 2, likelihood=likelihood, epsilon=0.05)
        bounds = layout.bounds()
        bounded = np.array([b != (None, None) for b in bounds])
        theta = np.where(bounded, -10.0, 0.0)
        u = layout.unpack(theta)
        factors = [u["P"]] + ([u["Q"]] if likelihood else [])
        assert bounded.sum() == 3 * 2 * len(factors)
        for factor in factors:
            assert np.allclose(np.diagonal(factor, axis1=1, axis2=2), np.exp(-10.0))
        assert np.all(u["mu"] == 0.0) and np.all(u["logits"] == 0.0)


def test_prediction_is_gaussian_mixture_regression_of_the_joint_model(angle_model):
    """Eq. 2.7-2.8 evaluated naively from priors_, means_, covariances_ (scipy densities)."""
    from scipy.stats import multivariate_normal
    m, d = angle_model, 2
    x = np.random.default_rng(0).uniform([-60, -10], [10, 50], size=(50, d))
    weights = np.array([p * multivariate_normal(mu[:d], cov[:d, :d]).pdf(x)
                        for p, mu, cov in zip(m.priors_, m.means_, m.covariances_)])
    weights /= weights.sum(axis=0)
    expected = sum(h[:, None] * (mu[d:] + (cov[d:, :d] @ np.linalg.solve(cov[:d, :d], (x - mu[:d]).T)).T)
                   for h, mu, cov in zip(weights, m.means_, m.covariances_))
    assert np.allclose(m.predict(x), expected, rtol=1e-8, atol=1e-8)


def test_lyapunov_function_decreases_everywhere_on_a_grid(angle_model, angle):
    low, high = workspace(angle)
    gx, gy = np.meshgrid(np.linspace(low[0], high[0], 60), np.linspace(low[1], high[1], 60))
    x = np.c_[gx.ravel(), gy.ravel()]
    x = x[np.linalg.norm(x, axis=1) > 1e-9]
    assert np.all(np.sum(angle_model.lyapunov_gradient(x) * angle_model.predict(x), axis=1) < 0)


def test_random_starts_all_converge_and_accuracy_beats_a_linear_system(angle_model, angle):
    low, high = workspace(angle)
    # 100 starts in the workspace, Euler steps of 30 ms (ten LASA samples) for 45 s
    ratio, distances = stability_ratio(angle_model.predict, low, high, dt=0.03, n_steps=1500,
                                       random_state=1)
    assert ratio == 1.0 and distances.max() < 1.0
    # the best stable linear system xdot = -c x (least squares c > 0)
    X, V = np.vstack([d.x for d in angle]), np.vstack([d.v for d in angle])
    c = -np.sum(X * V) / np.sum(X * X)
    assert c > 0
    starts = np.array([demo.start for demo in angle])
    reproduce = lambda field: list(np.swapaxes(integrate_field(field, starts, 0.003, 2000), 0, 1))
    e_traj, e_traj_linear = (trajectory_error(reproduce(f), angle)
                             for f in (angle_model.predict, lambda x: -c * x))
    assert e_traj < 0.04 and e_traj < 0.5 * e_traj_linear
    assert velocity_error(angle_model.predict, angle) < velocity_error(lambda x: -c * x, angle)


@pytest.mark.parametrize("objective", ["mse", "likelihood"])
@pytest.mark.parametrize("d", [2, 3])
def test_analytic_gradients_match_finite_differences(objective, d):
    rng = np.random.default_rng(d)
    layout = SEDSParameters(3, d, objective == "likelihood", epsilon=1e-3)
    X, V = rng.normal(size=(30, d)), rng.normal(size=(30, d))
    theta = 0.5 * rng.normal(size=layout.size)
    _, gradient = seds_objective(theta, X, V, layout, objective)
    step = 1e-6
    numeric = np.array([(seds_objective(theta + step * e, X, V, layout, objective)[0]
                         - seds_objective(theta - step * e, X, V, layout, objective)[0]) / (2 * step)
                        for e in np.eye(layout.size)])
    assert np.allclose(gradient, numeric, rtol=1e-5, atol=1e-7)


def test_parametrisation_covers_matrices_with_negative_definite_symmetric_part():
    rng = np.random.default_rng(0)
    layout = SEDSParameters(4, 3, False, epsilon=1e-6)
    for _ in range(20):
        A = layout.unpack(rng.normal(size=layout.size))["A"]
        assert np.linalg.eigvalsh(A + np.swapaxes(A, 1, 2)).max() <= -2e-6 + 1e-12


def test_likelihood_objective_and_three_dimensions():
    """Sec. 3.6-like: three 3-D demonstrations, 75 random starts that all converge."""
    demos = curved_3d_demos()
    X, V = np.vstack([d.x for d in demos]), np.vstack([d.v for d in demos])
    c = -np.sum(X * V) / np.sum(X * X)
    low, high = workspace(demos)
    linear = evaluate_field(lambda x: -c * x, demos, low, high, n_starts=10)["e_traj"]
    for objective in ("mse", "likelihood"):
        model = SEDS(objective=objective, random_state=0, max_iter=200).fit(demos)
        assert_seds_conditions(model)
        report = evaluate_field(model.predict, demos, low, high, n_starts=75, random_state=0)
        assert report["stability_ratio"] == 1.0
        assert report["e_traj"] < 0.3 * linear


def test_same_seed_same_model_and_target_away_from_origin(angle):
    shifted = [demo.translate([100.0, -50.0]) for demo in angle[:3]]
    first = SEDS(random_state=3, max_iter=50).fit(shifted)
    second = SEDS(random_state=3, max_iter=50).fit(shifted)
    assert np.array_equal(first.A_, second.A_) and np.array_equal(first.means_, second.means_)
    assert np.allclose(first.target_, [100.0, -50.0])
    assert np.allclose(first.predict(first.target_), 0.0)


def test_arrays_can_be_given_instead_of_trajectories(angle):
    X = np.vstack([d.x[::10] for d in angle])
    V = np.vstack([d.v[::10] for d in angle])
    model = SEDS(random_state=0, max_iter=100).fit(X, V)
    assert np.allclose(model.target_, 0.0)
    assert model.predict(X).shape == X.shape and model.predict(X[0]).shape == (2,)


def test_save_load_round_trip_and_corrupt_files(angle_model, angle, tmp_path):
    path = tmp_path / "seds.npz"
    angle_model.save(path)
    loaded = SEDS.load(path)
    X = np.vstack([d.x for d in angle])
    assert np.array_equal(loaded.predict(X), angle_model.predict(X))
    assert loaded.n_components == 5 and loaded.objective == "mse"
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    with pytest.raises(ValueError, match="not an mplearn model file"):
        SEDS.load(corrupt)
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(ValueError, match="not an mplearn model file"):
        SEDS.load(tmp_path / "text.npz")
    with pytest.raises(ValueError, match="no such model file"):
        SEDS.load(tmp_path / "missing.npz")


@pytest.mark.parametrize("kwargs, message", [
    ({"n_components": 0}, "n_components must be a positive integer"),
    ({"objective": "angle"}, "objective must be one of"),
    ({"max_iter": 2.5}, "max_iter must be a positive integer"),
    ({"epsilon": -1.0}, "epsilon must be a positive number"),
    ({"subsample": 0}, "subsample must be a positive integer"),
    ({"n_restarts": 0}, "n_restarts must be a positive integer"),
    ({"init": "kmeans"}, "init must be one of"),
    ({"select": "best"}, "select must be one of"),
])
def test_bad_hyperparameters_are_named(kwargs, message, angle):
    with pytest.raises(ValueError, match=message):
        SEDS(**kwargs).fit(angle)


def test_bad_inputs_give_clear_errors(angle_model, angle):
    X = np.vstack([d.x for d in angle])
    V = np.vstack([d.v for d in angle])
    bad = X.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="X contains NaN"):
        SEDS().fit(bad, V)
    with pytest.raises(ValueError, match="same shape"):
        SEDS().fit(X, V[:, :1])
    with pytest.raises(ValueError, match=r"X must have shape \(n_samples, n_dims\)"):
        SEDS().fit(X[:, 0], V[:, 0])
    with pytest.raises(ValueError, match="same number of dimensions"):
        SEDS().fit([angle[0], curved_3d_demos()[0]])
    with pytest.raises(TypeError, match=r"X\[0\] must be a Trajectory, got int"):
        SEDS().fit([1, 2, 3])
    with pytest.raises(ValueError, match="at least 10 samples"):
        SEDS().fit(X[:5], V[:5])
    with pytest.raises(ValueError, match=r"x must have shape \(n, 2\)"):
        angle_model.predict(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="x contains NaN"):
        angle_model.predict([[np.nan, 0.0]])
    with pytest.raises(ValueError, match="not fitted"):
        SEDS().predict([[0.0, 0.0]])


def test_cli_seds_fit_prints_one_json_object(cli, tmp_path, angle):
    from mplearn.io import save_trajectories
    data = tmp_path / "angle.npz"  # every 4th LASA sample, to keep the test fast
    save_trajectories([Trajectory(d.t[::4], d.x[::4], d.v[::4]) for d in angle], data)
    out, picture = tmp_path / "m.npz", tmp_path / "m.png"
    status, stdout, _ = cli("seds", "fit", "--data", f"file:{data}", "--seed", "0", "--restarts", "2",
                            "--out", str(out), "--plot", str(picture), "--json")
    assert status == 0
    document = json.loads(stdout)
    assert document["n_restarts"] == 2 and document["select"] == "reproduction"
    for key in ("train_seconds", "n_constraints", "e_traj", "e_velo", "stability_ratio", "violation"):
        assert key in document
    assert document["stability_ratio"] == 1.0 and document["n_constraints"] == 10
    assert 0.0 <= document["violation"] <= 1.0 and document["e_traj"] < 0.04
    assert SEDS.load(out).n_components == 5 and picture.stat().st_size > 0


def test_cli_bad_input_is_one_line_and_status_two(cli, tmp_path):
    status, stdout, stderr = cli("seds", "fit", "--data", "lasa:NoSuchShape", "--json")
    assert status == 2 and stdout == "" and stderr.count("\n") == 1 and "unknown LASA shape" in stderr
    status, _, stderr = cli("seds", "fit", "--data", "lasa:Angle", "--objective", "angle")
    assert status == 2 and "--objective" in stderr
