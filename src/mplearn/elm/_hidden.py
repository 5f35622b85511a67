"""The random hidden layer of an extreme learning machine (Sec. 3.2.2, Tab. 3.3).

For an input ``x`` of dimension ``d`` the ``R`` hidden states are logistic functions
of random projections (Eq. 3.9),

    h_j(x) = sigma(a_j * (W_inp x~)_j + b_j),   sigma(z) = 1 / (1 + exp(-z)),

of the normalised input ``x~ = g * (x - c)``, an affine map (gain ``g``, centre ``c``)
that sends a given input box onto ``[-1, 1]^d``. The input weights ``W_inp`` are drawn
uniformly in ``[-input_scaling, input_scaling]``, the slopes ``a`` in a range (Tab. 3.3:
constant 1) and the biases ``b`` uniformly in ``bias_range`` (Tab. 3.3: ``[-1, 1]``);
all stay fixed after the draw.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mplearn._blocks import for_each_block
from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, Seed

__all__ = ["HiddenLayer", "draw_hidden_layer", "logistic"]


def logistic(z: np.ndarray) -> np.ndarray:
    """The Fermi function ``1 / (1 + exp(-z))``, computed without overflow."""
    return _logistic_of_negated(np.negative(np.asarray(z, dtype=float)))


#: Largest ``-z`` passed to ``exp``: ``exp(700)`` is finite, and the logistic there
#: (1e-304) is 0 for every purpose, so no overflow warning is raised.
_EXP_LIMIT = 700.0


def _logistic_of_negated(negated: np.ndarray) -> np.ndarray:
    """``logistic(-negated) = 1 / (1 + exp(negated))`` written over ``negated`` (a float
    array of its own).

    In place, without temporaries: on (5000, 100) arrays each fresh temporary costs a
    round of page faults (NiVF scores thousands of candidates per round of Alg. 3.1).
    ``exp`` rather than the equal ``0.5 (1 + tanh(z / 2))``: numpy's float64 ``exp`` is
    2.2x faster than its ``tanh`` (a (5000, 100) array in place: 4.3 against 9.3 ms on 2
    AMD EPYC cores with AVX2), and it keeps its relative precision where ``h`` is small,
    where ``1 + tanh`` cancels.
    """
    np.minimum(negated, _EXP_LIMIT, out=negated)
    np.exp(negated, out=negated)
    negated += 1.0
    np.reciprocal(negated, out=negated)
    return negated


def _range(name: str, value) -> tuple[float, float]:
    low, high = (value, value) if np.ndim(value) == 0 else tuple(value)
    low, high = float(low), float(high)
    if not (np.isfinite(low) and np.isfinite(high)) or low > high:
        raise MplearnValueError(f"{name} must be a number or a range (low, high) with low <= high, got {value}")
    return low, high


@dataclass(frozen=True, eq=False)
class HiddenLayer:
    """A drawn hidden layer; immutable.

    Attributes
    ----------
    weights : ndarray, shape (n_hidden, n_inputs)
        ``W_inp``.
    slopes, biases : ndarray, shape (n_hidden,)
        ``a`` and ``b`` of Eq. (3.9).
    input_center, input_gain : ndarray, shape (n_inputs,)
        The input normalisation ``x~ = input_gain * (x - input_center)``.
    """

    weights: np.ndarray
    slopes: np.ndarray
    biases: np.ndarray
    input_center: np.ndarray
    input_gain: np.ndarray

    @property
    def n_hidden(self) -> int:
        return self.weights.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.weights.shape[1]

    def _check(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim != 2 or x.shape[1] != self.n_inputs:
            raise MplearnValueError(f"inputs must have shape (n_samples, {self.n_inputs}), got {x.shape}")
        return x

    def _effective_weights(self) -> np.ndarray:
        """``a_j W_ij g_i``: the slope and input gain folded into the weights, (R, d)."""
        return self.slopes[:, None] * self.weights * self.input_gain[None, :]

    @functools.cached_property
    def _scaled_cache(self) -> dict:
        return {}

    def _scaled(self, factor: float) -> tuple[np.ndarray, np.ndarray]:
        """``factor`` times the effective weights, transposed (d, R), and the biases (R,), kept:
        a layer never changes, and a roll-out evaluates it at every step."""
        if factor not in self._scaled_cache:
            self._scaled_cache[factor] = ((factor * self._effective_weights()).T.copy(),
                                          factor * self.biases)
        return self._scaled_cache[factor]

    def activations(self, x: ArrayLike) -> np.ndarray:
        """Net inputs ``a * (W x~) + b``, shape (n_samples, n_hidden)."""
        return self._net(x, 1.0)

    def _net(self, x, factor: float, *, squash: bool = False) -> np.ndarray:
        """``factor`` times the net inputs ``z``, or with ``squash`` ``logistic(-factor z)``.

        One fresh array, filled in blocks of :data:`~mplearn._blocks.BLOCK_ROWS` rows
        (on the cores, :func:`~mplearn._blocks.for_each_block`), each finished (bias, and
        the logistic with ``squash``) while it is in the cache: one (n, R) pass per step
        over a scan of thousands of points would stream through memory and, array by
        array, through fresh pages.
        """
        x = self._check(x)
        weights, bias = self._scaled(factor)
        net = np.empty((len(x), self.n_hidden))

        def fill(rows):
            block = net[rows]
            np.matmul(x[rows] - self.input_center, weights, out=block)
            block += bias
            if squash:
                _logistic_of_negated(block)

        for_each_block(len(x), fill)
        return net

    def states(self, x: ArrayLike) -> np.ndarray:
        """Hidden states ``h(x)`` (Eq. 3.9), shape (n_samples, n_hidden), for ``x`` (n_samples, n_inputs)."""
        # the negated net input straight from negated weights (the same numbers)
        return self._net(x, -1.0, squash=True)

    def jacobian(self, x: ArrayLike) -> np.ndarray:
        """Analytic Jacobian ``dh_j / dx_i`` (used by Eq. 3.9 and 3.20).

        ``dh_j/dx_i = h_j (1 - h_j) a_j W_ji g_i``, since ``sigma' = sigma (1 - sigma)``.

        Parameters
        ----------
        x : array-like, shape (n_samples, n_inputs)

        Returns
        -------
        ndarray, shape (n_samples, n_hidden, n_inputs)
        """
        h = self.states(x)
        return (h * (1.0 - h))[:, :, None] * self._effective_weights()[None, :, :]

    def states_and_jacobian(self, x: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Both ``states(x)`` (n, R) and ``jacobian(x)`` (n, R, d), sharing one evaluation."""
        h = self.states(x)
        return h, (h * (1.0 - h))[:, :, None] * self._effective_weights()[None, :, :]

    @classmethod
    def concatenate(cls, layers: Sequence[HiddenLayer]) -> HiddenLayer:
        """One layer whose neurons are those of ``layers``, in order.

        The states of the result are the members' states side by side,
        ``h(x) = [h^(1)(x), ..., h^(K)(x)]``, shape (n_samples, sum of ``n_hidden``), so a
        read-out of the result is the sum of read-outs of the members. The members must
        share the input normalisation (drawn for one input box) and ``n_inputs``.

        Parameters
        ----------
        layers : sequence of HiddenLayer
            At least one.

        Raises
        ------
        ValueError
            For no layers, or layers with different inputs or normalisations.
        """
        layers = list(layers)
        if not layers:
            raise MplearnValueError("concatenate needs at least one hidden layer")
        first = layers[0]
        for layer in layers[1:]:
            if (layer.n_inputs != first.n_inputs or not np.array_equal(layer.input_center, first.input_center)
                    or not np.array_equal(layer.input_gain, first.input_gain)):
                raise MplearnValueError("hidden layers to concatenate must share n_inputs, input_center "
                                        "and input_gain")
        return cls(weights=np.vstack([layer.weights for layer in layers]),
                   slopes=np.concatenate([layer.slopes for layer in layers]),
                   biases=np.concatenate([layer.biases for layer in layers]),
                   input_center=first.input_center, input_gain=first.input_gain)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The arrays that define the layer, for saving (see :meth:`from_arrays`)."""
        return {"weights": self.weights, "slopes": self.slopes, "biases": self.biases,
                "input_center": self.input_center, "input_gain": self.input_gain}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> HiddenLayer:
        """Rebuild a layer from :meth:`to_arrays` output, checking shapes."""
        weights = np.asarray(arrays["weights"], dtype=float)
        if weights.ndim != 2:
            raise MplearnValueError(f"hidden-layer weights must be 2-D, got shape {weights.shape}")
        n_hidden, n_inputs = weights.shape
        vectors = {}
        for key, size in (("slopes", n_hidden), ("biases", n_hidden),
                          ("input_center", n_inputs), ("input_gain", n_inputs)):
            vectors[key] = np.asarray(arrays[key], dtype=float)
            if vectors[key].shape != (size,):
                raise MplearnValueError(f"hidden-layer {key} must have shape ({size},), got {vectors[key].shape}")
        return cls(weights=weights, **vectors)


def draw_hidden_layer(n_inputs: int, n_hidden: int, *, input_scaling: float = 1.0,
                      slope: float | tuple[float, float] = 1.0, bias_range: float | tuple[float, float] = (-1.0, 1.0),
                      input_low: ArrayLike | None = None, input_high: ArrayLike | None = None,
                      random_state: Seed = None) -> HiddenLayer:
    """Draw a random hidden layer with the initialisation options of Tab. 3.3.

    Parameters
    ----------
    n_inputs, n_hidden : int
        Input dimension ``d`` and number of hidden neurons ``R``.
    input_scaling : float, default 1
        Input weights are uniform in ``[-input_scaling, input_scaling]`` (Tab. 4.2: 1).
    slope : float or (float, float), default 1
        Slopes ``a``: a constant or a uniform range.
    bias_range : float or (float, float), default (-1, 1)
        Biases ``b``: a constant or a uniform range.
    input_low, input_high : array-like, shape (n_inputs,), optional
        The input box mapped onto ``[-1, 1]^d``; default: no normalisation.
    random_state : int, numpy.random.Generator or None
        Seed of every draw.

    Returns
    -------
    HiddenLayer
    """
    for name, value in (("n_inputs", n_inputs), ("n_hidden", n_hidden)):
        if int(value) != value or value < 1:
            raise MplearnValueError(f"{name} must be a positive integer, got {value}")
    if not np.isfinite(input_scaling) or input_scaling <= 0:
        raise MplearnValueError(f"input_scaling must be a positive number, got {input_scaling}")
    slope_range, bias_bounds = _range("slope", slope), _range("bias_range", bias_range)
    rng = np.random.default_rng(random_state)
    n_inputs, n_hidden = int(n_inputs), int(n_hidden)
    weights = rng.uniform(-input_scaling, input_scaling, size=(n_hidden, n_inputs))
    slopes = rng.uniform(*slope_range, size=n_hidden)
    biases = rng.uniform(*bias_bounds, size=n_hidden)
    center, gain = np.zeros(n_inputs), np.ones(n_inputs)
    if (input_low is None) != (input_high is None):
        raise MplearnValueError("give both input_low and input_high, or neither")
    if input_low is not None:
        low = np.broadcast_to(np.asarray(input_low, dtype=float), (n_inputs,))
        high = np.broadcast_to(np.asarray(input_high, dtype=float), (n_inputs,))
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise MplearnValueError("input_low and input_high must be finite")
        span = high - low
        center = 0.5 * (low + high)
        gain = np.where(span > 0, 2.0 / np.where(span > 0, span, 1.0), 1.0)
    return HiddenLayer(weights, slopes, biases, center, gain)
