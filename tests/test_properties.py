"""Property tests (hypothesis): invariants that must hold for any input, not just the ones we tried.

The number of examples comes from the hypothesis profile (``tests/conftest.py``): few in
``make test``, many in ``make fuzz``.
"""

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mplearn import Trajectory
from mplearn.benchmark._measures import jerk_rmsd
from mplearn.elm import OnlineReadout, constrained_readout, output_constraint_rows, ridge_readout
from mplearn.metrics import rmse
from mplearn.stable._measures import trajectory_error
from mplearn.trajectory import cumulative_arc_length

finite = st.floats(-100, 100, allow_nan=False, allow_infinity=False)


@st.composite
def trajectories(draw, min_steps=3, max_steps=40, max_dims=3):
    n = draw(st.integers(min_steps, max_steps))
    d = draw(st.integers(1, max_dims))
    steps = draw(arrays(float, n - 1, elements=st.floats(0.01, 1.0)))
    t = np.concatenate([[draw(st.floats(-10, 10))], np.cumsum(steps)])
    t[1:] += t[0]
    x = draw(arrays(float, (n, d), elements=finite))
    return Trajectory(t, x)


@st.composite
def rotations(draw, d):
    """A random orthogonal matrix with determinant +1 (QR of a drawn matrix)."""
    matrix = draw(arrays(float, (d, d), elements=st.floats(-1, 1)))
    assume(abs(np.linalg.det(matrix)) > 1e-2)
    q, r = np.linalg.qr(matrix)
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


# ---------------------------------------------------------------- Trajectory
@given(trajectories(), st.integers(2, 60))
def test_resampling_keeps_the_interval_and_the_end_points(demo, n):
    copy = demo.resample(n_steps=n)
    assert copy.n_steps == n and copy.n_dims == demo.n_dims
    assert np.isclose(copy.t[0], demo.t[0]) and np.isclose(copy.t[-1], demo.t[-1])
    assert np.all(np.diff(copy.t) > 0)
    np.testing.assert_allclose(copy.start, demo.start, atol=1e-9 * (1 + np.abs(demo.x).max()))
    np.testing.assert_allclose(copy.goal, demo.goal, atol=1e-9 * (1 + np.abs(demo.x).max()))


@given(trajectories())
def test_resampling_on_the_same_grid_is_the_identity(demo):
    uniform = Trajectory(np.linspace(demo.t[0], demo.t[-1], demo.n_steps), demo.x)
    np.testing.assert_allclose(uniform.resample(n_steps=demo.n_steps).x, uniform.x,
                               atol=1e-9 * (1 + np.abs(demo.x).max()))


@given(trajectories(min_steps=4))
def test_arc_length_resampling_keeps_the_ends_the_interval_and_the_count(demo):
    assume(demo.path_length() > 1e-3 * (1 + np.abs(demo.x).max()))
    copy = demo.resample_arc_length()
    scale = 1 + np.abs(demo.x).max()
    np.testing.assert_allclose(copy.start, demo.start, atol=1e-6 * scale)
    np.testing.assert_allclose(copy.goal, demo.goal, atol=1e-6 * scale)
    assert copy.n_steps == demo.n_steps and np.isclose(copy.duration, demo.duration)


@given(st.integers(4, 40), st.integers(1, 3), st.data())
def test_arc_length_resampling_of_a_straight_movement_spaces_the_points_equally(n, d, data):
    direction = data.draw(arrays(float, d, elements=st.floats(-1, 1)))
    assume(np.linalg.norm(direction) > 0.1)
    progress = np.cumsum(data.draw(arrays(float, n, elements=st.floats(0.01, 1.0))))
    demo = Trajectory(np.arange(n, dtype=float), progress[:, None] * direction)
    steps = np.linalg.norm(np.diff(demo.resample_arc_length().x, axis=0), axis=1)
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-3)


@given(trajectories(), st.data())
def test_path_length_is_invariant_to_rotation_and_translation(demo, data):
    rotation = data.draw(rotations(demo.n_dims))
    offset = data.draw(arrays(float, demo.n_dims, elements=finite))
    moved = demo.rotate(rotation).translate(offset)
    assert np.isclose(moved.path_length(), demo.path_length(), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(cumulative_arc_length(moved.x), cumulative_arc_length(demo.x),
                               rtol=1e-9, atol=1e-8)


# ---------------------------------------------------------------- measures
@given(st.integers(5, 30), st.integers(2, 3), st.data())
def test_path_and_jerk_measures_are_invariant_to_a_common_rigid_motion(n, d, data):
    a = data.draw(arrays(float, (n, d), elements=finite))
    b = data.draw(arrays(float, (n, d), elements=finite))
    rotation = data.draw(rotations(d))
    offset = data.draw(arrays(float, d, elements=finite))
    move = lambda x: x @ rotation.T + offset
    assert np.isclose(rmse(move(a), move(b)), rmse(a, b), rtol=1e-9, atol=1e-9)
    assert np.isclose(jerk_rmsd(move(a), 0.01), jerk_rmsd(a, 0.01), rtol=1e-8, atol=1e-6)


@given(trajectories(min_steps=5, max_dims=2), st.data())
def test_trajectory_error_is_invariant_to_a_common_rigid_motion(demo, data):
    assume(demo.path_length() > 1.0)
    k = data.draw(st.integers(2, 30))
    steps = data.draw(arrays(float, (k, demo.n_dims), elements=st.floats(0.01, 10)))  # no repeated points
    signs = data.draw(arrays(bool, (k, demo.n_dims)))
    reproduction = np.cumsum(np.where(signs, steps, -steps), axis=0)
    rotation = data.draw(rotations(demo.n_dims))
    offset = data.draw(arrays(float, demo.n_dims, elements=finite))
    before = trajectory_error([reproduction], [demo])
    after = trajectory_error([reproduction @ rotation.T + offset], [demo.rotate(rotation).translate(offset)])
    assert np.isclose(after, before, rtol=1e-6, atol=1e-9)


# ---------------------------------------------------------------- ELM read-outs
@given(st.integers(1, 60), st.integers(1, 8), st.integers(1, 3), st.data())
def test_os_elm_over_any_chunking_equals_the_batch_ridge_solution(n, r, m, data):
    H = data.draw(arrays(float, (n, r), elements=st.floats(-1, 1)))
    T = data.draw(arrays(float, (n, m), elements=st.floats(-10, 10)))
    cuts = sorted(data.draw(st.lists(st.integers(0, n), max_size=6)))
    epsilon = data.draw(st.sampled_from([1e-3, 1e-1, 1.0]))
    online = OnlineReadout(r, m, epsilon)
    for start, stop in zip([0, *cuts], [*cuts, n]):
        if stop > start:
            online.update(H[start:stop], T[start:stop])
    batch = ridge_readout(H, T, epsilon)
    direct = np.linalg.solve(H.T @ H + epsilon * np.eye(r), H.T @ T)
    np.testing.assert_allclose(online.W, batch, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(batch, direct, rtol=1e-6, atol=1e-6)
    assert online.n_seen == n


@given(st.integers(5, 30), st.integers(2, 6), st.data())
def test_the_qp_read_out_satisfies_its_output_constraints(n, r, data):
    """Eq. (3.11): ``c(u)^T v(u) <= -margin`` at the constraint points, for any feasible set."""
    H = data.draw(arrays(float, (n, r), elements=st.floats(0.05, 1)))
    T = data.draw(arrays(float, (n, 2), elements=st.floats(-5, 5)))
    k = data.draw(st.integers(1, 5))
    states = data.draw(arrays(float, (k, r), elements=st.floats(0.05, 1)))
    directions = data.draw(arrays(float, (k, 2), elements=st.floats(0.1, 1)))  # one open half-plane: feasible
    G = output_constraint_rows(states, directions)
    h = np.full(k, -1e-3)
    W = constrained_readout(H, T, 1e-3, G, h)
    outputs = states @ W
    assert np.all(np.sum(directions * outputs, axis=1) <= -1e-3 + 1e-6)
