"""The curve index: exact nearest-sample distances, equal to a KD-tree's, on any point set."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from mplearn import Trajectory, _curve_index, metrics
from mplearn._curve_index import CurveIndex, _hierarchy, _segment_distance

pytestmark = pytest.mark.skipif(not _curve_index.available(), reason="needs the 'fast' extra (numba)")


def _figure_eight(n, rng):
    """A self-crossing curve that ends in a cluster of near-duplicates (a recording at rest)."""
    s = np.linspace(0.0, 2.0 * np.pi, n) ** 1.5
    curve = np.c_[np.sin(s), np.sin(s) * np.cos(s)] * 30.0
    curve[-n // 5:] = curve[-1] + rng.normal(scale=1e-9, size=(n // 5, 2))
    return curve


@pytest.mark.parametrize("n_samples, n_dims", [(1, 2), (15, 1), (16, 3), (17, 2), (1000, 7), (4001, 2)])
def test_distances_equal_the_kd_tree_on_unordered_points(n_samples, n_dims):
    rng = np.random.default_rng(n_samples)
    samples = rng.normal(size=(n_samples, n_dims))
    queries = rng.normal(scale=2.0, size=(500, n_dims))
    expected = cKDTree(samples).query(queries)[0]
    np.testing.assert_allclose(CurveIndex(samples).distances(queries), expected, rtol=1e-12, atol=0)


def test_distances_equal_the_kd_tree_on_a_crossing_curve_with_a_cluster():
    rng = np.random.default_rng(0)
    curve = _figure_eight(20_000, rng)
    # queries along another curve, off it, plus far points and points exactly on samples
    near = curve[::3] + rng.normal(scale=0.5, size=(len(curve[::3]), 2))
    queries = np.vstack([near, rng.uniform(-500, 500, size=(200, 2)), curve[::997]])
    distances = CurveIndex(curve, leaf_size=8).distances(queries)
    np.testing.assert_allclose(distances, cKDTree(curve).query(queries)[0], rtol=1e-12, atol=0)
    assert np.all(distances[-len(curve[::997]):] == 0.0)


def test_every_run_lies_within_its_deviation_of_its_chord():
    rng = np.random.default_rng(1)
    leaves = CurveIndex(np.cumsum(rng.normal(size=(999, 3)), axis=0), leaf_size=4).leaves
    start, end, deviation, offsets = _hierarchy(leaves)
    samples = leaves.reshape(-1, 3)
    for level in range(len(offsets) - 1):
        run = 4 * 2 ** level  # samples under one node of this level
        for node in range(offsets[level + 1] - offsets[level]):
            at = offsets[level] + node
            inside = samples[node * run:(node + 1) * run]
            actual = _segment_distance(inside, start[at], end[at] - start[at]).max()
            assert actual <= deviation[at] * (1 + 1e-12) + 1e-12
    assert offsets[-1] - offsets[-2] == 1  # one root


def test_bad_shapes_are_named():
    with pytest.raises(ValueError, match="samples must have shape"):
        CurveIndex(np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"queries must have shape \(n_queries, 2\)"):
        CurveIndex(np.zeros((5, 2))).distances(np.zeros((3, 3)))


def test_trajectory_error_of_long_curves_is_the_kd_tree_value(monkeypatch):
    t = np.linspace(0.0, 1.0, 30_000)
    demo = Trajectory(t, np.c_[np.cos(3 * t), np.sin(5 * t)] * 50.0)
    reproduction = demo.x * 1.01 + 0.2
    fast = [metrics.trajectory_error([reproduction], [demo], reverse=reverse) for reverse in (False, True)]
    monkeypatch.setattr(_curve_index, "available", lambda: False)  # the KD-tree, as without numba
    slow = [metrics.trajectory_error([reproduction], [demo], reverse=reverse) for reverse in (False, True)]
    np.testing.assert_allclose(fast, slow, rtol=1e-12)
    assert fast[0] > 0.001
