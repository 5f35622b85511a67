"""Linear read-outs of an ELM: ridge regression (Eq. 3.5) and OS-ELM (Eq. 5.10-5.13).

mplearn is time-major: hidden states are harvested row-wise, ``H`` of shape
``(n_samples, n_hidden)``, targets ``T`` of shape ``(n_samples, n_outputs)``, and the
read-out ``W`` has shape ``(n_hidden, n_outputs)`` so that predictions are ``H @ W``
(the thesis writes the transposes, ``W_out H``).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import qr, solve_triangular

from mplearn._errors import MplearnValueError
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike

__all__ = ["OnlineReadout", "ridge_readout"]


def _check_pair(H, T) -> tuple[np.ndarray, np.ndarray]:
    H, T = np.asarray(H, dtype=float), np.asarray(T, dtype=float)
    if H.ndim != 2:
        raise MplearnValueError(f"H must have shape (n_samples, n_hidden), got {H.shape}")
    if T.ndim == 1:
        T = T[:, None]
    if T.ndim != 2 or len(T) != len(H):
        raise MplearnValueError(f"T must have shape ({len(H)}, n_outputs), got {T.shape}")
    if len(H) == 0:
        raise MplearnValueError("H and T hold no samples")
    if not (np.all(np.isfinite(H)) and np.all(np.isfinite(T))):
        raise MplearnValueError("H and T must be finite")
    return H, T


def _check_epsilon(epsilon: float) -> float:
    if not np.isfinite(epsilon) or epsilon <= 0:
        raise MplearnValueError(f"epsilon (the ridge regularisation) must be > 0, got {epsilon}")
    return float(epsilon)


def ridge_readout(H: ArrayLike, T: ArrayLike, epsilon: float) -> np.ndarray:
    """Regularised least squares read-out, Eq. (3.4)-(3.5).

    ``W = argmin ||H W - T||^2 + epsilon ||W||^2 = (H^T H + epsilon I)^-1 H^T T``,
    computed by the orthogonal factorisation of :class:`OnlineReadout` (one chunk)
    rather than by inverting ``H^T H + epsilon I``: with the thesis's ``epsilon = 1e-8``
    that matrix has a condition number near 1e18 for logistic features, and forming
    it loses most digits.

    Parameters
    ----------
    H : array-like, shape (n_samples, n_hidden)
    T : array-like, shape (n_samples, n_outputs) or (n_samples,)
    epsilon : float
        Regularisation, > 0.

    Returns
    -------
    ndarray, shape (n_hidden, n_outputs)
    """
    H, T = _check_pair(H, T)
    return OnlineReadout(H.shape[1], T.shape[1], epsilon).update(H, T).W


class OnlineReadout:
    """Online sequential ELM read-out (OS-ELM; Liang et al. 2006; Sec. 5.3.2).

    OS-ELM is recursive least squares: after chunks ``(H_1, T_1) .. (H_k, T_k)`` the
    read-out is the ridge solution of all of them,

        P_k = (sum_i H_i^T H_i + epsilon I)^-1,   W_k = P_k sum_i H_i^T T_i,

    which the covariance form of Liang et al. updates chunk by chunk (Eq. 5.10-5.13;
    the thesis's Eq. 5.12 drops the leading ``P_k -`` and Eq. 5.13 has ``T_k`` where
    ``W_k`` belongs):

        P_{k+1} = P_k - P_k H^T (I + H P_k H^T)^-1 H P_k
        W_{k+1} = W_k + P_{k+1} H^T (T - H W_k).

    This class runs the same recursion in its square-root information form (Bierman
    1977): it keeps the upper-triangular ``S`` with ``S^T S = P^-1`` and ``Z = S W``,
    and folds each chunk in by a QR factorisation of ``[[S, Z], [H, T]]``. The result
    is mathematically identical, but the covariance form loses about four digits per
    chunk with the thesis's ``epsilon = 1e-8`` (measured: relative error 4e-5 against
    the batch solution), while this form stays at rounding level. The initial phase
    (Eq. 5.10-5.11) is the first update from the prior ``S = sqrt(epsilon) I, Z = 0``,
    so the first chunk may be smaller than the hidden layer.

    Parameters
    ----------
    n_hidden, n_outputs : int
    epsilon : float
        Regularisation, > 0.

    Attributes
    ----------
    S : ndarray, shape (n_hidden, n_hidden)
        Upper-triangular square root of the information matrix ``P^-1``.
    Z : ndarray, shape (n_hidden, n_outputs)
        ``S @ W``.
    n_seen : int
        Samples learned so far.
    """

    def __init__(self, n_hidden: int, n_outputs: int, epsilon: float):
        self.epsilon = _check_epsilon(epsilon)
        self.S = np.sqrt(self.epsilon) * np.eye(int(n_hidden))
        self.Z = np.zeros((int(n_hidden), int(n_outputs)))
        self.W = np.zeros_like(self.Z)
        self.n_seen = 0

    @classmethod
    @single_threaded
    def from_state(cls, S: ArrayLike, Z: ArrayLike, epsilon: float, n_seen: int) -> OnlineReadout:
        """Resume from a saved square root ``S`` (R, R) and ``Z`` (R, m).

        On one thread, as the fits that saved it: the triangular solve's rounding
        depends on the thread count, and a loaded model must predict the same bits.
        """
        S, Z = np.array(S, dtype=float), np.array(Z, dtype=float)
        if S.ndim != 2 or S.shape[0] != S.shape[1] or Z.ndim != 2 or Z.shape[0] != S.shape[0]:
            raise MplearnValueError(f"S must be (R, R) and Z (R, m), got {S.shape} and {Z.shape}")
        readout = cls(S.shape[0], Z.shape[1], epsilon)
        readout.S, readout.Z, readout.n_seen = S, Z, int(n_seen)
        readout.W = solve_triangular(S, Z)
        return readout

    @property
    def P(self) -> np.ndarray:
        """The inverse correlation matrix ``P`` of Eq. (5.11)-(5.12), shape (R, R)."""
        inverse_root = solve_triangular(self.S, np.eye(len(self.S)))
        return inverse_root @ inverse_root.T

    def update(self, H: ArrayLike, T: ArrayLike) -> OnlineReadout:
        """Learn one chunk: H (n, n_hidden), T (n, n_outputs). Returns self."""
        H, T = _check_pair(H, T)
        n_hidden, n_outputs = self.Z.shape
        if H.shape[1] != n_hidden or T.shape[1] != n_outputs:
            raise MplearnValueError(f"chunk shapes {H.shape}, {T.shape} do not match the read-out "
                                    f"({n_hidden} hidden, {n_outputs} outputs)")
        stacked = np.block([[self.S, self.Z], [H, T]])
        (triangle,) = qr(stacked, mode="r", overwrite_a=True, check_finite=False)
        self.S, self.Z = triangle[:n_hidden, :n_hidden], triangle[:n_hidden, n_hidden:]
        self.W = solve_triangular(self.S, self.Z)
        self.n_seen += len(H)
        return self
