import json
import os

import numpy as np
import pytest

from mplearn import Trajectory
from mplearn.data import load
from mplearn.io import load_trajectories, load_trajectory, save_trajectories


def demos(recorded: bool, dims: int = 2):
    rng = np.random.default_rng(1)
    out = []
    for n in (5, 9):
        t = np.cumsum(rng.uniform(0.01, 0.1, n))
        x = rng.normal(size=(n, dims)) * 1e3 / 7
        extra = dict(v=rng.normal(size=(n, dims)), a=rng.normal(size=(n, dims))) if recorded else {}
        out.append(Trajectory(t, x, **extra))
    return out


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".json"])
@pytest.mark.parametrize("recorded", [False, True])
@pytest.mark.parametrize("dims", [1, 3, 4])
def test_round_trips_are_exact(tmp_path, suffix, recorded, dims):
    original = demos(recorded, dims)
    path = tmp_path / f"demos{suffix}"
    save_trajectories(original, path)
    assert load_trajectories(path) == original
    assert load(f"file:{path}") == original
    assert not list(tmp_path.glob(".*tmp"))  # no temporary file left behind


def test_saved_files_get_the_usual_permissions(tmp_path):
    save_trajectories(demos(False)[:1], tmp_path / "one.csv")
    mask = os.umask(0o022)
    try:
        save_trajectories(demos(False)[:1], tmp_path / "two.csv")
    finally:
        os.umask(mask)
    assert os.stat(tmp_path / "two.csv").st_mode & 0o777 == 0o644


def test_single_trajectory_save_and_load(tmp_path):
    demo = demos(True)[0]
    save_trajectories([demo], tmp_path / "one.json")
    assert load_trajectory(tmp_path / "one.json") == demo
    save_trajectories(demos(True), tmp_path / "two.json")
    with pytest.raises(ValueError, match="holds 2 trajectories"):
        load_trajectory(tmp_path / "two.json")


def _mplearn_imports(module) -> set[str]:
    import ast
    import inspect
    tree = ast.parse(inspect.getsource(module))
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    imported |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    return {name for name in imported if name.startswith("mplearn")}


def test_trajectory_does_no_file_io_and_imports_only_leaf_modules_of_mplearn():
    import mplearn._spline
    import mplearn.trajectory
    # the errors, the type aliases and the path spline, which imports nothing of mplearn but the errors
    assert _mplearn_imports(mplearn.trajectory) <= {"mplearn._errors", "mplearn._typing", "mplearn._spline"}
    assert _mplearn_imports(mplearn._spline) <= {"mplearn._errors"}
    assert not hasattr(Trajectory, "save") and not hasattr(Trajectory, "load")


def test_lasa_export_round_trip(tmp_path):
    original = load("lasa:Angle")
    save_trajectories(original, tmp_path / "a.csv")
    assert load(f"file:{tmp_path / 'a.csv'}") == original


def test_csv_without_demo_column_is_one_demo(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("t,x,y\n0,0,0\n0.5,1,2\n1,2,3\n")
    (demo,) = load_trajectories(path)
    assert demo.n_steps == 3 and demo.n_dims == 2


@pytest.mark.parametrize("content, message", [
    ("", "is empty"),
    ("t,x,y\n", "no data rows"),
    ("t,x,y\n0,1,nan\n1,2,3\n", "NaN"),
    ("t,x,y\n0,1,2\n", "at least 2 samples"),
    ("demo,t,x,y\n0,0,1,2\n0,1,1,2\n1,0,1,2\n", "demo 1: a trajectory needs at least 2"),
    ("x,y\n1,2\n3,4\n", "'t' column"),
    ("t,x,y\n0,1\n", "row 2 has 2 fields"),
    ("t,x,y\n0,1,a\n1,2,3\n", "non-numeric"),
    ("t,x,y\n1,1,1\n0,2,3\n", "strictly increasing"),
])
def test_bad_csv_files_give_clear_errors(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=message):
        load_trajectories(path)


def test_foreign_and_corrupt_files_are_rejected(tmp_path):
    (tmp_path / "other.json").write_text(json.dumps({"format": "else", "demos": []}))
    with pytest.raises(ValueError, match="not an mplearn trajectory file"):
        load_trajectories(tmp_path / "other.json")
    (tmp_path / "future.json").write_text(json.dumps({"format": "mplearn.trajectories",
                                                      "version": 99, "demos": []}))
    with pytest.raises(ValueError, match="version 99"):
        load_trajectories(tmp_path / "future.json")
    (tmp_path / "broken.npz").write_bytes(b"not a zip file at all")
    with pytest.raises(ValueError, match="broken.npz"):
        load_trajectories(tmp_path / "broken.npz")
    with pytest.raises(ValueError, match="no such file"):
        load_trajectories(tmp_path / "missing.csv")
    with pytest.raises(ValueError, match="unsupported file type"):
        load_trajectories(tmp_path / "data.txt")


PEN = "demo,t,x,y,pen,stroke,label\n"


@pytest.mark.parametrize("content, options, message", [
    (PEN + "0,0,0,0,2,0,a\n0,1,1,1,1,0,a\n", {}, "1 \\(pen down\\) or 0"),
    (PEN + "0,0,0,0,1,1,a\n0,1,1,1,1,0,a\n", {}, "number the strokes 0, 1"),
    (PEN + "0,0,0,0,1,x,a\n0,1,1,1,1,0,a\n", {}, "non-numeric value in column 'stroke'"),
    (PEN + "0,0,0,0,0,,a\n0,1,1,1,0,,a\n", {}, "no pen-down sample"),
    ("demo,t,x,y,pen\n0,0,0,0,1\n0,1,1,1,1\n", {}, "needs a 'stroke' column"),
    (PEN + "0,0,0,0,1,0,a\n0,1,1,1,1,0,a\n", {"label": "b"}, "no demo is labelled 'b'"),
    (PEN + "0,0,0,0,1,0,a\n0,1,1,1,1,0,a\n", {"strokes": "each"}, "'joined' or 'separate'"),
    ("t,x,y\n0,0,0\n1,1,1\n", {"strokes": "separate"}, "says where the pen is down"),
    ("t,x,y\n0,0,0\n1,1,1\n", {"label": "a"}, "labels its demos"),
])
def test_bad_pen_recordings_and_options_give_clear_errors(tmp_path, content, options, message):
    path = tmp_path / "pen.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=message):
        load_trajectories(path, **options)


def test_a_pen_recording_bridges_its_lifts_again_and_reads_strokes_and_labels(tmp_path):
    from mplearn.data import join_strokes, load
    rows = ["0,0.0,0,0,1,0,a", "0,0.1,1,0,1,0,a", "0,0.15,9,9,0,,a",       # a pen-up row: not read
            "0,0.2,3,1,1,1,a", "0,0.3,4,2,1,1,a", "1,0.0,0,0,1,0,b", "1,0.2,2,2,1,0,b"]
    path = tmp_path / "pen.csv"
    path.write_text(PEN + "\n".join(rows) + "\n")
    a, b = load(f"file:{path}")
    path_a, clock = join_strokes([np.array([[0, 0], [1, 0]]), np.array([[3, 1], [4, 2]])], [[0, 0.1], [0.2, 0.3]])
    np.testing.assert_array_equal(a.x, path_a)
    np.testing.assert_array_equal(a.t, clock)
    assert b.n_steps == 2
    assert [d.n_steps for d in load(f"file:{path}?strokes=separate")] == [2, 2, 2]
    (only,) = load(f"file:{path}?label=b")
    np.testing.assert_array_equal(only.x, b.x)
    with pytest.raises(ValueError, match="unknown file option 'lable'"):
        load(f"file:{path}?lable=b")
