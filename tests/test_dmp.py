"""Dynamic movement primitives: canonical systems, exact integration, imitation, generalisation."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mplearn.data import load
from mplearn.dmp import (
    DMP,
    discretise,
    forcing_residual,
    gaussian_basis,
    integrate,
    phase,
    shape_extent,
    similarity_transform,
    system_gains,
)
from mplearn.trajectory import Trajectory


@pytest.fixture(scope="module")
def worm():
    return load("lasa:Worm")


def wavy(n_dims=2, n=400, duration=2.0, seed=0):
    """A smooth rest-to-rest movement with a wiggle, from (1, 2, ...) to the origin."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, duration, n)
    tau = t / duration
    blend = 10 * tau**3 - 15 * tau**4 + 6 * tau**5  # minimum jerk
    start = np.arange(1, n_dims + 1, dtype=float) * 10
    wiggle = np.sin(np.pi * blend)[:, None] * rng.uniform(-5, 5, n_dims)
    return Trajectory(t, (1 - blend)[:, None] * start + wiggle)


def test_linear_phase_falls_from_one_to_zero_and_exponential_reaches_one_percent():
    t = np.linspace(0, 3, 7)
    np.testing.assert_allclose(phase(t, 3.0, "linear"), 1 - t / 3)
    assert phase([4.0], 3.0, "linear")[0] == 0.0  # stays at zero after the duration
    np.testing.assert_allclose(phase([0.0, 3.0], 3.0, "exponential"), [1.0, 0.01])
    with pytest.raises(ValueError, match="canonical"):
        phase(t, 3.0, "cubic")
    with pytest.raises(ValueError, match="duration"):
        phase(t, 0.0)


def test_gains_are_critically_damped():
    K, D = system_gains("park")
    assert (K, D) == (200.0, pytest.approx(2 * np.sqrt(200)))
    K, D = system_gains("ijspeert")
    assert (K, D) == (25.0 * 6.25, 25.0)
    with pytest.raises(ValueError, match="system"):
        system_gains("schaal")


def test_exact_integration_matches_an_ode_solver_for_a_piecewise_linear_input():
    K, D, tau, dt = 200.0, 2 * np.sqrt(200.0), 1.5, 0.01
    t = np.arange(0, 1.5 + 1e-12, dt)
    rng = np.random.default_rng(1)
    q = rng.normal(size=(len(t), 3, 2)) * 50
    u0, v0 = rng.normal(size=(3, 2)), rng.normal(size=(3, 2))
    U, V = integrate(u0, v0, q, dt, K, D, tau)

    def rhs(time, y):
        u, v = y[:6], y[6:]
        qt = np.array([np.interp(time, t, q[:, i, j]) for i in range(3) for j in range(2)])
        return np.concatenate([v, -K / tau**2 * u - D / tau * v + qt])

    ref = solve_ivp(rhs, (0, t[-1]), np.concatenate([u0.ravel(), v0.ravel()]), t_eval=t,
                    rtol=1e-10, atol=1e-10, max_step=dt / 4)
    np.testing.assert_allclose(U.reshape(len(t), 6), ref.y[:6].T, atol=1e-6)
    np.testing.assert_allclose(V.reshape(len(t), 6), ref.y[6:].T, atol=1e-5)
    assert discretise(K, D, tau, dt).shape == (2, 4)


def test_forcing_residual_is_zero_for_the_pure_spring_damper():
    # a critically damped spring-damper from rest, solved in closed form, needs no forcing
    K, D, tau = system_gains("park")[0], system_gains("park")[1], 1.0
    w = np.sqrt(K)
    t = np.linspace(0, 1, 200)[:, None]
    u = 3.0 * (1 + w * t) * np.exp(-w * t)
    v = -3.0 * w * w * t * np.exp(-w * t)
    a = -3.0 * w * w * (1 - w * t) * np.exp(-w * t)
    np.testing.assert_allclose(forcing_residual(u, v, a, np.zeros(1), tau, K, D), 0, atol=1e-9)


@pytest.mark.parametrize("system", ["park", "ijspeert"])
@pytest.mark.parametrize("forcing", ["elm", "gbf"])
def test_reproduces_one_smooth_demo_closely(system, forcing):
    demo = wavy()
    model = DMP(system, forcing, n_basis=40, random_state=0).fit(demo)
    assert model.rmse(demo) < 0.01 * shape_extent(demo)
    copy = model.reproduce(demo)[0]
    np.testing.assert_array_equal(copy.t, demo.t)
    np.testing.assert_allclose(copy.x[0], demo.x[0])


def test_locally_weighted_regression_also_learns_the_forcing_term():
    demo = wavy()
    model = DMP("park", "gbf", n_basis=60, regression="lwr").fit(demo)
    assert model.rmse(demo) < 0.02 * shape_extent(demo)


def test_worm_demos_are_reproduced_well_below_two_percent_with_elm(worm):
    model = DMP("park", "elm", random_state=0).fit(worm)
    assert model.rmse(worm) / shape_extent(worm) < 0.01  # measured 0.33 %
    # a single phase-only forcing term only reproduces the demos' average
    pooled = DMP("park", "elm", random_state=0, condition_on_start=False).fit(worm)
    assert pooled.rmse(worm) > 3 * model.rmse(worm)


def test_batched_rollout_equals_single_rollouts_and_step_equals_open_loop(worm):
    model = DMP("ijspeert", "gbf").fit(worm)
    starts = model.start_ + np.array([[0, 0], [5, -3], [-8, 4]])
    t, U = model.open_loop(starts, model.goal_)
    assert U.shape == (3, len(t), 2)
    for start, batch in zip(starts, U):
        np.testing.assert_allclose(model.open_loop(start, model.goal_)[1], batch, atol=1e-10)
    rollout = model.configure(starts, model.goal_)
    stepped = [rollout.u.copy()] + [rollout.step()[0] for _ in range(len(t) - 1)]
    np.testing.assert_allclose(np.swapaxes(np.array(stepped), 0, 1), U, atol=1e-9)


def test_rollouts_converge_to_the_goal_after_the_duration(worm):
    model = DMP("park", "elm", random_state=0).fit(worm)
    goal = np.array([10.0, -5.0])
    t, U = model.open_loop(model.start_ + 5, goal, run_time=2 * model.duration_)
    assert np.linalg.norm(U[-1] - goal) < 1e-3 * shape_extent(worm)


def test_park_with_similarity_transform_turns_and_scales_the_whole_movement():
    demo = wavy()
    model = DMP("park", "gbf", condition_on_start=False).fit(demo)
    goal = np.array([3.0, 4.0])
    angle, scale = 2.0, 1.7
    R = scale * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    _, base = model.open_loop(demo.start, demo.goal)
    _, moved = model.open_loop(goal + R @ (demo.start - demo.goal), goal)
    np.testing.assert_allclose(moved, goal + (base - demo.goal) @ R.T, atol=1e-9)


def test_ijspeert_scales_each_dimension_by_the_goal_offset():
    demo = wavy()
    model = DMP("ijspeert", "gbf").fit(demo)
    factors = np.array([2.0, 0.5])
    _, base = model.open_loop(demo.start, demo.goal)
    _, moved = model.open_loop(demo.goal + factors * (demo.start - demo.goal), demo.goal)
    np.testing.assert_allclose(moved, demo.goal + factors * (base - demo.goal), atol=1e-9)


def test_similarity_transform_maps_source_onto_target_in_three_dimensions():
    rng = np.random.default_rng(3)
    source = rng.normal(size=3)
    targets = np.vstack([rng.normal(size=(4, 3)), -2 * source, 3 * source])
    A = similarity_transform(source, targets)
    np.testing.assert_allclose(np.einsum("nij,j->ni", A, source), targets, atol=1e-12)
    for matrix, target in zip(A, targets):
        scale = np.linalg.norm(target) / np.linalg.norm(source)
        np.testing.assert_allclose(matrix @ matrix.T, scale**2 * np.eye(3), atol=1e-12)
        assert np.linalg.det(matrix) > 0
    np.testing.assert_array_equal(similarity_transform(np.zeros(3), source), np.eye(3))


def test_any_number_of_dimensions():
    demo = wavy(n_dims=3)
    other = wavy(n_dims=3, seed=2).scale(1.3)  # another start: demos are told apart by it
    model = DMP("park", "elm", random_state=1).fit([demo, other])
    assert model.coef_.shape == (50, 3)
    assert model.rmse([demo, other]) < 0.01 * shape_extent(demo)
    # demos with one start cannot be told apart: their forcing terms are averaged
    same = DMP("park", "elm", random_state=1).fit([demo, wavy(n_dims=3, seed=2)])
    np.testing.assert_allclose(same.blend_weights(demo.start - demo.goal), [[0.5, 0.5]])


def test_partial_fit_equals_a_batch_fit_on_all_demos(worm):
    # the reference start is that of the first fit, so compare in the translation frame
    batch = DMP("park", "elm", random_state=0, spatial_transform="translation").fit(worm)
    online = DMP("park", "elm", random_state=0, spatial_transform="translation").fit(worm[:3])
    online.partial_fit(worm[3:])
    np.testing.assert_allclose(online.coef_, batch.coef_, rtol=1e-6, atol=1e-6 * np.abs(batch.coef_).max())
    np.testing.assert_allclose(online.demo_coef_, batch.demo_coef_, atol=1e-9 * np.abs(batch.demo_coef_).max())
    assert online.n_seen_ == 7


def test_trajectory_fit_reproduces_a_curved_demo_better_and_refines_like_a_batch_fit():
    angle = load("lasa:Angle")
    demo = angle[0]
    # low stiffness (K = 20, as for the primitives of Ch. 8): forcing errors integrate into
    # path errors; the trajectory fit minimises the rollout error itself
    forcing = DMP("park", "elm", stiffness=20.0, random_state=0).fit(demo)
    trajectory = DMP("park", "elm", stiffness=20.0, random_state=0, fit_target="trajectory").fit(demo)
    assert trajectory.rmse(demo) < 0.7 * forcing.rmse(demo)  # measured 0.051 against 0.093 mm
    # the rows are exact: the rollout is u_free + G W, so the fitted residual is the rollout error
    from mplearn.dmp._dmp import trajectory_rows, uniform_positions
    t, x = uniform_positions(demo)
    s = trajectory._phase(t - t[0], demo.duration)
    G, target = trajectory_rows(trajectory._states(s), s, demo.start - demo.goal, x - demo.goal,
                                demo.duration, demo.duration / (demo.n_steps - 1), 20.0, trajectory.damping_)
    copy = trajectory.reproduce(demo)[0].x
    np.testing.assert_allclose(copy - x, G @ trajectory.coef_ - target, atol=1e-9)
    # settle rows: the rollout also rests at the goal after the duration
    settled = DMP("park", "elm", stiffness=20.0, random_state=0, fit_target="trajectory",
                  fit_settle=0.5).fit(demo)
    ends = [np.linalg.norm(m.open_loop(run_time=1.5 * m.duration_)[1][-1] - demo.goal)
            for m in (trajectory, settled)]
    assert ends[1] < 0.1 * ends[0]  # measured 0.03 against 1.3 mm
    # OS-ELM refinement with trajectory rows equals the batch fit on all demos
    kw = dict(stiffness=20.0, random_state=0, spatial_transform="translation", fit_target="trajectory")
    batch = DMP("park", "elm", **kw).fit(angle[:4])
    online = DMP("park", "elm", **kw).fit(angle[:2]).partial_fit(angle[2:4])
    np.testing.assert_allclose(online.coef_, batch.coef_, rtol=1e-6, atol=1e-6 * np.abs(batch.coef_).max())
    np.testing.assert_allclose(online.demo_coef_, batch.demo_coef_, atol=1e-9 * np.abs(batch.demo_coef_).max())


@pytest.mark.parametrize("system", ["park", "ijspeert"])
def test_trajectory_fit_of_both_systems_is_saved_and_refined_after_loading(tmp_path, worm, system):
    model = DMP(system, "elm", random_state=0, fit_target="trajectory", fit_settle=0.25).fit(worm[:3])
    assert model.rmse(worm[:3]) < 0.03 * shape_extent(worm)
    model.save(tmp_path / "m.npz")
    loaded = DMP.load(tmp_path / "m.npz")
    assert (loaded.fit_target, loaded.fit_settle) == ("trajectory", 0.25)
    loaded.partial_fit(worm[3:])
    model.partial_fit(worm[3:])
    np.testing.assert_allclose(loaded.coef_, model.coef_, rtol=1e-9, atol=1e-12)


def test_gaussian_basis_is_normalised_with_centres_from_one_to_zero():
    basis = gaussian_basis(10, "linear")
    np.testing.assert_allclose(basis.centers, np.linspace(1, 0, 10))
    np.testing.assert_allclose(basis.states(np.linspace(0, 1, 33)).sum(axis=1), 1.0)


@pytest.mark.parametrize("forcing, regression", [("elm", "ridge"), ("gbf", "lwr")])
def test_save_load_round_trip(tmp_path, worm, forcing, regression):
    model = DMP("ijspeert", forcing, regression=regression, random_state=0).fit(worm[:3])
    model.save(tmp_path / "m.npz")
    loaded = DMP.load(tmp_path / "m.npz")
    np.testing.assert_array_equal(loaded.open_loop(worm[0].start)[1], model.open_loop(worm[0].start)[1])
    loaded.partial_fit(worm[3:])  # still refinable
    model.partial_fit(worm[3:])
    np.testing.assert_allclose(loaded.coef_, model.coef_, rtol=1e-9, atol=1e-12)


def test_load_rejects_foreign_and_corrupt_files(tmp_path):
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not an mplearn model"):
        DMP.load(tmp_path / "junk.npz")
    from mplearn.elm import ELMRegressor
    ELMRegressor(n_hidden=5, random_state=0).fit(np.arange(10.0)[:, None], np.arange(10.0)).save(tmp_path / "e.npz")
    with pytest.raises(ValueError, match="expected 'DMP'"):
        DMP.load(tmp_path / "e.npz")


@pytest.mark.parametrize("kwargs, needle", [
    ({"system": "schaal"}, "system must be one of"),
    ({"forcing": "rbf"}, "forcing must be one of"),
    ({"forcing": "elm", "regression": "lwr"}, "needs forcing='gbf'"),
    ({"n_basis": 1}, "n_basis must be an integer >= 2"),
    ({"epsilon": -1.0}, "epsilon must be a positive"),
    ({"spatial_transform": "affine"}, "spatial_transform"),
    ({"fit_target": "positions"}, "fit_target must be one of"),
    ({"forcing": "gbf", "regression": "lwr", "fit_target": "trajectory"}, "needs regression='ridge'"),
    ({"fit_settle": -0.5}, "fit_settle must be"),
])
def test_bad_hyperparameters_fail_at_fit(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        DMP(**kwargs).fit(wavy())


def test_bad_inputs_name_the_argument():
    model = DMP("park", "gbf")
    with pytest.raises(ValueError, match="not fitted"):
        model.open_loop()
    with pytest.raises(ValueError, match="empty"):
        model.fit([])
    with pytest.raises(TypeError, match="demos"):
        model.fit([np.zeros((3, 2))])
    with pytest.raises(ValueError, match="same number of dimensions"):
        model.fit([wavy(2), wavy(3)])
    model.fit(wavy())
    with pytest.raises(ValueError, match="start must have shape"):
        model.open_loop(np.zeros(3))
    with pytest.raises(ValueError, match="goal contains NaN"):
        model.open_loop(goal=[np.nan, 0.0])
    with pytest.raises(ValueError, match="duration must be a positive"):
        model.open_loop(duration=-1.0)
    with pytest.raises(ValueError, match="demos have 3 dimensions"):
        model.partial_fit(wavy(3))


def test_step_accepts_a_perturbed_state_and_recovers(worm):
    model = DMP("park", "gbf").fit(worm[0])
    rollout = model.configure(worm[0].start)
    for _ in range(100):
        rollout.step()
    pushed = rollout.u + np.array([5.0, -5.0])
    rollout.step(u=pushed)
    assert rollout.t == pytest.approx(101 * model.dt_)
    _, rest = rollout.open_loop(run_time=2 * model.duration_)
    assert np.linalg.norm(rest[0, -1] - worm[0].goal) < 0.05  # still reaches the goal (mm)


@pytest.mark.parametrize("n_steps, n_starts, n_dims", [(300, 1, 2), (300, 3, 5), (300, 40, 2), (1, 1, 2), (2, 1, 3)])
def test_rollout_on_python_floats_equals_the_batched_numpy_rollout_bit_for_bit(monkeypatch, n_steps, n_starts,
                                                                                n_dims):
    from mplearn.dmp import _transformation
    rng = np.random.default_rng(n_starts)
    u0, v0 = rng.standard_normal((n_starts, n_dims)), rng.standard_normal((n_starts, n_dims))
    q = rng.standard_normal((n_steps, n_starts, n_dims)).cumsum(axis=0)
    args = (u0, v0, q, 0.01, 25.0, 10.0, 1.3)
    scalar = _transformation.integrate(*args)
    monkeypatch.setattr(_transformation, "_SCALAR_SIZE", -1)      # every size on numpy arrays
    batched = _transformation.integrate(*args)
    monkeypatch.setattr(_transformation, "_SCALAR_SIZE", 10**9)   # every size on Python floats
    floats = _transformation.integrate(*args)
    for a, b, c in zip(scalar, batched, floats):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(c, b)


def test_an_unevenly_sampled_demo_is_resampled_before_its_derivatives():
    # a pen path whose events come at uneven times, two of them 0.1 ms apart (as a pad records)
    word = load("words:ab")[0]
    rng = np.random.default_rng(0)
    t = np.sort(np.concatenate([[0.0, word.duration], rng.uniform(0.0, word.duration, 150)]))
    t = np.unique(np.round(t, 6))
    t = np.insert(t, 40, t[40] - 1e-4)
    uneven = Trajectory(t, np.column_stack([np.interp(t, word.t, word.x[:, d]) for d in range(2)]))
    assert np.min(np.diff(uneven.t)) < 2e-4 and not uneven.has_recorded_derivatives
    rmse = DMP(random_state=0).fit([uneven]).rmse([uneven])
    assert rmse < 1.5 * DMP(random_state=0).fit([word]).rmse([word]) + 0.1     # mm; 1.55 mm without resampling
