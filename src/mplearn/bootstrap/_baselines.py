"""Libraries without a cycle: what bootstrapping must beat at equal size and encoding.

A learning step earns its place only against the simplest thing that could work. For a
bootstrapped library that is *no cycle at all*: decompose the training demonstrations
once, cut every segment and every pair of consecutive segments from them (the chunks of
Fig. 8.2, cut from the demonstration), encode each chunk once as the cycle encodes a
primitive (a DMP of the Bootstrapper's parameters fitted to that chunk alone, Eq.
8.2-8.3), and keep a random subset of the library's size. Two cuts:

* :func:`one_pass_library`: at the segmentation points of one decomposition with a
  given library under the cycle's stop rule (default the hand-made ``mjm51``, which
  finds the strokes of handwriting: the strongest such baseline measured);
* :func:`random_cut_library`: at random points, as many per demonstration as that
  decomposition has (no library at all).

Both return a :class:`BootstrapLibrary` (the straight primitive and the chunks' DMPs),
so every comparison (:func:`compare_with_static`) treats them as it treats a learned one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike
from mplearn.bootstrap._chunks import cut_pieces, generate_chunks, singles_and_pairs
from mplearn.bootstrap._select import encode_chunks
from mplearn.bootstrap._state import BootstrapLibrary

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import Bootstrapper
    from mplearn.decompose import PrimitiveLibrary
    from mplearn.trajectory import Trajectory

__all__ = ["one_pass_library", "random_cut_library", "same_size_one_pass"]


def one_pass_library(X: Trajectory | ArrayLike | Sequence[Trajectory | ArrayLike], size: int | None = None, *,
                     segmentation: PrimitiveLibrary | BootstrapLibrary | str = "mjm51", model: Bootstrapper | None = None,
                     random_state: int | np.random.Generator | None = None) -> BootstrapLibrary:
    """The one-pass library: chunks at one decomposition's segmentation points, each encoded once.

    Parameters
    ----------
    X : Trajectory, array-like (n_steps, 2), or list of them
        The training demonstrations.
    size : int, optional
        Primitives of the library, the straight one included (at least 2): a random subset
        of the chunks, or every chunk when there are fewer (the default).
    segmentation : library spec, default "mjm51"
        The library whose decomposition under the cycle's stop rule cuts the chunks.
    model : Bootstrapper, optional
        The decomposition settings and the DMP encoding (default ``Bootstrapper()``).
    random_state : int, Generator or None
        Draws the subset and seeds the DMPs' hidden layers.

    Returns
    -------
    BootstrapLibrary
    """
    model, paths, rng = _setup(X, size, model, random_state)
    return _encoded(_one_pass_chunks(paths, segmentation, model), size, model, rng)


def _one_pass_chunks(paths, segmentation, model) -> list[np.ndarray]:
    """Every single and pair chunk of ``segmentation``'s decomposition of ``paths``, from the demonstrations."""
    return [c for d in model.decompose(paths, segmentation) for c in generate_chunks(d, source="demonstration")[0]]


def random_cut_library(X: Trajectory | ArrayLike | Sequence[Trajectory | ArrayLike], size: int | None = None, *,
                       segmentation: PrimitiveLibrary | BootstrapLibrary | str = "mjm51", model: Bootstrapper | None = None,
                       random_state: int | np.random.Generator | None = None) -> BootstrapLibrary:
    """Chunks cut at random points (as many per demonstration as ``segmentation`` finds), each encoded once.

    Parameters are those of :func:`one_pass_library`; the cut points are drawn uniformly
    among the samples of the arc-length resampled demonstration at least ``min_steps``
    from its ends.
    """
    model, paths, rng = _setup(X, size, model, random_state)
    chunks = []
    gap = int(model._decomposer().min_steps)
    for decomposition in model.decompose(paths, segmentation):
        n = len(decomposition.path)
        inner = rng.choice(np.arange(gap, n - gap), size=min(decomposition.n_via_points, n - 2 * gap), replace=False)
        chunks.extend(singles_and_pairs(cut_pieces(decomposition.path, [0, *np.sort(inner).tolist(), n - 1]))[0])
    return _encoded(chunks, size, model, rng)


def _setup(X, size, model, random_state):
    from mplearn.bootstrap._cycle import Bootstrapper, as_paths
    if size is not None and (isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 2):
        raise MplearnValueError(f"size must be an integer >= 2 or None, got {size!r}")
    model = Bootstrapper() if model is None else model
    model.validate_params()
    return model, as_paths(X), np.random.default_rng(random_state)


def _encoded(chunks: list[np.ndarray], size: int | None, model: Bootstrapper,
             rng: np.random.Generator) -> BootstrapLibrary:
    """The straight primitive and ``size - 1`` of ``chunks`` (a random subset), each its own DMP."""
    if size is not None and size - 1 < len(chunks):
        chunks = [chunks[i] for i in np.sort(rng.choice(len(chunks), size - 1, replace=False))]
    library = BootstrapLibrary(precision=model.precision)
    encode_chunks(library, [[chunk] for chunk in chunks], model._record(), rng)
    return library


def same_size_one_pass(X: Trajectory | ArrayLike | Sequence[Trajectory | ArrayLike],
                       libraries: Sequence[BootstrapLibrary], model: Bootstrapper | None = None,
                       seeds: Sequence[int | None] | None = None) -> list[BootstrapLibrary]:
    """One :func:`one_pass_library` per learned library, of its size (seeded by ``seeds``, default 0, 1, ...).

    A baseline holds every chunk when there are fewer chunks than the learned library has primitives.
    """
    seeds = list(range(len(libraries))) if seeds is None else list(seeds)
    model, paths, _ = _setup(X, None, model, None)
    chunks = _one_pass_chunks(paths, "mjm51", model)         # one decomposition for every seed
    return [_encoded(chunks, len(library), model, np.random.default_rng(seed))
            for library, seed in zip(libraries, seeds)]
