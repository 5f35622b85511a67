"""Fuzz targets, one per loader: any bytes give trajectories/models or a ValueError, nothing else.

Each target starts from a valid file and lets hypothesis flip, cut, splice and insert
bytes (or writes arbitrary text). A loader may only return valid objects or raise
``ValueError`` (``TypeError`` for a wrong argument type never happens here). Few examples
in ``make test``; ``make fuzz`` runs thousands (profile ``fuzz``, see conftest.py).
"""

import io
import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mplearn import Trajectory
from mplearn.io import load_trajectories, save_trajectories


def _valid(suffix: str) -> bytes:
    import tempfile
    from pathlib import Path
    t = np.linspace(0, 1, 12)
    demos = [Trajectory(t, np.column_stack([np.sin(t), np.cos(t)])), Trajectory(t, np.column_stack([t, t ** 2]))]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"seed{suffix}"
        save_trajectories(demos, path)
        return path.read_bytes()


SEEDS = {suffix: _valid(suffix) for suffix in (".csv", ".npz", ".json")}


@st.composite
def mutated(draw, seed: bytes):
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 8))):
        kind = draw(st.sampled_from(["flip", "cut", "insert", "splice"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif kind == "cut":
            del data[at:at + draw(st.integers(1, 64))]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=32))
        else:
            stop = draw(st.integers(at, len(data)))
            data[at:at] = data[at:stop][:256]
    return bytes(data)


def _check(path) -> None:
    try:
        demos = load_trajectories(path)
    except ValueError:
        return
    assert demos and all(isinstance(d, Trajectory) and np.all(np.isfinite(d.x)) for d in demos)


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".json"])
def test_mutated_trajectory_files_load_or_raise_value_error(tmp_path_factory, suffix):
    folder = tmp_path_factory.mktemp("fuzz")

    @given(mutated(SEEDS[suffix]))
    def run(data):
        path = folder / f"case{suffix}"
        path.write_bytes(data)
        _check(path)
    run()


json_values = st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
                           lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
                               st.sampled_from(["t", "x", "v", "a", "demos", "format", "version"]), inner,
                               max_size=5), max_leaves=30)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("scratch")


@given(document=json_values)
def test_arbitrary_json_documents_load_or_raise_value_error(scratch, document):
    path = scratch / "case.json"
    path.write_text(json.dumps(document))
    _check(path)


@given(text=st.text(alphabet="0123456789.,-+eE\n tdemoxyzvna\ufeff\"", max_size=300))
def test_arbitrary_csv_text_loads_or_raises_value_error(scratch, text):
    path = scratch / "case.csv"
    path.write_text("t,x,y\n" + text)
    _check(path)


@pytest.fixture(scope="module")
def model_seeds(tmp_path_factory):
    from mplearn.data import load
    from mplearn.dmp import DMP
    folder = tmp_path_factory.mktemp("models")
    seeds = {}
    for forcing in ("gbf", "elm"):
        path = folder / f"{forcing}.npz"
        DMP(forcing=forcing, n_basis=10, random_state=0).fit(load("synthetic:stroke")).save(path)
        seeds[forcing] = path.read_bytes()
    return folder, seeds


@pytest.mark.parametrize("forcing", ["gbf", "elm"])
def test_mutated_model_files_load_or_raise_value_error(model_seeds, forcing):
    from mplearn.dmp import DMP
    folder, seeds = model_seeds

    @given(mutated(seeds[forcing]))
    def run(data):
        path = folder / "case.npz"
        path.write_bytes(data)
        try:
            model = DMP.load(path)
        except ValueError:
            return
        assert np.all(np.isfinite(model.coef_))
    run()


def test_the_npz_seed_itself_is_valid(tmp_path):
    path = tmp_path / "ok.npz"
    path.write_bytes(SEEDS[".npz"])
    assert len(load_trajectories(path)) == 2
    assert io.BytesIO(SEEDS[".npz"]).read(2) == b"PK"
