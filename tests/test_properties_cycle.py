"""Property tests (hypothesis) of the decomposition (Ch. 7) and the bootstrapping cycle (Ch. 8).

For any drawn 2-D path: the segments of a decomposition tile the path from its start to
its goal and the reproduction joins both ends; a bootstrapping run never deletes the
straight primitive and its counters stay consistent with its history. Examples per test
come from the hypothesis profile (``tests/conftest.py``).
"""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mplearn.bootstrap import STRAIGHT, Bootstrapper
from mplearn.decompose import Decomposer
from mplearn.trajectory import cumulative_arc_length


@st.composite
def paths(draw, max_points=12):
    """A smooth-ish 2-D path: a cubic spline through a few drawn control points (mm)."""
    n = draw(st.integers(3, max_points))
    points = draw(arrays(float, (n, 2), elements=st.floats(-50, 50, allow_nan=False)))
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assume(np.all(steps > 1.0) and np.ptp(points, axis=0).max() > 5.0)
    from scipy.interpolate import CubicSpline
    u = np.concatenate([[0.0], np.cumsum(steps)])
    return CubicSpline(u, points, axis=0)(np.linspace(0.0, u[-1], 30 * n))


@given(path=paths(), library=st.sampled_from(["mjm7", "mjm51"]), max_error=st.sampled_from([None, 0.05]))
def test_segments_tile_the_path_and_the_reproduction_joins_start_and_goal(path, library, max_error):
    result = Decomposer(library, max_error=max_error).fit(path).result_
    segments = result.segments
    assert segments[0].start_index == 0 and segments[-1].end_index == len(result.path) - 1
    for a, b in zip(segments, segments[1:]):
        assert a.end_index == b.start_index and a.end == b.start
    reproduction = result.reproduce(20)
    np.testing.assert_allclose(reproduction[[0, -1]], path[[0, -1]], atol=1e-6)
    assert result.n_via_points == len(segments) - 1 and result.pmse >= 0
    lengths = cumulative_arc_length(result.path)
    covered = sum(lengths[s.end_index] - lengths[s.start_index] for s in segments)
    assert np.isclose(covered, lengths[-1])


@settings(max_examples=5)
@given(path=paths(max_points=6), seed=st.integers(0, 2**16), rounds=st.integers(0, 2))
def test_bootstrapping_keeps_the_straight_primitive_and_consistent_counters(path, seed, rounds):
    model = Bootstrapper(3, polish_rounds=rounds, random_state=seed).fit(path)
    library, history = model.library_, model.history_
    assert STRAIGHT in library
    assert [h["iteration"] for h in history] == [1, 2, 3]
    for before, after in zip(history, history[1:]):
        assert after["n_library"] == before["n_library_after"]          # nothing changes between iterations
    for h in history:
        assert h["n_library_after"] == h["n_library"] + h["n_new"] - h["n_deleted"]
    assert len(library) == history[-1]["n_library_after"]
    for id in library.ids:
        state = library.state[id]
        assert 0 <= state.age <= 3 and state.usage >= 0
        assert id == STRAIGHT or state.life >= 1                        # life < 1 is deleted (Sec. 8.2.3)
    assert model.result_.n_via_points == model.result_.decompositions[0].n_via_points
