"""Refinement against the demonstration: the consolidation that ends a bootstrapping run.

After the ``G`` cycles of Fig. 8.1 every primitive that the final decomposition uses is
refitted to the pieces of the demonstrations it explains there (the demonstration
between the segmentation points of each segment it is placed on, normalised as the
chunks are). A new DMP with a sharper hidden layer (input weights and biases uniform
in ``[-a, a]`` with ``a = polish_scaling``; Tab. 8.1's ``a = 1`` leaves the sigmoids
nearly linear on the phase, so 15 neurons span little more than a cubic) is fitted
to them in one batch (Eq. 8.2-8.3), and the demonstrations are decomposed again; this
is repeated ``rounds`` times, since the new primitives move the segmentation points.
The library of the round with the lowest PMSE over the demonstrations is kept, among the
rounds that need no more via points than the unrefined library (the unrefined library
itself when no round improves on it): a round can move the segmentation points onto a
worse split, and the next one back.

This step is not in the thesis (Sec. 8.2.3 consolidates by deletion only). It is what
turns the learned library's fit into accuracy: measured on ``words:Hello`` (seeds 0-1,
G = 100), the learned / mjm51 PMSE fell from 0.47 and 0.83 to 0.24 and 0.39 at the same
decomposition settings, with the via points unchanged (see
``docs/results/tab8_2_static_vs_bootstrapped.md``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mplearn.bootstrap._chunks import demonstrated_pieces
from mplearn.bootstrap._dmp import dmp_path, primitive_dmp, train
from mplearn.bootstrap._state import STRAIGHT
from mplearn.decompose import normalize_path
from mplearn.metrics import decomposition_error

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import Bootstrapper
    from mplearn.bootstrap._state import BootstrapLibrary

__all__ = ["polish"]


def polish(model: Bootstrapper, paths: Sequence[np.ndarray], library: BootstrapLibrary, params: dict, rounds: int,
           rng: np.random.Generator) -> list:
    """Refit the used primitives to the demonstration pieces they explain (see the module notes).

    Parameters
    ----------
    model : Bootstrapper
        Gives the decomposition settings (:meth:`Bootstrapper.decomposer_for`).
    paths : list of ndarray, shape (n_steps, 2)
        The demonstrations.
    library : BootstrapLibrary
        Changed in place: each refitted primitive gets its new path and DMP.
    params : dict
        The Bootstrapper's parameters (the DMP of Tab. 8.1 with ``polish_scaling``).
    rounds : int
        Refit-and-decompose rounds; 0 returns the plain decomposition.
    rng : numpy Generator
        Seeds the new DMPs' hidden layers.

    Returns
    -------
    list of Decomposition
        The demonstrations decomposed with the kept library.
    """
    decompositions = model.decompose(paths, library)
    sharp = {**params, "input_scaling": params["polish_scaling"], "bias_scaling": params["polish_scaling"]}
    best = (decomposition_error(decompositions, squared=True), decompositions, _primitives(library))
    limit = sum(d.n_via_points for d in decompositions)
    for _ in range(int(rounds)):
        pieces: dict[str, list] = {}
        for decomposition in decompositions:
            for segment, piece in zip(decomposition.segments, demonstrated_pieces(decomposition)):
                chord = np.hypot(*(piece[-1] - piece[0]))
                if segment.primitive != STRAIGHT and chord > 0:
                    pieces.setdefault(segment.primitive, []).append(normalize_path(piece))
        for id, chunks in pieces.items():
            dmp = train(primitive_dmp(sharp, int(rng.integers(2**31 - 1))), chunks, int(params["n_steps"]),
                        refine=False)
            library.set(id, dmp_path(dmp), dmp)
        decompositions = model.decompose(paths, library)
        if decomposition_error(decompositions, squared=True) < best[0] and sum(d.n_via_points for d in decompositions) <= limit:
            best = (decomposition_error(decompositions, squared=True), decompositions, _primitives(library))
    for id, (path, dmp) in best[2].items():        # restore the kept round's primitives
        library.set(id, path, dmp)
    return best[1]


def _primitives(library) -> dict:
    """Path and DMP of every learned primitive (both immutable), to restore a round."""
    return {id: (library.primitives[id].path, library.dmps[id]) for id in library.ids if id != STRAIGHT}

