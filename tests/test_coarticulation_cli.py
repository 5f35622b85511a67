"""``mplearn coarticulate``."""

import json

import pytest


def test_json_fields(cli):
    status, out, err = cli("coarticulate", "--via", "0.651,-0.4276", "--encoding", "elm",
                           "--epochs", "5", "--noise", "0.005", "--rollouts", "4", "--seed", "1", "--json")
    assert status == 0, err
    report = json.loads(out)  # exactly one JSON object
    assert {"r2_min_jerk", "target_distance", "via_timing", "seconds", "history"} <= set(report)
    assert len(report["history"]) == 6 and report["history"][-1]["epoch"] == 5
    assert report["r2_min_jerk"] == report["history"][-1]["r2_min_jerk"] > 0.9
    assert len(report["via_timing"]) == 1 and 0 < report["via_timing"][0] < 1
    assert report["rollouts"] == 4 and report["encoding"] == "elm"


def test_expected_loop_json_has_the_same_fields(cli):
    status, out, err = cli("coarticulate", "--via", "0.651,-0.4276", "--epochs", "4", "--loop", "expected",
                           "--rollouts", "3", "--samples", "2", "--seed", "0", "--json")
    assert status == 0, err
    report = json.loads(out)
    assert report["rollouts"] == 3
    assert {"r2_min_jerk", "target_distance", "via_timing", "seconds", "history"} <= set(report)
    assert report["loop"] == "expected" and report["noise"] == 0.3 and len(report["history"]) == 5
    assert report["history"][-1]["cost"] >= 0
    # --settle reaches the loop: the same run (seed) scores its candidates differently
    status, out, err = cli("coarticulate", "--via", "0.651,-0.4276", "--epochs", "4", "--loop", "expected",
                           "--rollouts", "3", "--samples", "2", "--seed", "0", "--settle", "1", "--json")
    assert status == 0, err
    heavier = json.loads(out)
    assert heavier["settle"] == 1 and report["settle"] == pytest.approx(0.2)
    assert heavier["history"][1]["cost"] != pytest.approx(report["history"][1]["cost"], rel=1e-3)
    # without --rollouts each loop takes its own default: 20 candidates (expected), 10 roll-outs (text)
    for loop, rollouts in (("expected", 20), ("text", 10)):
        status, out, err = cli("coarticulate", "--via", "0.651,-0.4276", "--epochs", "1", "--loop", loop, "--json")
        assert status == 0, err
        assert json.loads(out)["rollouts"] == rollouts


def test_two_via_points_text_output(cli):
    status, out, _ = cli("coarticulate", "--via", "0.5,0.5", "--via", "1,0", "--goal", "0.5,-0.5",
                         "--encoding", "gbf", "--epochs", "2")
    assert status == 0 and "GBF DMP" in out and "R^2 to minimum jerk" in out


@pytest.mark.parametrize("argv, needle", [
    (("--via", "nan,0.2"), "--via must be two finite numbers"),
    (("--via", "1"), "--via must be two finite numbers"),
    (("--via", "1,1", "--epochs", "0"), "must be at least 1, got 0"),
    (("--via", "1,1", "--noise", "-0.1"), "noise (sigma) must be a number from 0 to 1000"),
    (("--via", "1,1", "--encoding", "rbf"), "encoding must be one of"),
    (("--via", "1,1", "--rollouts", "0"), "--rollouts"),
    (("--via", "1,1", "--loop", "pi2"), "--loop must be one of"),
    (("--via", "1,1", "--loop", "expected", "--samples", "0"), "--samples"),
    (("--via", "1,1", "--settle", "-1"), "settle must be a number from 0 to 1000"),
    (("--via", "1,1", "--settle", "1e308"), "settle must be a number from 0 to 1000"),
    (("--via", "1,1", "--noise", "1e308"), "noise (sigma) must be a number from 0 to 1000"),
    (("--via", "1,1", "--samples", "99999999999999999999"), "above the limit"),
    (("--via", "1,1", "--start", "1e308,0"), "--start must be two finite numbers X,Y within"),
])
def test_bad_input_is_one_line_and_exit_2(cli, argv, needle):
    status, out, err = cli("coarticulate", *argv, "--json")
    assert status == 2 and out == ""
    assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
