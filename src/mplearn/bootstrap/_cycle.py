"""The bootstrapping cycle of Fig. 8.1: decompose, self-generate chunks, learn, consolidate.

The grow cycle (``strategy="grow"``, the presets ``CYCLES["thesis"]`` and
``CYCLES["payoff"]``), one iteration (``g = 1 .. G``):

1. *Decompose* every demonstration with the current library (Ch. 7; Tab. 8.1: error
   margin ``epsilon`` = 0.025 read as the primitives' thickness relative to the drawing
   size, i.e. precision ``p = 1 / epsilon = 40``, with which the thesis's mjm51 numbers
   for ``Hello`` (21 via points, 25 iterations; Fig. 7.8E, Tab. 8.2) agree; ``delta`` = 2).
2. *Self-generate chunks*: each segment and each pair of consecutive segments,
   ``N = 2J - 1`` (:func:`generate_chunks`), cut by default from the demonstration
   between the segmentation points (departure, below) or, as Sec. 8.2.1 reads, from
   the reproduced trajectory.
3. / 4. *Assign* each chunk by the R^2 of Eq. (8.1) to the most similar primitive if
   ``R^2 >= theta`` (refine its DMP by OS-ELM, Eq. 8.4-8.5) or else to a new candidate
   (learn a new DMP, Eq. 8.2-8.3); later chunks of the iteration are compared with the
   new candidates too. The straight primitive keeps ``f = 0``: chunks that match it
   are counted but do not change it.
5. *Consolidate* (Sec. 8.2.3): a primitive that was in the library during this
   iteration's decomposition gets its life counter incremented if the decomposition
   used it and decremented otherwise; at ``life < 1`` it is deleted, except the
   straight primitive. Primitives created in this iteration start with
   ``life = gamma`` and are first judged by the next decomposition.

With ``polish_rounds`` (default 3; the text's cycle has 0) the used primitives are then
refined against the demonstration (:func:`~mplearn.bootstrap.polish`).

The default is the compact cycle (``strategy="select"``, ``CYCLES["compact"]``,
:mod:`mplearn.bootstrap._select`): steps 1-3 as above, but each chunk group is a
candidate that competes with the library, and step 5 keeps the ``n_primitives``
primitives and candidates that a least-PMSE decomposition at a via-point budget uses
most; the cycle stops once that training objective stalls (``patience``).

The RMSE of an iteration is the point-wise RMSE of the reproduction,
``sqrt(PMSE)`` of Eq. (7.2) (units of the demonstration), averaged over the
demonstrations.

Departures from the text (``CYCLES["thesis"]`` restores the text's reading, ``mplearn
bootstrap --cycle thesis``), measured against the static mjm51 set and against libraries
without a cycle under identical settings (``docs/results/fig8_ablation.md``,
``docs/results/tab8_2_static_vs_bootstrapped.md``):

* ``strategy="select"``: the grow cycle bought nothing over a library cut once from the
  training words (a random subset of the one-pass chunks of its size reproduced unseen
  words and LASA recordings better, and its library grew to some 240 primitives); the
  compact cycle keeps at most 100 and beats that baseline (``fig8_ablation.md``).
* ``input_scaling = bias_scaling = 10``: each new DMP's hidden layer is sharper than
  Tab. 8.1's ``a = 1``, whose sigmoids are nearly linear on the phase.
* ``chunks="demonstration"``: the training chunks are the handwriting between the
  segmentation points, not the library's reproduction of it. With the text's chunks
  the grow cycle's library's PMSE on ``Hello`` was 1.48x mjm51's; with these, 0.62x.
* ``polish_rounds=3``: a final refit of every used primitive to the pieces of the
  demonstration it explains under the stop rule (:func:`~mplearn.bootstrap.polish`). On
  ``Hello`` it takes the compact cycle from 0.63 to 0.29 x mjm51's PMSE under the stop
  rule (``tab8_2_static_vs_bootstrapped.md``) and the held-out words from 0.78 to 0.69 x
  the one-pass library's, at a cost on the LASA recordings (0.54 to 0.73 x,
  ``fig8_ablation.md``).
* ``CYCLES["payoff"]``, the previous default: the grow cycle with that final polish.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted, is_real
from mplearn._params import POSITIVE, POSITIVE_SEQUENCE, Interval, Options
from mplearn._typing import ArrayLike
from mplearn.bootstrap._chunks import CHUNK_SOURCES, generate_chunks
from mplearn.bootstrap._dmp import dmp_path, train
from mplearn.bootstrap._parallel import connect, decompose_all
from mplearn.bootstrap._polish import polish
from mplearn.bootstrap._select import encode_chunks, select_iteration, straight_budgets
from mplearn.bootstrap._similarity import assign_chunks
from mplearn.bootstrap._state import STRAIGHT, BootstrapLibrary
from mplearn.decompose import MAX_PRECISION, Decomposer, Decomposition, PrimitiveLibrary, load_library, validate_path
from mplearn.dmp._dmp import FIT_TARGETS
from mplearn.metrics import decomposition_error
from mplearn.trajectory import Trajectory

__all__ = ["Bootstrapper", "bootstrap", "BootstrapResult", "CYCLES", "STRATEGIES", "TAB_8_1", "STOP_RULES",
           "margin_decomposer"]

#: How the decomposition of step (1) finalises a segment: the intersection and reach
#: tests of Sec. 7.2.3 at precision ``1 / epsilon``, or a maximum error of ``epsilon``
#: times the drawing size (:class:`mplearn.decompose.Decomposer`, ``max_error``).
STOP_RULES = ("intersection", "max_error")

#: How the library learns: ``"select"`` (the default) keeps the primitives that pay at a
#: via-point budget (:mod:`mplearn.bootstrap._select`); ``"grow"`` is Fig. 8.1 as Sec. 8.2
#: reads it (OS-ELM refinement, deletion by the life counter).
STRATEGIES = ("select", "grow")

#: Presets of :class:`Bootstrapper` (``mplearn bootstrap --cycle``): ``"compact"`` is the
#: default; ``"payoff"`` the grow cycle with the measured departures of the previous
#: default (demonstration chunks, the final polish); ``"thesis"`` the cycle as Sec. 8.2
#: reads, with Tab. 8.1's hidden layer.
_GROW = {"strategy": "grow", "input_scaling": 1.0, "bias_scaling": 1.0, "patience": None}
CYCLES = {"compact": {},
          "payoff": {**_GROW, "polish_rounds": 3},
          "thesis": {**_GROW, "chunks": "reproduction", "polish_rounds": 0}}

#: The defaults of Tab. 8.1 (experiments of Sec. 8.3).
TAB_8_1 = {"error_margin": 0.025, "reach": 2, "regularization": 1e-10, "n_hidden": 15,
           "input_scaling": 1.0, "bias_scaling": 1.0, "stiffness": 20.0, "n_steps": 200,
           "theta": 0.98, "life": 1}


def margin_decomposer(error_margin: float = TAB_8_1["error_margin"], stop_rule: str = "intersection",
                      **params: Any) -> Decomposer:
    """The decomposition of Tab. 8.1 for an error margin ``epsilon`` (the Bootstrapper's default).

    Parameters
    ----------
    error_margin : float, default 0.025
        ``epsilon``: the primitives' thickness as a fraction of the drawing size; the
        decomposer runs at precision ``p = 1 / epsilon`` (Sec. 7.2.3).
    stop_rule : {"intersection", "max_error"}, default "intersection"
        The intersection and reachable-area tests of Sec. 7.2.3, or a maximum error of
        ``epsilon`` times the drawing size (:data:`STOP_RULES`).
    **params
        Further :class:`~mplearn.decompose.Decomposer` parameters (``reach``,
        ``criterion``, ``n_points``, ...).

    Returns
    -------
    Decomposer
        ``Decomposer(precision=1 / epsilon, max_error=epsilon or None, **params)``.
    """
    if not is_real(error_margin) or not 1.0 / MAX_PRECISION <= error_margin <= 1.0:
        raise MplearnValueError(f"error_margin must be a number from {1.0 / MAX_PRECISION:g} (precision "
                                f"{MAX_PRECISION:g}) to 1, got {error_margin!r}")
    if stop_rule not in STOP_RULES:
        raise MplearnValueError(f"stop_rule must be one of {STOP_RULES}, got {stop_rule!r}")
    max_error = float(error_margin) if stop_rule == "max_error" else None
    return Decomposer(precision=1.0 / float(error_margin), max_error=max_error, **params)


def as_paths(X: Any) -> list[np.ndarray]:
    """One or several 2-D demonstrations (Trajectory or array (n, 2)) as a list of arrays."""
    if isinstance(X, Trajectory) or (isinstance(X, np.ndarray) and X.ndim == 2):
        X = [X]
    if isinstance(X, (str, bytes)) or not hasattr(X, "__len__") or len(X) == 0:
        raise MplearnTypeError("X must be a Trajectory, an array of shape (n_steps, 2) or a non-empty "
                               "list of them")
    paths = []
    for i, demo in enumerate(X):
        x = validate_path(demo, name=f"demonstration {i}")
        if len(x) < 3:
            raise MplearnValueError(f"demonstration {i} needs at least 3 samples, got {len(x)}")
        paths.append(x)
    return paths


@dataclass
class BootstrapResult:
    """What one bootstrapping run returns (picklable; :meth:`summary` is JSON-able)."""

    history: list
    library: BootstrapLibrary
    decompositions: list
    seconds: float
    seed: object = None
    params: dict = field(default_factory=dict)

    @property
    def pmse(self) -> float:
        return decomposition_error(self.decompositions, squared=True)

    @property
    def rmse(self) -> float:
        return decomposition_error(self.decompositions)

    @property
    def n_via_points(self) -> float:
        values = [d.n_via_points for d in self.decompositions]
        return int(values[0]) if len(values) == 1 else float(np.mean(values))

    @property
    def iterations(self) -> float:
        values = [d.iterations for d in self.decompositions]
        return int(values[0]) if len(values) == 1 else float(np.mean(values))

    def summary(self) -> dict:
        """The JSON document of ``mplearn bootstrap`` (without ``test``)."""
        return {"history": self.history, "pmse": self.pmse, "rmse": self.rmse,
                "n_via_points": self.n_via_points, "iterations": self.iterations,
                **{key: self.decompositions[0].settings[key] for key in ("precision", "stop_rule")},
                "n_library": len(self.library), "n_used": int(sum(d.n_segments for d in self.decompositions)),
                "seconds": self.seconds, "seed": self.seed, "library": self.library.table()}


class Bootstrapper(BaseEstimator):
    """Bootstrap a primitive library from complex 2-D trajectories (Ch. 8, Fig. 8.1).

    Defaults are those of Tab. 8.1 and Sec. 8.3, except the departures named in the module
    notes: the default is the compact cycle (``strategy="select"``,
    :mod:`mplearn.bootstrap._select`); ``CYCLES["payoff"]`` and ``CYCLES["thesis"]`` are the
    grow cycle of Fig. 8.1.

    Parameters
    ----------
    iterations : int, default 100
        ``G``, cycles of Fig. 8.1 (at most, with ``patience``).
    strategy : {"select", "grow"}, default "select"
        How the library learns (:data:`STRATEGIES`): keep the ``n_primitives`` most used at
        the via-point ``budget`` (the compact cycle), or refine by OS-ELM and delete by the
        life counter (Fig. 8.1 as Sec. 8.2 reads).
    n_primitives : int, default 100
        ``N``, the compact cycle's library size at most, the straight primitive included
        (at most twice mjm51's 51; chosen by held-out words, ``fig8_ablation.md``).
    budget : sequence of float, default (0.4, 0.6)
        The compact cycle's via-point budgets per demonstration, as fractions of the via
        points that the straight primitive alone needs under the cycle's stop rule.
    patience : int or None, default 3
        Stop after this many iterations without a lower training objective (the compact
        cycle's ``budget_pmse``, the grow cycle's ``pmse``); ``None`` runs all ``iterations``.
    theta : float, default 0.98
        ``theta``: R^2 (Eq. 8.1) at or above which a chunk refines an existing primitive.
    life : int, default 1
        ``gamma``: the life counter a new primitive starts with.
    decomposer : Decomposer, optional
        The decomposition of step (1) (Ch. 7), a sub-estimator: its ``library`` is
        replaced by the cycle's library at every decomposition, its other parameters
        are the settings under which every PMSE and via-point count of the cycle is
        measured (``set_params(decomposer__reach=1)``). Default
        :func:`margin_decomposer` (): Tab. 8.1's error margin ``epsilon`` = 0.025 read as
        precision ``p = 1 / epsilon = 40`` with the intersection and reachable-area tests
        of Sec. 7.2.3, ``delta`` = 2 challenged points, the PMSE criterion. A decomposer
        without a ``precision`` decomposes at Tab. 8.1's ``p = 40`` too.
    n_hidden : int, default 15
        ``R``: ELM hidden neurons of each DMP.
    regularization : float, default 1e-10
        ``lambda`` of Eq. (8.2).
    input_scaling, bias_scaling : float, default 10
        ELM input weights and biases uniform in ``[-a, a]`` (the phase is mapped onto
        ``[-1, 1]`` first). Tab. 8.1's ``a = 1`` (the grow presets) leaves the sigmoids
        nearly linear on the phase, so 15 neurons span little more than a cubic.
    stiffness : float, default 20
        ``K``; the damping is ``2 sqrt(K)``.
    n_steps : int, default 200
        ``tau``: time steps of a chunk.
    n_points : int, default 100
        ``T_norm``: points of the R^2 comparison of Eq. (8.1) (the decomposition's
        matching has the decomposer's ``n_points``).
    fit_target : {"forcing", "trajectory"}, default "forcing"
        What each primitive's read-out is fitted to (:class:`~mplearn.dmp.DMP`): the
        forcing term of Eq. (8.2)-(8.5), as in the thesis, or the chunk's positions
        through the rollouts of the features, over the duration and the run-out of
        :func:`dmp_path` (``fit_settle`` = 0.5). Both refine by OS-ELM.
    chunks : {"demonstration", "reproduction"}, default "demonstration"
        Cut the training chunks from the demonstration between the segmentation
        points (departure, see the module notes) or, as Sec. 8.2.1 and Fig. 8.2 read,
        from the reproduced trajectory (:func:`generate_chunks`).
    polish_rounds : int, default 3
        Rounds of the final refinement against the demonstration
        (:func:`~mplearn.bootstrap.polish`); 0 is the text's cycle.
    polish_scaling : float, default 10
        ELM input weights and biases of the refined primitives, uniform in
        ``[-polish_scaling, polish_scaling]``.
    random_state : int, Generator or None
        Seeds the ELM hidden layer of every new DMP.

    Attributes
    ----------
    library_ : BootstrapLibrary
    history_ : list of dict
        Per iteration: ``iteration, n_library`` (at its decomposition), ``n_used``
        (segments of the reproduction, all demonstrations), ``n_distinct`` (distinct
        primitives used), ``rmse, pmse, n_via_points, n_chunks, n_new, n_refined,
        n_deleted, n_library_after``; the compact cycle adds ``budget_pmse`` and
        ``n_candidates``.
    result_ : BootstrapResult
        With the decomposition by the final (refined) library.

    See Also
    --------
    mplearn.bootstrap.one_pass_library : the library without a cycle, its baseline.
    mplearn.decompose.Decomposer : step (1) of every iteration.

    References
    ----------
    .. [1] A. Lemme, R. F. Reinhart, J. J. Steil. Self-supervised bootstrapping of a
       movement primitive library from complex trajectories. IEEE-RAS International
       Conference on Humanoid Robots, 2014.

    Examples
    --------
    >>> from mplearn.data import load
    >>> from mplearn.bootstrap import Bootstrapper
    >>> model = Bootstrapper(iterations=2, random_state=0).fit(load("words:ab"))
    >>> bool(len(model.library_) > 1)               # grown from one straight primitive
    True
    """

    def __init__(self, iterations: int = 100, *, strategy: str = "select", n_primitives: int = 100,
                 budget: Sequence[float] = (0.4, 0.6), patience: int | None = 3,
                 decomposer: Decomposer | None = None, theta: float = 0.98,
                 life: int = 1, n_hidden: int = 15, regularization: float = 1e-10, input_scaling: float = 10.0,
                 bias_scaling: float = 10.0, stiffness: float = 20.0, n_steps: int = 200, n_points: int = 100,
                 fit_target: str = "forcing", chunks: str = "demonstration", polish_rounds: int = 3,
                 polish_scaling: float = 10.0, random_state: int | np.random.Generator | None = None):
        self.iterations = iterations
        self.strategy = strategy
        self.n_primitives = n_primitives
        self.budget = budget
        self.patience = patience
        self.decomposer = decomposer
        self.theta = theta
        self.life = life
        self.n_hidden = n_hidden
        self.regularization = regularization
        self.input_scaling = input_scaling
        self.bias_scaling = bias_scaling
        self.stiffness = stiffness
        self.n_steps = n_steps
        self.n_points = n_points
        self.fit_target = fit_target
        self.chunks = chunks
        self.polish_rounds = polish_rounds
        self.polish_scaling = polish_scaling
        self.random_state = random_state

    _constraints = {
        "iterations": [Interval(int, 0, None)], "life": [Interval(int, 1, None)],
        "n_hidden": [Interval(int, 2, None)], "n_steps": [Interval(int, 10, None)],
        "n_points": [Interval(int, 10, None)], "polish_rounds": [Interval(int, 0, None)],
        "n_primitives": [Interval(int, 2, None)], "patience": [Interval(int, 1, None), None],
        "strategy": [Options(*STRATEGIES)],
        "budget": [POSITIVE_SEQUENCE],
        "regularization": [POSITIVE], "input_scaling": [POSITIVE], "bias_scaling": [POSITIVE],
        "stiffness": [POSITIVE], "polish_scaling": [POSITIVE],
        "theta": [Interval(float, 0, 1, closed="neither")],
        "fit_target": [Options(*FIT_TARGETS)], "chunks": [Options(*CHUNK_SOURCES)],
    }

    def _check_relations(self) -> None:
        if self.decomposer is not None and not isinstance(self.decomposer, Decomposer):
            raise MplearnTypeError(f"decomposer must be a mplearn.decompose.Decomposer or None, "
                                   f"got {type(self.decomposer).__name__}")
        self.decomposer_for(PrimitiveLibrary()).validate_params()   # its settings, before any work

    def _decomposer(self) -> Decomposer:
        return margin_decomposer() if self.decomposer is None else self.decomposer

    @property
    def precision(self) -> float:
        """``p``: the precision the cycle decomposes at (Sec. 7.2.3), the decomposer's or Tab. 8.1's 40."""
        precision = self._decomposer().precision
        return 1.0 / TAB_8_1["error_margin"] if precision is None else float(precision)

    def decomposer_for(self, library: PrimitiveLibrary | BootstrapLibrary | str | None = None) -> Decomposer:
        """The decomposition of step (1), with ``library`` (default: the learned ``library_``).

        A copy of :attr:`decomposer` at :attr:`precision` with ``library``: the settings
        (:meth:`Decomposer.settings`) under which every PMSE and via-point count of the
        cycle is measured; compare other libraries with it
        (:func:`mplearn.decompose.compare_libraries`).
        """
        if library is None:
            check_fitted(self, "library_", "fit or pass a library")
        library = load_library(self.library_ if library is None else library)   # one snapshot, not one per fit
        template = self._decomposer()
        return type(template)(**{**template.get_params(deep=False), "library": library,
                                 "precision": self.precision})

    def decompose(self, X: ArrayLike | Trajectory | Sequence[ArrayLike | Trajectory],
                  library: PrimitiveLibrary | BootstrapLibrary | str | None = None,
                  client: Any = None) -> list[Decomposition]:
        """Decompose demonstrations with ``library`` (default: the learned ``library_``),
        here or on a Dask ``client``'s workers (:func:`~mplearn.bootstrap._parallel.decompose_all`)."""
        decomposer = self.decomposer_for(library)
        return decompose_all([(decomposer, x) for x in as_paths(X)], client)

    def fit(self, X: ArrayLike | Trajectory | Sequence[ArrayLike | Trajectory],
            library: BootstrapLibrary | None = None,
            callback: Callable[[dict[str, Any]], object] | None = None,
            scheduler: str | None = None) -> Bootstrapper:
        """Run ``iterations`` cycles of Fig. 8.1 on the demonstrations ``X``.

        Parameters
        ----------
        X : Trajectory, array-like (n_steps, 2), or list of them
            The complex trajectories (only their paths count).
        library : BootstrapLibrary, optional
            Continue from this library (it is copied); default: only the straight primitive.
        callback : callable, optional
            Called as ``callback(entry)`` with each iteration's history entry.
        scheduler : str, optional
            Address of a Dask scheduler (``tcp://host:8786``): each iteration's
            decompositions then run on its workers (the same run as here, to rounding).

        Returns
        -------
        self
        """
        self.validate_params()
        paths = as_paths(X)
        if scheduler is None:
            return self._fit(paths, library, callback, None)
        with connect(scheduler) as client:
            return self._fit(paths, library, callback, client)

    def _fit(self, paths, library, callback, client) -> Bootstrapper:
        rng = np.random.default_rng(self.random_state)
        library = BootstrapLibrary(precision=self.precision) if library is None else library.copy()
        library.primitives.precision = self.precision
        params = self._record()
        started = time.perf_counter()
        history: list[dict] = []
        budgets = straight_budgets(self, paths, client) if self.strategy == "select" else None
        objective = "budget_pmse" if self.strategy == "select" else "pmse"
        for g in range(1, int(self.iterations) + 1):
            entry = (self._iteration(g, paths, library, params, rng, client) if budgets is None
                     else select_iteration(self, g, paths, library, params, rng, budgets, client))
            history.append(entry)
            if callback is not None:
                callback(entry)
            if self.patience is not None and _stalled([e[objective] for e in history], int(self.patience)):
                break
        decompositions = polish(self, paths, library, params, self.polish_rounds, rng)
        self.library_, self.history_ = library, history
        seed = self.random_state if isinstance(self.random_state, (int, np.integer, type(None))) else None
        self.result_ = BootstrapResult(history=history, library=library, decompositions=decompositions,
                                       seconds=time.perf_counter() - started,
                                       seed=None if seed is None else int(seed), params=params)
        return self

    def _record(self) -> dict[str, Any]:
        """The parameters as :attr:`BootstrapResult.params` keeps them (JSON-able): the
        decomposer as its own parameters (without the library) at :attr:`precision`."""
        decomposer = {key: value for key, value in self.decomposer_for(PrimitiveLibrary()).get_params().items()
                      if key != "library"}
        return {**self.get_params(deep=False), "decomposer": decomposer}

    def _iteration(self, g, paths, library, params, rng, client) -> dict:
        decompositions = self.decompose(paths, library, client)              # (1)
        existing = library.ids
        used: dict[str, int] = {}
        chunks = []
        for dec in decompositions:
            for segment in dec.segments:
                used[segment.primitive] = used.get(segment.primitive, 0) + 1
            chunks.extend(generate_chunks(dec, source=self.chunks)[0])      # (2)
        reps = library.primitives.stacked(self.n_points)
        labels, _ = assign_chunks(chunks, reps, self.theta, self.n_points)
        groups: dict[int, list] = {}
        for label, chunk in zip(labels, chunks):
            groups.setdefault(label, []).append(chunk)
        n_new = n_refined = 0
        for label, members in groups.items():
            if label < len(existing):                                        # (4) refine
                id = existing[label]
                if id == STRAIGHT:
                    library.state[id].n_chunks += len(members)
                    continue
                dmp = train(library.dmps[id], members, int(self.n_steps), refine=True)
                library.set(id, dmp_path(dmp), dmp, g, len(members))
                n_refined += 1
            else:                                                            # (3) create
                encode_chunks(library, [members], params, rng, g, int(self.life))
                n_new += 1
        n_deleted = len(library.consolidate(existing, used))                 # (5) consolidate
        return {"iteration": g, "n_library": len(existing), "n_used": int(sum(used.values())),
                "n_distinct": len(used), "rmse": decomposition_error(decompositions),
                "pmse": decomposition_error(decompositions, squared=True),
                "n_via_points": int(sum(d.n_via_points for d in decompositions)),
                "decomposition_iterations": int(sum(d.iterations for d in decompositions)),
                "n_chunks": len(chunks), "n_new": n_new, "n_refined": n_refined,
                "n_deleted": n_deleted, "n_library_after": len(library)}


def _stalled(objective: list[float], patience: int) -> bool:
    """Whether the last ``patience`` values of ``objective`` all failed to lower its best before them."""
    return len(objective) > patience and min(objective[-patience:]) >= min(objective[:-patience])


def bootstrap(X: ArrayLike | Trajectory | Sequence[ArrayLike | Trajectory], iterations: int = 100,
              random_state: int | np.random.Generator | None = None,
              callback: Callable[[dict[str, Any]], object] | None = None, **params: Any) -> BootstrapResult:
    """Shorthand: ``Bootstrapper(iterations, random_state=..., **params).fit(X).result_``."""
    return Bootstrapper(iterations, random_state=random_state, **params).fit(X, callback=callback).result_
