import numpy as np
import pytest

from mplearn.data import LASA_SHAPES, LASA_SINGLE_SHAPES, list_sources, load
from mplearn.data._lasa import lasa_dt


def test_all_thirty_shapes_have_seven_planar_demos():
    lasa = [source for source in list_sources() if source["uri"].startswith("lasa:")]
    assert len(lasa) == 30 == len(LASA_SHAPES)
    assert all(source["n_demos"] == 7 and source["n_dims"] == 2 for source in lasa)


def test_single_pattern_shapes_are_the_26_without_multi_models_in_order():
    multi = [shape for shape in LASA_SHAPES if shape.startswith("Multi_Models")]
    assert len(multi) == 4 and len(LASA_SINGLE_SHAPES) == 26
    assert [shape for shape in LASA_SHAPES if shape not in multi] == list(LASA_SINGLE_SHAPES)


def test_lasa_demos_end_at_the_origin_with_recorded_velocities():
    demos = load("lasa:Sshape")
    for demo in demos:
        assert demo.n_steps == 1000
        assert np.allclose(demo.goal, 0.0)
        assert demo.has_recorded_derivatives
        # the recorded velocity agrees with the derivative of the positions
        derived = np.gradient(demo.x, demo.t, axis=0)
        assert np.median(np.linalg.norm(derived - demo.v, axis=1)) < 0.05 * np.median(
            np.linalg.norm(demo.v, axis=1))
    assert 0.001 < lasa_dt("Sshape") < 0.01
    assert 10 < np.abs(demos[0].x).max() < 100  # millimetres on a tablet


def test_shape_names_are_case_insensitive_and_unknown_ones_are_listed():
    assert load("lasa:sshape") == load("lasa:Sshape")
    with pytest.raises(ValueError, match="unknown LASA shape 'NoSuchShape'.*Angle"):
        load("lasa:NoSuchShape")


@pytest.mark.parametrize("uri, message", [
    ("nothing", "unknown data source"),
    ("lasa:", "names nothing"),
    ("ftp:somewhere", "unknown data source"),
])
def test_bad_uris(uri, message):
    with pytest.raises(ValueError, match=message):
        load(uri)
