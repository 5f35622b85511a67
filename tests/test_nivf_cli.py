"""``mplearn nivf fit`` / ``plot``: the CLI contract of DESIGN.md."""

import json


def test_nivf_fit_prints_one_json_object_and_saves_a_loadable_model(cli, tmp_path):
    model = tmp_path / "angle.npz"
    status, out, err = cli("nivf", "fit", "--data", "lasa:Angle", "--lyapunov", "pquadratic",
                           "--seed", "1", "--n-candidates", "1000", "--out", str(model), "--json")
    assert status == 0, err
    document = json.loads(out)
    assert {"train_seconds", "n_constraints", "e_traj", "e_velo", "stability_ratio",
            "violation"} <= set(document)
    assert document["stability_ratio"] == 1.0 and document["stable"]
    assert document["e_traj"] < 0.05
    picture = tmp_path / "angle.png"
    status, out, err = cli("nivf", "plot", "--model", str(model), "--data", "lasa:Angle",
                           "--out", str(picture), "--json")
    assert status == 0, err
    assert json.loads(out)["out"] == str(picture) and picture.stat().st_size > 0


def test_nivf_cli_errors_are_one_line_and_exit_two(cli, tmp_path):
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(b"not a model at all")
    status, out, err = cli("nivf", "plot", "--model", str(corrupt), "--out", str(tmp_path / "x.png"))
    assert status == 2 and out == ""
    assert err.startswith("mplearn: error:") and "not an mplearn model file" in err
    assert len(err.strip().splitlines()) == 1
    status, _, err = cli("nivf", "fit", "--data", "lasa:Nope", "--json")
    assert status == 2 and len(err.strip().splitlines()) == 1
    status, _, err = cli("nivf", "fit", "--data", "lasa:Angle", "--lyapunov", "cubic")
    assert status == 2


def test_candidate_members_reach_the_elm_candidate(cli, tmp_path):
    model = tmp_path / "angle.npz"
    status, out, err = cli("nivf", "fit", "--data", "lasa:Angle", "--lyapunov", "elm", "--candidate-members", "1",
                           "--n-candidates", "1000", "--out", str(model), "--json")
    assert status == 0, err
    from mplearn.stable import NiVF
    loaded = NiVF.load(model)
    assert loaded.lyapunov_.layer.n_hidden == 100 and loaded.lyapunov.n_members == 1  # Alg. 3.2 as printed
    status, _, err = cli("nivf", "fit", "--data", "lasa:Angle", "--candidate-members", "2")
    assert status == 2 and "applies to --lyapunov elm only" in err
