"""The bootstrapping cycle of Ch. 8: chunks, R^2 assignment, learning, consolidation."""

import numpy as np
import pytest

from mplearn.bootstrap import (
    STRAIGHT,
    BootstrapLibrary,
    Bootstrapper,
    assign_chunks,
    bootstrap,
    generate_chunks,
    path_r2,
    r2_scores,
    run_trials,
    three_parabolas,
)
from mplearn.bootstrap._dmp import dmp_path, primitive_dmp, train
from mplearn.decompose import Decomposer, minimum_jerk_curve
from mplearn.trajectory import cumulative_arc_length

TOY = three_parabolas(n_steps=240)


@pytest.fixture(scope="module")
def toy_run():
    return bootstrap(TOY, iterations=6, random_state=0)


def _straight_decomposition():
    library = BootstrapLibrary().snapshot()
    return Decomposer(library, precision=40).fit(TOY).result_


def test_chunks_are_every_primitive_and_every_pair():
    result = _straight_decomposition()
    chunks, skipped = generate_chunks(result)
    J = result.n_segments
    assert J > 3 and skipped == 0
    assert len(chunks) == 2 * J - 1                       # N = 2J - 1 (Sec. 8.2.1)
    for chunk in chunks:
        np.testing.assert_allclose(chunk[0], [0, 0], atol=1e-12)
        np.testing.assert_allclose(chunk[-1], [1, 0], atol=1e-12)


def test_demonstration_chunks_follow_the_demonstration_not_the_straight_lines():
    result = _straight_decomposition()
    from_demo, _ = generate_chunks(result, source="demonstration")
    from_repro, _ = generate_chunks(result)
    assert len(from_demo) == len(from_repro) == 2 * result.n_segments - 1
    # A single straight primitive normalises to the chord itself; the demonstration
    # between the same segmentation points bends away from it.
    assert np.max(np.abs(from_repro[0][:, 1])) < 1e-12
    assert np.max(np.abs(from_demo[0][:, 1])) > 0.01
    np.testing.assert_allclose(from_demo[0][[0, -1]], [[0, 0], [1, 0]], atol=1e-12)
    with pytest.raises(ValueError, match="source"):
        generate_chunks(result, source="demo")


def test_chunk_normalisation_keeps_length_ratio_and_angle():
    result = _straight_decomposition()
    chunks, _ = generate_chunks(result, n_points=50)
    a, b = result.segments[0], result.segments[1]
    pair = chunks[result.n_segments]                      # first pair: segments 0 and 1
    first, second = pair[:50], pair[49:]
    ratio = cumulative_arc_length(second)[-1] / cumulative_arc_length(first)[-1]
    assert ratio == pytest.approx(b.scale / a.scale, rel=1e-6)
    d1, d2 = first[-1] - first[0], second[-1] - second[0]
    turn = np.arctan2(d1[0] * d2[1] - d1[1] * d2[0], d1 @ d2)
    assert turn == pytest.approx(np.angle(np.exp(1j * (b.angle - a.angle))), abs=1e-9)


def test_r2_is_one_for_a_perfect_match_and_falls_with_the_difference():
    arc = minimum_jerk_curve(0.5, 0.3, 100)
    assert path_r2(arc, arc) == pytest.approx(1.0)
    values = [path_r2(arc, minimum_jerk_curve(0.5, h, 100)) for h in (0.28, 0.2, -0.3)]
    assert 1.0 > values[0] > values[1] > values[2]
    assert r2_scores(np.stack([arc, arc[::-1]]), arc)[0] == pytest.approx(1.0)


def test_assignment_threshold_refines_similar_and_creates_new():
    line = np.column_stack([np.linspace(0, 1, 100), np.zeros(100)])
    near = minimum_jerk_curve(0.5, 0.02, 100)             # nearly straight: R^2 > 0.98
    arch = minimum_jerk_curve(0.5, 0.4, 100)
    assert path_r2(line, near) >= 0.98 > path_r2(line, arch)
    labels, scores = assign_chunks([near, arch, minimum_jerk_curve(0.5, 0.39, 100)], line[None], theta=0.98)
    assert labels == [0, 1, 1]                            # refine; new candidate; joins the candidate
    labels, _ = assign_chunks([near], line[None], theta=0.9999)
    assert labels == [1]                                  # a stricter threshold creates a new one
    with pytest.raises(ValueError, match="theta"):
        assign_chunks([near], line[None], theta=1.0)


def test_assignment_scores_are_r2_scores_against_every_representative_so_far():
    # the incremental assignment (denominators kept per representative) against the
    # definition: each chunk scored by r2_scores on the stacked representatives
    from mplearn.trajectory import arc_length_path
    rng = np.random.default_rng(3)
    library = np.stack([arc_length_path(minimum_jerk_curve(0.5, h, 60), 100) for h in (0.0, 0.3)])
    chunks = [minimum_jerk_curve(rng.uniform(0.2, 0.8), rng.uniform(-0.5, 0.5), int(rng.integers(30, 90)))
              for _ in range(25)]
    labels, scores = assign_chunks(chunks, library, theta=0.95)
    reps = list(library)
    for chunk, label, score in zip(chunks, labels, scores):
        path = arc_length_path(chunk, 100)
        r2 = r2_scores(np.stack(reps), path)
        assert score == r2.max()                          # bit for bit
        if label == len(reps):
            reps.append(path)
        else:
            assert label == int(np.argmax(r2)) and score >= 0.95
    assert len(reps) > len(library)                       # some chunks made new candidates


def test_library_grows_from_one_straight_primitive_and_compresses(toy_run):
    history = toy_run.history
    assert history[0]["n_library"] == 1 and history[0]["n_distinct"] == 1
    assert max(h["n_library"] for h in history[1:]) > 3
    assert STRAIGHT in toy_run.library
    # the learned primitives need far fewer segments than the straight line ...
    assert history[-1]["n_via_points"] <= history[0]["n_via_points"] / 2
    assert toy_run.n_via_points <= history[0]["n_via_points"] / 2
    # ... at an accuracy bounded by the primitive thickness (error margin 0.025)
    size = np.ptp(TOY.x, axis=0).min()
    assert all(h["rmse"] < 2 * 0.025 * size for h in history)
    assert toy_run.pmse > 0 and toy_run.summary()["n_library"] == len(toy_run.library)


def test_same_seed_same_result_and_different_seed_differs(toy_run):
    again = bootstrap(TOY, iterations=6, random_state=0)
    assert again.history == toy_run.history
    other = bootstrap(TOY, iterations=6, random_state=1)
    assert other.history != toy_run.history


def test_life_counter_deletes_unused_primitives_but_never_the_straight_one():
    library = BootstrapLibrary()
    zigzag = np.column_stack([np.linspace(0, 1, 9), [0, .5, -.5, .5, -.5, .5, -.5, .5, 0]])
    dmp = train(primitive_dmp(dict(input_scaling=1, bias_scaling=1, n_hidden=15, stiffness=20,
                                   regularization=1e-10), 0), [zigzag], 200, refine=False)
    library.set("junk", dmp_path(dmp), dmp)
    library.state["junk"].life = 1
    library.state[STRAIGHT].life = 0                      # would be deleted, were it not straight
    model = Bootstrapper(1, random_state=0)
    used = {segment.primitive for segment in model.decompose(TOY, library)[0].segments}   # step (1)
    assert "junk" not in used
    assert used == {STRAIGHT}                             # the zigzag fits no part of the toy
    model.fit(TOY, library=library)
    assert "junk" not in model.library_                   # unused -> life 0 < 1 -> deleted
    states = {row["id"]: row for row in model.library_.table()}
    assert states[STRAIGHT]["life"] == 1 and states[STRAIGHT]["age"] == 1     # used: 0 + 1
    with pytest.raises(ValueError, match="never deleted"):
        model.library_.remove(STRAIGHT)


def test_life_counter_rule_of_sec_8_2_3():
    # gamma + 1 when used, gamma - 1 when not, deleted when gamma < 1, never the straight one
    library = BootstrapLibrary()
    for id in ("kept", "dies", "lives_on", "fresh"):
        library.set(id, np.column_stack([np.linspace(0, 1, 5), np.zeros(5)]), None)
    lives = {STRAIGHT: 0, "kept": 1, "dies": 1, "lives_on": 3, "fresh": 1}
    for id, life in lives.items():
        library.state[id].life = life
    seen = [STRAIGHT, "kept", "dies", "lives_on"]             # "fresh" was created after step (1)
    deleted = library.consolidate(seen, {"kept": 2})
    assert deleted == ["dies"]                                # 1 - 1 = 0 < 1
    after = {row["id"]: row for row in library.table()}
    assert after["kept"]["life"] == 2 and after["kept"]["usage"] == 2
    assert after["lives_on"]["life"] == 2                     # unused but 3 - 1 >= 1
    assert after[STRAIGHT]["life"] == -1                      # below 1, and still there
    assert after["fresh"]["life"] == 1 and after["fresh"]["age"] == 0
    assert all(after[id]["age"] == 1 for id in (STRAIGHT, "kept", "lives_on"))


def test_save_load_round_trip(toy_run, tmp_path):
    file = tmp_path / "library.npz"
    toy_run.library.save(file)
    loaded = BootstrapLibrary.load(file)
    assert loaded.ids == toy_run.library.ids
    assert loaded.table() == toy_run.library.table()
    for id in loaded.ids:
        np.testing.assert_array_equal(loaded.primitives[id].path, toy_run.library.primitives[id].path)
        if id != STRAIGHT:
            np.testing.assert_allclose(dmp_path(loaded.dmps[id]), loaded.primitives[id].path, atol=1e-9)
    model = Bootstrapper(1)
    assert model.decompose(TOY, loaded)[0].pmse == pytest.approx(model.decompose(TOY, toy_run.library)[0].pmse)
    Bootstrapper(1, random_state=3).fit(TOY, library=loaded)          # can learn on
    (tmp_path / "bad.npz").write_bytes(b"not a library")
    with pytest.raises(ValueError, match="not an mplearn model"):
        BootstrapLibrary.load(tmp_path / "bad.npz")


def test_trials_in_parallel_equal_serial():
    serial = run_trials(TOY, [0, 1], iterations=2, n_jobs=1)
    parallel = run_trials(TOY, [0, 1], iterations=2, n_jobs=2)
    assert [r.history for r in parallel] == [r.history for r in serial]
    assert [r.library.ids for r in parallel] == [r.library.ids for r in serial]


def test_trials_on_a_dask_scheduler_equal_serial():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        on_dask = run_trials(TOY, [0], iterations=2, scheduler=cluster.scheduler_address)
    serial = run_trials(TOY, [0], iterations=2, n_jobs=1)[0].history
    # the same trial to rounding, not bit for bit: a worker thread's BLAS calls may run on
    # OpenBLAS's own thread count (it ignores a count set from a thread other than the first),
    # and its sums round differently (rmse 1e-14 apart on 2 AMD cores)
    assert [sorted(step) for step in on_dask[0].history] == [sorted(step) for step in serial]
    for on_worker, here in zip(on_dask[0].history, serial):
        for key, value in here.items():
            assert on_worker[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key


@pytest.mark.parametrize("X, message", [
    (np.zeros((10, 2)), "path length zero"),
    (np.full((10, 2), np.nan), "NaN"),
    (np.ones((10, 3)), "2-D"),
    (np.array([[0.0, 0.0], [1.0, 1.0]]), "at least 3"),
    ("words:Hello", "Trajectory"),
])
def test_bad_demonstrations_are_refused(X, message):
    with pytest.raises((ValueError, TypeError), match=message):
        bootstrap(X, iterations=1)


@pytest.mark.parametrize("params, message", [
    ({"theta": 1.2}, "theta"), ({"life": 0}, "life"), ({"iterations": -1}, "iterations"),
    ({"n_hidden": 1}, "n_hidden"), ({"fit_target": "positions"}, "fit_target"),
    ({"decomposer": "mjm51"}, "decomposer must be"), ({"decomposer": Decomposer(reach=-1)}, "reach"),
])
def test_impossible_parameters_are_refused(params, message):
    params = dict(params)
    iterations = params.pop("iterations", 1)
    with pytest.raises((ValueError, TypeError), match=message):
        bootstrap(TOY, iterations=iterations, **params)


def test_trajectory_fit_target_reaches_every_learned_primitive(tmp_path):
    result = bootstrap(TOY, iterations=3, random_state=0, fit_target="trajectory")
    assert result.params["fit_target"] == "trajectory"
    learned = [id for id in result.library.ids if id != STRAIGHT]
    assert learned
    for id in learned:
        dmp = result.library.dmps[id]
        assert (dmp.fit_target, dmp.fit_settle) == ("trajectory", 0.5)  # the settle of dmp_path
        np.testing.assert_allclose(dmp_path(dmp), result.library.primitives[id].path, atol=1e-9)
    result.library.save(tmp_path / "library.npz")
    loaded = BootstrapLibrary.load(tmp_path / "library.npz")
    assert all(loaded.dmps[id].fit_target == "trajectory" for id in learned)


def test_polish_refits_each_used_primitive_to_the_pieces_it_explains():
    from mplearn.bootstrap import demonstrated_pieces, polish
    from mplearn.decompose import normalize_path
    model = Bootstrapper(4, polish_rounds=0, random_state=2)
    model.fit(TOY)
    library = model.library_.copy()
    before = model.decompose(TOY, library)[0]
    pieces = {}
    for segment, piece in zip(before.segments, demonstrated_pieces(before)):
        pieces.setdefault(segment.primitive, []).append(normalize_path(piece))
    polish(model, [TOY.x], library, model.get_params(), 1, np.random.default_rng(0))
    single = [id for id, found in pieces.items() if id != STRAIGHT and len(found) == 1]
    assert single, "the toy decomposition should place some learned primitive exactly once"
    for id in single:
        assert path_r2(library.primitives[id].path, pieces[id][0]) > 0.99
        assert path_r2(library.primitives[id].path, pieces[id][0]) >= path_r2(model.library_.primitives[id].path,
                                                                               pieces[id][0])
    assert library.primitives[STRAIGHT].path.tolist() == model.library_.primitives[STRAIGHT].path.tolist()


def test_learned_library_is_a_primitive_library_for_decompose(toy_run, tmp_path):
    from mplearn.decompose import PrimitiveLibrary, compare_libraries, decompose, load_library
    file = tmp_path / "learned.npz"
    toy_run.library.save(file)
    plain = PrimitiveLibrary.load(file)
    assert plain.ids == toy_run.library.ids and plain.precision == toy_run.library.primitives.precision
    assert plain[STRAIGHT].metadata["usage"] == toy_run.library.state[STRAIGHT].usage
    direct = decompose(TOY, library=toy_run.library)
    assert direct.pmse == pytest.approx(decompose(TOY, library=str(file)).pmse)
    assert direct.pmse == pytest.approx(toy_run.pmse)
    rows = compare_libraries([TOY], [load_library(file), "mjm51"])
    assert [row["settings"]["precision"] for row in rows] == [40.0, 40.0]     # the first library's
    plain.save(tmp_path / "plain.npz")
    with pytest.raises(ValueError, match="without DMPs"):
        BootstrapLibrary.load(tmp_path / "plain.npz")


def test_decomposition_reports_its_settings():
    result = Decomposer("mjm7", max_error=0.025, reach=1).fit(TOY).result_
    assert result.settings["stop_rule"] == "max_error" and result.settings["max_error"] == 0.025
    assert result.settings["precision"] == 20.0 and result.settings["reach"] == 1
    assert result.to_dict()["stop_rule"] == "max_error"
    assert Decomposer("mjm51").fit(TOY).result_.settings["stop_rule"] == "intersection"


def test_the_decomposer_is_a_sub_estimator_whose_settings_the_cycle_measures_under():
    from sklearn.base import clone

    from mplearn.bootstrap import margin_decomposer
    default = Bootstrapper(1, polish_rounds=0, random_state=0)
    assert default.get_params()["decomposer"] is None
    assert default.precision == 40.0 == margin_decomposer().precision
    model = Bootstrapper(1, decomposer=margin_decomposer(0.05, stop_rule="max_error", reach=1), polish_rounds=0,
                         random_state=0)
    assert model.get_params()["decomposer__reach"] == 1 and model.get_params()["decomposer__precision"] == 20.0
    copy = clone(model).set_params(decomposer__precision=25.0)
    assert copy.decomposer is not model.decomposer and model.decomposer.precision == 20.0
    result = copy.fit(TOY).result_
    settings = result.decompositions[0].settings
    assert (settings["precision"], settings["stop_rule"], settings["reach"]) == (25.0, "max_error", 1)
    assert settings["max_error"] == 0.05 and result.library.primitives.precision == 25.0
    assert result.params["decomposer"]["precision"] == 25.0 and "library" not in result.params["decomposer"]
    assert copy.decomposer.library == "mjm51"               # the template's library is replaced, not changed
    unset = Bootstrapper(1, decomposer=Decomposer(), polish_rounds=0)
    assert unset.precision == 40.0 and unset.decomposer_for("mjm7").settings()["precision"] == 40.0


@pytest.mark.parametrize("args, message", [((0.0,), "error_margin"), ((0.02, "budget"), "stop_rule")])
def test_margin_decomposer_refuses_impossible_settings(args, message):
    from mplearn.bootstrap import margin_decomposer
    with pytest.raises(ValueError, match=message):
        margin_decomposer(*args)


def test_trial_summary_is_one_trials_values_or_the_mean_and_deviation_of_several(toy_run):
    from mplearn.bootstrap import trial_history, trial_summary
    one = trial_summary([toy_run])
    assert one["pmse"] == toy_run.pmse and one["n_library"] == len(toy_run.library) and one["pmse_std"] == 0
    assert one["history"][2]["n_used"] == toy_run.history[2]["n_used"] and "n_used_std" not in one["history"][2]
    other = bootstrap(TOY, iterations=6, random_state=1, polish_rounds=0)
    two = trial_summary([toy_run, other])
    assert two["pmse"] == pytest.approx((toy_run.pmse + other.pmse) / 2)
    assert two["pmse_std"] == pytest.approx(abs(toy_run.pmse - other.pmse) / 2)
    third = two["history"][2]
    assert third["n_used"] == pytest.approx((toy_run.history[2]["n_used"] + other.history[2]["n_used"]) / 2)
    assert [e["iteration"] for e in two["history"]] == list(range(1, 7))
    assert trial_history([toy_run, toy_run])[1]["rmse_std"] == 0.0
    with pytest.raises(ValueError, match="at least one"):
        trial_summary([])
