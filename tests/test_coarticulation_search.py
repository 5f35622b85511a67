"""The expected-cost refinement loop (extension of Ch. 6): cost, batching, refinement."""

import numpy as np
import pytest

from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement, integrate_forcing, noisy_rollouts, task_cost
from mplearn.coarticulation._cma import Exploration
from mplearn.coarticulation._response import LinearRollout

TASK = np.array([[-1.0, 0.0], [0.6510, -0.4276], [0.0, 0.0]])


def test_integrate_forcing_matches_the_rollouts_of_the_text_loop():
    model = Coarticulation("gbf", n_epochs=1, random_state=0).fit(TASK)
    U, _ = noisy_rollouts(model.features_, model.coef_, TASK[0], TASK[-1], 0.0, 1)
    f = (model._H @ model.coef_)[:, None, :]
    V_U, V = integrate_forcing(f, TASK[0], TASK[-1])
    assert np.allclose(V_U[:, 0], U[0]) and V.shape == V_U.shape
    assert np.allclose(V[0], 0)  # starts at rest


def test_task_cost_is_zero_only_on_the_task_and_dimensionless():
    n = 11
    U = np.zeros((n, 1, 2))
    U[:, 0] = np.linspace(TASK[0], TASK[-1], n)
    U[5, 0] = TASK[1]
    V = np.zeros_like(U)
    assert task_cost(U, V, TASK, [5]) == pytest.approx(0.0)
    moved = U.copy()
    moved[5, 0] += [0.1, 0.0]
    length = np.sum(np.linalg.norm(np.diff(TASK, axis=0), axis=1))
    assert task_cost(moved, V, TASK, [5])[0] == pytest.approx(0.01 / length ** 2)
    drifting = V.copy()
    drifting[-1, 0] = [1.0, 0.0]  # at C but not at rest: settle s later it is settle away
    assert task_cost(U, drifting, TASK, [5], settle=0.1)[0] == pytest.approx(0.01 / length ** 2)
    assert task_cost(U, drifting, TASK, [5], settle=0.3)[0] == pytest.approx(0.09 / length ** 2)
    assert task_cost(2 * U, 2 * V, 2 * TASK, [5]) == pytest.approx(task_cost(U, V, TASK, [5]))


def expected_cost(model, coef, n=400):
    """Monte-Carlo expected task cost of a read-out under the model's command noise (seeded)."""
    f = model._H @ coef
    xi = np.random.default_rng(0).standard_normal((model.n_steps, n, 2))
    U, V = integrate_forcing(f[:, None, :] * (1 + model.noise * xi), TASK[0], TASK[-1])
    return task_cost(U, V, TASK, [50], model.settle).mean()


def test_refinement_lowers_the_expected_cost_and_keeps_the_task():
    model = ExpectedCostRefinement("elm", n_epochs=1, random_state=3).fit(TASK)
    first = model.coef_
    model.refine(80)
    assert expected_cost(model, model.coef_) < 0.9 * expected_cost(model, first)
    assert model.history_[-1]["r2_min_jerk"] > model.history_[0]["r2_min_jerk"]
    x = model.trajectory()
    length = np.sum(np.linalg.norm(np.diff(TASK, axis=0), axis=1))
    assert np.linalg.norm(x - TASK[1], axis=1).min() < 0.02 * length
    assert model.history_[-1]["target_distance"] < 0.02 * length
    assert model.last_rollouts_.shape == (model.n_samples, model.n_steps, 2)
    f = model._H @ model.coef_
    assert np.all(np.abs(f[0]) < 0.01 * np.abs(f).max())  # the onset command stays near its pin, 0


def test_cma_exploration_finds_the_minimum_of_an_ill_conditioned_quadratic():
    rng = np.random.default_rng(0)
    scales = np.array([1.0, 10.0, 100.0])
    search, mean = Exploration(3, 10, sigma=1.0, min_sigma=1e-6), np.array([3.0, 3.0, 3.0])
    for _ in range(300):
        steps = search.ask(rng, 10)
        mean = mean + search.tell(steps, np.sum((scales * (mean + steps)) ** 2, axis=1))
    assert np.all(np.abs(mean) < 1e-3)
    assert search.C[2, 2] < search.C[0, 0]  # it learned to step less along the steep axis


def test_runs_are_seeded_and_refine_continues():
    a = ExpectedCostRefinement("gbf", n_epochs=6, random_state=1).fit(TASK)
    b = ExpectedCostRefinement("gbf", n_epochs=3, random_state=1).fit(TASK).refine(3)
    assert np.allclose(a.coef_, b.coef_) and len(b.history_) == 7


def test_state_noise_model_runs():
    model = ExpectedCostRefinement("elm", n_epochs=3, noise_model="states", noise=0.005, random_state=0).fit(TASK)
    assert np.isfinite(model.history_[-1]["r2_min_jerk"])


@pytest.mark.parametrize("kw, needle", [
    ({"noise_model": "muscle"}, "noise_model must be one of"),
    ({"n_samples": 0}, "n_samples must be a positive integer"),
    ({"exploration": -1.0}, "exploration must be"),
    ({"learning_rate": 0.0}, "learning_rate must be a number in"),
    ({"noise": -0.1}, "noise"),
])
def test_bad_parameters_name_themselves(kw, needle):
    with pytest.raises(ValueError, match=needle):
        ExpectedCostRefinement(**kw).fit(TASK)


def test_refine_before_fit_fails_clearly():
    with pytest.raises(ValueError, match="not fitted"):
        ExpectedCostRefinement().refine(1)


def test_rollout_uses_the_command_noise_and_leaves_the_model_alone():
    model = ExpectedCostRefinement("gbf", n_epochs=2, random_state=0).fit(TASK)
    coef = model.coef_.copy()
    clean = model.rollout()
    noisy = model.rollout(50, noise=0.3, random_state=1)
    assert clean.shape == (1, model.n_steps, 2) and noisy.shape == (50, model.n_steps, 2)
    assert np.allclose(noisy.mean(axis=0), clean[0], atol=0.05)  # zero-mean multiplicative noise
    assert np.allclose(noisy[:, 0], TASK[0])  # every roll-out starts at A
    assert np.allclose(model.rollout(5, noise=0.3, random_state=1), model.rollout(5, noise=0.3, random_state=1))
    assert np.array_equal(model.coef_, coef)


def test_linear_rollout_is_the_integration():
    rng = np.random.default_rng(0)
    f = rng.standard_normal((100, 3, 2))
    xi = 0.3 * rng.standard_normal((100, 4, 2))
    U, V = integrate_forcing(f, TASK[0], TASK[-1])
    full = LinearRollout.of_dmp(TASK[0], TASK[-1], 100)
    assert np.allclose(full(f), U, atol=1e-12)
    picked = LinearRollout.of_dmp(TASK[0], TASK[-1], 100, positions=[50, 99], velocities=[99])
    assert np.allclose(picked(f), np.concatenate([U[[50, 99]], V[[99]]]), atol=1e-12)
    noisy = f[:, :, None, :] * (1 + xi[:, None])                     # (100, 3, 4, 2)
    Un, Vn = integrate_forcing(noisy.reshape(100, 12, 2), TASK[0], TASK[-1])
    expected = np.concatenate([Un[[50, 99]], Vn[[99]]]).reshape(3, 3, 4, 2)
    assert np.allclose(picked.under_command_noise(f, xi), expected, atol=1e-12)


def test_cma_scale_stays_finite_under_a_pure_noise_cost():
    rng = np.random.default_rng(0)
    search = Exploration(8, 20, sigma=0.5, min_sigma=0.005)
    for _ in range(2000):
        steps = search.ask(rng, 20)
        search.tell(steps, rng.standard_normal(20))  # selection by noise alone
    assert np.isfinite(search.sigma) and np.max(np.linalg.eigvalsh(search.C)) == pytest.approx(1.0)
    assert search.sigma * np.sqrt(np.max(np.linalg.eigvalsh(search.C))) >= 0.005 * (1 - 1e-9)  # the floor holds


def test_cma_converges_on_an_exact_cost_that_is_flat_in_some_directions():
    # the cost of a noise-free loop: exact, and blind to half of the search space; C collapses
    # in the other half, which overflowed sigma before its condition number was bounded
    rng = np.random.default_rng(0)
    search = Exploration(8, 20, sigma=0.5, min_sigma=0.005)
    x = np.ones(8)
    for _ in range(3000):
        steps = search.ask(rng, 20)
        x = x + search.tell(steps, np.sum((x[:4] + steps[:, :4]) ** 2, axis=1))
    values = np.linalg.eigvalsh(search.C)
    assert np.isfinite(search.sigma) and np.all(np.isfinite(x))
    assert values.min() >= 0.5e-14 * values.max()  # bounded condition (to the roundoff of eigvalsh)
    assert np.max(np.abs(x[:4])) < 1e-6  # it still converges where the cost sees it


def test_settle_is_the_price_of_arriving_at_rest():
    # a via point behind the start: the long, fast stroke B -> C is where the noise makes
    # arriving moving cheaper than braking; a longer settle buys a slower arrival at C
    points = np.array([[-1.0, 0.0], [-1.5, 0.1], [0.0, 0.0]])
    end_speed = []
    for settle in (0.1, 0.4):
        x = ExpectedCostRefinement("elm", n_epochs=150, settle=settle, random_state=0).fit(points).trajectory()
        end_speed.append(np.linalg.norm(x[-1] - x[-2]) * (len(x) - 1))
    assert end_speed[1] < 0.8 * end_speed[0]
