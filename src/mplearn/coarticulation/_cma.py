"""Covariance matrix adaptation of the exploration (CMA-ES; Hansen 2016, "The CMA Evolution
Strategy: A Tutorial", Eq. 30-47 with the default constants) for the expected-cost loop.

Only the search distribution lives here: the loop draws ``lambda`` steps ``sigma y_k``,
``y_k ~ N(0, C)``, scores them, and passes the ranks back; the mean (the read-out) is
moved by the loop itself.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Exploration"]

#: Smallest eigenvalue of ``C`` relative to its largest.
MIN_RATIO = 1e-14


class Exploration:
    """The search distribution ``N(0, sigma^2 C)`` of CMA-ES and its updates.

    Parameters
    ----------
    n_dims : int
        Dimension of the search space.
    n_candidates : int
        ``lambda`` samples per generation; the best ``mu = lambda // 2`` are recombined
        with log-rank weights.
    sigma : float
        Initial step size (``C = I`` at the start).
    min_sigma : float
        Floor of ``sigma * sqrt(largest eigenvalue of C)``, so that the search never
        stops moving under a noisy cost.

    Attributes
    ----------
    sigma, C : float, ndarray (n_dims, n_dims)
    weights : ndarray, shape (mu,)
    """

    def __init__(self, n_dims: int, n_candidates: int, sigma: float, min_sigma: float):
        n, lam = int(n_dims), int(n_candidates)
        mu = max(lam // 2, 1)
        w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
        self.weights = w / w.sum()
        self.mu_eff = 1.0 / np.sum(self.weights ** 2)
        me = self.mu_eff
        self.c_sigma = (me + 2) / (n + me + 5)
        self.d_sigma = 1 + 2 * max(0.0, np.sqrt((me - 1) / (n + 1)) - 1) + self.c_sigma
        self.c_c = (4 + me / n) / (n + 4 + 2 * me / n)
        self.c_1 = 2 / ((n + 1.3) ** 2 + me)
        self.c_mu = min(1 - self.c_1, 2 * (me - 2 + 1 / me) / ((n + 2) ** 2 + me))
        self.chi_n = np.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n ** 2))
        self.sigma, self.min_sigma = float(sigma), float(min_sigma)
        self.C = np.eye(n)
        self.p_sigma, self.p_c = np.zeros(n), np.zeros(n)
        self.generation = 0
        self._decompose()

    def _decompose(self) -> None:
        values, self._vectors = np.linalg.eigh(self.C)
        # condition number of C at most 1 / MIN_RATIO: on a cost that is exact (no noise) and
        # flat in some directions, C collapses in the others to roundoff, the whitened steps
        # overflow and sigma with them (measured: noise = 0 crashed within 1000 epochs)
        floor = MIN_RATIO * values.max()
        if values.min() < floor:
            values = np.maximum(values, floor)
            self.C = (self._vectors * values) @ self._vectors.T
        self._roots = np.sqrt(values)

    def ask(self, rng, n_candidates: int) -> np.ndarray:
        """Steps ``sigma y_k``, shape (n_candidates, n_dims)."""
        y = (rng.standard_normal((n_candidates, len(self.C))) * self._roots) @ self._vectors.T
        return self.sigma * y

    def tell(self, steps, cost) -> np.ndarray:
        """Update from the steps (lambda, n_dims) and their costs (lambda,).

        Returns
        -------
        ndarray, shape (n_dims,)
            The recombined step ``sigma sum_i w_i y_(i)`` of the best ``mu``: where the
            mean moves (Hansen's ``c_m = 1``).
        """
        order = np.argsort(cost, kind="stable")[:len(self.weights)]
        y = steps[order] / self.sigma
        y_w = self.weights @ y
        mean_step = self.sigma * y_w
        whitened = (self._vectors @ ((self._vectors.T @ y_w) / self._roots))
        cs, cc, me = self.c_sigma, self.c_c, self.mu_eff
        self.p_sigma = (1 - cs) * self.p_sigma + np.sqrt(cs * (2 - cs) * me) * whitened
        self.generation += 1
        norm = np.linalg.norm(self.p_sigma) / np.sqrt(1 - (1 - cs) ** (2 * self.generation))
        h_sigma = float(norm < (1.4 + 2 / (len(self.C) + 1)) * self.chi_n)
        self.p_c = (1 - cc) * self.p_c + h_sigma * np.sqrt(cc * (2 - cc) * me) * y_w
        rank_mu = (y.T * self.weights) @ y
        self.C = ((1 - self.c_1 - self.c_mu) * self.C
                  + self.c_1 * (np.outer(self.p_c, self.p_c) + (1 - h_sigma) * cc * (2 - cc) * self.C)
                  + self.c_mu * rank_mu)
        self.C = (self.C + self.C.T) / 2
        self.sigma *= np.exp(cs / self.d_sigma * (np.linalg.norm(self.p_sigma) / self.chi_n - 1))
        self._decompose()
        # the same distribution with C scaled to a largest eigenvalue of 1 (C / s, p_c / sqrt(s),
        # sigma sqrt(s) leave every later update unchanged): under a noisy cost C shrinks and sigma
        # grows without bound (measured: sigma 1e38 after 3000 epochs), which would overflow
        scale = self._roots.max() ** 2
        self.C, self.p_c, self._roots = self.C / scale, self.p_c / np.sqrt(scale), self._roots / np.sqrt(scale)
        self.sigma *= np.sqrt(scale)
        self.sigma = max(self.sigma, self.min_sigma / self._roots.max())
        return mean_step
