"""The compact cycle (select at a via-point budget) and the libraries without a cycle it is judged against."""

import copy

import numpy as np
import pytest

from mplearn.bootstrap import (
    STRAIGHT,
    BootstrapLibrary,
    Bootstrapper,
    compare_with_static,
    generate_chunks,
    group_totals,
    one_pass_library,
    path_r2,
    random_cut_library,
    same_size_one_pass,
    three_parabolas,
)
from mplearn.bootstrap._cycle import _stalled, as_paths
from mplearn.bootstrap._dmp import dmp_path
from mplearn.bootstrap._select import select_iteration, straight_budgets
from mplearn.data import load
from mplearn.decompose import Decomposer

TOY = three_parabolas(n_steps=240)
HELLO = load("words:Hello")[0]


def _budget_pmse(model, library, budgets):
    decomposer = model.decomposer_for(library)
    values = []
    for k in budgets[0]:
        decomposer.via_points = k
        values.append(decomposer.fit(TOY).result_.pmse)
    return float(np.mean(values))


def test_budgets_are_fractions_of_the_straight_primitives_via_points():
    model = Bootstrapper(budget=(0.5, 1.0))
    line = Decomposer(BootstrapLibrary().snapshot(), precision=40).fit(TOY).result_.n_via_points
    assert straight_budgets(model, as_paths(TOY)) == [[round(0.5 * line), line]]


def test_compact_cycle_caps_the_library_and_beats_the_straight_primitive_at_the_budget():
    model = Bootstrapper(6, n_primitives=5, patience=None, random_state=0).fit(TOY)
    history = model.history_
    assert len(history) == 6 and len(model.library_) <= 5 and STRAIGHT in model.library_
    assert all(h["n_library_after"] <= 5 and h["n_candidates"] > h["n_library"] for h in history)
    budgets = straight_budgets(model, as_paths(TOY))
    straight = _budget_pmse(model, BootstrapLibrary(), budgets)
    learned = _budget_pmse(model, model.library_, budgets)
    assert learned < straight / 4                              # the pieces it kept pay at the budget
    assert history[-1]["budget_pmse"] < straight / 4


def test_the_kept_primitives_are_the_most_used_at_the_budget():
    model = Bootstrapper(1, n_primitives=1000, random_state=0)
    paths = as_paths(TOY)
    budgets = straight_budgets(model, paths)
    first = BootstrapLibrary()
    select_iteration(model, 1, paths, first, model._record(), np.random.default_rng(0), budgets)
    library = copy.deepcopy(first)
    uncapped, capped = copy.deepcopy(library), copy.deepcopy(library)
    select_iteration(model, 2, paths, uncapped, model._record(), np.random.default_rng(1), budgets)
    small = Bootstrapper(1, n_primitives=4, random_state=0)
    select_iteration(small, 2, paths, capped, small._record(), np.random.default_rng(1), budgets)
    added = {id: uncapped.state[id].usage - (library.state[id].usage if id in library else 0)
             for id in uncapped.ids if id != STRAIGHT}
    assert all(added[id] > 0 for id in added if id not in library)   # unused candidates (life 1 - 1) are gone
    order = sorted(added, key=lambda id: -added[id])          # stable: the library's order breaks ties
    assert capped.ids == [STRAIGHT] + sorted(order[:3], key=uncapped.ids.index)


def test_patience_stops_once_the_objective_stalls():
    assert not _stalled([3.0, 2.0, 1.0], 2)
    assert _stalled([3.0, 2.0, 2.0, 2.5], 2)                   # no value below 2.0 in the last two
    assert not _stalled([3.0, 3.0], 2)                         # not yet `patience` values after a best
    model = Bootstrapper(50, patience=2, random_state=0).fit(TOY)
    objective = [h["budget_pmse"] for h in model.history_]
    assert len(objective) < 50 and _stalled(objective, 2) and not _stalled(objective[:-1], 2)


@pytest.mark.parametrize("params, message", [({"n_primitives": 1}, "n_primitives"), ({"budget": ()}, "budget"),
                                             ({"budget": (0.5, -1)}, "budget"), ({"patience": 0}, "patience"),
                                             ({"strategy": "bogus"}, "strategy")])
def test_impossible_compact_parameters_are_refused(params, message):
    with pytest.raises(ValueError, match=message):
        Bootstrapper(1, **params).fit(TOY)


def test_one_pass_library_encodes_every_chunk_of_mjm51s_segmentation_once():
    model = Bootstrapper()
    chunks, _ = generate_chunks(model.decompose(HELLO, "mjm51")[0], source="demonstration")
    library = one_pass_library(HELLO, random_state=0)
    assert len(library) == len(chunks) + 1 and library.ids[0] == STRAIGHT
    for id, chunk in zip(library.ids[1:], chunks):
        dmp = library.dmps[id]
        np.testing.assert_allclose(library.primitives[id].path, dmp_path(dmp))
        assert path_r2(library.primitives[id].path, chunk) > 0.9        # each DMP is its chunk
    sample = one_pass_library(HELLO, 10, random_state=0)
    assert len(sample) == 10
    assert sample.primitives.stacked(50).shape == (10, 50, 2)


def test_random_cuts_cut_as_many_chunks_at_other_points():
    one_pass = one_pass_library(HELLO, random_state=0)
    cuts = random_cut_library(HELLO, random_state=0)
    assert abs(len(cuts) - len(one_pass)) <= 2                 # as many cuts (zero-chord chunks skipped)
    assert len(random_cut_library(HELLO, 7, random_state=1)) == 7
    again = random_cut_library(HELLO, 7, random_state=1)
    np.testing.assert_array_equal(again.primitives.stacked(30), random_cut_library(HELLO, 7, random_state=1)
                                  .primitives.stacked(30))


@pytest.mark.parametrize("size", [1, 2.5, True])
def test_baseline_sizes_are_checked(size):
    with pytest.raises(ValueError, match="size"):
        one_pass_library(HELLO, size)


def test_a_baseline_equal_to_the_learned_library_compares_as_one():
    model = Bootstrapper(2, random_state=0).fit(TOY)
    row = compare_with_static(model, [model.library_], [TOY], baselines={"same": [model.library_.copy()]})
    assert row["pmse_ratio_same"] == pytest.approx(1.0)
    assert row["equal_via_points"]["pmse_ratio_same"] == pytest.approx(1.0)
    assert row["baselines"]["same"]["n_via_points"] == row["n_via_points"]
    others = same_size_one_pass([TOY], [model.library_], model, seeds=[3])
    assert len(others[0]) == min(len(model.library_), len(one_pass_library(TOY)))    # all chunks, when fewer
    row = compare_with_static(model, [model.library_], [TOY], baselines={"one_pass": others})
    assert row["equal_via_points"]["pmse_ratio_one_pass"] == pytest.approx(
        row["equal_via_points"]["pmse"] / row["equal_via_points"]["baselines"]["one_pass"]["pmse"])


def test_group_totals_are_geometric_means_and_counts():
    def row(ratio, equal_ratio, wins):
        return {"pmse_ratio_mjm51": ratio, "n_via_points": 3.0, "static": {"mjm51": {"n_via_points": 4.0}},
                "wins": wins, "equal_via_points": {"pmse_ratio_mjm51": equal_ratio, "pmse_ratio_one_pass": 0.5,
                                                   "via_points": 4.0, "wins": equal_ratio <= 1}}
    rows = {"a": row(0.25, 0.5, True), "b": row(4.0, 2.0, False), "c": row(1.0, 1.0, True)}
    totals = group_totals(rows, {"first": ["a", "b"], "none": [], "all": ["a", "b", "c"]})
    assert set(totals) == {"first", "all"}
    assert totals["first"]["pmse_ratio_mjm51"] == pytest.approx(1.0)
    assert totals["first"]["equal_via_points"]["pmse_ratio_mjm51"] == pytest.approx(1.0)
    assert totals["all"]["equal_via_points"]["pmse_ratio_one_pass"] == pytest.approx(0.5)
    assert totals["all"]["n_wins"] == 2 and totals["all"]["equal_via_points"]["n_wins"] == 2


def test_one_runs_decompositions_on_a_dask_cluster_equal_serial():
    distributed = pytest.importorskip("dask.distributed")
    serial = Bootstrapper(2, random_state=0).fit(TOY)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        on_dask = Bootstrapper(2, random_state=0).fit(TOY, scheduler=cluster.scheduler_address)
    assert on_dask.library_.ids == serial.library_.ids        # the same primitives kept, in order
    for on_workers, here in zip(on_dask.history_, serial.history_):
        for key, value in here.items():                       # to rounding (worker threads' BLAS)
            assert on_workers[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key


def test_an_unreachable_scheduler_is_one_clear_error():
    with pytest.raises(ValueError, match="cannot reach the Dask scheduler"):
        Bootstrapper(1).fit(TOY, scheduler="tcp://127.0.0.1:9")
