"""The iterative decomposition of Sec. 7.2 (Fig. 7.4) and its result table (Tab. 7.1).

Procedure (block numbers of Fig. 7.4):

0. Noise beyond the precision is averaged out (see the notes below), then the
   demonstration is resampled once at equal arc-length steps with a cubic spline
   (:func:`mplearn.trajectory.arc_length_path`, ``resolution`` points); segmentation
   points are indices into this path, and a segment is compared with the primitives
   after linear resampling of that path at ``n_points`` equal arc-length steps.
1-2. The whole path is one segment, matched with the best primitive of the library
   (least criterion, Eq. 7.1-7.3, or most parallel, Eq. 7.4), all primitives at once.
3-4. Among the non-finalised segments the one with the largest maximum error is taken;
   its point of maximum error, Eq. (7.5), is the candidate segmentation point.
5-6. If the demonstration does not cross the primitive beyond its thickness
   (:func:`intersects`: offsets across the primitive beyond the thickness on both
   sides), does not stray more than ``deviation`` thicknesses to one side, and stays
   within the reachable area of the library (:func:`exits_reach`), the segment is
   finalised (10). With ``max_error`` set, the alternative stop rule replaces these
   tests: a segment is finalised once its maximum error is at most ``max_error``
   times the drawing size.
7. Otherwise the left part (segment start to candidate) and the right part (candidate
   to segment end) are matched. The search also tries left parts that start up to
   ``reach`` (``delta``, Tab. 8.1: 2) segmentation points further left and right parts
   that end up to ``reach`` points further right, all in one vectorised call.
8. If the split reproduces neither side better than the old primitive did there (the
   criterion on the same demonstration points), the candidate is rejected and the
   segment finalised (10); only splits asked for by an intersection alone are tested.
9. Otherwise the candidate is established. Neighbouring segmentation points are
   deleted when the longer left (right) part that skips them needs no further
   segmentation (no intersection, within reach: "more general primitives without
   intersections", Sec. 7.2.3); the farthest such reach wins.

The loop ends when every segment is final (or after ``max_iterations`` searches).
An iteration is one search of block 7, accepted or rejected. With a budget of via points
(``via_points``) the segmentation then comes from :mod:`mplearn.decompose._optimal`, with
the iterative algorithm's segmentation points among its candidates (so that within a
budget at least as large it weighs, and in practice beats, that segmentation): every segment final, reason ``"optimal"``.

Choices where the thesis is silent or where we depart from it:

* *One-sided excursions* (``deviation``, default 2 thicknesses). Read literally, the
  intersection test never splits a demonstration that stays on one side of its best
  primitive, however far: an L-shaped corner matched by the most curved arch of
  ``mjm7`` is then final (a single arch), and so are loops beyond the library's
  curvature. We also split when the offset across the primitive exceeds ``deviation``
  thicknesses; ``deviation=None`` restores the literal test.
* *Offsets, not pairings*: both tests use the part of the error vector across the
  primitive (the cross product of Sec. 7.2.3 divided by the direction's norm), so a
  shift of the arc-length pairing along the path, as noise causes, is no intersection.
* *Noise handling before matching*: the thesis compares noisy demonstrations with
  primitives of a given thickness; where the noise of the samples exceeds that
  thickness every segment "intersects" its primitive and the jitter at rest phases
  (strokes that stop at a corner) becomes hooks of spurious segmentation points. The
  noise deviation ``sigma`` is estimated from the second differences of the samples
  (:func:`_noise_level`, robust: a median). If the band ``3 sigma`` exceeds 0.7
  thicknesses, consecutive samples are averaged (Gaussian window in recording order,
  :func:`_denoise`) until the remaining band is 0.7 thicknesses, over at most 8
  samples so that the drawing is not blurred; where 8 are not enough the thickness is
  widened to the remaining band / 0.7 (Sec. 7.2.3: the precision "may be adjusted to
  account for the variance of many samples"). :attr:`Decomposition.thickness` is the
  thickness used. Clean data (words, machine-made compositions) are left untouched.
* *Perception at the precision*: samples closer than the thickness to the previous
  kept sample are dropped before the spline resampling (:func:`perceive`), so that the
  jitter of noisy samples at rest phases does not turn into scribbles of arc length
  (the price: the tip of a cusp may be cut by up to one thickness).
* *Block 8*: the split improves the reproduction if the criterion of at least one side
  beats the old primitive restricted to that side, on the same demonstration points
  (a whole-segment comparison rejects the first splits of long words, where the
  arc-length pairing of one primitive with a whole word is meaningless). The test
  only guards splits asked for by an intersection alone: a segment that leaves the
  reachable area, strays beyond ``deviation`` thicknesses or (stop rule by error)
  exceeds ``max_error`` has features that must be captured (Sec. 7.2.4) and is split.
* *Reachable area*: the area that the library's normalised primitives sweep
  (:meth:`PrimitiveLibrary.reach_envelope`), widened by the thickness.
* The *drawing area* of the precision is the
bounding box of the demonstration (its shortest side, but at least a tenth of its
longest, so that a nearly straight demonstration keeps a usable thickness); the
thickness is that size divided by the precision ``p``; a candidate closer than
``min_steps`` path samples to an end of its segment finalises the segment.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import BaseEstimator
from mplearn._params import POSITIVE, Interval, Options
from mplearn._typing import ArrayLike
from mplearn.decompose._criteria import (
    CRITERIA,
    _complex,
    _crosses,
    _placed_pmse,
    _primitive_terms,
    criterion_cost,
    exits_reach,
    normal_offsets,
    place,
    pmse,
)
from mplearn.decompose._library import LibrarySpec, PrimitiveLibrary, _as_path, check_precision, load_library
from mplearn.decompose._optimal import optimal_segmentation
from mplearn.trajectory import Trajectory, arc_length_path, cumulative_arc_length

# Noise handling before matching (see the module notes): the band that holds the
# measurement noise (in standard deviations), and what of that band may remain after
# averaging, as a fraction of the thickness.
_NOISE_BAND = 3.0
_RESIDUAL_BAND = 0.7
_MAX_AVERAGED = 8.0

__all__ = ["Decomposer", "Decomposition", "Segment", "decompose", "drawing_size"]


@dataclass(frozen=True)
class Segment:
    """One row of Tab. 7.1: a placed primitive.

    Attributes
    ----------
    primitive : str
        Id of the primitive in the library.
    start, end : tuple of float
        Start and end points (units of the demonstration).
    scale : float
        ``|end - start|``: the primitive's unit chord is scaled to this length.
    angle : float
        Rotation in radians, ``atan2`` of ``end - start``.
    final : bool
        Whether the segment was finalised (no further decomposition).
    start_index, end_index : int
        Indices of the segmentation points in :attr:`Decomposition.path`.
    max_error, pmse : float
        Eq. (7.1) and Eq. (7.2) between the segment and its primitive.
    reason : str
        Why the segment is final: ``"fits"`` (blocks 5-6: no intersection, within
        reach), ``"no improvement"`` (block 8), ``"too short"`` (no candidate point at
        least ``min_chord`` thicknesses from both ends), ``"optimal"`` (the
        ``via_points`` budget); ``""`` if not final.
    """

    primitive: str
    start: tuple
    end: tuple
    scale: float
    angle: float
    final: bool
    start_index: int
    end_index: int
    max_error: float
    pmse: float
    reason: str = ""

    def as_dict(self) -> dict:
        return {"primitive": self.primitive, "start": list(self.start), "scale": self.scale,
                "angle": self.angle, "final": self.final, "end": list(self.end),
                "start_index": self.start_index, "end_index": self.end_index,
                "max_error": self.max_error, "pmse": self.pmse, "reason": self.reason}


@dataclass
class Decomposition:
    """The result: the segment table (Tab. 7.1) and how it was reached.

    Attributes
    ----------
    segments : list of Segment
    path : ndarray, shape (resolution, 2)
        The demonstration resampled at equal arc-length steps.
    library : PrimitiveLibrary
    pmse : float
        Eq. (7.2) of the whole reproduction: the arc-length weighted mean of the
        segments' PMSE (squared units of the demonstration).
    iterations : int
        Searches of block 7 (accepted or rejected).
    seconds : float
        Wall time of the decomposition.
    thickness : float
        The primitives' thickness in units of the demonstration (drawing size / p,
        widened where the noise of the samples exceeds it, see the module notes).
    criterion : str
    converged : bool
        False when ``max_iterations`` stopped the loop.
    history : list of list of tuple
        With ``record_history``: after each accepted split, the segmentation as
        ``(start_index, end_index, primitive_id)`` triples (iteration 1 is the start).
    settings : dict
        The decomposition settings that produced it (:meth:`Decomposer.settings`):
        ``precision, stop_rule, max_error, deviation, reach, criterion, n_points``;
        two results are comparable when their settings are equal.
    """

    segments: list
    path: np.ndarray
    library: PrimitiveLibrary
    pmse: float
    iterations: int
    seconds: float
    thickness: float
    criterion: str
    converged: bool = True
    history: list = field(default_factory=list)
    settings: dict = field(default_factory=dict)

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def n_via_points(self) -> int:
        """Segmentation points inside the demonstration: ``n_segments - 1``."""
        return len(self.segments) - 1

    @property
    def segmentation_points(self) -> np.ndarray:
        """All segmentation points, both ends included, shape (n_segments + 1, 2)."""
        return np.array([s.start for s in self.segments] + [self.segments[-1].end])

    def table(self) -> list[dict]:
        """Tab. 7.1 as a list of rows ``{"primitive", "start", "scale", "angle", "final", ...}``."""
        return [s.as_dict() for s in self.segments]

    def reproduce(self, n_points: int = 50) -> np.ndarray:
        """The reproduction as one path: the placed primitives joined end to end.

        Parameters
        ----------
        n_points : int, default 50
            Points per primitive (equal arc-length steps).

        Returns
        -------
        ndarray, shape (n_segments * (n_points - 1) + 1, 2)
        """
        return join_primitives(self.library, [s.primitive for s in self.segments],
                         [s.start for s in self.segments], [s.end for s in self.segments],
                         n_points)

    def to_dict(self) -> dict:
        """The JSON document of the ``decompose`` command."""
        return {"segments": self.table(), "pmse": self.pmse, "n_via_points": self.n_via_points,
                "n_segments": self.n_segments, "iterations": self.iterations,
                "seconds": self.seconds, "thickness": self.thickness,
                "library": self.library.name, "converged": self.converged, **self.settings}


def join_primitives(library: PrimitiveLibrary, ids: Sequence[str], starts: ArrayLike, ends: ArrayLike,
              n_points: int = 50) -> np.ndarray:
    """Join primitives ``ids`` placed from ``starts[i]`` to ``ends[i]`` into one path."""
    paths = library.stacked(n_points)
    index = {id: i for i, id in enumerate(library.ids)}
    pieces = []
    for k, (id, a, b) in enumerate(zip(ids, starts, ends)):
        placed = place(paths[index[id]][None], np.asarray(a, float), np.asarray(b, float))[0]
        pieces.append(placed if k == 0 else placed[1:])
    return np.concatenate(pieces)


def drawing_size(x: ArrayLike) -> float:
    """The size of the drawing area of a path: the shortest side of its bounding box.

    At least a tenth of the longest side, so that a nearly straight path keeps a
    usable thickness. Units of ``x``.
    """
    sides = np.ptp(np.asarray(x, dtype=float), axis=0)
    return float(max(sides.min(), 0.1 * sides.max()))


def perceive(x: ArrayLike, thickness: float) -> np.ndarray:
    """Drop samples closer than ``thickness`` to the previously kept sample.

    What an agent of this precision can tell apart: jitter of noisy samples within
    the thickness, as at rest phases, would otherwise become scribbles of spurious
    arc length in the spline resampling. The first and last samples are always kept;
    on clean data sampled more finely than the thickness the path moves by less than
    the thickness, except that the tip of a cusp may be cut by up to one thickness
    (visible with coarse libraries, e.g. mjm7 at p = 20).

    Parameters
    ----------
    x : ndarray, shape (n_steps, 2)
    thickness : float

    Returns
    -------
    ndarray, shape (n_kept, 2)
    """
    # the distance to the previous sample is the distance to the last kept one
    # whenever that sample was kept (the same subtraction): computed for all at once
    steps = np.hypot(*(x[1:] - x[:-1]).T).tolist()
    keep, last, kept_last = [0], x[0], True
    for i in range(1, len(x) - 1):
        if (steps[i - 1] if kept_last else np.hypot(*(x[i] - last))) >= thickness:
            keep.append(i)
            last, kept_last = x[i], True
        else:
            kept_last = False
    if np.hypot(*(x[-1] - last)) < thickness and len(keep) > 1:
        keep.pop()
    keep.append(len(x) - 1)
    return x[keep]


def _noise_level(x) -> float:
    """A robust estimate of the measurement noise of the samples ``x`` (units of ``x``).

    The standard deviation of independent noise per coordinate, from the second
    differences of consecutive samples: white noise of deviation ``sigma`` gives them
    the deviation ``sqrt(6) sigma``, while a smooth movement sampled densely adds
    little, and the median (scaled to a deviation by 1.4826) ignores the few samples
    at corners and fast turns. Clean recordings give a value far below the thickness.
    """
    x = np.asarray(x, dtype=float)
    if len(x) < 5:
        return 0.0
    second = np.diff(x, n=2, axis=0)
    return float(1.4826 * np.median(np.abs(second)) / np.sqrt(6.0))


def _denoise(x, sigma: float, thickness: float) -> tuple[np.ndarray, float]:
    """Average consecutive samples until the noise band fits within the thickness.

    A Gaussian moving average over the samples, in recording order (so that the many
    samples of a rest phase, as at a corner where the strokes stop, collapse to their
    mean), of the width that averages ``n = (3 sigma / (0.7 thickness))^2`` samples (a
    Gaussian window of deviation ``w`` samples averages ``2 sqrt(pi) w``): the band of
    the remaining noise, ``3 sigma / sqrt(n)``, is then 0.7 thicknesses. At most 8
    samples are averaged, so that the drawing is not blurred; where that is not enough
    the thickness is widened to the remaining band / 0.7 (the precision adjusted to the
    variance of the samples, Sec. 7.2.3).

    Returns
    -------
    x : ndarray, shape (n_steps, 2)
    thickness : float
    """
    from scipy.ndimage import gaussian_filter1d
    n = min((_NOISE_BAND * sigma / (_RESIDUAL_BAND * thickness)) ** 2, _MAX_AVERAGED)
    x = gaussian_filter1d(x, n / (2.0 * np.sqrt(np.pi)), axis=0, mode="nearest")
    return x, max(thickness, _NOISE_BAND * sigma / np.sqrt(n) / _RESIDUAL_BAND)


def validate_path(x: Trajectory | ArrayLike, name: str = "the demonstration") -> np.ndarray:
    """A 2-D demonstration (Trajectory or array) as a checked array of shape (n_steps, 2).

    Raises
    ------
    TypeError, ValueError
        Naming ``name``: not numeric, not 2-D, fewer than two samples, NaN or infinite
        values, or a path of length zero.
    """
    x = _as_path(name, x.x if isinstance(x, Trajectory) else x, unit="samples")
    if not np.any(np.diff(x, axis=0)):
        raise MplearnValueError(f"{name} has path length zero: all its points coincide")
    return x


def _norm(v: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(v, axis=-1)`` of 2-D vectors ``(..., 2)``, the same arithmetic."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


class _Matcher:
    """Vectorised matching of candidate segments of one resampled path."""

    def __init__(self, path, library, criterion, n_points, thickness, max_error, deviation=None,
                 min_chord=0.0):
        self.path, self.s = path, cumulative_arc_length(path)
        self.points = _complex(np.ascontiguousarray(path))       # one interpolation for both axes
        self.paths = library.stacked(n_points)
        self.terms = _primitive_terms(self.paths) if criterion == "pmse" else None
        self.envelope = library.reach_envelope()
        self.criterion, self.thickness, self.max_error = criterion, thickness, max_error
        self.deviation, self.min_chord = deviation, min_chord
        self.u = np.linspace(0.0, 1.0, n_points)

    def resample(self, i0, i1) -> np.ndarray:
        """Segments ``[i0, i1]`` at equal arc-length steps, shape (n, n_points, 2)."""
        targets = self.s[i0, None] + (self.s[i1] - self.s[i0])[:, None] * self.u
        x = np.interp(targets.ravel(), self.s, self.points).view(np.float64)
        x = x.reshape(*targets.shape, 2)
        x[:, 0], x[:, -1] = self.path[i0], self.path[i1]
        return x

    def improves(self, seg: dict, c: int, left: dict, right: dict) -> bool:
        """Block 8: does the split at ``c`` reproduce either side better than ``seg`` did?

        The old primitive, restricted to the arc-length range of each side, is compared
        with that side's new primitive on the same demonstration points.
        """
        fraction = (self.s[c] - self.s[seg["i0"]]) / (self.s[seg["i1"]] - self.s[seg["i0"]])
        rep = _complex(seg["rep"])
        for part, (low, high) in ((left, (0.0, fraction)), (right, (fraction, 1.0))):
            old = np.interp(low + (high - low) * self.u, self.u, rep).view(np.float64).reshape(-1, 2)
            if part["cost"] < float(criterion_cost(self.criterion, part["x"], old)):
                return True
        return False

    def match(self, i0, i1) -> list[dict]:
        i0, i1 = np.asarray(i0, dtype=int), np.asarray(i1, dtype=int)
        x = self.resample(i0, i1)                                   # (n, N, 2)
        start, end = self.path[i0], self.path[i1]
        rows = np.arange(len(i0))
        if self.criterion == "pmse":                                # one product, no placing
            costs = _placed_pmse(x, self.terms)                     # (n, K)
            best = np.argmin(costs, axis=1)
            chosen = place(self.paths[best][:, None], start, end)[:, 0]
        else:
            reproductions = place(self.paths, start, end)           # (n, K, N, 2)
            costs = criterion_cost(self.criterion, x[:, None], reproductions)   # (n, K)
            best = np.argmin(costs, axis=1)
            chosen = reproductions[rows, best]                      # (n, N, 2)
        errors = _norm(x - chosen)                                  # (n, N)
        # Eq. (7.5) among the points that lie at least min_chord from both segment ends
        far = np.minimum(_norm(x - start[:, None]), _norm(x - end[:, None])) >= self.min_chord
        if self.max_error is None:
            offsets = normal_offsets(x, chosen)
            must = exits_reach(x, start, end, self.envelope, self.thickness)
            if self.deviation is not None:
                must |= np.abs(offsets).max(axis=1) > self.deviation * self.thickness
            split = must | _crosses(offsets, self.thickness)
        else:
            must = split = errors.max(axis=1) > self.max_error
        argmax = np.where(far.any(axis=1), np.argmax(np.where(far, errors, -1.0), axis=1), -1)
        columns = zip(i0.tolist(), i1.tolist(), best.tolist(), x, chosen, costs[rows, best].tolist(),
                      errors.max(axis=1).tolist(), argmax.tolist(), pmse(x, chosen).tolist(),
                      (self.s[i1] - self.s[i0]).tolist(), split.tolist(), must.tolist())
        return [{"i0": a, "i1": b, "k": k, "x": xn, "rep": rep, "cost": cost, "mpe": mpe, "argmax": am,
                 "pmse": pm, "length": length, "split": sp, "must": mu, "final": False, "reason": ""}
                for a, b, k, xn, rep, cost, mpe, am, pm, length, sp, mu in columns]


class Decomposer(BaseEstimator):
    """Decompose a 2-D trajectory into a sequence of library primitives (Ch. 7).

    Parameters
    ----------
    library : {"mjm7", "mjm51", "elm"}, path or PrimitiveLibrary, default "mjm51"
    criterion : {"pmse", "mpe", "area", "parallel"}, default "pmse"
        Matching criterion, Eq. (7.2), (7.1), (7.3) or (7.4); the thesis's default is PMSE.
    precision : float, optional
        ``p``; default the library's (20 for mjm7/ELM, 100 for mjm51).
    reach : int, default 2
        ``delta`` (Tab. 8.1): how many neighbouring segmentation points the left/right
        search may delete on each side.
    max_error : float, optional
        The alternative stop rule: split while the maximum error exceeds
        ``max_error * drawing size`` (Tab. 8.1's error margin ``epsilon`` = 0.025).
        ``None`` (default) uses the intersection and reachable-area tests.
    n_points : int, default 100
        ``N`` of Eq. (7.1)-(7.4): samples per compared segment.
    resolution : int, optional
        Points of the arc-length resampled demonstration; default ``max(n_steps, 500)``.
    drawing_area : float, optional
        Size of the drawing area in units of the demonstration; default
        :func:`drawing_size` of the demonstration.
    min_steps : int, default 3
        A candidate point must be this many path samples away from its segment's ends.
    max_iterations : int, default 1000
    record_history : bool, default False
    deviation : float or None, default 2.0
        Also split a segment whose demonstration strays more than ``deviation``
        thicknesses across its primitive, even on one side only (see the module notes);
        ``None`` is the thesis's literal intersection test.
    min_chord : float, default 2.0
        A candidate point must lie at least ``min_chord`` thicknesses from both ends
        of its segment (a primitive is longer than it is thick).
    via_points : int, optional
        The third stop rule, not the thesis's: a budget. Instead of the iterative
        algorithm, the segmentation with the least PMSE among those with at most
        ``via_points`` via points (dynamic programming,
        :func:`mplearn.decompose.optimal_segmentation`); every segment's chord is at
        least ``min_chord`` thicknesses. Two libraries decomposed with the same budget
        are compared at equal compactness. Needs ``criterion="pmse"`` and no
        ``max_error``.

    Attributes
    ----------
    result_ : Decomposition

    See Also
    --------
    mplearn.decompose.compare_libraries : several libraries under identical settings.
    mplearn.bootstrap.Bootstrapper : learns a library by decomposing with it (Ch. 8).

    References
    ----------
    .. [1] A. Soltoggio, A. Lemme. Movement primitives as a robotic tool to interpret
       trajectories through learning-by-doing. *International Journal of Automation and
       Computing* 10(5), 375-386, 2013. :doi:`10.1007/s11633-013-0734-9`
    .. [2] R. Bellman. On the approximation of curves by line segments using dynamic
       programming. *Communications of the ACM* 4(6), 284, 1961. :doi:`10.1145/366573.366611`
       (the budget rule, ``via_points``)

    Examples
    --------
    >>> from mplearn.data import load
    >>> from mplearn.decompose import Decomposer
    >>> hello = load("words:Hello")[0]
    >>> result = Decomposer("mjm51").fit(hello).result_
    >>> bool(result.n_segments > 10), result.n_via_points == result.n_segments - 1
    (True, True)
    >>> Decomposer("mjm51", via_points=12).fit(hello).result_.n_via_points <= 12
    True
    """

    def __init__(self, library: LibrarySpec = "mjm51", criterion: str = "pmse", precision: float | None = None,
                 reach: int = 2, max_error: float | None = None, n_points: int = 100, resolution: int | None = None,
                 drawing_area: float | None = None, min_steps: int = 3, max_iterations: int = 1000, record_history: bool = False,
                 deviation: float | None = 2.0, min_chord: float = 2.0, via_points: int | None = None):
        self.deviation = deviation
        self.via_points = via_points
        self.min_chord = min_chord
        self.library = library
        self.criterion = criterion
        self.precision = precision
        self.reach = reach
        self.max_error = max_error
        self.n_points = n_points
        self.resolution = resolution
        self.drawing_area = drawing_area
        self.min_steps = min_steps
        self.max_iterations = max_iterations
        self.record_history = record_history

    _constraints = {
        "criterion": [Options(*CRITERIA)],
        "reach": [Interval(int, 0, None)], "n_points": [Interval(int, 3, None)],
        "min_steps": [Interval(int, 1, None)], "max_iterations": [Interval(int, 0, None)],
        "resolution": [Interval(int, 10, None), None],
        "via_points": [Interval(int, 0, None), None],
        "max_error": [POSITIVE, None], "drawing_area": [POSITIVE, None],
        "deviation": [POSITIVE, None], "min_chord": [Interval(float, 0, None)],
    }

    def _check_relations(self) -> None:
        if self.via_points is not None and (self.criterion != "pmse" or self.max_error is not None):
            raise MplearnValueError("via_points minimises the PMSE: it needs criterion='pmse' and no max_error")
        if self.precision is not None:
            check_precision(self.precision)

    def settings(self, library: LibrarySpec | None = None) -> dict:
        """The settings a decomposition with ``library`` runs under (JSON-able).

        ``precision`` is this decomposer's, or else the library's own (Sec. 7.2.3);
        ``stop_rule`` is ``"intersection"`` (blocks 5-6 of Fig. 7.4, with the
        one-sided ``deviation``), ``"max_error"`` or ``"via_points"`` (the budget).
        """
        precision = self.precision if self.precision is not None else load_library(library or self.library).precision
        rule = ("via_points" if self.via_points is not None
                else "intersection" if self.max_error is None else "max_error")
        return {"precision": float(precision), "stop_rule": rule,
                "via_points": None if self.via_points is None else int(self.via_points),
                "max_error": None if self.max_error is None else float(self.max_error),
                "deviation": None if self.deviation is None else float(self.deviation),
                "reach": int(self.reach), "criterion": self.criterion, "n_points": int(self.n_points)}

    def fit(self, X: Trajectory | ArrayLike) -> Decomposer:
        """Decompose ``X``.

        Parameters
        ----------
        X : Trajectory or array-like, shape (n_steps, 2)
            Only the path counts (the algorithm is agnostic to timing).

        Returns
        -------
        self
        """
        self.validate_params()
        x = validate_path(X)
        library = load_library(self.library)
        if len(library) == 0:
            raise MplearnValueError("library is empty")
        library.stacked(int(self.n_points))     # computed once per library, not per call:
        library.reach_envelope()                # the copy below shares them
        library = library.copy()         # the result keeps the primitives it used
        if self.precision is not None:
            library.precision = self.precision
        started = time.perf_counter()
        resolution = int(self.resolution or max(len(x), 500))
        size = float(self.drawing_area or drawing_size(x))
        thickness = size / library.precision
        sigma = _noise_level(x)
        if _NOISE_BAND * sigma > _RESIDUAL_BAND * thickness:    # noise beyond the precision
            x, thickness = _denoise(x, sigma, thickness)
        path = arc_length_path(perceive(x, thickness), resolution)
        max_error = None if self.max_error is None else float(self.max_error) * size
        matcher = _Matcher(path, library, self.criterion, int(self.n_points), thickness, max_error,
                           self.deviation, self.min_chord * thickness)
        segments, iterations, converged, history = self._refine_segments(matcher, library, resolution)
        if self.via_points is not None:
            segments = self._within_budget(path, library, matcher, segments, thickness)
        seconds = time.perf_counter() - started
        total = matcher.s[-1]
        self.result_ = Decomposition(
            segments=[_segment(seg, path, library) for seg in segments], path=path,
            library=library, pmse=float(sum(s["pmse"] * s["length"] for s in segments) / total),
            iterations=iterations, seconds=seconds, thickness=thickness,
            criterion=self.criterion, converged=converged, history=history,
            settings=self.settings(library))
        return self


    def _refine_segments(self, matcher: _Matcher, library: PrimitiveLibrary, resolution: int) -> tuple:
        """Fig. 7.4's loop from one segment over the whole path (blocks 3-10).

        Returns ``(segments, iterations, converged, history)``: the final segments, the
        splits tried, whether the loop ended before ``max_iterations``, and the
        segmentation after every accepted split (with ``record_history``).
        """
        iterations, converged, reach = 0, True, int(self.reach)
        segments = matcher.match([0], [resolution - 1])
        history = [[(0, resolution - 1, library.ids[segments[0]["k"]])]] if self.record_history else []
        while True:
            open_ = [j for j, seg in enumerate(segments) if not seg["final"]]
            if not open_:
                break
            j = max(open_, key=lambda j: segments[j]["mpe"])            # blocks 3-4
            seg = segments[j]
            if not seg["split"]:                                      # blocks 5-6
                seg["final"], seg["reason"] = True, "fits"            # block 10
                continue
            if iterations >= self.max_iterations:
                converged = False
                break
            iterations += 1
            width = seg["i1"] - seg["i0"]
            if seg["argmax"] < 0:                                     # nothing to split at
                seg["final"], seg["reason"] = True, "too short"
                continue
            c = seg["i0"] + int(round(seg["argmax"] / (self.n_points - 1) * width))
            if c - seg["i0"] < self.min_steps or seg["i1"] - c < self.min_steps:
                seg["final"], seg["reason"] = True, "too short"
                continue
            n_left = min(reach, j) + 1
            n_right = min(reach, len(segments) - 1 - j) + 1
            starts = [segments[j - k]["i0"] for k in range(n_left)]
            ends = [segments[j + r]["i1"] for r in range(n_right)]
            found = matcher.match(starts + [c] * n_right, [c] * n_left + ends)   # block 7
            lefts, rights = found[:n_left], found[n_left:]
            if not seg["must"] and not matcher.improves(seg, c, lefts[0], rights[0]):   # block 8
                seg["final"], seg["reason"] = True, "no improvement"
                continue
            k = max([0] + [k for k in range(1, n_left) if not lefts[k]["split"]])
            r = max([0] + [r for r in range(1, n_right) if not rights[r]["split"]])
            segments[j - k:j + r + 1] = [lefts[k], rights[r]]       # block 9
            if self.record_history:
                history.append([(s["i0"], s["i1"], library.ids[s["k"]]) for s in segments])
        return segments, iterations, converged, history

    def _within_budget(self, path, library, matcher, segments, thickness) -> list:
        """The least-PMSE segments within the ``via_points`` budget, seeded with ``segments``."""
        seeds = [seg["i0"] for seg in segments[1:]]
        points, _ = optimal_segmentation(path, library.stacked(int(self.n_points)), int(self.via_points),
                                         self.min_chord * thickness, seeds=seeds)
        optimal = matcher.match(points[:-1], points[1:])
        for seg in optimal:
            seg["final"], seg["reason"] = True, "optimal"
        return optimal


def _segment(seg: dict, path: np.ndarray, library: PrimitiveLibrary) -> Segment:
    a, b = path[seg["i0"]], path[seg["i1"]]
    d = b - a
    return Segment(primitive=library.ids[seg["k"]], start=(float(a[0]), float(a[1])),
                   end=(float(b[0]), float(b[1])), scale=float(np.hypot(*d)),
                   angle=float(np.arctan2(d[1], d[0])), final=bool(seg["final"]),
                   start_index=seg["i0"], end_index=seg["i1"], max_error=seg["mpe"],
                   pmse=seg["pmse"], reason=seg["reason"])


def decompose(X: Trajectory | ArrayLike, library: LibrarySpec = "mjm51", **params: Any) -> Decomposition:
    """Decompose a 2-D trajectory; shorthand for ``Decomposer(library, **params).fit(X).result_``."""
    return Decomposer(library, **params).fit(X).result_


def compose_primitives(library: LibrarySpec, ids: Sequence[str], scales: ArrayLike, angles: ArrayLike,
                       start: ArrayLike = (0.0, 0.0), n_points: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """A machine-made trajectory: primitives ``ids`` chained with given scales and angles.

    Segment ``i`` runs from the end of segment ``i - 1`` (the first from ``start``) to
    that point plus ``scales[i] * (cos angles[i], sin angles[i])`` (Fig. 7.6, 7.7).

    Returns
    -------
    path : ndarray, shape (len(ids) * (n_points - 1) + 1, 2)
    corners : ndarray, shape (len(ids) + 1, 2)
        The junctions, both ends included.
    """
    library = load_library(library)
    scales, angles = np.asarray(scales, dtype=float), np.asarray(angles, dtype=float)
    if not (len(ids) == len(scales) == len(angles)) or len(ids) == 0:
        raise MplearnValueError("ids, scales and angles must have the same, nonzero length")
    if np.any(~np.isfinite(scales)) or np.any(scales <= 0):
        raise MplearnValueError(f"scales must be positive, got {scales}")
    steps = scales[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    corners = np.vstack([np.zeros(2), np.cumsum(steps, axis=0)]) + np.asarray(start, dtype=float)
    return join_primitives(library, list(ids), corners[:-1], corners[1:], n_points), corners
