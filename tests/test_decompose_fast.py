"""The decomposition's fast internals give the results of their plain formulations.

The matcher of Fig. 7.4 (block 2 and 7) scores many candidate segments per
decomposition; its arithmetic was reorganised for speed (fewer array passes, the
primitives' terms of the PMSE product computed once per library, one interpolation
for both coordinates). The references below are the plain formulations it replaced;
the decompositions must be the same: the same segmentation points, iterations and
history, the PMSE to 1e-12.
"""

import numpy as np
import pytest

from mplearn.data import load
from mplearn.decompose import (
    Decomposer,
    Primitive,
    PrimitiveLibrary,
    _algorithm,
    criterion_cost,
    exits_reach,
    mjm7,
    mjm51,
    normal_offsets,
    perceive,
    place,
    placed_pmse,
    pmse,
)


def reference_offsets(x, x_hat):
    e = x - x_hat
    t = np.gradient(x_hat, axis=-2)
    norm = np.sqrt(np.sum(t * t, axis=-1))
    cross = t[..., 0] * e[..., 1] - t[..., 1] * e[..., 0]
    return np.divide(cross, norm, out=np.zeros_like(cross), where=norm > 0)


def reference_intersects(x, x_hat, thickness):
    offsets = reference_offsets(x, x_hat)
    return np.any(offsets > thickness, axis=-1) & np.any(offsets < -thickness, axis=-1)


def reference_exits_reach(x, start, end, envelope, thickness):
    d = end - start
    length2 = np.sum(d * d, axis=-1)
    closed = length2 <= 0.0
    safe = np.where(closed, 1.0, length2)
    rel = x - start[..., None, :]
    u = np.sum(rel * d[..., None, :], axis=-1) / safe[..., None]
    v = (d[..., None, 0] * rel[..., 1] - d[..., None, 1] * rel[..., 0]) / safe[..., None]
    margin = (thickness / np.sqrt(safe))[..., None]
    grid, low, high = envelope
    outside = ((u < grid[0] - margin) | (u > grid[-1] + margin)
               | (v < np.interp(u, grid, low) - margin) | (v > np.interp(u, grid, high) + margin))
    return closed | np.any(outside, axis=-1)


def reference_perceive(x, thickness):
    keep, last = [0], x[0]
    for i in range(1, len(x) - 1):
        if np.hypot(*(x[i] - last)) >= thickness:
            keep.append(i)
            last = x[i]
    if np.hypot(*(x[-1] - last)) < thickness and len(keep) > 1:
        keep.pop()
    keep.append(len(x) - 1)
    return x[keep]


class ReferenceMatcher(_algorithm._Matcher):
    """The matcher as first written: each quantity by the public criteria, segment by segment."""

    def resample(self, i0, i1):
        targets = self.s[i0, None] + (self.s[i1] - self.s[i0])[:, None] * self.u
        x = np.stack([np.interp(targets.ravel(), self.s, self.path[:, k]) for k in range(2)], axis=-1)
        x = x.reshape(*targets.shape, 2)
        x[:, 0], x[:, -1] = self.path[i0], self.path[i1]
        return x

    def improves(self, seg, c, left, right):
        fraction = (self.s[c] - self.s[seg["i0"]]) / (self.s[seg["i1"]] - self.s[seg["i0"]])
        for part, (low, high) in ((left, (0.0, fraction)), (right, (fraction, 1.0))):
            where = low + (high - low) * self.u
            old = np.stack([np.interp(where, self.u, seg["rep"][:, k]) for k in range(2)], axis=-1)
            if part["cost"] < float(criterion_cost(self.criterion, part["x"], old)):
                return True
        return False

    def match(self, i0, i1):
        i0, i1 = np.asarray(i0, dtype=int), np.asarray(i1, dtype=int)
        x = self.resample(i0, i1)
        start, end = self.path[i0], self.path[i1]
        if self.criterion == "pmse":
            costs = placed_pmse(x, self.paths)
            best = np.argmin(costs, axis=1)
            chosen = place(self.paths[best][:, None], start, end)[:, 0]
        else:
            reproductions = place(self.paths, start, end)
            costs = criterion_cost(self.criterion, x[:, None], reproductions)
            best = np.argmin(costs, axis=1)
            chosen = reproductions[np.arange(len(i0)), best]
        errors = np.linalg.norm(x - chosen, axis=-1)
        far = np.minimum(np.linalg.norm(x - start[:, None], axis=-1),
                         np.linalg.norm(x - end[:, None], axis=-1)) >= self.min_chord
        candidate_errors = np.where(far, errors, -1.0)
        if self.max_error is None:
            must = reference_exits_reach(x, start, end, self.envelope, self.thickness)
            if self.deviation is not None:
                must |= np.abs(reference_offsets(x, chosen)).max(axis=1) > self.deviation * self.thickness
            split = must | reference_intersects(x, chosen, self.thickness)
        else:
            must = split = errors.max(axis=1) > self.max_error
        return [{"i0": int(i0[n]), "i1": int(i1[n]), "k": int(best[n]), "x": x[n], "rep": chosen[n],
                 "cost": float(costs[n, best[n]]), "mpe": float(errors[n].max()),
                 "argmax": int(np.argmax(candidate_errors[n])) if far[n].any() else -1,
                 "pmse": float(pmse(x[n], chosen[n])), "length": float(self.s[i1[n]] - self.s[i0[n]]),
                 "split": bool(split[n]), "must": bool(must[n]), "final": False, "reason": ""}
                for n in range(len(i0))]


def learned_like():
    """A library of the kind bootstrapping learns: normalised pieces of a recorded word."""
    x = load("words:Amarsi")[0].x
    cut = np.linspace(0, len(x) - 1, 7).astype(int)
    return PrimitiveLibrary([Primitive.from_path(f"piece{k}", x[a:b + 1])
                             for k, (a, b) in enumerate(zip(cut[:-1], cut[1:]))], precision=40.0, name="pieces")


def segmentation(result):
    return ([(s.start_index, s.end_index, s.primitive, s.reason, s.final) for s in result.segments],
            result.iterations, result.converged, result.history, result.thickness)


@pytest.fixture(scope="module")
def words():
    rng = np.random.default_rng(0)
    hello, ab = load("words:Hello")[0].x, load("words:ab")[0].x
    return {"Hello": hello, "noisy ab": ab + rng.normal(0.0, 0.3, ab.shape)}


@pytest.mark.parametrize("library", [mjm7, mjm51, learned_like])
@pytest.mark.parametrize("params", [{}, {"criterion": "mpe"}, {"criterion": "parallel"}, {"max_error": 0.025},
                                    {"deviation": None, "reach": 1}])
def test_decompositions_equal_those_of_the_plain_matcher(words, library, params, monkeypatch):
    library = library()
    for name, x in words.items():
        fast = Decomposer(library, record_history=True, **params).fit(x).result_
        with monkeypatch.context() as patch:
            patch.setattr(_algorithm, "_Matcher", ReferenceMatcher)
            plain = Decomposer(library, record_history=True, **params).fit(x).result_
        assert segmentation(fast) == segmentation(plain), name
        assert fast.pmse == pytest.approx(plain.pmse, rel=1e-12, abs=0.0)
        for a, b in zip(fast.segments, plain.segments):
            assert (a.pmse, a.max_error) == pytest.approx((b.pmse, b.max_error), rel=1e-12, abs=0.0)


def test_offsets_and_reach_equal_their_plain_formulas():
    rng = np.random.default_rng(1)
    x, x_hat = rng.normal(size=(2, 3, 4, 50, 2))
    x_hat[0, 0, 10:20] = x_hat[0, 0, 10]                  # still points: a zero direction
    np.testing.assert_array_equal(normal_offsets(x, x_hat), reference_offsets(x, x_hat))
    envelope = mjm7().reach_envelope()
    segments = np.cumsum(rng.normal(scale=0.05, size=(200, 30, 2)), axis=1)
    segments[:3, -1] = segments[:3, 0]                     # closed loops
    start, end = segments[:, 0], segments[:, -1]
    for thickness in (0.001, 0.01, 0.05):
        fast = exits_reach(segments, start, end, envelope, thickness)
        np.testing.assert_array_equal(fast, reference_exits_reach(segments, start, end, envelope, thickness))
        assert fast.any() and not fast.all()                # both answers occur


def test_perception_keeps_the_samples_of_the_plain_loop():
    rng = np.random.default_rng(2)
    x = np.cumsum(rng.normal(scale=0.1, size=(400, 2)), axis=0)
    x[100:150] = x[100] + rng.normal(scale=0.01, size=(50, 2))     # a rest phase with jitter
    for thickness in (0.01, 0.05, 0.1, 0.3, 5.0):
        np.testing.assert_array_equal(perceive(x, thickness), reference_perceive(x, thickness))
    assert len(perceive(x, 0.1)) < len(x)


def test_a_library_computes_its_matrices_once_for_every_decomposition():
    library = mjm51()
    first = Decomposer(library).fit(load("words:ab")[0].x).result_.library
    copy = library.copy()
    assert first.stacked(100) is library.stacked(100)
    assert copy.stacked(100) is library.stacked(100)
    assert copy.reach_envelope() is library.reach_envelope()
