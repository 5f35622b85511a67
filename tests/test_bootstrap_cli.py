"""``mplearn bootstrap``: the JSON contract and clear errors."""

import json

import numpy as np
import pytest

from mplearn.bootstrap import BootstrapLibrary, three_parabolas


@pytest.fixture(scope="module")
def toy_csv(tmp_path_factory):
    toy = three_parabolas(n_steps=240)
    path = tmp_path_factory.mktemp("data") / "toy.csv"
    rows = np.column_stack([toy.t, toy.x])
    np.savetxt(path, rows, delimiter=",", header="t,x,y", comments="")
    return f"file:{path}"


def test_bootstrap_json_has_the_contract_fields(cli, tmp_path, toy_csv):
    status, out, err = cli("bootstrap", "--data", toy_csv, "--iterations", "3", "--seed", "2",
                           "--test", toy_csv, "--out", str(tmp_path), "--json")
    assert status == 0, err
    document = json.loads(out)
    assert {"history", "pmse", "n_via_points", "n_library", "seconds", "test"} <= set(document)
    assert [h["iteration"] for h in document["history"]] == [1, 2, 3]
    assert all({"iteration", "n_library", "n_used", "rmse"} <= set(h) for h in document["history"])
    assert document["history"][0]["n_library"] == 1
    assert document["test"][0]["uri"] == toy_csv and document["test"][0]["rmse"] > 0
    assert len(BootstrapLibrary.load(tmp_path / "library.npz")) == document["n_library"]
    assert json.loads((tmp_path / "bootstrap.json").read_text())["pmse"] == document["pmse"]


def test_bootstrap_trials_report_means_under_the_given_precision(cli, toy_csv):
    status, out, err = cli("bootstrap", "--data", toy_csv, "--iterations", "2", "--trials", "2",
                           "--jobs", "1", "--precision", "20", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert document["trials"] == 2 and len(document["trial_results"]) == 2
    assert "rmse_std" in document["history"][0]
    assert document["precision"] == 20 and document["params"]["decomposer"]["precision"] == 20


@pytest.mark.parametrize("extra", [["--iterations", "0"], ["--theta", "1.5"], ["--trials", "0"],
                                   ["--life", "0"], ["--precision", "-1"], ["--precision", "0.5"], ["--n-primitives", "1"]])
def test_bad_options_give_one_line_and_status_2(cli, toy_csv, extra):
    status, out, err = cli("bootstrap", "--data", toy_csv, *extra, "--json")
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1


def test_unknown_data_gives_one_line_and_status_2(cli):
    status, out, err = cli("bootstrap", "--data", "nonsense:thing", "--json")
    assert status == 2 and len(err.strip().splitlines()) == 1


def test_learned_library_round_trips_through_decompose_and_library_show(cli, tmp_path, toy_csv):
    status, out, err = cli("bootstrap", "--data", toy_csv, "--iterations", "3", "--seed", "1",
                           "--out", str(tmp_path), "--json", "--quiet")
    assert status == 0, err
    learned = json.loads(out)
    assert learned["precision"] == 40 and learned["stop_rule"] in ("intersection", "max_error")
    assert set(learned["static"]) == {"mjm7", "mjm51"}
    library = tmp_path / "library.npz"
    status, out, err = cli("decompose", "--data", toy_csv, "--library", library, "--compare", "mjm51", "--json")
    assert status == 0, err
    decomposed = json.loads(out)
    # the saved library decomposes at the precision it was learned at, and gives the same result
    assert decomposed["precision"] == learned["precision"]
    assert decomposed["stop_rule"] == learned["stop_rule"]
    assert np.isclose(decomposed["pmse"], learned["pmse"])
    assert decomposed["n_via_points"] == learned["n_via_points"]
    compared = decomposed["compare"][0]
    assert compared["library"] == "mjm51" and compared["settings"]["precision"] == decomposed["precision"]
    assert np.isclose(compared["pmse"], learned["static"]["mjm51"]["pmse"])
    equal = learned["equal_via_points"]
    status, out, err = cli("decompose", "--data", toy_csv, "--library", library, "--compare", "mjm51",
                           "--via-points", str(int(equal["via_points"])), "--json")
    assert status == 0, err
    budgeted = json.loads(out)
    # at equal via points: the budget is mjm51's count under the cycle's rule, for both libraries
    assert equal["via_points"] == learned["static"]["mjm51"]["n_via_points"]
    assert budgeted["stop_rule"] == "via_points" and budgeted["n_via_points"] <= equal["via_points"]
    assert np.isclose(budgeted["pmse"], equal["pmse"])
    assert np.isclose(budgeted["compare"][0]["pmse"], equal["static"]["mjm51"]["pmse"])
    status, out, err = cli("library", "show", library, "--json", "--plot", tmp_path / "lib.png")
    assert status == 0, err
    shown = json.loads(out)
    assert shown["n_primitives"] == learned["n_library"] == len(shown["primitives"])
    assert shown["primitives"][0]["id"] == "line"
    assert all({"usage", "age", "life"} <= set(row) for row in shown["primitives"])
    assert (tmp_path / "lib.png").stat().st_size > 0


def test_bootstrap_learns_from_several_data_uris(cli, toy_csv):
    status, out, err = cli("bootstrap", "--data", toy_csv, "--data", "words:lo", "--iterations", "2",
                           "--json", "--quiet")
    assert status == 0, err
    document = json.loads(out)
    assert document["uri"] == [toy_csv, "words:lo"]


@pytest.mark.parametrize("extra", [["--iterations", "99999999999999999999"], ["--cycle", "fancy"],
                                   ["--chunks", "elsewhere"]])
def test_unbounded_or_unknown_options_fail_at_once(cli, toy_csv, extra):
    status, out, err = cli("bootstrap", "--data", toy_csv, *extra, "--json")
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1


def test_out_that_is_a_file_fails_before_the_work(cli, tmp_path, toy_csv):
    blocker = tmp_path / "taken"
    blocker.write_text("not a folder")
    status, out, err = cli("bootstrap", "--data", toy_csv, "--out", blocker, "--json")
    assert status == 2 and "expected a folder" in err
    assert blocker.read_text() == "not a folder"


def test_progress_off_a_terminal_prints_plain_lines(capsys):
    import time

    from mplearn.cli._common import PlainProgress, progress
    assert isinstance(progress(False), PlainProgress)            # pytest's stderr is no terminal
    with PlainProgress(interval=3600.0) as bar:                  # only the completion is printed
        task = bar.add_task("trials", total=2)
        bar.advance(task)
        bar.advance(task)
    assert [line.split(",")[0] for line in capsys.readouterr().err.strip().splitlines()] == ["trials: 2/2"]
    with PlainProgress(interval=0.05) as bar:                    # lines keep coming during a long step
        task = bar.add_task("long", total=3)
        bar.advance(task)
        time.sleep(0.18)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) >= 2 and all(line.startswith("long: 1/3") for line in lines)


def test_heartbeat_says_a_long_step_is_still_working(capsys):
    import time

    from mplearn.cli._common import heartbeat
    with heartbeat("fit", interval=0.05):
        time.sleep(0.18)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) >= 2 and all(line.startswith("fit: still working") for line in lines)
    with heartbeat("fit", quiet=True, interval=0.01):
        time.sleep(0.05)
    assert capsys.readouterr().err == ""


def test_bootstrap_reports_the_one_pass_library_and_the_groups(cli, toy_csv):
    status, out, err = cli("bootstrap", "--data", toy_csv, "--iterations", "2", "--test", "words:dog",
                           "--test", "lasa:Sshape", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert set(document["groups"]) == {"training", "unseen", "lasa"}
    assert document["groups"]["lasa"]["n"] == 1 and document["groups"]["unseen"]["n"] == 1
    sshape = next(row for row in document["test"] if row["uri"] == "lasa:Sshape")["equal_via_points"]
    assert document["groups"]["lasa"]["equal_via_points"]["pmse_ratio_one_pass"] == pytest.approx(
        sshape["pmse"] / sshape["baselines"]["one_pass"]["pmse"])
    assert set(document["baselines"]) == {"one_pass"} and document["params"]["strategy"] == "select"
