"""Baseline participants that need nothing beyond numpy/scipy and the listed packages.

Every factory has the participant signature ``factory(demos, *, dt, random_state)``
and returns a trained :class:`~mplearn.benchmark.Module`. Positions are millimetres
relative to the target (LASA: goal at the origin), velocities mm/s.

``linear``  a stable linear system ``v = -A x`` (least squares, Hurwitz-checked).
``elm``     an ELM regressor ``x -> v`` without stability constraints (it may diverge,
            which the benchmark records).
``gmr``     Gaussian mixture regression ``v = E[v | x]`` with the ``gmr`` package.
``clfdm``   CLF-DM (Khansari-Zadeh & Billard 2014): the GMR field plus the online
            correction of a control Lyapunov function, the paper's WSAQF energy with
            L = 3 asymmetric components learned to minimise violations of the
            demonstrations (:class:`mplearn.baselines.CLFDM`).
``tpgmm``   TP-GMM (Calinon et al. 2013) with start and goal frames: the product of the
            frames' Gaussians, moved with each draw's start and (moving) target, gives a
            reference by GMR on the phase that a spring-damper with variable stiffness
            and damping tracks (:class:`mplearn.baselines.TPGMM`).
``promp``   ProMP (Paraschos et al. 2013) with ``movement_primitives``: the weight
            distribution is conditioned on each draw's start and goal; a feedback
            controller tracks the conditioned mean, which is shifted with the target.
"""

from __future__ import annotations

import numpy as np

from mplearn.benchmark._participants import SteppingModule, VectorFieldModule, _available_if

__all__ = ["linear", "elm", "gmr", "clfdm", "tpgmm", "promp"]


def _stack(demos, every: int = 1):
    X = np.vstack([demo.x[::every] - demo.goal for demo in demos])
    V = np.vstack([demo.v[::every] for demo in demos])
    return X, V


# --------------------------------------------------------------------- linear
def linear(demos, *, dt, random_state=None):
    """``v = -A x`` with ``A`` from least squares; a scalar gain when ``A`` is not Hurwitz."""
    X, V = _stack(demos)
    A = -np.linalg.lstsq(X, V, rcond=None)[0].T
    if not np.all(np.linalg.eigvals(A).real > 0):
        gain = -np.sum(X * V) / np.sum(X * X)
        A = max(gain, 1e-3) * np.eye(X.shape[1])
    return VectorFieldModule(lambda x: -x @ A.T)


# ------------------------------------------------------------------------ elm
def elm(demos, *, dt, random_state=None):
    """An ELM (Tab. 4.2: R = 100, epsilon = 1e-8) regressing ``v`` on ``x``, no constraints."""
    from mplearn.elm import ELMRegressor
    X, V = _stack(demos)
    model = ELMRegressor(n_hidden=100, epsilon=1e-8, random_state=random_state).fit(X, V)
    return VectorFieldModule(model.predict)


# ------------------------------------------------------------------------ gmr
def _fit_gmm(demos, random_state, n_components: int = 6):
    """Joint GMM over ``(x, v)`` fitted by EM with the ``gmr`` package; returns its regression."""
    from gmr import GMM
    X, V = _stack(demos, every=4)
    gmm = GMM(n_components=n_components, random_state=random_state)
    gmm.from_samples(np.hstack([X, V]), init_params="kmeans++", n_iter=100)
    return GaussianMixtureRegression(gmm.priors, gmm.means, gmm.covariances, X.shape[1]), X.shape[1]


class GaussianMixtureRegression:
    """``E[v | x] = sum_k h_k(x) (A_k x + b_k)`` of a joint GMM, vectorised over ``x`` (n, d).

    ``A_k = S_k^{vx} (S_k^{xx})^-1``, ``b_k = mu_k^v - A_k mu_k^x``, ``h_k`` the posterior
    of component ``k`` given ``x`` (computed by log-sum-exp). The same expectation as
    ``gmr.GMM.predict``, without rebuilding a conditional mixture at every call.
    """

    def __init__(self, priors, means, covariances, d):
        priors, means, covariances = (np.asarray(a, dtype=float) for a in (priors, means, covariances))
        Sxx, Svx = covariances[:, :d, :d], covariances[:, d:, :d]
        inverse = np.linalg.inv(Sxx)
        self.A = np.einsum("kij,kjl->kil", Svx, inverse)
        self.b = means[:, d:] - np.einsum("kij,kj->ki", self.A, means[:, :d])
        self.mu = means[:, :d]
        self.chol = np.linalg.cholesky(inverse)  # inverse = L L^T
        self.log_weight = (np.log(np.maximum(priors, 1e-300))
                           + np.sum(np.log(np.diagonal(self.chol, axis1=1, axis2=2)), axis=1))

    def __call__(self, x):
        from scipy.special import logsumexp
        x = np.asarray(x, dtype=float)
        z = np.einsum("nkd,kde->nke", x[:, None, :] - self.mu[None], self.chol)
        log_h = self.log_weight[None] - 0.5 * np.sum(z * z, axis=2)
        h = np.exp(log_h - logsumexp(log_h, axis=1, keepdims=True))
        local = np.einsum("kij,nj->nki", self.A, x) + self.b[None]
        return np.einsum("nk,nki->ni", h, local)


@_available_if(lambda: __import__("gmr"))
def gmr(demos, *, dt, random_state=None):
    """GMR dynamical system ``v = E[v | x]`` (6 components), no stability guarantee."""
    field, _ = _fit_gmm(demos, random_state)
    return VectorFieldModule(field)


# ---------------------------------------------------------------------- clfdm
@_available_if(lambda: __import__("gmr"))
def clfdm(demos, *, dt, random_state=None):
    """CLF-DM (Khansari-Zadeh & Billard 2014): ``v = f(x) + u(x)`` with ``f`` the GMR field
    of :func:`gmr` and ``u`` the online correction of a learned WSAQF control Lyapunov
    function (L = 3 asymmetric components), see :class:`mplearn.baselines.CLFDM`."""
    from mplearn.baselines import CLFDM
    regression, _ = _fit_gmm(demos, random_state)
    model = CLFDM(n_asymmetric=3, subsample=4, dynamics=regression, random_state=random_state).fit(demos)
    return VectorFieldModule(model.predict)


# ---------------------------------------------------------------------- tpgmm
class TPGMMModule(SteppingModule):
    """TP-GMM's virtual spring-damper (see :class:`mplearn.baselines.TPGMM`).

    At each step the goal frame sits at the current target and the start frame at the
    draw's start; with the reference ``x^`` at the phase ``s = min(t / T, 1)``,
    ``x'' = K^P (x^ - x) + K^V (x^' - x')`` is integrated (semi-implicit Euler) and the new
    velocity returned. Done when ``t >= T`` and ``||v|| < tolerance``.
    """

    def __init__(self, model, tolerance: float = 1.0):
        self.model, self.tolerance = model, float(tolerance)

    def start(self, x0, target, dt):
        x0 = np.array(x0, dtype=float)
        return {"x0": x0, "v": np.zeros_like(x0), "step": 0}

    def step(self, state, x, target, t, dt):
        T = self.model.duration_
        s = np.minimum(np.array([t, t + dt]) / T, 1.0)
        reference, stiffness, damping = self.model.reference(state["x0"], target, s)
        velocity = (reference[1] - reference[0]) / dt
        error = reference[0] - np.asarray(x, dtype=float)
        a = (np.einsum("nij,nj->ni", stiffness[0], error)
             + np.einsum("nij,nj->ni", damping[0], velocity - state["v"]))
        v = state["v"] + dt * a
        state["v"], state["step"] = v, state["step"] + 1
        done = np.zeros(len(v), dtype=bool)
        if t >= T and state["step"] > 40:
            done = np.linalg.norm(v, axis=1) < self.tolerance
            v = np.where(done[:, None], 0.0, v)
        return v, done


def tpgmm(demos, *, dt, random_state=None):
    """TP-GMM with 5 components in start and goal frames, EM-fitted (Calinon et al. 2013)."""
    from mplearn.baselines import TPGMM
    return TPGMMModule(TPGMM(n_components=5, random_state=random_state).fit(demos))


# ---------------------------------------------------------------------- promp
class ProMPModule(SteppingModule):
    """ProMP conditioned on each draw's start and goal, tracked with a P-controller.

    ``v = dY/dt (t) + gain (Y(t) + s(t) (g(t) - g(0)) - x)`` with ``Y`` the conditioned
    mean trajectory over the mean demonstration duration ``T``, ``s = min(t/T, 1)``;
    after ``T`` the reference rests at the (moving) target. Done when ``t >= T`` and
    ``||v|| < tolerance``.
    """

    def __init__(self, promp, duration: float, gain: float = 20.0, tolerance: float = 1.0):
        self.promp, self.duration, self.gain, self.tolerance = promp, float(duration), float(gain), float(tolerance)

    def start(self, x0, target, dt):
        n_steps = int(np.ceil(self.duration / dt)) + 1
        s = np.clip(np.arange(n_steps) * dt / self.duration, 0.0, 1.0)
        means, velocities = [], []
        for start, goal in zip(np.asarray(x0, dtype=float), np.asarray(target, dtype=float)):
            conditioned = self.promp.condition_position(start, t=0.0, t_max=1.0)
            conditioned = conditioned.condition_position(goal, t=1.0, t_max=1.0)
            means.append(conditioned.mean_trajectory(s))
            velocities.append(conditioned.mean_velocities(s) / self.duration)
        return {"Y": np.stack(means, axis=1), "Yd": np.stack(velocities, axis=1),
                "g0": np.array(target, dtype=float), "step": 0}

    def step(self, state, x, target, t, dt):
        Y, Yd = state["Y"], state["Yd"]
        k = min(int(round(t / dt)), len(Y) - 1)
        blend = min(t / self.duration, 1.0)
        reference = Y[k] + blend * (target - state["g0"])
        feedforward = Yd[k] if t < self.duration else 0.0
        v = feedforward + self.gain * (reference - x)
        state["step"] += 1
        done = np.zeros(len(x), dtype=bool)
        if t >= self.duration and state["step"] > 40:
            done = np.linalg.norm(v, axis=1) < self.tolerance
            v[done] = 0.0
        return v, done


@_available_if(lambda: __import__("movement_primitives.promp"))
def promp(demos, *, dt, random_state=None):
    """ProMP with 20 Gaussian weights per dimension, learned by EM (``imitate``)."""
    from movement_primitives.promp import ProMP
    n = 100
    Ts, Ys = [], []
    for demo in demos:
        s = np.linspace(0.0, 1.0, n)
        t = demo.t[0] + s * demo.duration
        Ts.append(s)
        Ys.append(np.column_stack([np.interp(t, demo.t, demo.x[:, j]) for j in range(demo.n_dims)]))
    model = ProMP(n_dims=demos[0].n_dims, n_weights_per_dim=20)
    model.imitate(np.array(Ts), np.array(Ys))
    return ProMPModule(model, float(np.mean([demo.duration for demo in demos])))


