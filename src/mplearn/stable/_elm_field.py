"""An ELM field under Alg. 4.3 as one lean callable, for the fit's own roll-outs.

A fit's checks integrate a handful of starts for thousands of Euler steps (the outlier
check's seven reproductions, the repairs' and the ex-post check's 100 random starts),
where numpy's time goes to the calls of a step rather than to its arithmetic.
:class:`ELMControl` evaluates ``v(x) = W^T h(project_Omega(x - x*))`` in seven numpy
calls on arrays prepared once: the input normalisation folded into the weights and
biases, the logistic as in :meth:`~mplearn.elm.HiddenLayer.states`. The same numbers
as ``NiVF.control`` to rounding (a different order of the sums; ``tests/test_elm_field.py``),
about 1.2x faster for a batch of seven (29 against 35 us on 2 AMD EPYC cores): here a
numpy call costs microseconds whatever its size, and a step is a handful of them.
"""

from __future__ import annotations

import numpy as np

from mplearn.elm._hidden import HiddenLayer, _logistic_of_negated
from mplearn.stable._workspace import Box

__all__ = ["ELMControl"]


class ELMControl:
    """``v(x) = W^T h(project_Omega(x - target))`` (Alg. 4.3, lines 1-5); immutable.

    Parameters
    ----------
    layer : HiddenLayer
        Inputs relative to the target.
    readout : ndarray, shape (n_hidden, d)
        ``W``.
    box : Box
        Omega relative to the target.
    target : ndarray, shape (d,)
        Absolute.
    """

    def __init__(self, layer: HiddenLayer, readout: np.ndarray, box: Box, target: np.ndarray):
        weights, biases = layer._scaled(-1.0)  # the negated net input, as HiddenLayer.states
        self._weights = weights
        self._biases = biases - layer.input_center @ weights
        self._readout = np.ascontiguousarray(readout, dtype=float)
        self._low, self._high = box.low, box.high
        self._target = np.asarray(target, dtype=float)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Velocities (n, d) at absolute positions ``x`` (n, d)."""
        u = x - self._target
        np.clip(u, self._low, self._high, out=u)
        negated = u @ self._weights
        negated += self._biases
        return _logistic_of_negated(negated) @ self._readout
