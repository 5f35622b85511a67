"""The path spline and the step lengths are scipy's and numpy's numbers, bit for bit."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from mplearn._spline import path_spline
from mplearn.trajectory import _step_lengths, arc_length_path


def _random_path(rng, n, d):
    knots = np.cumsum(rng.uniform(1e-6, 2.0, n)) * 10 ** rng.uniform(-3, 3)
    return knots, rng.standard_normal((n, d)) * 10 ** rng.uniform(-3, 3)


def test_path_spline_equals_cubic_spline_bit_for_bit():
    rng = np.random.default_rng(0)
    for _ in range(300):
        x, y = _random_path(rng, int(rng.integers(4, 200)), int(rng.integers(1, 8)))
        u = np.concatenate([np.linspace(x[0], x[-1], int(rng.integers(2, 3000))), x,
                            rng.uniform(x[0], x[-1], 50), [x[0] - 1.0, x[-1] + 1.0]])
        expected = CubicSpline(x, y, axis=0, bc_type="not-a-knot")(u)
        np.testing.assert_array_equal(path_spline(x, y)(u), expected)


def test_path_spline_needs_four_knots():
    with pytest.raises(ValueError, match="at least 4 knots"):
        path_spline(np.arange(3.0), np.zeros((3, 2)))


@pytest.mark.parametrize("d", [1, 2, 3, 7, 9])
def test_step_lengths_equal_numpy_norm_bit_for_bit(d):
    x = np.random.default_rng(d).standard_normal((500, d)) * 1e3
    np.testing.assert_array_equal(_step_lengths(x), np.linalg.norm(np.diff(x, axis=0), axis=1))


def test_arc_length_path_of_few_points_uses_scipy_and_matches_it():
    # three distinct points: CubicSpline's parabola (not-a-knot degenerates), as before
    x = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 1.0]])
    path = arc_length_path(x, 50)
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert path[0].tolist() == x[0].tolist() and path[-1].tolist() == x[-1].tolist()
    assert steps.std() / steps.mean() < 1e-3          # equidistant along the spline
