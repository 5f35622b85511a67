"""The compact cycle (the default): the library keeps what pays at a via-point budget.

The text's consolidation (Sec. 8.2.3) deletes a primitive only once a decomposition
stops using it, and refines the others by every chunk that resembles them. Measured
against libraries cut once from the training words (``docs/results/fig8_ablation.md``)
that cycle buys nothing: its library grows to some 240 primitives, and a random subset
of the one-pass chunks of that size reproduces unseen words and the LASA recordings
better. This cycle treats library learning as the optimisation it is, *the least PMSE
of the training set at a budget of via points for a library of at most N primitives*,
and keeps Fig. 8.1's steps:

1. *Decompose* every demonstration with the library under the cycle's stop rule (Ch. 7):
   its segmentation points are the library's own reading of the handwriting.
2. *Self-generate chunks*: every segment and every pair of consecutive segments, cut from
   the demonstration between those points (``N = 2J - 1``, :func:`generate_chunks`).
3. *New candidates*: the chunks are grouped by the R^2 of Eq. (8.1) (a chunk joins the
   first earlier one it resembles, ``R^2 >= theta``), and each group becomes a candidate,
   a new DMP fitted to its chunks (Eq. 8.2-8.3). A candidate competes with the library's
   primitives even where it resembles one: the library renews itself from its own latest
   segmentation. (Dropping the chunks that resemble a primitive, as Sec. 8.2.2 refines
   with them, measured worse: held-out PMSE 0.63 against 0.49 of mjm51's, seed 0.)
4. *Consolidate at the budget*: every demonstration is decomposed with the library and
   its candidates at each budget ``K = round(b * K_line)``, a fraction ``b`` of the via
   points the straight primitive alone needs under the cycle's rule, by the least-PMSE
   decomposition within it (:func:`mplearn.decompose.optimal_segmentation`; the cycle's
   other decomposition settings, whatever its stop rule and criterion). A primitive
   or candidate the budget decompositions use gains a life, one they do not use loses one
   and goes below ``life`` = 1 (Sec. 8.2.3); of the rest the ``n_primitives`` most used
   stay (the straight primitive always).

The training objective, the mean PMSE of the budget decompositions, is the history's
``budget_pmse``; the cycle stops after ``patience`` iterations that did not lower it. No
primitive is refined during the cycle: refitting each kept primitive to the pieces it
explains at the budget (a Lloyd step) changed the held-out PMSE by under 1 % in a probe
(seed 0), so the kept primitives are the chunks themselves, encoded once. After the
cycle, the Bootstrapper's final polish (``polish_rounds``) refits the used primitives to
the pieces they explain under the stop rule (:func:`~mplearn.bootstrap.polish`).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn.bootstrap._chunks import generate_chunks
from mplearn.bootstrap._dmp import dmp_path, primitive_dmp, train
from mplearn.bootstrap._parallel import decompose_all
from mplearn.bootstrap._similarity import assign_chunks
from mplearn.bootstrap._state import STRAIGHT, BootstrapLibrary
from mplearn.metrics import decomposition_error

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import Bootstrapper

__all__ = ["straight_budgets", "select_iteration", "encode_chunks"]


def straight_budgets(model: Bootstrapper, paths: Sequence[np.ndarray], client: Any = None) -> list[list[int]]:
    """The via-point budgets of step (4): ``round(b * K_line)`` per demonstration and budget ``b``.

    Parameters
    ----------
    model : Bootstrapper
        Its decomposition settings and ``budget`` fractions.
    paths : list of ndarray, shape (n_steps, 2)
    client : dask.distributed.Client, optional
        Decompose on its workers.

    Returns
    -------
    list of list of int
        For each demonstration, one budget (at least 1) per fraction of ``model.budget``.
    """
    line = BootstrapLibrary(precision=model.precision)
    counts = [d.n_via_points for d in model.decompose(paths, line, client)]
    return [[max(1, int(round(float(b) * count))) for b in model.budget] for count in counts]


def encode_chunks(library: BootstrapLibrary, groups: Sequence[Sequence[np.ndarray]], params: dict,
                  rng: np.random.Generator, iteration: int = 0, life: int = 1) -> list[str]:
    """Add one primitive per group of normalised chunks: a new DMP fitted to them (Eq. 8.2-8.3).

    Parameters
    ----------
    library : BootstrapLibrary
        Changed in place.
    groups : sequence of sequence of ndarray, shape (n_i, 2)
        The chunks of each new primitive.
    params : dict
        The Bootstrapper's parameters (:func:`primitive_dmp`).
    rng : numpy Generator
        Seeds each DMP's hidden layer.
    iteration, life : int
        The primitives' creation iteration and initial life counter.

    Returns
    -------
    list of str
        The new primitives' ids, in the order of ``groups``.
    """
    ids = []
    for members in groups:
        dmp = train(primitive_dmp(params, int(rng.integers(2**31 - 1))), members, int(params["n_steps"]),
                    refine=False)
        id = library.new_id()
        library.set(id, dmp_path(dmp), dmp, iteration, len(members))
        library.state[id].life = int(life)
        ids.append(id)
    return ids


def select_iteration(model: Bootstrapper, g: int, paths: Sequence[np.ndarray], library: BootstrapLibrary,
                     params: dict, rng: np.random.Generator, budgets: Sequence[Sequence[int]],
                     client: Any = None) -> dict:
    """One iteration of the compact cycle (see the module notes); changes ``library`` in place.

    Its decompositions run here or, with a Dask ``client``, on the cluster's workers.

    Returns
    -------
    dict
        The history entry: the keys of :attr:`Bootstrapper.history_` (``n_deleted`` counts
        the candidates that were not kept too), with ``budget_pmse`` (the training
        objective) and ``n_candidates`` (library and candidates at step 4).
    """
    decompositions = model.decompose(paths, library, client)                              # (1)
    chunks = [c for d in decompositions for c in generate_chunks(d, source=model.chunks)[0]]   # (2)
    existing = library.ids
    labels, _ = assign_chunks(chunks, np.empty((0, model.n_points, 2)), model.theta, model.n_points)
    groups: dict[int, list] = {}
    for label, chunk in zip(labels, chunks):
        groups.setdefault(label, []).append(chunk)
    encode_chunks(library, list(groups.values()), params, rng, g, model.life)              # (3)
    candidates = library.ids
    decomposer = model.decomposer_for(library)                                           # (4)
    decomposer.set_params(criterion="pmse", max_error=None)    # the least PMSE within K, whatever the stop rule
    at_budget = decompose_all([(copy.copy(decomposer).set_params(via_points=int(k)), path)
                               for path, path_budgets in zip(paths, budgets) for k in path_budgets], client)
    used: dict[str, int] = {}
    for result in at_budget:
        for segment in result.segments:
            used[segment.primitive] = used.get(segment.primitive, 0) + 1
    deleted = library.consolidate(candidates, used)
    ranked = sorted((id for id in library.ids if id != STRAIGHT), key=lambda id: -used.get(id, 0))
    for id in ranked[max(0, int(model.n_primitives) - 1):]:
        library.remove(id)
        deleted.append(id)
    return {"iteration": g, "n_library": len(existing), "n_used": int(sum(d.n_segments for d in decompositions)),
            "n_distinct": len({s.primitive for d in decompositions for s in d.segments}),
            "rmse": decomposition_error(decompositions),
            "pmse": decomposition_error(decompositions, squared=True),
            "n_via_points": int(sum(d.n_via_points for d in decompositions)),
            "decomposition_iterations": int(sum(d.iterations for d in decompositions)),
            "n_chunks": len(chunks), "n_new": len(candidates) - len(existing), "n_refined": 0,
            "n_deleted": len(deleted),
            "n_candidates": len(candidates), "budget_pmse": decomposition_error(at_budget, squared=True),
            "n_library_after": len(library)}
