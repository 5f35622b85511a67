"""Synthetic movements: minimum-jerk strokes, via-point trajectories, compositions, URIs."""

import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from mplearn.data import load
from mplearn.data._synthetic import (
    SYNTHETIC_NAMES,
    compose_strokes,
    load_synthetic,
    minimum_jerk,
    minimum_jerk_spline,
    minimum_jerk_via_points,
)

TASK = np.array([[-1.0, 0.0], [0.6510, -0.4276], [0.0, 0.0]])  # A, B, C of Sec. 6.3.2
MULTI = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, -0.2], [1.5, -0.5, 0.3], [0.2, -1.0, 0.1]])
MULTI_TIMES = np.array([0.0, 0.4, 1.1, 1.6])


def _monomials(s, nu):
    """The nu-th derivative of (1, s, ..., s^5) at s."""
    return [math.perm(j, nu) * s ** (j - nu) if j >= nu else 0.0 for j in range(6)]


def _optimality_solution(points, times, t):
    """Piecewise quintic from the optimality conditions, assembled and solved directly.

    Interpolation at both ends of every segment, continuity of derivatives 1-4 at the
    inner points, rest (zero velocity and acceleration) at both ends.
    """
    n_seg = len(points) - 1
    lengths = np.diff(times)
    matrix, rhs = np.zeros((6 * n_seg, 6 * n_seg)), np.zeros((6 * n_seg, points.shape[1]))
    rows = []
    for k in range(n_seg):
        rows.append(({k: _monomials(0.0, 0)}, points[k]))
        rows.append(({k: _monomials(lengths[k], 0)}, points[k + 1]))
    for k in range(n_seg - 1):
        for nu in range(1, 5):
            rows.append(({k: _monomials(lengths[k], nu),
                          k + 1: [-c for c in _monomials(0.0, nu)]}, 0.0))
    for nu in (1, 2):
        rows.append(({0: _monomials(0.0, nu)}, 0.0))
        rows.append(({n_seg - 1: _monomials(lengths[-1], nu)}, 0.0))
    for i, (blocks, value) in enumerate(rows):
        for k, coefficients in blocks.items():
            matrix[i, 6 * k:6 * k + 6] = coefficients
        rhs[i] = value
    coefficients = np.linalg.solve(matrix, rhs).reshape(n_seg, 6, -1)
    segment = np.clip(np.searchsorted(times, t, side="right") - 1, 0, n_seg - 1)
    powers = (t - times[segment])[:, None] ** np.arange(6)
    return np.einsum("nj,njd->nd", powers, coefficients[segment])


def _gauss(times, n_nodes=8):
    """Gauss-Legendre nodes and weights on each interval between ``times``."""
    nodes, weights = np.polynomial.legendre.leggauss(n_nodes)
    half, middle = np.diff(times)[:, None] / 2, (times[:-1] + times[1:])[:, None] / 2
    return (middle + half * nodes).ravel(), (half * weights).ravel()


def _jerk_cost(jerk, weights):
    """Eq. (6.5): 1/2 int |d^3x/dt^3|^2 dt by quadrature; jerk shape (n_nodes, n_dims)."""
    return 0.5 * float(np.sum(weights[:, None] * jerk**2))


def _bump_jerk(times, coefficients, t):
    """Third derivative of sum_k (t - t_k)^3 (t - t_k+1)^3 p_k(t) on [t_k, t_k+1].

    The perturbation vanishes with its first two derivatives at every via time, so it
    keeps the via points and the rest at both ends. ``coefficients`` has shape
    (n_segments, n_coefficients, n_dims).
    """
    jerk = np.zeros((len(t), coefficients.shape[2]))
    for k, (left, right) in enumerate(zip(times[:-1], times[1:])):
        inside = (t >= left) & (t <= right)
        half = (right - left) / 2
        bump = Polynomial.fromroots([left] * 3 + [right] * 3) / half**6
        local = Polynomial([-(left + half) / half, 1 / half])  # [left, right] -> [-1, 1]
        for d in range(coefficients.shape[2]):
            shape = Polynomial(coefficients[k, :, d])(local)
            jerk[inside, d] = (bump * shape).deriv(3)(t[inside])
    return jerk


# ------------------------------------------------------------------- minimum_jerk
def test_minimum_jerk_stroke_profile():
    start, goal, duration = np.array([1.0, -2.0, 0.5]), np.array([3.0, 0.0, -0.5]), 2.0
    x, v, a = minimum_jerk(start, goal, duration, np.array([0.0, 1.0, 2.0]))
    np.testing.assert_allclose(x, [start, (start + goal) / 2, goal], atol=1e-12)
    np.testing.assert_allclose(v[1], 1.875 * (goal - start) / duration, rtol=1e-12)
    np.testing.assert_allclose(v[[0, 2]], 0.0, atol=1e-12)
    np.testing.assert_allclose(a, 0.0, atol=1e-12)


def test_minimum_jerk_derivatives_are_analytic():
    t, h = np.array([0.1, 0.37, 0.8]), 1e-5
    position = lambda times: minimum_jerk([0.0, 1.0], [2.0, -1.0], 1.3, times)
    x, v, a = position(t)
    np.testing.assert_allclose(v, (position(t + h)[0] - position(t - h)[0]) / (2 * h), rtol=1e-7)
    np.testing.assert_allclose(a, (position(t + h)[1] - position(t - h)[1]) / (2 * h), rtol=1e-7)


# -------------------------------------------------------- minimum_jerk_via_points
def test_via_points_passed_at_their_times_and_rest_at_the_ends():
    x, v, a = minimum_jerk_via_points(MULTI, MULTI_TIMES, MULTI_TIMES)
    np.testing.assert_allclose(x, MULTI, atol=1e-9)
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-9)
    np.testing.assert_allclose(a[[0, -1]], 0.0, atol=1e-9)
    assert np.all(np.linalg.norm(v[1:-1], axis=1) > 0.1)  # co-articulated: no stop inside


def test_via_points_equal_the_optimality_conditions():
    t = np.linspace(MULTI_TIMES[0], MULTI_TIMES[-1], 301)
    x, _, _ = minimum_jerk_via_points(MULTI, MULTI_TIMES, t)
    np.testing.assert_allclose(x, _optimality_solution(MULTI, MULTI_TIMES, t), atol=1e-9)


def test_via_points_have_the_least_jerk_cost_under_the_constraints():
    rng = np.random.default_rng(7)
    nodes, weights = _gauss(MULTI_TIMES)
    jerk = minimum_jerk_spline(MULTI, MULTI_TIMES)(nodes, 3)
    optimum = _jerk_cost(jerk, weights)
    for _ in range(20):
        coefficients = rng.normal(size=(len(MULTI_TIMES) - 1, 3, MULTI.shape[1]))
        scale = 10 ** rng.uniform(-3, -1)
        perturbation = _bump_jerk(MULTI_TIMES, coefficients, nodes)
        for sign in (1, -1):
            assert _jerk_cost(jerk + sign * scale * perturbation, weights) > optimum


def test_via_points_beat_stopping_at_every_corner():
    nodes, weights = _gauss(MULTI_TIMES)
    smooth = _jerk_cost(minimum_jerk_spline(MULTI, MULTI_TIMES)(nodes, 3), weights)
    strokes = sum(
        _jerk_cost(minimum_jerk_spline(MULTI[k:k + 2], MULTI_TIMES[k:k + 2])(part, 3), w)
        for k, (part, w) in enumerate(zip(nodes.reshape(3, -1), weights.reshape(3, -1))))
    assert smooth < 0.9 * strokes


def test_two_points_reduce_to_the_stroke():
    start, goal, times = np.array([0.5, -1.0, 2.0]), np.array([-1.5, 0.0, 1.0]), [0.3, 1.5]
    t = np.linspace(0.3, 1.5, 50)
    via = minimum_jerk_via_points([start, goal], times, t)
    stroke = minimum_jerk(start, goal, 1.2, t - 0.3)
    for got, expected in zip(via, stroke):
        np.testing.assert_allclose(got, expected, atol=1e-10)


@pytest.mark.parametrize("points, times, t, match", [
    (TASK, [0.0, 0.5, 0.5], [0.2], "strictly increasing"),
    (TASK, [0.0, 1.0], [0.2], "one time per point"),
    (TASK[:1], [0.0], [0.0], "at least 2 points"),
    ([[0.0, np.nan], [1.0, 1.0]], [0.0, 1.0], [0.2], "NaN"),
    (TASK, [0.0, 0.5, 1.0], [1.2], r"t must lie within \[0.0, 1.0\]"),
])
def test_via_points_reject_bad_input(points, times, t, match):
    with pytest.raises(ValueError, match=match):
        minimum_jerk_via_points(points, times, t)


# --------------------------------------------------------------- compose_strokes
def test_composition_passes_its_corners_and_stops_there():
    t = np.linspace(0.0, 1.6, 321)
    x, v, a = compose_strokes(MULTI, MULTI_TIMES, t)
    at_corner = np.isin(t, MULTI_TIMES)
    assert at_corner.sum() == len(MULTI_TIMES)
    np.testing.assert_allclose(x[at_corner], MULTI, atol=1e-12)
    np.testing.assert_allclose(v[at_corner], 0.0, atol=1e-12)
    np.testing.assert_allclose(a[at_corner], 0.0, atol=1e-12)
    middle = np.isclose(t, 0.75)  # half-way through the second stroke
    np.testing.assert_allclose(x[middle][0], (MULTI[1] + MULTI[2]) / 2, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(v[middle]), 1.875 * np.linalg.norm(
        MULTI[2] - MULTI[1]) / 0.7, rtol=1e-12)


def test_smooth_composition_is_the_via_point_trajectory():
    t = np.linspace(0.0, 1.6, 81)
    for got, expected in zip(compose_strokes(MULTI, MULTI_TIMES, t, smooth=True),
                             minimum_jerk_via_points(MULTI, MULTI_TIMES, t)):
        np.testing.assert_array_equal(got, expected)


def test_composition_noise_is_seeded_uniform_and_bounded():
    t = np.linspace(0.0, 1.6, 2001)
    clean, v_clean, _ = compose_strokes(MULTI, MULTI_TIMES, t)
    x, v, _ = compose_strokes(MULTI, MULTI_TIMES, t, noise=0.01, random_state=3)
    spread = 0.01 * np.sum(np.linalg.norm(np.diff(MULTI, axis=0), axis=1))
    error = x - clean
    assert np.abs(error).max() <= spread and np.abs(error).max() > 0.99 * spread
    assert abs(np.mean(np.abs(error)) - spread / 2) < 0.05 * spread  # uniform: mean |e| = L/2
    np.testing.assert_array_equal(x, compose_strokes(MULTI, MULTI_TIMES, t, noise=0.01,
                                                     random_state=3)[0])
    assert not np.array_equal(x, compose_strokes(MULTI, MULTI_TIMES, t, noise=0.01,
                                                 random_state=4)[0])
    np.testing.assert_array_equal(v, v_clean)


# ------------------------------------------------------------------------- URIs
def test_default_via_point_task_through_the_dispatcher():
    (demo,) = load("synthetic:via-point")
    assert demo.n_steps == 101 and demo.duration == 1.0 and demo.has_recorded_derivatives
    np.testing.assert_allclose(demo.x[[0, 50, 100]], TASK, atol=1e-9)
    np.testing.assert_allclose(demo.recorded_v[[0, -1]], 0.0, atol=1e-9)
    np.testing.assert_allclose(demo.recorded_a[[0, -1]], 0.0, atol=1e-9)


@pytest.mark.parametrize("name", SYNTHETIC_NAMES)
def test_recorded_derivatives_match_the_positions(name):
    (demo,) = load_synthetic(f"{name}?duration=2&dt=0.002")
    smooth = np.abs(demo.t - 1.0) > 0.003  # the jerk of ``corners`` jumps at t = 1
    derived_v = np.gradient(demo.x, demo.t, axis=0, edge_order=2)
    derived_a = np.gradient(demo.recorded_v, demo.t, axis=0, edge_order=2)
    for derived, recorded in ((derived_v, demo.recorded_v), (derived_a, demo.recorded_a)):
        assert np.abs(derived - recorded)[smooth].max() < 1e-3 * np.abs(recorded).max()


def test_uri_parameters():
    (stroke,) = load_synthetic("stroke?start=1,2,3&goal=0,0,0&duration=2&n=5")
    np.testing.assert_allclose(stroke.t, [0.0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(stroke.x[[0, 2, 4]], [[1, 2, 3], [0.5, 1, 1.5], [0, 0, 0]])
    (via,) = load_synthetic("via-point?via=1,1;2,0&times=0.2,0.7&dt=0.1")
    np.testing.assert_allclose(via.x[[0, 2, 7, 10]], [[-1, 0], [1, 1], [2, 0], [0, 0]], atol=1e-9)
    (corners,) = load_synthetic("corners?points=0,0;1,0;1,1&noise=0.01&seed=3")
    expected = compose_strokes([[0, 0], [1, 0], [1, 1]], [0, 0.5, 1], np.linspace(0, 1, 101),
                               noise=0.01, random_state=3)
    np.testing.assert_array_equal(corners.x, expected[0])
    (smooth,) = load_synthetic("corners?smooth=1")
    np.testing.assert_allclose(smooth.x, load_synthetic("via-point")[0].x, atol=1e-12)


@pytest.mark.parametrize("spec, match", [
    ("spiral", "unknown synthetic source 'spiral'; known: stroke, via-point, corners"),
    ("stroke?speed=2", "unknown parameter 'speed' for synthetic:stroke; known: start, goal"),
    ("stroke?start=a,b", "parameter 'start' must be one point"),
    ("stroke?start=0,0;1,1", "parameter 'start' must be one point"),
    ("stroke?duration=inf", "parameter 'duration' must be a number"),
    ("stroke?duration=-1", "parameter 'duration' must be positive"),
    ("stroke?dt=2", r"parameter 'dt' must be in \(0, duration=1.0\]"),
    ("stroke?n=1", "parameter 'n' must be an integer >= 2"),
    ("stroke?n=2.5", "parameter 'n' must be a non-negative integer"),
    ("stroke?dt=0.1&n=5", "at most one of the parameters 'dt' and 'n'"),
    ("stroke?goal=1,1&goal=2,2", "parameter 'goal' is given twice"),
    ("via-point?via=1,2,3", "'start', 'via' and 'goal' must have the same number"),
    ("via-point?times=0.5,0.7", "parameter 'times' must give the 1 passage time"),
    ("corners?times=1.5", r"increasing within \(0, duration=1.0\)"),
    ("corners?points=0,0;1", "parameter 'points' must be points like"),
    ("corners?smooth=2", "parameter 'smooth' must be 0 or 1"),
    ("corners?noise=-0.1", "noise must be a number from 0 to 1"),
])
def test_bad_specs_raise_clear_errors(spec, match):
    with pytest.raises(ValueError, match=match):
        load(f"synthetic:{spec}")
