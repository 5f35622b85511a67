"""Forcing-term features of the phase: Gaussian basis functions or an ELM hidden layer.

Both map phases ``s`` of shape ``(n,)`` to feature rows ``h(s)`` of shape ``(n, R)``
so that the forcing term is the linear read-out ``f(s) = h(s) @ W`` with ``W`` of shape
``(R, n_dims)`` (time-major transpose of the thesis's ``W_out h``).

* :class:`GaussianBasis` — normalised Gaussian basis functions, Eq. (2.6) / (6.1),
  ``h_j(s) = Phi_j(s) / sum_i Phi_i(s)``, ``Phi_j(s) = exp(-l_j (s - c_j)^2)``. The
  centres are spaced equally in *time* over the movement and mapped to phase (for the
  linear canonical system this is the "linear distribution of c between 1 and 0" of
  Sec. 6.2.1); each width is set so that a basis function has fallen to ``overlap``
  (default 0.8, as in ``movement_primitives``) at the next centre.
* :class:`ELMFeatures` — the ELM hidden layer of Eq. (6.2), ``h(s) = sigma(w s + b)``,
  drawn by :func:`mplearn.elm.draw_hidden_layer` with the phase interval ``[0, 1]``
  mapped onto ``[-1, 1]``.

Gaussian weights may also be fitted by locally weighted regression (Schaal & Atkeson
1998; ``DMP(regression="lwr")``), the classic alternative to ridge regression.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, Seed
from mplearn.dmp._canonical import DEFAULT_ALPHA_S, phase
from mplearn.elm import HiddenLayer, draw_hidden_layer

__all__ = ["ELMFeatures", "GaussianBasis", "gaussian_basis"]


@dataclass(frozen=True, eq=False)
class GaussianBasis:
    """Normalised Gaussian basis functions of the phase, Eq. (2.6) / (6.1); immutable.

    Attributes
    ----------
    centers, widths : ndarray, shape (n_basis,)
        ``c_j`` and ``l_j``.
    """

    centers: np.ndarray
    widths: np.ndarray

    @property
    def n_features(self) -> int:
        return len(self.centers)

    def activations(self, s: ArrayLike) -> np.ndarray:
        """Unnormalised ``Phi_j(s)``, shape (n, n_basis)."""
        s = np.asarray(s, dtype=float).reshape(-1, 1)
        return np.exp(-self.widths * (s - self.centers) ** 2)

    def states(self, s: ArrayLike) -> np.ndarray:
        """``h(s) = Phi(s) / sum Phi(s)``, shape (n, n_basis), for phases ``s`` (n,)."""
        phi = self.activations(s)
        return phi / np.maximum(phi.sum(axis=1, keepdims=True), 1e-300)

    def to_arrays(self) -> dict:
        return {"centers": self.centers, "widths": self.widths}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> GaussianBasis:
        centers, widths = (np.asarray(arrays[k], dtype=float) for k in ("centers", "widths"))
        if centers.ndim != 1 or centers.shape != widths.shape:
            raise MplearnValueError("Gaussian basis centers and widths must be vectors of one length")
        return cls(centers, widths)


def gaussian_basis(n_basis: int, canonical: str = "linear", alpha_s: float = DEFAULT_ALPHA_S,
                   overlap: float = 0.8) -> GaussianBasis:
    """Centres equally spaced in time, widths from the neighbour ``overlap``.

    Parameters
    ----------
    n_basis : int
        ``R`` >= 2.
    canonical : {"linear", "exponential"}
    alpha_s : float
        Decay of the exponential canonical system.
    overlap : float in (0, 1)
        Value of ``Phi_j`` at the centre ``c_{j+1}``: ``l_j = -ln(overlap) / (c_{j+1} - c_j)^2``.
    """
    if int(n_basis) != n_basis or n_basis < 2:
        raise MplearnValueError(f"n_basis must be an integer >= 2, got {n_basis}")
    if not 0.0 < overlap < 1.0:
        raise MplearnValueError(f"overlap must be in (0, 1), got {overlap}")
    centers = phase(np.linspace(0.0, 1.0, int(n_basis)), 1.0, canonical, alpha_s)
    gaps = np.diff(centers) ** 2
    widths = -math.log(overlap) / np.concatenate([gaps, gaps[-1:]])
    return GaussianBasis(centers, widths)


@dataclass(frozen=True, eq=False)
class ELMFeatures:
    """The ELM hidden layer of the phase, Eq. (6.2); immutable.

    Attributes
    ----------
    layer : HiddenLayer
        One input (the phase), ``R`` logistic neurons.
    """

    layer: HiddenLayer

    @property
    def n_features(self) -> int:
        return self.layer.n_hidden

    def states(self, s: ArrayLike) -> np.ndarray:
        """``h(s) = sigma(w s + b)``, shape (n, R), for phases ``s`` (n,)."""
        return self.layer.states(np.asarray(s, dtype=float).reshape(-1, 1))

    def to_arrays(self) -> dict:
        return self.layer.to_arrays()

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> ELMFeatures:
        return cls(HiddenLayer.from_arrays(arrays))

    @classmethod
    def draw(cls, n_hidden: int, *, input_scaling: float = 20.0, bias_range: tuple[float, float] = (-20.0, 20.0),
             random_state: Seed = None) -> ELMFeatures:
        """Draw ``R`` neurons; the phase interval [0, 1] is mapped onto [-1, 1] first."""
        return cls(draw_hidden_layer(1, n_hidden, input_scaling=input_scaling,
                                     bias_range=bias_range, input_low=[0.0], input_high=[1.0],
                                     random_state=random_state))


def _per_start(H, W) -> np.ndarray:
    """``H W_n`` for every start ``n``, shape (m, n_starts, n_dims), in one matrix product.

    H : (m, n_basis); W : (n_starts, n_basis, n_dims).
    """
    n, r, d = W.shape
    return (H @ W.transpose(1, 0, 2).reshape(r, n * d)).reshape(len(H), n, d)
