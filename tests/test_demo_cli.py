"""``mplearn demo --quick``: the main job end to end (its own file, so that the test runner can give
this long test a worker of its own)."""

import json

import pytest


def test_demo_quick_writes_pictures_and_a_summary(cli, tmp_path):
    status, out, _ = cli("demo", "--quick", "--out", str(tmp_path), "--json")
    assert status == 0
    summary = json.loads(out)
    assert summary["history"][0]["n_library"] == 1 and summary["n_library"] > 1
    trained = [row for row in summary["words"] if row["trained"]]
    unseen = [row for row in summary["words"] if not row["trained"]]
    assert [row["word"] for row in trained] == summary["train"]
    assert len(unseen) == len(summary["test"]) + len(summary["test_lasa"]) and summary["test_lasa"]
    # the learned library needs fewer via points than the straight primitive it grew from
    assert sum(row["n_via_points"] for row in trained) < summary["before"]["n_via_points"]
    for row in summary["words"]:        # every learned number beside mjm51's, under the same settings
        assert row["pmse_ratio_mjm51"] == pytest.approx(row["pmse"] / row["static"]["mjm51"]["pmse"])
    assert summary["training"]["n_wins"] == sum(row["wins"] for row in trained)
    for row in summary["words"]:        # at equal via points: mjm51's count under the cycle's rule, for all
        equal = row["equal_via_points"]
        assert equal["via_points"] == row["static"]["mjm51"]["n_via_points"]
        assert equal["n_via_points"] <= equal["via_points"] and equal["static"]["mjm51"]["n_via_points"] <= equal["via_points"]
    words = [row for row in unseen if row["word"] in summary["test"]]
    assert summary["unseen"]["equal_via_points"]["n_wins"] == sum(row["equal_via_points"]["wins"] for row in words)
    assert summary["lasa"]["n"] == len(summary["test_lasa"])
    for row in summary["words"]:        # the library without a cycle, of the learned library's size, beside it
        equal = row["equal_via_points"]
        assert equal["pmse_ratio_one_pass"] == pytest.approx(equal["pmse"] / equal["baselines"]["one_pass"]["pmse"])
    assert summary["n_baseline"] == summary["n_library"]
    assert summary["settings"]["precision"] == 40 and summary["settings"]["stop_rule"] == "intersection"
    assert set(summary["pictures"]) == {"library", "decompositions", "learning_curves", "payoff"}
    assert all((tmp_path / name).read_bytes()[:4] == b"\x89PNG" for name in summary["pictures"].values())
    assert "<img" in (tmp_path / "report.html").read_text()
    assert json.loads((tmp_path / "summary.json").read_text()) == summary
