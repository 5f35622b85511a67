"""NiVF (Ch. 3): workspace, sampling (Alg. 3.1), candidates, control (Alg. 4.3), checks, IO."""

import json

import numpy as np
import pytest

from mplearn import Trajectory
from mplearn._blocks import BLOCK_ROWS
from mplearn.data import load
from mplearn.elm import draw_hidden_layer, ridge_readout
from mplearn.stable import (
    Box,
    ELMCandidate,
    ELMLyapunov,
    NiVF,
    QuadraticLyapunov,
    Rollout,
    UnstableModelError,
    convergence_share,
    evaluate_field,
    fit_pquadratic,
    learn_elm_lyapunov,
    lies_flat,
    relative_spread,
    reproduce,
    rollout,
    trajectory_error,
    violation,
    workspace_box,
)
from mplearn.stable._readout import WhitenedReadout
from mplearn.stable._sampling import ConstraintType, sample_constraints


def lasa(shape, n_demos=3, step=5):
    """A few LASA demos, subsampled in time (fast tests)."""
    return [Trajectory(d.t[::step], d.x[::step], v=d.v[::step]) for d in load(f"lasa:{shape}")[:n_demos]]


def spiral_demos(n=3):
    """Demos of the stable spiral dx/dt = A x (mm, mm/s), which violates L_q a little."""
    A = np.array([[-0.5, -2.0], [2.0, -0.5]])
    demos = []
    for angle in np.linspace(0.3, 2.0, n):
        t = np.linspace(0.0, 6.0, 300)
        x = np.empty((len(t), 2))
        x[0] = 40.0 * np.array([np.cos(angle), np.sin(angle)])
        for k in range(1, len(t)):
            x[k] = x[k - 1] + (t[1] - t[0]) * A @ x[k - 1]
        demos.append(Trajectory(t, x, v=x @ A.T))
    return demos


# ------------------------------------------------------------------ workspace
def test_box_border_samples_lie_on_faces_with_outward_normals():
    box = Box([-1.0, -2.0, 0.0], [3.0, 2.0, 1.0])
    rng = np.random.default_rng(0)
    points, normals = box.sample_border(rng, 500)
    assert box.contains(points).all()
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    center = 0.5 * (box.low + box.high)
    assert np.all(np.sum((points - center) * normals, axis=1) > 0)  # outward
    axis = np.argmax(np.abs(normals), axis=1)
    on_face = np.where(normals[np.arange(500), axis] > 0, box.high[axis], box.low[axis])
    assert np.allclose(points[np.arange(500), axis], on_face)
    assert np.allclose(box.project([[10.0, 0.0, 0.5]]), [[3.0, 0.0, 0.5]])
    assert len(box.grid(5)) == 125
    border, border_normals = box.border_grid(5)
    assert len(border) == 6 * 25 and border_normals.shape == border.shape


def test_workspace_box_is_forty_percent_longer_and_rejects_bad_input():
    box = workspace_box([[0.0, 0.0], [10.0, 20.0]], 0.4)
    assert np.allclose(box.span, [14.0, 28.0])
    assert box.contains(np.array([[0.0, 0.0]]))[0]
    with pytest.raises(ValueError, match="margin"):
        workspace_box([[0.0, 0.0], [1.0, 1.0]], -1)
    with pytest.raises(ValueError, match="low < high"):
        Box([0.0, 1.0], [1.0, 1.0])


# --------------------------------------------------------------- QP, sampling
def test_whitened_readout_without_constraints_is_ridge_regression():
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 1, (200, 2))
    T = np.c_[np.sin(3 * X[:, 0]), X[:, 1] ** 2]
    layer = draw_hidden_layer(2, 30, random_state=0)
    H = layer.states(X)
    W = WhitenedReadout(H, T, 1e-3).solve()
    assert np.allclose(W, ridge_readout(H, T, 1e-3), atol=1e-6)


def test_sampling_adds_the_most_violating_points_until_the_share_is_reached():
    # Learn v(x) = x (unstable) from data, constrain x^T v < 0 in a box: Alg. 3.1 must fix it.
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, (300, 2))
    box = Box([-1.0, -1.0], [1.0, 1.0])
    layer = draw_hidden_layer(2, 40, input_low=box.low, input_high=box.high, random_state=0)
    readout = WhitenedReadout(layer.states(X), X, 1e-6)

    def draw(rng_, n):
        u = box.sample_interior(rng_, n)
        return u, layer.states(u)

    from mplearn.elm._qp import output_constraint_rows
    kind = ConstraintType("lyapunov", draw, lambda W, c: np.sum(c[0] * (c[1] @ W), axis=1),
                          lambda c, i: (output_constraint_rows(c[1][i:i + 1], c[0][i:i + 1]), [-1e-3]))
    result = sample_constraints(readout, [kind], n_candidates=500, p=0.99, random_state=0,
                                point_of=lambda c, i: c[0][i])
    assert result.converged and result.counts["lyapunov"] > 0
    assert result.points["lyapunov"].shape == (result.counts["lyapunov"], 2)
    u = box.sample_interior(np.random.default_rng(5), 2000)
    assert np.mean(np.sum(u * (layer.states(u) @ result.W), axis=1) < 0) > 0.97
    stopped = sample_constraints(WhitenedReadout(layer.states(X), X, 1e-6), [kind],
                                 n_candidates=500, max_rounds=2, random_state=0)
    assert not stopped.converged and "max_rounds" in stopped.message
    with pytest.raises(ValueError, match="p must"):
        sample_constraints(readout, [kind], p=0.0)


def test_batched_sampling_adds_spread_violators_and_keeps_the_stopping_rule():
    # The unstable v(x) = x of the test above, with up to 6 points per round.
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, (300, 2))
    box = Box([-1.0, -1.0], [1.0, 1.0])
    layer = draw_hidden_layer(2, 40, input_low=box.low, input_high=box.high, random_state=0)
    rounds = []

    def draw(rng_, n):
        u = box.sample_interior(rng_, n)
        return u, layer.states(u)

    def score(W, c):
        return np.sum(c[0] * (c[1] @ W), axis=1)

    def plain_rows(c, i):
        return output_constraint_rows(c[1][i:i + 1], c[0][i:i + 1]), [-1e-3]

    def rows(c, i):
        rounds[-1].append(c[0][i])
        return plain_rows(c, i)

    def scored(W, c):
        rounds.append([])
        value = score(W, c)
        rounds[-1].append(("worst", c[0][np.argmax(value)], int(np.sum(value >= 0))))
        return value

    from mplearn.elm._qp import output_constraint_rows
    from mplearn.stable._sampling import SPREAD
    kind = ConstraintType("lyapunov", draw, scored, rows)
    result = sample_constraints(WhitenedReadout(layer.states(X), X, 1e-6), [kind], n_candidates=500,
                                random_state=0, point_of=lambda c, i: c[0][i], batch=6)
    assert result.converged and result.fulfilled["lyapunov"] == 1.0   # p = 1: the last draw is clean
    chosen = [r for r in rounds if len(r) > 1]
    assert len(chosen) == result.rounds and sum(len(r) - 1 for r in chosen) == result.counts["lyapunov"]
    assert any(len(r) == 7 for r in chosen)   # some rounds add the whole batch
    for (_, worst, n_violated), *points in chosen:
        assert 1 <= len(points) <= min(6, n_violated)
        assert np.array_equal(points[0], worst)   # Alg. 3.1's argmax comes first
        gaps = np.linalg.norm(np.array(points)[:, None] - np.array(points)[None], axis=2)
        assert np.all(gaps[np.triu_indices(len(points), 1)] >= SPREAD * np.sqrt(2) * 1.9)
    one = sample_constraints(WhitenedReadout(layer.states(X), X, 1e-6),
                             [ConstraintType("lyapunov", draw, score, plain_rows)], n_candidates=500,
                             random_state=0)   # Alg. 3.1 as printed: one point per round
    assert one.converged and one.rounds == one.counts["lyapunov"] > result.rounds
    with pytest.raises(ValueError, match="batch"):
        sample_constraints(WhitenedReadout(layer.states(X), X, 1e-6), [kind], batch=0)


# ----------------------------------------------------------------- candidates
def test_pquadratic_stays_in_the_eigenvalue_range_and_beats_lq():
    demos = spiral_demos()
    X, V = np.vstack([d.x for d in demos]), np.vstack([d.v for d in demos])
    # Stretched by S, the spiral violates L_q; P = S^-T S^-1 (eigenvalue ratio 0.25) does not.
    S = np.diag([1.5, 0.75])
    X, V = X @ S.T, V @ S.T
    candidate, info = fit_pquadratic(X, V, alpha=0.1, random_state=0)
    eigenvalues = np.linalg.eigvalsh(candidate.matrix)
    assert eigenvalues.min() >= 0.1 - 1e-9 and eigenvalues.max() <= 1 + 1e-9
    assert info["violation_quadratic"] > 0.05
    assert info["violation"] == 0.0
    assert info["violation"] == pytest.approx(violation(candidate, X, V))
    with pytest.raises(ValueError, match="alpha"):
        fit_pquadratic(X, V, alpha=0.0)


def test_elm_candidate_satisfies_the_conditions_of_eq_3_19():
    demos = lasa("JShape_2")
    X, V = np.vstack([d.x for d in demos]), np.vstack([d.v for d in demos])
    box = workspace_box(X, 0.4, include=np.zeros(2))
    candidate, info = learn_elm_lyapunov(X, V, box, n_candidates=1000, input_scaling=4.0,
                                         random_state=0)
    assert info["converged"]
    assert candidate.value(np.zeros((1, 2)))[0] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(candidate.gradient(np.zeros((1, 2))), 0.0, atol=1e-6)
    u = box.grid(41)
    u = u[np.linalg.norm(u, axis=1) > 2.0]
    assert np.mean(candidate.value(u) > 0) > 0.99
    assert np.mean(np.sum(u * candidate.gradient(u), axis=1) > 0) > 0.99
    # far more compliant with the data than L_q (Tab. 3.2: 0.198 -> 0.000)
    assert info["violation"] < 0.5 * violation(QuadraticLyapunov.identity(2), X, V)
    # analytic gradient (Eq. 3.20) against finite differences
    x0, step = np.array([[10.0, -5.0]]), 1e-5
    numeric = [(candidate.value(x0 + step * e) - candidate.value(x0 - step * e))[0] / (2 * step)
               for e in np.eye(2)]
    assert np.allclose(candidate.gradient(x0)[0], numeric, rtol=1e-4, atol=1e-8)
    # evaluated in blocks, the gradient of a scan grid equals Eq. 3.20 through the Jacobian
    u = box.grid(75)  # 5625 points: three blocks, the last one partial
    assert len(u) > 2 * BLOCK_ROWS and len(u) % BLOCK_ROWS
    reference = np.einsum("j,nji->ni", candidate.weights, candidate.layer.jacobian(u))
    scale = np.einsum("j,nji->ni", np.abs(candidate.weights), np.abs(candidate.layer.jacobian(u)))
    assert np.all(np.abs(candidate.gradient(u) - reference) <= 1e-12 * scale)


def test_elm_candidate_targets_weigh_samples_by_speed_unless_told_directions():
    # in one sector, fast samples head inward and turn left, slow ones (as demos that
    # start at rest) head inward and turn right, at interleaved points
    rng = np.random.default_rng(0)
    angle, radius = rng.uniform(0.2, 1.2, 400), rng.uniform(10, 30, 400)
    inward = -np.c_[np.cos(angle), np.sin(angle)]
    left = np.c_[-np.sin(angle), np.cos(angle)]
    slow = np.arange(400) % 2 == 1
    X = -radius[:, None] * inward
    V = np.where(slow[:, None], 0.05 * (inward - 0.5 * left), inward + 0.5 * left)
    box = workspace_box(X, 0.4, include=np.zeros(2))
    along = {}
    for targets in ("velocity", "direction"):
        candidate, info = learn_elm_lyapunov(X, V, box, n_candidates=500, input_scaling=4.0,
                                             targets=targets, random_state=0)
        assert info["converged"]
        g = -candidate.gradient(X[~slow])
        along[targets] = np.mean(np.sum(g * V[~slow], axis=1) / np.linalg.norm(g, axis=1)
                                 / np.linalg.norm(V[~slow], axis=1))
    # velocities: -grad L follows the fast samples; directions: the mean of both groups
    assert along["velocity"] > along["direction"] + 0.05
    assert ELMCandidate().targets == "direction"
    with pytest.raises(ValueError, match="targets"):
        learn_elm_lyapunov(X, V, box, targets="speed")


def _elm_data(shape="JShape_2"):
    demos = lasa(shape)
    X, V = np.vstack([d.x for d in demos]), np.vstack([d.v for d in demos])
    return X - demos[0].goal, V, workspace_box(X - demos[0].goal, 0.4, include=np.zeros(2))


def test_elm_candidate_with_one_member_is_alg_3_2_as_before():
    X, V, box = _elm_data()
    learner = ELMCandidate(n_hidden=30, n_members=1).fit(X, V, box, random_state=3, n_candidates=500)
    reference, info = learn_elm_lyapunov(X, V, box, n_hidden=30, input_scaling=4.0, n_candidates=500,
                                         random_state=3)
    assert learner.n_members == 1 and learner.candidate_.layer.n_hidden == 30
    assert np.array_equal(learner.candidate_.weights, reference.weights)
    assert np.array_equal(learner.candidate_.layer.weights, reference.layer.weights)
    assert learner.info_ == info


def test_elm_ensemble_is_the_mean_of_its_members_and_meets_eq_3_19():
    X, V, box = _elm_data()
    learner = ELMCandidate(n_hidden=30, n_members=3).fit(X, V, box, random_state=3, n_candidates=500)
    rng = np.random.default_rng(3)  # the members, one after the other from the same generator
    fits = [learn_elm_lyapunov(X, V, box, n_hidden=30, input_scaling=4.0, n_candidates=500,
                               random_state=rng) for _ in range(3)]
    members = [candidate for candidate, _ in fits]
    ensemble = learner.candidate_
    assert isinstance(ensemble, ELMLyapunov) and ensemble.layer.n_hidden == 90
    u = box.grid(31)
    u = u[np.linalg.norm(u, axis=1) > 2.0]
    values = np.array([m.value(u) for m in members])
    gradients = np.array([m.gradient(u) for m in members])
    assert np.allclose(ensemble.value(u), values.mean(axis=0), rtol=1e-10, atol=1e-12)
    assert np.allclose(ensemble.gradient(u), gradients.mean(axis=0), rtol=1e-10, atol=1e-12)
    assert not np.allclose(values[0], values[1])  # the members are different draws
    # the conditions of Eq. 3.19: (a), (c) exactly; (b), (d) wherever every member meets them
    assert ensemble.value(np.zeros((1, 2)))[0] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(ensemble.gradient(np.zeros((1, 2))), 0.0, atol=1e-6)
    positive = np.all(values > 0, axis=0)
    outward = np.all(np.einsum("nd,knd->kn", u, gradients) > 0, axis=0)
    assert positive.mean() > 0.9 and outward.mean() > 0.9  # each member's sampled share is >= p
    assert np.all(ensemble.value(u[positive]) > 0)
    assert np.all(np.sum(u[outward] * ensemble.gradient(u[outward]), axis=1) > 0)
    info = learner.info_
    assert info["violation"] == violation(ensemble, X, V)
    assert info["member_violations"] == [fit[1]["violation"] for fit in fits]
    assert info["n_decrease"] == sum(fit[1]["n_decrease"] for fit in fits)
    assert info["converged"] is all(fit[1]["converged"] for fit in fits)


def test_elm_ensemble_rejects_bad_n_members():
    X, V, box = _elm_data()
    for bad in (0, -1, 1.5, True, "2", None):
        with pytest.raises(ValueError, match="n_members must be a positive integer"):
            ELMCandidate(n_members=bad).fit(X, V, box, random_state=0)
    with pytest.raises(ValueError, match="exceeds the limit"):
        ELMCandidate(n_hidden=500, n_members=5).fit(X, V, box, random_state=0)
    with pytest.raises(ValueError, match="n_members must be a positive integer"):
        NiVF(ELMCandidate(n_members=0), random_state=0).fit(spiral_demos(2))


# ----------------------------------------------------------------------- NiVF
@pytest.fixture(scope="module")
def sshape_model():
    return NiVF("pquadratic", n_candidates=1000, random_state=0).fit(lasa("Sshape"))


def test_nivf_is_stable_accurate_and_flags_nothing(sshape_model):
    model = sshape_model
    demos = lasa("Sshape")
    assert model.stable_ and model.sampling_["converged"]
    assert model.verification_["convergence_share"] == 1.0
    assert model.verification_["border_violations"] == 0
    assert model.n_constraints_["lyapunov"] > 0 and model.n_constraints_["border"] > 0
    assert np.allclose(model.predict(model.target_[None, :]), 0.0, atol=1e-6)  # v(x*) = 0
    measures = evaluate_field(model.predict, demos, model.workspace_.low, model.workspace_.high,
                              control=model.control, gradient=model.lyapunov_gradient, n_starts=30)
    assert measures["stability_ratio"] == 1.0
    assert measures["e_traj"] < 0.03
    assert measures["violation"] == pytest.approx(model.violation_)


def test_unconstrained_elm_is_worse_than_nivf():
    demos = lasa("Sshape")
    free = NiVF("quadratic", n_candidates=1000, max_rounds=0, refine_rounds=0, fixed_point=False,
                on_unstable="ignore", random_state=0).fit(demos)
    assert not free.stable_ and free.n_constraints_ == {"lyapunov": 0, "border": 0}
    with pytest.warns(RuntimeWarning, match="missed its stability target"):
        NiVF("quadratic", n_candidates=500, max_rounds=0, refine_rounds=0, fixed_point=False,
             random_state=0).fit(demos)
    with pytest.raises(UnstableModelError, match="random starts"):
        NiVF("quadratic", n_candidates=500, max_rounds=0, refine_rounds=0, fixed_point=False,
             on_unstable="raise", random_state=0).fit(demos)


def test_nivf_with_learned_candidate_on_a_hard_shape():
    demos = lasa("JShape_2")
    model = NiVF("elm", n_candidates=1000, random_state=0).fit(demos)
    assert model.stable_ and isinstance(model.lyapunov_, ELMLyapunov)
    assert model.violation_ < 0.05  # L_q violates a third of J-2's samples
    assert model.n_constraints_["candidate_decrease"] > 0


def test_choice_among_draws_keeps_the_first_that_covers_the_demos():
    demos = lasa("Leaf_2", n_demos=4)
    model = NiVF("elm", n_candidates=1000, n_draws=3, n_starts=30, random_state=1).fit(demos)
    draws = np.array(model.sampling_["draws"])  # (forward, reverse) E_traj of each draw
    assert 1 <= len(draws) <= 3 and model.stable_
    covered = draws[:, 1] <= 1.25 * draws[:, 0]
    # stops at the first covering draw; without one, keeps the best sum of both ways
    assert covered[-1] if covered.any() else len(draws) == 3
    kept = len(draws) - 1 if covered.any() else int(np.argmin(draws.sum(axis=1)))
    paths = reproduce(model.control, demos, tolerance=model.radius)
    assert trajectory_error(paths, demos) == pytest.approx(draws[kept, 0], rel=1e-9)
    # the default is one draw, as in the thesis; a bad count is refused
    assert "draws" not in NiVF("pquadratic", n_candidates=500, verify=False,
                               random_state=0).fit(demos).sampling_
    with pytest.raises(ValueError, match="n_draws"):
        NiVF(n_draws=0).fit(demos)


def test_a_draw_that_leaves_one_demo_is_redone_once(monkeypatch, tmp_path):
    demos = lasa("Sshape", n_demos=4)
    params = dict(n_candidates=500, n_starts=20, random_state=0)
    plain = NiVF("pquadratic", **params).fit(demos)
    # an Sshape fit reproduces its demos alike: checked once, not redone
    assert plain.sampling_["attempts"] == 1 and len(plain.sampling_["demo_spread"]) == 1
    assert plain.sampling_["demo_spread"][0] < plain.outlier_ratio
    # every draw reported as leaving one demo: redone once (not until one passes), both listed
    monkeypatch.setattr(NiVF, "_demo_spread", lambda self, demos: 100.0)
    redone = NiVF("pquadratic", **params).fit(demos)
    assert redone.sampling_["attempts"] == 2 and redone.sampling_["demo_spread"] == [100.0, 100.0]
    assert not np.allclose(redone.coef_, plain.coef_)   # the next draw, not the same one again
    off = NiVF("pquadratic", outlier_ratio=None, **params).fit(demos)
    assert off.sampling_["attempts"] == 1 and off.sampling_["demo_spread"] == []
    np.testing.assert_allclose(off.coef_, plain.coef_)
    off.save(tmp_path / "off.npz")
    assert not NiVF.load(tmp_path / "off.npz").outlier_ratio   # still off (None is saved as 0)
    for bad in (-1.0, "5", True):
        with pytest.raises(ValueError, match="outlier_ratio"):
            NiVF(outlier_ratio=bad).fit(demos)


def test_refinement_that_makes_the_qp_infeasible_keeps_the_last_pass():
    # LASA Line, L_ELM, seed 1: a grid refinement left the next pass's QP infeasible
    model = NiVF("elm", random_state=1).fit(load("lasa:Line"))
    assert model.stable_ and model.sampling_["converged"]


def test_nivf_in_three_dimensions():
    rng = np.random.default_rng(3)
    demos = []
    for _ in range(3):
        t = np.linspace(0, 2, 120)
        start = np.array([0.1, -0.4, 0.15]) + rng.normal(0, 0.01, 3)
        s = 1 - (10 * (t / 2) ** 3 - 15 * (t / 2) ** 4 + 6 * (t / 2) ** 5)
        x = np.outer(s, start) + np.outer(np.sin(np.pi * s), [0.0, 0.0, 0.1])
        demos.append(Trajectory(t, x))
    model = NiVF("pquadratic", n_candidates=1000, n_starts=40, radius=0.01, random_state=0).fit(demos)
    assert model.stable_ and model.verification_["convergence_share"] == 1.0
    assert model.predict(demos[0].x).shape == (120, 3)


def test_predict_is_the_guaranteed_field_and_raw_is_one_keyword_away(sshape_model):
    from mplearn.stable._measures import integrate_field
    model = sshape_model
    inside = model.workspace_.sample_interior(np.random.default_rng(3), 50)
    assert np.array_equal(model.predict(inside), model.predict(inside, raw=True))   # the same field in Omega
    far = model.workspace_.high + np.array([[100.0, 40.0], [300.0, -50.0]])
    assert np.array_equal(model.predict(far), model.control(far))
    assert np.array_equal(model.predict(far, raw=True), model.predict_relative(far - model.target_))
    assert not np.allclose(model.predict(far), model.predict(far, raw=True))
    # starts far outside Omega, in every direction, reach the target under predict
    rng = np.random.default_rng(4)
    span = model.workspace_.high - model.workspace_.low
    starts = model.target_ + rng.uniform(-3, 3, (40, 2)) * span
    ends = integrate_field(model.predict, starts, dt=0.01, n_steps=20_000)[-1]
    assert np.max(np.linalg.norm(ends - model.target_, axis=1)) < 1.0


def test_control_projects_outside_points_and_offsets_the_goal(sshape_model):
    model = sshape_model
    far = model.workspace_.high + 100.0
    assert np.allclose(model.control(far[None, :]), model.predict(model.workspace_.high[None, :], raw=True))
    goal = model.target_ + [5.0, -3.0]
    x = np.array([[10.0, 20.0]])
    assert np.allclose(model.control(x + [5.0, -3.0], goal), model.control(x))
    path = rollout(model, far[None, :], dt=0.01, n_steps=3000, tolerance=1.0)
    assert np.linalg.norm(path[-1, 0] - model.target_) < 2.0  # comes back from outside Omega
    run = Rollout(model, [[-20.0, 30.0], [30.0, 30.0]])
    for _ in range(3000):
        run.step(0.01)
    assert run.stopped.all() and run.step_count == 3000
    # Alg. 4.3 stops below 1 mm/s: near, not at, the target
    assert np.all(np.linalg.norm(run.x - model.target_, axis=1) < 5.0)
    assert np.all(np.linalg.norm(model.control(run.x), axis=1) < 1.0)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="lyapunov must be one of"):
        NiVF("cubic").fit(spiral_demos())
    with pytest.raises(TypeError, match="Trajectory"):
        NiVF().fit([np.zeros((5, 2))])
    with pytest.raises(ValueError, match="epsilon"):
        NiVF(epsilon=0).fit(spiral_demos())
    with pytest.raises(ValueError, match="not fitted"):
        NiVF().predict(np.zeros((1, 2)))
    with pytest.raises(ValueError, match="workspace must contain"):
        NiVF(workspace=([10.0, 10.0], [20.0, 20.0])).fit(spiral_demos())
    with pytest.raises(ValueError, match="constraints_per_round"):
        NiVF(constraints_per_round=0).fit(spiral_demos())


def test_save_load_round_trip_and_corrupt_files(sshape_model, tmp_path):
    path = tmp_path / "model.npz"
    sshape_model.save(path)
    loaded = NiVF.load(path)
    x = np.random.default_rng(0).uniform(-30, 30, (50, 2))
    assert np.array_equal(loaded.predict(x), sshape_model.predict(x))
    assert np.array_equal(loaded.lyapunov_gradient(x), sshape_model.lyapunov_gradient(x))
    assert loaded.verification_ == json.loads(json.dumps(sshape_model.verification_))
    assert loaded.stable_
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(ValueError, match="not an mplearn model file"):
        NiVF.load(tmp_path / "junk.npz")
    truncated = tmp_path / "cut.npz"
    truncated.write_bytes(path.read_bytes()[:2000])
    with pytest.raises(ValueError, match="not an mplearn model file"):
        NiVF.load(truncated)
    from mplearn.elm import ELMRegressor
    ELMRegressor(n_hidden=5, random_state=0).fit(x, x).save(tmp_path / "elm.npz")
    with pytest.raises(ValueError, match="expected 'NiVF'"):
        NiVF.load(tmp_path / "elm.npz")


def test_save_load_of_elm_candidate(tmp_path):
    model = NiVF("elm", n_candidates=500, verify=False, refine_rounds=0, on_unstable="ignore",
                 random_state=1).fit(spiral_demos(2))
    model.save(tmp_path / "elm.npz")
    loaded = NiVF.load(tmp_path / "elm.npz")
    x = np.random.default_rng(0).uniform(-30, 30, (20, 2))
    assert np.array_equal(loaded.lyapunov_value(x), model.lyapunov_value(x))


def test_save_load_of_an_elm_ensemble_candidate(tmp_path):
    model = NiVF(ELMCandidate(n_hidden=20, n_members=2), n_candidates=500, verify=False, refine_rounds=0,
                 on_unstable="ignore", random_state=1).fit(spiral_demos(2))
    assert model.lyapunov_.layer.n_hidden == 40 and len(model.lyapunov_info_["member_violations"]) == 2
    model.save(tmp_path / "ensemble.npz")
    loaded = NiVF.load(tmp_path / "ensemble.npz")
    assert loaded.lyapunov.get_params()["n_members"] == 2 and loaded.lyapunov_.layer.n_hidden == 40
    x = np.random.default_rng(0).uniform(-30, 30, (20, 2))
    assert np.array_equal(loaded.lyapunov_value(x), model.lyapunov_value(x))
    assert np.array_equal(loaded.lyapunov_gradient(x), model.lyapunov_gradient(x))
    assert np.array_equal(loaded.predict(x), model.predict(x))
    assert loaded.lyapunov_info_["member_violations"] == model.lyapunov_info_["member_violations"]


def test_constraint_region_restricts_the_sampling():
    demos = lasa("Sshape")
    model = NiVF("pquadratic", n_candidates=500, border=False, refine_rounds=1, verify=False,
                 constraint_region=lambda x: x[:, 1] < 0.0, on_unstable="ignore",
                 random_state=0).fit(demos)
    points = model.constraint_points_["lyapunov"]
    assert len(points) > 0 and np.all(points[:, 1] < 0.0)
    assert model.n_constraints_["border"] == 0


def test_plot_field_draws_streamlines(sshape_model):
    from mplearn.plot import _pyplot, plot_field
    figure, ax = _pyplot().subplots()
    assert plot_field(sshape_model.predict, sshape_model.workspace_.low,
                      sshape_model.workspace_.high, ax, n_grid=20) is ax
    assert ax.collections
    assert ax.get_xlabel().startswith("x_1 [") and ax.get_ylabel().startswith("x_2 [")
    ax.set_xlabel("x [m]")
    plot_field(sshape_model.predict, sshape_model.workspace_.low, sshape_model.workspace_.high, ax, n_grid=5)
    assert ax.get_xlabel() == "x [m]"  # a label the caller set stays
    _pyplot().close(figure)


def test_verification_reports_an_unstable_field(sshape_model, tmp_path):
    from mplearn.stable import verify_field
    sshape_model.save(tmp_path / "m.npz")
    broken = NiVF.load(tmp_path / "m.npz")
    broken.coef_ = -broken.coef_  # the reversed field flows away from the target
    report = verify_field(broken, n_grid=41, n_starts=20)
    assert report["lyapunov_violation_share"] > 0.9
    assert report["border_violations"] > 0
    assert report["convergence_share"] == 0.0
    good = verify_field(sshape_model, n_grid=41, n_starts=20)
    assert good["convergence_share"] == 1.0 and good["lyapunov_violation_share"] < 0.01


def test_scan_points_grow_linearly_with_the_dimension():
    for d in (5, 7, 9):
        box = Box(-np.ones(d), 2 * np.ones(d))
        inside = box.grid(11)
        border, normals = box.border_grid(11)
        assert len(inside) <= 5000 * d and len(border) <= 5000 * d
        assert box.contains(inside).all() and box.contains(border).all()
        on_face = np.isclose(np.abs(normals) * border, np.abs(normals) * np.where(normals > 0, 2, -1))
        assert np.all(on_face.sum(axis=1) == d) and np.allclose(np.abs(normals).sum(axis=1), 1)
        assert np.array_equal(inside, box.grid(11))  # reproducible
    # small dimensions keep their regular grids
    assert len(Box(-np.ones(3), np.ones(3)).grid(41)) == 41 ** 3


def test_nivf_in_seven_dimensions_fits_with_bounded_scans():
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 2.0, 80)
    s = 10 * (t / 2) ** 3 - 15 * (t / 2) ** 4 + 6 * (t / 2) ** 5
    demos = [Trajectory(t, np.outer(1 - s, rng.uniform(0.5, 1.0, 7)) + np.outer(np.sin(np.pi * s), rng.normal(0, 0.1, 7)))
             for _ in range(2)]
    model = NiVF("quadratic", n_hidden=20, n_candidates=300, refine_rounds=2, n_starts=10,
                 radius=0.05, on_unstable="ignore", random_state=0).fit(demos)
    assert model.coef_.shape == (20, 7)
    assert model.verification_["grid_points"] <= 5000 * 7
    assert model.verification_["border_points"] <= 5000 * 7
    assert model.predict(demos[0].x).shape == (80, 7)


def test_small_border_grids_are_the_regular_face_grids():
    border, normals = Box(np.array([0.0, 0.0]), np.array([1.0, 2.0])).border_grid(3)
    expected = [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2],    # x = low, x = high
                [0, 0], [0.5, 0], [1, 0], [0, 2], [0.5, 2], [1, 2]]  # y = low, y = high
    assert np.array_equal(border, expected)
    assert np.array_equal(normals[[0, 3, 6, 9]], [[-1, 0], [1, 0], [0, -1], [0, 1]])


def test_epsilon_defaults_to_the_thesis_value_up_to_3d_and_lets_a_5d_joint_field_settle():
    # joint-space-like demos (rad): minimum-jerk strokes with a common bend, as a 7-DoF teach-in
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 3.0, 200)
    s = 10 * (t / 3) ** 3 - 15 * (t / 3) ** 4 + 6 * (t / 3) ** 5
    goal, bend = rng.uniform(-0.5, 0.5, 5), rng.normal(0.0, 0.3, 5)
    starts = goal + rng.uniform(-1.0, 1.0, 5) + rng.normal(0.0, 0.05, (2, 5))
    demos = [Trajectory(t, a + np.outer(s, goal - a) + np.outer(np.sin(np.pi * s), bend)) for a in starts]
    model = NiVF(n_candidates=1000, n_starts=20, radius=0.01, random_state=0).fit(demos)
    assert model.epsilon_ == 1e-5
    share, _ = convergence_share(model.control, model.workspace_, model.target_, dt=model.sim_dt_,
                                 n_steps=model.sim_steps_, n_starts=50, radius=0.01, random_state=5)
    assert share == 1.0
    assert NiVF(n_candidates=500, random_state=0).fit(lasa("Angle")[:2]).epsilon_ == 1e-8
    assert NiVF(epsilon=1e-6, n_candidates=500, random_state=0).fit(lasa("Angle")[:2]).epsilon_ == 1e-6


def test_lies_flat_finds_a_line_in_2d_and_a_plane_in_3d_and_not_lasa():
    rng = np.random.default_rng(0)
    line = np.outer(rng.uniform(-1, 1, 50), [0.6, 0.8]) + [3.0, -2.0]
    assert lies_flat(line)
    plane = rng.normal(size=(80, 2)) @ np.array([[1.0, 0.0, 0.5], [0.0, 1.0, -0.25]])
    assert lies_flat(plane)
    assert not lies_flat(plane + [[0.0, 0.0, 1e-3]] * rng.normal(size=(80, 1)))
    assert lies_flat(np.ones((4, 2)))               # one point repeated
    assert lies_flat(rng.normal(size=(2, 3)))       # fewer points than a 3-D simplex
    assert not lies_flat(np.vstack([d.x for d in load("lasa:Line")]))
    with pytest.raises(ValueError, match=r"\(n, d\)"):
        lies_flat(np.ones(3))


def test_relative_spread_is_the_ratio_of_the_smallest_to_the_largest_spread():
    rng = np.random.default_rng(1)
    frame = np.linalg.qr(rng.normal(size=(2, 2)))[0]   # any rotation: the spread is a property of the shape
    ellipse = np.array([[3.0 * np.cos(a), 0.6 * np.sin(a)] for a in np.linspace(0, 2 * np.pi, 400, endpoint=False)])
    assert relative_spread(ellipse @ frame.T + [5.0, -1.0]) == pytest.approx(0.2, rel=1e-9)
    assert relative_spread(np.ones((5, 3))) == 0.0
    assert relative_spread(rng.normal(size=(3, 3))) < 1e-12   # 3 points span a plane of 3-D, to rounding


@pytest.mark.parametrize("lyapunov", ["pquadratic", "elm"])
def test_a_straight_stroke_gets_a_larger_epsilon_and_a_stable_field_of_sensible_speed(lyapunov):
    # every sample on one line: off it the thesis's epsilon lets the QP drive the field to
    # 20-160 times the demonstrated speed and the fit fails its check (docs/results/flat_demos.md)
    demos = load("synthetic:stroke")
    model = NiVF(lyapunov=lyapunov, random_state=0).fit(demos)
    assert model.epsilon_ == 1e-4
    assert model.stable_ and model.sampling_["attempts"] == 1
    speeds = np.linalg.norm(model.predict(model.workspace_.sample_interior(np.random.default_rng(0), 500)), axis=1)
    assert speeds.max() < 20 * np.linalg.norm(demos[0].v, axis=1).max()
    told = NiVF(lyapunov=lyapunov, epsilon=1e-6, n_candidates=500, refine_rounds=0, verify=False, random_state=0)
    assert told.fit(demos).epsilon_ == 1e-6


def test_the_epsilon_used_is_saved_and_read_back_and_older_files_get_their_default(tmp_path):
    model = NiVF(n_candidates=500, refine_rounds=0, verify=False, random_state=0).fit(load("synthetic:stroke"))
    model.save(tmp_path / "stroke.npz")
    assert NiVF.load(tmp_path / "stroke.npz").epsilon_ == model.epsilon_ == 1e-4
    meta, arrays = model._to_document()
    del meta["stats"]["epsilon"]                    # as written before epsilon_ was saved
    assert NiVF._from_document(meta, arrays).epsilon_ == 1e-8
    meta["params"]["epsilon"] = 1e-6
    assert NiVF._from_document(meta, arrays).epsilon_ == 1e-6


def test_the_elm_candidate_regularises_flat_demos_more_unless_told():
    stroke = load("synthetic:stroke")[0]
    X, V = stroke.x - stroke.goal, stroke.v
    box = workspace_box(X, include=np.zeros(2))
    fitted = {}
    for epsilon in (None, 1e-5, 1e-8):
        candidate = ELMCandidate(n_members=1, epsilon=epsilon).fit(X, V, box, random_state=0, n_candidates=500)
        fitted[epsilon] = candidate.candidate_.weights
    assert np.array_equal(fitted[None], fitted[1e-5])
    assert not np.allclose(fitted[None], fitted[1e-8])
    with pytest.raises(ValueError, match="lyapunov__epsilon must be a number of at least 1e-15"):
        NiVF(lyapunov=ELMCandidate(epsilon=0.0)).fit(load("synthetic:stroke"))


def test_value_and_gradient_from_one_evaluation_equal_the_two_calls():
    from mplearn.stable._verify import _value_and_gradient
    X, V, box = _elm_data()
    candidate = ELMCandidate(n_hidden=20, n_members=2).fit(X, V, box, random_state=0, n_candidates=300).candidate_
    x = box.sample_interior(np.random.default_rng(1), 2500)  # more than one block of rows
    value, gradient = candidate.value_and_gradient(x)
    assert np.array_equal(value, candidate.value(x)) and np.array_equal(gradient, candidate.gradient(x))
    quadratic = QuadraticLyapunov.identity(2)  # no value_and_gradient: asked twice
    value, gradient = _value_and_gradient(quadratic, x)
    assert np.array_equal(value, quadratic.value(x)) and np.array_equal(gradient, quadratic.gradient(x))
