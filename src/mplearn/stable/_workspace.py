"""The workspace Omega: axis-aligned boxes, their samples and scans (Sec. 3.3.2).

:class:`Box` holds Omega (``[low, high]``) with uniform samples of its interior and its
border (with outward normals), regular and low-discrepancy scans; :func:`workspace_box`
makes Omega from the demonstrations (40 % larger than the data, Tab. 4.2), and
:func:`lies_flat` tells demonstrations that lie on a line or plane.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

__all__ = ["Box", "lies_flat", "relative_spread", "workspace_box"]


@dataclass(frozen=True, eq=False)
class Box:
    """An axis-aligned hypercube ``Omega = [low, high]`` (Sec. 3.3.2); immutable.

    Attributes
    ----------
    low, high : ndarray, shape (n_dims,)
        Corners, in the units of the data (LASA: mm), ``low < high``.
    """

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self):
        low = np.asarray(self.low, dtype=float).ravel()
        high = np.asarray(self.high, dtype=float).ravel()
        if low.shape != high.shape or not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise MplearnValueError(f"low and high must be finite vectors of one length, got {low} and {high}")
        if np.any(low >= high):
            raise MplearnValueError(f"the box needs low < high in every dimension, got {low} and {high}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def n_dims(self) -> int:
        return len(self.low)

    @property
    def span(self) -> np.ndarray:
        return self.high - self.low

    def contains(self, x: ArrayLike) -> np.ndarray:
        """Boolean mask, shape (n,), of the points of ``x`` (n, d) inside the closed box."""
        x = np.asarray(x, dtype=float)
        return np.all((x >= self.low) & (x <= self.high), axis=-1)

    def project(self, x: ArrayLike) -> np.ndarray:
        """Closest points of the box (Alg. 4.3, line 3): outside points go onto the border."""
        return np.clip(np.asarray(x, dtype=float), self.low, self.high)

    def sample_interior(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform in the box, shape (n, d)."""
        return rng.uniform(self.low, self.high, size=(int(n), self.n_dims))

    def _faces(self):
        """Face areas (2 d,), each face given by (axis, side) with side 0 = low, 1 = high."""
        d = self.n_dims
        area = np.array([np.prod(np.delete(self.span, axis)) for axis in range(d)])
        return np.repeat(area, 2), np.repeat(np.arange(d), 2), np.tile([0, 1], d)

    def sample_border(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n`` points uniform on the surface ``dOmega`` and their outward unit normals.

        Returns
        -------
        points, normals : ndarray, shape (n, d)
        """
        area, axes, sides = self._faces()
        face = rng.choice(len(area), size=int(n), p=area / area.sum())
        points = self.sample_interior(rng, n)
        normals = np.zeros_like(points)
        rows = np.arange(int(n))
        points[rows, axes[face]] = np.where(sides[face] == 1, self.high[axes[face]], self.low[axes[face]])
        normals[rows, axes[face]] = np.where(sides[face] == 1, 1.0, -1.0)
        return points, normals

    def grid(self, n_per_dim: int) -> np.ndarray:
        """Scan points covering the box, shape (n, d): a regular grid, or a linear-size set.

        The regular grid of ``n_per_dim ** d`` points when that is at most
        :data:`MAX_GRID_POINTS` (every grid of 1-D to 3-D NiVF and its check); beyond,
        where the grid grows exponentially with ``d`` (9^7 = 4.8 million points for the
        7-D refinement), ``SCAN_POINTS_PER_DIM * d`` points of a scrambled Halton
        sequence (seed 0, so the same box gives the same points): a low-discrepancy set
        that covers the box evenly at a cost linear in ``d``.
        """
        n_per_dim, d = int(n_per_dim), self.n_dims
        if n_per_dim ** d <= MAX_GRID_POINTS:
            axes = [np.linspace(lo, hi, n_per_dim) for lo, hi in zip(self.low, self.high)]
            return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d)
        return self.low + _halton(d, SCAN_POINTS_PER_DIM * d) * self.span

    def border_grid(self, n_per_dim: int) -> tuple[np.ndarray, np.ndarray]:
        """Scan points on every face and their outward normals, shapes (n, d).

        Per face the regular ``(d - 1)``-dimensional grid of :meth:`grid` (low face
        before high face, axis by axis) while all ``2 d`` faces together hold at most
        :data:`MAX_GRID_POINTS`; beyond, ``SCAN_POINTS_PER_DIM / 2`` scrambled Halton
        points per face (``SCAN_POINTS_PER_DIM * d`` in all).
        """
        n_per_dim, d = int(n_per_dim), self.n_dims
        regular = 2 * d * n_per_dim ** (d - 1) <= MAX_GRID_POINTS
        points, normals = [], []
        for axis in range(d):
            others = [k for k in range(d) if k != axis]
            if d == 1:
                face = np.empty((1, 0))
            elif regular:
                face = Box(self.low[others], self.high[others]).grid(n_per_dim)
            else:
                face = self.low[others] + _halton(d - 1, SCAN_POINTS_PER_DIM // 2,
                                                  seed=axis) * self.span[others]
            for side, value in ((-1.0, self.low[axis]), (1.0, self.high[axis])):
                part = np.empty((len(face), d))
                part[:, others] = face
                part[:, axis] = value
                normal = np.zeros_like(part)
                normal[:, axis] = side
                points.append(part)
                normals.append(normal)
        return np.vstack(points), np.vstack(normals)


MAX_GRID_POINTS = 100_000
SCAN_POINTS_PER_DIM = 5000


@lru_cache(maxsize=32)
def _halton(d: int, n: int, seed: int = 0) -> np.ndarray:
    """``n`` points of a scrambled Halton sequence in ``[0, 1)^d`` (reproducible, read-only).

    Radical inverses ``i = 1 .. n`` in the first ``d`` primes, each digit level mapped
    through its own random permutation (seeded): the scrambling of Owen's random digit
    permutations that ``scipy.stats.qmc.Halton`` uses, computed here in a few
    vectorised passes (scipy.stats alone takes a second to import) and cached, since
    the refinement and the ex-post check ask for the same points again.
    """
    rng = np.random.default_rng(seed)
    index = np.arange(1, int(n) + 1)
    points = np.empty((int(n), int(d)))
    for axis, base in enumerate(_primes(int(d))):
        rest, scale, value = index.copy(), 1.0 / base, np.zeros(int(n))
        for _ in range(int(np.ceil(np.log(n + 1) / np.log(base))) + 1):
            value += rng.permutation(base)[rest % base] * scale
            rest //= base
            scale /= base
        points[:, axis] = value
    points.flags.writeable = False
    return points


def _primes(count: int) -> list[int]:
    found = []
    candidate = 2
    while len(found) < count:
        if all(candidate % p for p in found if p * p <= candidate):
            found.append(candidate)
        candidate += 1
    return found


def workspace_box(points: ArrayLike, margin: float = 0.4, include: ArrayLike | None = None) -> Box:
    """The workspace Omega: the bounding box of ``points`` enlarged by ``margin``.

    Tab. 4.2: "the workspace is 40% bigger than the area covered by the training
    data"; read here as each side of the bounding box being ``1 + margin`` times as long
    (``margin / 2`` of the side added at either end).

    Parameters
    ----------
    points : array-like, shape (n, d)
    margin : float, default 0.4
    include : array-like, shape (d,), optional
        A point the box must contain (the target).
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or len(points) == 0 or not np.all(np.isfinite(points)):
        raise MplearnValueError(f"points must be a finite (n, d) array, got shape {points.shape}")
    if not np.isfinite(margin) or margin < 0:
        raise MplearnValueError(f"margin must be a number >= 0, got {margin}")
    if include is not None:
        points = np.vstack([points, np.asarray(include, dtype=float)[None, :]])
    low, high = points.min(axis=0), points.max(axis=0)
    span = high - low
    span = np.where(span > 0, span, max(float(span.max()), 1.0))
    return Box(low - 0.5 * margin * span, high + 0.5 * margin * span)


#: Positions lie flat when their spread in some direction is below this share of their
#: largest spread (:func:`lies_flat`).
FLAT_SPREAD = 1e-6


def relative_spread(points: ArrayLike) -> float:
    """The smallest over the largest singular value of the centred ``points``: 0 when they
    lie in a proper affine subspace (a line in 2-D, a plane in 3-D; always for fewer than
    ``d + 1`` points), 1 when they spread alike in every direction.

    Parameters
    ----------
    points : array-like, shape (n, d)

    Returns
    -------
    float
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or len(points) == 0:
        raise MplearnValueError(f"points must be an (n, d) array, got shape {points.shape}")
    values = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    if len(values) < points.shape[1] or not values[0] > 0:
        return 0.0
    return float(values[-1] / values[0])


def lies_flat(points: ArrayLike) -> bool:
    """Whether ``points`` lie in a proper affine subspace: a straight stroke in 2-D, a
    planar motion in 3-D.

    True when their :func:`relative_spread` is at most ``FLAT_SPREAD`` (1e-6). Off such
    a subspace no sample constrains a field learned from the points (see NiVF's
    ``epsilon``). Data that are not exactly flat are far above the bound: the LASA shapes
    at least 0.16 (Line), a single LASA demonstration 0.009, a straight stroke with 0.1 %
    noise 0.0025 (docs/results/flat_demos.md).

    Parameters
    ----------
    points : array-like, shape (n, d)

    Returns
    -------
    bool
    """
    return relative_spread(points) <= FLAT_SPREAD
