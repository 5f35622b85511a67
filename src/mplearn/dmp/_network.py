"""One ELM network for many movement primitives and their sequence (Sec. 5.2-5.4).

The network of Fig. 5.1 has one random hidden layer shared by two read-outs:

* the *movement-primitive* part (Eq. 5.4-5.5): inputs the phase ``s``, the start
  ``u_l`` of the primitive relative to its goal and the address ``phi`` (one-of-K),

      h = sigma(W1 s + W2 u_l + W3 phi + b),     f^ = h @ W_out,

  whose output is the forcing term of Park's transformation system (Eq. 5.1) with the
  linear canonical system (Eq. 5.2), learned from Eq. (5.3) in the normalised space
  (goal at the origin); the read-out acts on ``h(s) - h(0)`` so that ``f^(0) = 0``
  (see :meth:`PrimitiveNetwork.features`);
* the *sequencer* (Eq. 5.6-5.8): at ``s = 0`` the same hidden layer, read out by
  ``W_fdb``, predicts the next start and address, ``(u_l(k+1), phi(k+1)) = h(k) @ W_fdb``,
  which are fed back as the next inputs.

Primitives are added one at a time with OS-ELM (Eq. 5.10-5.13). The one-of-K address
*grows* with each new primitive (the open point of Sec. 5.5): the new address
component gets its own freshly drawn input column of ``W3``; all earlier addresses
have a zero in it, so their hidden states, and hence everything learned for them, stay
exactly as they were. The read-out ``W_out`` does not change shape; the sequencer
read-out gains one output column, which is exactly zero for all data seen before (the
OS-ELM information form ``Z = S W`` simply gets a zero column).

Execution follows Alg. 5.4: the sequencer is updated only at ``s = 0``; a primitive
then runs from ``u_l`` to the origin of its normalised space while the sequencer's
inputs stay fixed. Blending (Sec. 5.4.4) feeds an address between two one-of-K codes.

Read-out objective (``fit_target``): the thesis fits ``W_out`` to the forcing term of
Eq. (5.3) (``"forcing"``, the default). ``"trajectory"`` fits it to the *positions* the
primitive produces instead: Eq. (5.1) is linear in ``f^ = H W_out``, so the rollout of
a demo's start is ``u(t) = u_free(t) + G W_out``, where ``u_free`` is the rollout with
``f^ = 0`` and each column of ``G`` is the rollout of one feature column from rest at
the origin (same discrete integrator as :meth:`open_loop`). Ridge regression of
``u_demo - u_free`` on ``G`` then minimises exactly the reproduction error of Sec. 5.4.2
instead of a proxy for it: the forcing fit weighs every error of ``f^`` alike, although
the transformation system low-pass filters ``f^`` (the fast parts of the residual, from
the demo's acceleration, barely move the path), so with a read-out shared by many
primitives it spends weights on detail that never reaches the path. It is the same
linear model, the same OS-ELM recursion and the same ``W_out`` (execution, blending and
growth are unchanged); only the regression rows differ. Measured on all 30 LASA shapes
in one network (R = 300, first demo each, 5 seeds): worst shape 2.1-2.5 % of its extent
with the forcing fit (epsilon_MP 1e-5; about 2.15 % with 1e-8 .. 1e-12), 1.4-1.6 % with
the trajectory fit and epsilon_MP = 1e-10 (``benchmarks/dmp_speed.py``; over 10 random
presentation orders 1.2-1.9 %, ``experiments/fig5_3_memory_capacity.py``).

Blending (``blend_smoothing``): the read-out is fitted only at the one-of-K codes, and
the hidden states at an intermediate address are far from those at both ends (input
weights up to 10 on ``phi``), so the thesis's blending by address is unconstrained
there; with epsilon_MP = 1e-5 the blends of Fig. 5.5 overshoot by metres. With
``blend_smoothing = lam > 0`` each new primitive ``k`` adds, for every earlier primitive
``j``, regression rows that penalise the deviation of the forcing term at the seven
intermediate addresses ``phi_w = (1 - w) phi_j + w phi_k`` (w = 1/8 .. 7/8, at 100 phases,
start ``(1 - w) u_j + w u_k`` from the mean starts) from the mix of the two ends,

    lam' (h~(s, u_w, phi_w) - (1 - w) h~(s, u_w, phi_j) - w h~(s, u_w, phi_k)) W_out = 0,

(``h~``: the pinned features), a Tikhonov term that asks the read-out to be linear in
``phi`` along the segment; ``lam'`` is scaled so that ``lam = 1`` gives these rows the same
weight (sum of squares) as the primitive's own data. Blending by address then goes
smoothly from one primitive to the other, as the thesis expects, at some cost in
reproduction accuracy (Fig. 5.5 measured in ``docs/results/fig5_5_blending.md``).

Input normalisation (the thesis is silent on it): the phase is mapped from [0, 1]
onto [-1, 1] and the start is divided by ``start_scale``, so that the input weights
drawn in [-10, 10] (Sec. 5.4.2) act on inputs of order one.
"""

from __future__ import annotations

import secrets
from collections.abc import Sequence
from typing import Any

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._estimator import BaseEstimator, NotFittedError, check_fitted
from mplearn._params import POSITIVE, RANGE, Interval, Options
from mplearn._persist import Persistent
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike
from mplearn.dmp._canonical import phase
from mplearn.dmp._checks import _positive
from mplearn.dmp._dmp import demo_derivatives, evenly_sampled, reproduction_rmse, trajectory_rows, uniform_positions
from mplearn.dmp._transformation import forcing_residual, integrate, system_gains
from mplearn.elm import OnlineReadout, logistic
from mplearn.trajectory import Trajectory, as_trajectories

__all__ = ["PrimitiveNetwork"]


class PrimitiveNetwork(Persistent, BaseEstimator):
    """Many DMPs and their activation sequence in one ELM (Sec. 5.2-5.4, Fig. 5.1).

    Parameters
    ----------
    n_hidden : int, default 200
        ``R`` (Fig. 5.3 sweeps 40 ... 200).
    stiffness : float, default 200
        ``K`` of Eq. (5.1) (Sec. 5.4.2); ``D = 2 sqrt(K)``.
    epsilon_mp : float, default 1e-5
        Ridge regularisation of the primitive read-out (``epsilon_MP``, Sec. 5.4.4).
    epsilon_seq : float, default 1
        Ridge regularisation of the sequencer read-out (``epsilon_Seq``, Sec. 5.4.1).
    input_scaling : float, default 10
        Input weights uniform in ``[-input_scaling, input_scaling]`` (Sec. 5.4.2).
    bias_range : (float, float), default (-1, 1)
        Biases ``b`` (Sec. 5.4.2).
    start_scale : float, optional
        Starts are divided by it before entering the network (units of ``x``). Default:
        four times the largest start distance of the first primitive added (measured on
        seven LASA shapes: about as accurate at the demonstrated starts as one time, but
        between them 2.7 % instead of 3.4 % of the extent, at most 5 % instead of 12 %);
        give it explicitly when the primitives differ much in size.
    fit_target : {"forcing", "trajectory"}, default "forcing"
        What the read-out is fitted to (see the module notes): the forcing term of
        Eq. (5.3), or the demo's positions through the rollout of the features.
    blend_smoothing : float, default 0
        Weight of the blend rows (see the module notes; 0: none, as in the thesis).
    random_state : int or None
        Seed of all input weights, including the columns drawn as addresses grow.

    Attributes
    ----------
    n_primitives_ : int
        ``I``, the current length of the address ``phi``.
    input_weights_ : dict of ndarray
        ``"s"`` (R,), ``"u"`` (R, n_dims), ``"phi"`` (R, I), ``"b"`` (R,).
    coef_ : ndarray, shape (R, n_dims)
        ``W_out`` of Eq. (5.5) (transposed).
    sequencer_coef_ : ndarray, shape (R, n_dims + I) or None
        ``W_fdb`` of Eq. (5.7)-(5.8) (transposed): next start, then next address.
    primitives_ : list of dict
        Per primitive: ``name``, mean ``start`` (relative to the goal), ``duration``,
        ``n_steps``.
    """

    _KIND = "PrimitiveNetwork"

    def __init__(self, n_hidden: int = 200, *, stiffness: float = 200.0, epsilon_mp: float = 1e-5,
                 epsilon_seq: float = 1.0, input_scaling: float = 10.0, bias_range: tuple[float, float] = (-1.0, 1.0),
                 start_scale: float | None = None, fit_target: str = "forcing",
                 blend_smoothing: float = 0.0, random_state: int | None = None):
        self.n_hidden = n_hidden
        self.stiffness = stiffness
        self.epsilon_mp = epsilon_mp
        self.epsilon_seq = epsilon_seq
        self.input_scaling = input_scaling
        self.bias_range = bias_range
        self.start_scale = start_scale
        self.fit_target = fit_target
        self.blend_smoothing = blend_smoothing
        self.random_state = random_state

    # -------------------------------------------------------------- hidden layer
    _constraints = {
        "n_hidden": [Interval(int, 1, None)],
        "stiffness": [POSITIVE], "epsilon_mp": [POSITIVE], "epsilon_seq": [POSITIVE], "input_scaling": [POSITIVE],
        "start_scale": [POSITIVE, None],
        "fit_target": [Options("forcing", "trajectory")],
        "blend_smoothing": [Interval(float, 0, None)],
        "bias_range": [RANGE],
    }

    def _column(self, index: int) -> np.ndarray:
        """The input column of address component ``index``, drawn from its own stream."""
        rng = np.random.default_rng([self.seed_, 1, index])
        return rng.uniform(-self.input_scaling, self.input_scaling, size=int(self.n_hidden))

    def _initialise(self, n_dims: int, starts: np.ndarray) -> None:
        self.validate_params()
        if self.random_state is None:
            self.seed_ = secrets.randbits(63)
        elif isinstance(self.random_state, (int, np.integer)):
            self.seed_ = int(self.random_state)
        else:
            raise MplearnTypeError("random_state must be an int or None (the network draws more columns later)")
        R = int(self.n_hidden)
        rng = np.random.default_rng([self.seed_, 0])
        scale = self.input_scaling
        self.input_weights_ = {"s": rng.uniform(-scale, scale, R),
                               "u": rng.uniform(-scale, scale, (R, n_dims)),
                               "phi": np.zeros((R, 0)),
                               "b": rng.uniform(*self.bias_range, R)}
        self.n_dims_ = n_dims
        self.start_scale_ = (float(self.start_scale) if self.start_scale is not None
                             else 4.0 * float(np.linalg.norm(starts, axis=1).max()))
        if self.start_scale_ <= 0:
            raise MplearnValueError("start_scale cannot be derived: the first primitive ends where it starts")
        self.n_primitives_ = 0
        self.primitives_: list[dict[str, Any]] = []
        self._mp = OnlineReadout(R, n_dims, self.epsilon_mp)
        self.coef_ = self._mp.W
        self._seq: OnlineReadout | None = None
        self.sequencer_coef_: np.ndarray | None = None
        self.gains_ = system_gains("park", self.stiffness)

    def _check_fitted(self) -> None:
        check_fitted(self, "n_primitives_", "add_primitive or fit")
        if not self.n_primitives_:
            raise NotFittedError("this PrimitiveNetwork holds no primitive yet; call add_primitive or fit")

    def address(self, index: int) -> np.ndarray:
        """The one-of-K address ``phi`` of primitive ``index``, shape (I,)."""
        self._check_fitted()
        if isinstance(index, bool) or int(index) != index or not 0 <= index < self.n_primitives_:
            raise MplearnValueError(f"index must be an integer in [0, {self.n_primitives_}), got {index}")
        phi = np.zeros(self.n_primitives_)
        phi[int(index)] = 1.0
        return phi

    def states(self, s: ArrayLike, starts: ArrayLike, phi: ArrayLike) -> np.ndarray:
        """Hidden states of Eq. (5.4) / (5.6), shape (n, R).

        Parameters
        ----------
        s : array-like, shape (n,)
            Phase in [0, 1] (0 for the sequencer).
        starts : array-like, shape (n, n_dims) or (n_dims,)
            ``u_l``, start relative to the goal (units of ``x``).
        phi : array-like, shape (n, I) or (I,)
            Address.
        """
        s = np.asarray(s, dtype=float).ravel()
        n = len(s)
        starts = np.broadcast_to(np.asarray(starts, dtype=float), (n, self.n_dims_))
        phi = np.asarray(phi, dtype=float)
        if phi.shape[-1] != self.n_primitives_:
            raise MplearnValueError(f"phi must have {self.n_primitives_} components, got shape {phi.shape}")
        phi = np.broadcast_to(phi, (n, self.n_primitives_))
        w = self.input_weights_
        net = (np.outer(2.0 * s - 1.0, w["s"]) + (starts / self.start_scale_) @ w["u"].T
               + phi @ w["phi"].T + w["b"])
        return logistic(net)

    # ------------------------------------------------------------------ learning
    @single_threaded
    def add_primitive(self, demos: Trajectory | Sequence[Trajectory], name: str | None = None) -> int:
        """Learn one more primitive from its demonstrations (OS-ELM); returns its index.

        The address grows by one component (see the module notes). Each demo is
        normalised so that its goal is the origin; the phase falls linearly from 1 to
        0 over its samples (Sec. 5.3.1) and the targets are Eq. (5.3), with recorded velocity
        and acceleration where present (:func:`~mplearn.dmp.demo_derivatives`). With
        ``fit_target="trajectory"`` the rows are instead the rollouts of the features and
        the targets the demo's positions minus the rollout without forcing term, on the
        uniform time grid that :meth:`reproduce` uses.
        """
        demos = as_trajectories(demos)
        starts = np.array([demo.start - demo.goal for demo in demos])
        if not hasattr(self, "input_weights_"):
            self._initialise(demos[0].n_dims, starts)
        elif demos[0].n_dims != self.n_dims_:
            raise MplearnValueError(f"demos have {demos[0].n_dims} dimensions, the network {self.n_dims_}")
        index = self.n_primitives_
        w = self.input_weights_
        w["phi"] = np.column_stack([w["phi"], self._column(index)])
        self.n_primitives_ += 1
        if self._seq is not None:  # the new address output: zero for all earlier data
            self._seq.Z = np.column_stack([self._seq.Z, np.zeros(len(self._seq.Z))])
            self._seq.W = np.column_stack([self._seq.W, np.zeros(len(self._seq.W))])
            self.sequencer_coef_ = self._seq.W
        phi = self.address(index)
        K, D = self.gains_
        n_samples = 0
        for demo in demos:
            n_samples += demo.n_steps
            tau = demo.duration
            offset = demo.start - demo.goal
            if self.fit_target == "trajectory":
                self._mp.update(*self._trajectory_rows(demo, phi))
                continue
            demo = evenly_sampled(demo)
            s = phase(demo.t - demo.t[0], tau, "linear")
            v, a = demo_derivatives(demo)
            target = (forcing_residual(demo.x, v, a, demo.goal, tau, K, D) / K
                      - s[:, None] * offset)
            self._mp.update(self.features(s, offset, phi), target)
        if self.blend_smoothing > 0:
            for earlier in range(index):
                rows = self._blend_rows(earlier, np.asarray(self.primitives_[earlier]["start"]),
                                        index, starts.mean(axis=0))
                weight = self.blend_smoothing * np.sqrt(n_samples / len(rows))
                self._mp.update(weight * rows, np.zeros((len(rows), self.n_dims_)))
        self.coef_ = self._mp.W
        self.primitives_.append({
            "name": name if name is not None else f"primitive{index}",
            "start": starts.mean(axis=0).tolist(),
            "duration": float(np.mean([demo.duration for demo in demos])),
            "n_steps": int(round(np.mean([demo.n_steps for demo in demos]))),
        })
        return index

    def _blend_rows(self, first, u_first, second, u_second, n_phases: int = 100, n_blends: int = 7):
        """Rows ``h~(phi_w) - (1 - w) h~(phi_first) - w h~(phi_second)`` of the blend penalty, (m, R)."""
        s = np.linspace(0.0, 1.0, n_phases)
        a, b = self.address(first), self.address(second)
        rows = []
        for w in np.arange(1, n_blends + 1) / (n_blends + 1):
            u = (1 - w) * u_first + w * u_second
            rows.append(self.features(s, u, (1 - w) * a + w * b)
                        - (1 - w) * self.features(s, u, a) - w * self.features(s, u, b))
        return np.vstack(rows)

    def _trajectory_rows(self, demo, phi):
        """Regression rows of the trajectory fit: ``(G, u_demo - u_free)``, shapes (n, R), (n, d).

        ``u = u_free + G W_out`` exactly for the rollout of :meth:`open_loop` from the
        demo's start (Eq. 5.1 is linear in ``f^``): the columns of ``G`` are the rollouts of
        the single feature columns from rest at the origin.
        """
        t, x = uniform_positions(demo)
        s = phase(t - t[0], demo.duration, "linear")
        offset = demo.start - demo.goal
        return trajectory_rows(self.features(s, offset, phi), s, offset, x - demo.goal, demo.duration,
                               demo.duration / (len(t) - 1), *self.gains_)

    def fit(self, primitives: Sequence[Trajectory | Sequence[Trajectory]],
            names: Sequence[str] | None = None) -> PrimitiveNetwork:
        """Learn several primitives from scratch, one after the other.

        Parameters
        ----------
        primitives : sequence of (Trajectory or sequence of Trajectory)
            The demonstrations of each primitive.
        names : sequence of str, optional
        """
        primitives = list(primitives)
        if not primitives:
            raise MplearnValueError("primitives is empty")
        labels: list[str | None] = [None] * len(primitives) if names is None else list(names)
        if len(labels) != len(primitives):
            raise MplearnValueError(f"names has {len(labels)} entries for {len(primitives)} primitives")
        for attribute in ("input_weights_", "n_primitives_"):
            self.__dict__.pop(attribute, None)
        for demos, name in zip(primitives, labels):
            self.add_primitive(demos, name)
        return self

    @single_threaded
    def fit_sequence(self, order: Sequence[int], starts: ArrayLike | None = None,
                     cyclic: bool = True) -> PrimitiveNetwork:
        """Learn the sequencer read-out ``W_fdb`` (Eq. 5.6-5.8) by ridge regression.

        Parameters
        ----------
        order : sequence of int, length L
            Primitive indices in their order of execution.
        starts : array-like, shape (n_examples, L, n_dims), optional
            Start ``u_l`` of each element in each example sequence (units of ``x``);
            default: each primitive's mean start (one example).
        cyclic : bool, default True
            The last element is followed by the first (a loop, as in Fig. 5.4).
        """
        self._check_fitted()
        order = [int(i) for i in order]
        if len(order) < 2 and not cyclic:
            raise MplearnValueError("order must hold at least two primitives (or set cyclic=True)")
        phis = np.array([self.address(i) for i in order])
        if starts is None:
            starts = np.array([[self.primitives_[i]["start"] for i in order]])
        starts = np.asarray(starts, dtype=float)
        if starts.ndim != 3 or starts.shape[1:] != (len(order), self.n_dims_):
            raise MplearnValueError(f"starts must have shape (n_examples, {len(order)}, {self.n_dims_}), "
                                    f"got {starts.shape}")
        follow = list(range(1, len(order))) + ([0] if cyclic else [])
        here = list(range(len(follow)))
        X_u = starts[:, here].reshape(-1, self.n_dims_)
        X_phi = np.tile(phis[here], (len(starts), 1))
        T = np.hstack([starts[:, follow].reshape(-1, self.n_dims_), np.tile(phis[follow], (len(starts), 1))])
        H = self.states(np.zeros(len(X_u)), X_u, X_phi)
        self._seq = OnlineReadout(int(self.n_hidden), T.shape[1], self.epsilon_seq).update(H, T)
        self.sequencer_coef_ = self._seq.W
        return self

    # ----------------------------------------------------------------- execution
    def features(self, s: ArrayLike, starts: ArrayLike, phi: ArrayLike) -> np.ndarray:
        """Read-out features of the primitive part, ``h(s, u_l, phi) - h(0, u_l, phi)``, (n, R).

        Pinning the features at the end of the movement makes ``f^(0) = 0`` exactly for
        every start and address, blends included, so that the goal stays the attractor
        of Eq. (5.1) after the phase has run out (Park's forcing term has no phase
        factor; an unconstrained read-out leaves an offset, large for blends).
        """
        s = np.asarray(s, dtype=float).ravel()
        return self.states(s, starts, phi) - self.states(np.zeros(len(s)), starts, phi)

    def forcing_term(self, s: ArrayLike, starts: ArrayLike, phi: ArrayLike) -> np.ndarray:
        """``f^ = (h(s, u_l, phi) - h(0, u_l, phi)) @ W_out`` (Eq. 5.5, pinned), shape (n, n_dims)."""
        self._check_fitted()
        return self.features(s, starts, phi) @ self.coef_

    def _phi_batch(self, phi, n) -> np.ndarray:
        if np.ndim(phi) == 0:
            phi = self.address(phi)
        phi = np.asarray(phi, dtype=float)
        if phi.shape[-1] != self.n_primitives_ or phi.ndim > 2:
            raise MplearnValueError(f"phi must be an index or have shape ({self.n_primitives_},) or "
                                    f"(n_starts, {self.n_primitives_}), got {phi.shape}")
        return np.broadcast_to(phi, (n, self.n_primitives_)) if phi.ndim == 1 else phi

    @single_threaded
    def open_loop(self, phi: int | ArrayLike, starts: ArrayLike, duration: float | None = None,
                  n_steps: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Generate movements in the normalised space (goal at the origin).

        Parameters
        ----------
        phi : int or array-like, shape (I,) or (n_starts, I)
            A primitive index or addresses (blends: anything between one-of-K codes).
        starts : array-like, shape (n_starts, n_dims) or (n_dims,)
            ``u_l``, each also the DMP start ``u0`` (goal 0), as in Alg. 5.4.
        duration : float, optional
            Seconds; default: the mean duration of the primitive with the largest
            address component (of the first start).
        n_steps : int, optional
            Samples from ``s = 1`` to ``s = 0``; default: that primitive's sample count.

        Returns
        -------
        t : ndarray, shape (n_steps,)
        U : ndarray, shape (n_starts, n_steps, n_dims)
        """
        self._check_fitted()
        starts = np.atleast_2d(np.asarray(starts, dtype=float))
        if starts.ndim != 2 or starts.shape[1] != self.n_dims_ or not np.all(np.isfinite(starts)):
            raise MplearnValueError(f"starts must be finite with shape (n_starts, {self.n_dims_}), got {starts.shape}")
        n = len(starts)
        phi = self._phi_batch(phi, n)
        if len(phi) != n:
            raise MplearnValueError(f"phi has {len(phi)} rows for {n} starts")
        main = self.primitives_[int(np.argmax(phi[0]))]
        duration = main["duration"] if duration is None else _positive("duration", duration)
        n_steps = main["n_steps"] if n_steps is None else int(n_steps)
        if n_steps < 2:
            raise MplearnValueError(f"n_steps must be >= 2, got {n_steps}")
        t = np.linspace(0.0, duration, n_steps)
        s = phase(t, duration, "linear")
        return t, self._integrate(starts, self._forcing_grid(s, starts, phi), s, duration)

    def _forcing_grid(self, s, starts, phi) -> np.ndarray:
        """Forcing term at phases ``s`` (m,) for each start/address row, shape (m, n, d)."""
        m, n = len(s), len(starts)
        H = self.states(np.repeat(s, n), np.tile(starts, (m, 1)), np.tile(phi, (m, 1))).reshape(m, n, -1)
        H -= self.states(np.zeros(n), starts, phi)[None]  # pinned features, see features()
        return H @ self.coef_

    def _integrate(self, starts, f, s, duration) -> np.ndarray:
        """Eq. (5.1) with goal 0 from ``starts`` at rest; returns (n, m, d)."""
        K, D = self.gains_
        q = K * (f + s[:, None, None] * starts[None]) / duration**2  # goal 0: K (f - s (0 - u0))
        dt = duration / (len(s) - 1)
        U, _ = integrate(starts, np.zeros_like(starts), q, dt, K, D, duration)
        return np.swapaxes(U, 0, 1)

    def reproduce(self, index: int, demos: Trajectory | Sequence[Trajectory]) -> list[Trajectory]:
        """Reproduce the demos of primitive ``index`` from their starts, goals and times."""
        phi = self.address(index)
        copies = []
        for demo in as_trajectories(demos):
            _, U = self.open_loop(phi, demo.start - demo.goal, demo.duration, demo.n_steps)
            t = np.linspace(demo.t[0], demo.t[-1], demo.n_steps)
            x = U[0] + demo.goal
            if not np.allclose(t, demo.t):
                x = np.column_stack([np.interp(demo.t, t, x[:, d]) for d in range(x.shape[1])])
            copies.append(Trajectory(demo.t, x))
        return copies

    def rmse(self, index: int, demos: Trajectory | Sequence[Trajectory]) -> float:
        """Reproduction RMSE of Sec. 5.4.2 for the demos of primitive ``index``."""
        demos = as_trajectories(demos)
        return reproduction_rmse(demos, self.reproduce(index, demos))

    @single_threaded
    def blend(self, first: int, second: int, weights: ArrayLike, duration: float | None = None,
              n_steps: int | None = None, mode: str = "address") -> tuple[np.ndarray, np.ndarray]:
        """Blend two primitives (Sec. 5.4.4).

        The start is always ``(1 - w) u_first + w u_second`` (mean demo starts).
        ``mode="address"`` is the thesis's blending by the intermediate address
        ``phi = (1 - w) phi_first + w phi_second`` fed to the shared hidden layer;
        ``mode="forcing"`` mixes the two primitives' forcing terms instead,
        ``f = (1 - w) f(s, u, phi_first) + w f(s, u, phi_second)``, which is linear in
        ``w`` and hence always between the two (an address blend is only as smooth as
        the read-out is between the one-of-K codes it was fitted at;
        ``blend_smoothing > 0`` makes it so).

        Parameters
        ----------
        weights : array-like, shape (n_blends,)
            ``w`` in [0, 1] (0: the first primitive, 1: the second).
        mode : {"address", "forcing"}

        Returns
        -------
        t : ndarray, shape (n_steps,)
        U : ndarray, shape (n_blends, n_steps, n_dims)
            In the normalised space (goal at the origin).
        """
        w = np.asarray(weights, dtype=float).reshape(-1, 1)
        if not np.all(np.isfinite(w)):
            raise MplearnValueError("weights must be finite")
        if mode not in ("address", "forcing"):
            raise MplearnValueError(f"mode must be 'address' or 'forcing', got {mode!r}")
        a, b = self.address(first), self.address(second)
        starts = ((1 - w) * np.asarray(self.primitives_[first]["start"])
                  + w * np.asarray(self.primitives_[second]["start"]))
        if mode == "address":
            return self.open_loop((1 - w) * a + w * b, starts, duration, n_steps)
        main = self.primitives_[first]
        duration = main["duration"] if duration is None else _positive("duration", duration)
        n_steps = main["n_steps"] if n_steps is None else int(n_steps)
        t = np.linspace(0.0, duration, n_steps)
        s = phase(t, duration, "linear")
        n = len(starts)
        f = ((1 - w.ravel())[None, :, None] * self._forcing_grid(s, starts, np.tile(a, (n, 1)))
             + w.ravel()[None, :, None] * self._forcing_grid(s, starts, np.tile(b, (n, 1))))
        return t, self._integrate(starts, f, s, duration)

    def _check_sequencer(self):
        self._check_fitted()
        if self.sequencer_coef_ is None:
            raise MplearnValueError("no sequence learned yet; call fit_sequence first")

    @single_threaded
    def recall_sequence(self, starts: ArrayLike, phi: int | ArrayLike, n_steps: int,
                        snap: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Run the sequencer loop alone (Eq. 5.6-5.8, ``s = 0``).

        Parameters
        ----------
        starts : array-like, shape (n_starts, n_dims) or (n_dims,)
            ``u_l(0)``.
        phi : int or array-like, shape (I,) or (n_starts, I)
            ``phi(0)``.
        n_steps : int
            Number of updates.
        snap : bool, default False
            Replace each recalled address by the one-of-K code of its largest component
            before feeding it back (a winner-take-all gate); by default the raw read-out
            is fed back, as in Eq. (5.7).

        Returns
        -------
        U_l : ndarray, shape (n_steps + 1, n_starts, n_dims)
        Phi : ndarray, shape (n_steps + 1, n_starts, I)
        """
        self._check_sequencer()
        u = np.atleast_2d(np.asarray(starts, dtype=float))
        address = np.array(self._phi_batch(phi, len(u)), dtype=float)
        U_l, Phi = [u], [address]
        for _ in range(int(n_steps)):
            out = self.states(np.zeros(len(u)), u, address) @ self.sequencer_coef_
            u, address = out[:, :self.n_dims_], out[:, self.n_dims_:]
            if snap:
                address = np.eye(self.n_primitives_)[address.argmax(axis=1)]
            U_l.append(u)
            Phi.append(address)
        return np.array(U_l), np.array(Phi)

    def execute(self, starts: ArrayLike, phi: int | ArrayLike, n_primitives: int, origin: ArrayLike | None = None,
                snap: bool = True) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
        """Execute a complex motion by Alg. 5.4: primitives chained by the sequencer.

        Parameters
        ----------
        starts : array-like, shape (n_starts, n_dims) or (n_dims,)
            ``u_l(0)``, the first primitive's start relative to its goal.
        phi : int or array-like
            ``phi(0)``.
        n_primitives : int
            How many primitives to run.
        origin : array-like, shape (n_starts, n_dims) or (n_dims,), optional
            World position of the first start (default ``u_l(0)``: the first goal is
            the origin).
        snap : bool, default True
            Snap recalled addresses to one-of-K (see :meth:`recall_sequence`). The
            ridge read-out with ``epsilon_Seq = 1`` returns addresses like 0.99 with
            small other components; the primitive part, fitted with ``epsilon_MP = 1e-5``
            at exact one-of-K codes only, is so sensitive to them that a raw 0.99
            address distorts the movement by tens of millimetres (measured on LASA
            ``Sshape``: end 20 mm from the goal instead of 0.4 mm). ``False`` follows
            Alg. 5.4 literally.

        Returns
        -------
        segments : list of ndarray, each shape (n_starts, n_steps_k, n_dims)
            World positions of each primitive; a segment starts where the previous ended.
        addresses : ndarray, shape (n_primitives, n_starts, I)
            The addresses used.
        starts : ndarray, shape (n_primitives, n_starts, n_dims)
            The starts ``u_l`` used; primitive ``k`` aims at ``segment[:, 0] - u_l``.
        """
        self._check_sequencer()
        u_l = np.atleast_2d(np.asarray(starts, dtype=float))
        address = np.array(self._phi_batch(phi, len(u_l)), dtype=float)
        position = u_l.copy() if origin is None else np.broadcast_to(
            np.asarray(origin, dtype=float), u_l.shape).copy()
        segments, addresses, used = [], [], []
        for k in range(int(n_primitives)):
            _, U = self.open_loop(address, u_l)  # lines 4-12: s from 1 to 0, inputs fixed
            goal = position - u_l
            world = U + goal[:, None, :]
            segments.append(world)
            addresses.append(address.copy())
            used.append(u_l.copy())
            position = world[:, -1]
            if k + 1 < n_primitives:  # lines 13-15: s = 0, one sequencer update
                (_, u_l), (_, address) = self.recall_sequence(u_l, address, 1, snap=snap)
        return segments, np.array(addresses), np.array(used)

    # -------------------------------------------------------------- persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format, OS-ELM states included (refinable after loading)."""
        self._check_fitted()
        params = self.get_params()
        params["bias_range"] = [float(v) for v in self.bias_range]
        params["random_state"] = self.seed_
        fitted = {"n_dims": self.n_dims_, "start_scale": self.start_scale_,
                  "primitives": self.primitives_, "has_sequencer": self._seq is not None}
        arrays = {f"w.{k}": v for k, v in self.input_weights_.items()}
        arrays.update({"mp.S": self._mp.S, "mp.Z": self._mp.Z})
        if self._seq is not None:
            arrays.update({"seq.S": self._seq.S, "seq.Z": self._seq.Z})
        return {"params": params, "fitted": fitted}, arrays

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> PrimitiveNetwork:
        """A network written by :meth:`save`."""
        model = cls(**meta["params"])
        model.validate_params()
        fitted = meta["fitted"]
        model.seed_ = int(meta["params"]["random_state"])
        model.n_dims_ = int(fitted["n_dims"])
        model.start_scale_ = float(fitted["start_scale"])
        model.primitives_ = list(fitted["primitives"])
        model.input_weights_ = {k: np.asarray(arrays[f"w.{k}"], dtype=float) for k in ("s", "u", "phi", "b")}
        model.n_primitives_ = model.input_weights_["phi"].shape[1]
        model.gains_ = system_gains("park", model.stiffness)
        model._mp = OnlineReadout.from_state(arrays["mp.S"], arrays["mp.Z"], model.epsilon_mp, 0)
        model.coef_ = model._mp.W
        model._seq = (OnlineReadout.from_state(arrays["seq.S"], arrays["seq.Z"], model.epsilon_seq, 0)
                      if fitted["has_sequencer"] else None)
        model.sequencer_coef_ = None if model._seq is None else model._seq.W
        if len(model.primitives_) != model.n_primitives_ or model.coef_.shape != (model.n_hidden, model.n_dims_):
            raise MplearnValueError("inconsistent shapes")
        return model
