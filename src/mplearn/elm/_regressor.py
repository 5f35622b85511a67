"""An extreme learning machine regressor: random hidden layer + linear read-out."""

from __future__ import annotations

import numpy as np
from sklearn.utils.validation import validate_data

from mplearn._errors import MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._limits import check_limit
from mplearn._persist import Persistent, array_entry, check_params, meta_number
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.elm._hidden import HiddenLayer, draw_hidden_layer
from mplearn.elm._readout import OnlineReadout

__all__ = ["ELMRegressor"]


class ELMRegressor(Persistent, BaseEstimator):
    """Extreme learning machine (Huang & Siew 2006; Sec. 3.2.2) with batch or online learning.

    ``y(x) = W_out^T h(x)`` with the random hidden layer of
    :func:`~mplearn.elm.draw_hidden_layer` and a ridge read-out (Eq. 3.5), or OS-ELM
    (Eq. 5.10-5.13) through :meth:`partial_fit`.

    Parameters
    ----------
    n_hidden : int, default 100
        ``R`` (Tab. 4.2: 100).
    epsilon : float, default 1e-8
        Ridge regularisation ``epsilon`` (Tab. 4.2: 1e-8).
    input_scaling, slope, bias_range
        See :func:`~mplearn.elm.draw_hidden_layer` (Tab. 4.2: 1, 1, [-1, 1]).
    normalize_inputs : bool, default True
        Map the bounding box of the first training inputs onto ``[-1, 1]^d``.
    random_state : int, Generator or None
        Seed of the hidden layer.

    Attributes
    ----------
    n_features_in_ : int
    n_outputs_ : int
        Outputs of the targets; 0 for 1-D targets (then :meth:`predict` returns 1-D).
    layer_ : HiddenLayer
    coef_ : ndarray, shape (n_hidden, n_outputs)
        The read-out ``W_out`` (transposed, time-major convention).
    """

    _KIND = "ELMRegressor"

    def __init__(self, n_hidden: int = 100, epsilon: float = 1e-8, input_scaling: float = 1.0,
                 slope: float | tuple[float, float] = 1.0, bias_range: float | tuple[float, float] = (-1.0, 1.0),
                 normalize_inputs: bool = True,
                 random_state: Seed = None):
        self.n_hidden = n_hidden
        self.epsilon = epsilon
        self.input_scaling = input_scaling
        self.slope = slope
        self.bias_range = bias_range
        self.normalize_inputs = normalize_inputs
        self.random_state = random_state

    def _draw(self, X: np.ndarray) -> HiddenLayer:
        box = (X.min(axis=0), X.max(axis=0)) if self.normalize_inputs else (None, None)
        return draw_hidden_layer(X.shape[1], self.n_hidden, input_scaling=self.input_scaling,
                                 slope=self.slope, bias_range=self.bias_range,
                                 input_low=box[0], input_high=box[1],
                                 random_state=self.random_state)

    def _inputs(self, X, reset: bool) -> np.ndarray:
        """``X`` checked by scikit-learn's ``validate_data`` (2-D, finite, real, not sparse)."""
        return validate_data(self, X, reset=reset, dtype=float)

    @single_threaded
    def fit(self, X: ArrayLike, y: ArrayLike) -> ELMRegressor:
        """Draw the hidden layer and learn the ridge read-out.

        Parameters
        ----------
        X : array-like, shape (n_samples, n_inputs)
        y : array-like, shape (n_samples, n_outputs) or (n_samples,)
            The targets ``T``.
        """
        for name in ("layer_", "coef_", "n_outputs_"):
            self.__dict__.pop(name, None)
        self._online = None
        return self.partial_fit(X, y)

    def partial_fit(self, X: ArrayLike, y: ArrayLike) -> ELMRegressor:
        """Learn one more chunk with OS-ELM; the first call draws the hidden layer.

        After chunks ``X_1 .. X_k`` the read-out equals the ridge solution (Eq. 3.5)
        of all of them together, with the hidden layer drawn from the first chunk's
        input box; a model trained by :meth:`fit` is refined from its batch solution.
        """
        first = not hasattr(self, "layer_")
        X, y = validate_data(self, X, y, reset=first, dtype=float, multi_output=True, y_numeric=True)
        if first:
            self.layer_ = self._draw(X)
            self.n_outputs_ = 0 if y.ndim == 1 else y.shape[1]
            self._online = OnlineReadout(self.layer_.n_hidden, max(self.n_outputs_, 1), self.epsilon)
        if (0 if y.ndim == 1 else y.shape[1]) != self.n_outputs_:
            raise MplearnValueError(f"y must have {self.n_outputs_ or 1} output(s) as in the first fit, got shape {y.shape}")
        self.coef_ = self._online.update(self.layer_.states(X), y).W
        return self

    def _check_fitted(self):
        check_fitted(self, "coef_", "fit or partial_fit")

    def predict(self, X: ArrayLike) -> np.ndarray:
        """Outputs ``H(X) @ coef_``, shape (n_samples, n_outputs), or (n_samples,) for 1-D targets."""
        self._check_fitted()
        out = self.layer_.states(self._inputs(X, reset=False)) @ self.coef_
        return out[:, 0] if self.n_outputs_ == 0 else out

    def jacobian(self, X: ArrayLike) -> np.ndarray:
        """Analytic Jacobian of the outputs, shape (n_samples, n_outputs, n_inputs) (Eq. 3.20)."""
        self._check_fitted()
        return np.einsum("rm,nrd->nmd", self.coef_, self.layer_.jacobian(self._inputs(X, reset=False)))

    # ------------------------------------------------------------ persistence
    def _to_document(self) -> tuple[dict, dict]:
        self._check_fitted()
        params = {key: getattr(self, key) for key in
                  ("n_hidden", "epsilon", "input_scaling", "normalize_inputs")}
        params.update({key: np.asarray(getattr(self, key), dtype=float).tolist()
                       for key in ("slope", "bias_range")}, n_seen=self._online.n_seen,
                      n_outputs=self.n_outputs_)
        return {"params": params}, {**self.layer_.to_arrays(), "S": self._online.S, "Z": self._online.Z}

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> ELMRegressor:
        """The model of :meth:`save`, OS-ELM state included (refinable by :meth:`partial_fit`)."""
        params = dict(meta["params"])
        n_seen = meta_number(params, "n_seen", 0, integer=True)
        n_outputs = meta_number(params, "n_outputs", 0, integer=True) if "n_outputs" in params else None
        params = {k: v for k, v in params.items() if k not in ("n_seen", "n_outputs")}
        model = cls(**check_params(cls, params))
        model.layer_ = HiddenLayer.from_arrays(arrays)
        R = check_limit("N_HIDDEN", model.layer_.n_hidden, "the number of hidden neurons")
        S = array_entry(arrays, "S", (R, R))
        model._online = OnlineReadout.from_state(S, array_entry(arrays, "Z", (R, None)),
                                                 model.epsilon, n_seen)
        model.coef_ = model._online.W
        model.n_features_in_ = model.layer_.n_inputs
        model.n_outputs_ = model.coef_.shape[1] if n_outputs is None else n_outputs
        if model.n_outputs_ not in (0, model.coef_.shape[1]):
            raise MplearnValueError(f"n_outputs is {model.n_outputs_}, the read-out has {model.coef_.shape[1]}")
        return model
