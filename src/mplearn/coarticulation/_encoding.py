"""The two forcing-term encodings of Sec. 6.3.2: global (ELM) and local (GBF).

* :func:`elm_encoding` — the ELM hidden layer of Eq. (6.2), ``h(s) = sigma(w s + b)``
  on the phase ``s`` itself, ``R = 15`` neurons, input weights ``w`` and biases ``b``
  uniform in ``[-1, 1]`` (no input normalisation).
* :func:`gbf_encoding` — the normalised Gaussian basis functions of Eq. (6.1),
  ``R = 15`` centres spaced linearly from 1 to 0 and variance 0.1 each,
  ``Phi_j(s) = exp(-(s - c_j)^2 / (2 * 0.1))``.

Both return the immutable feature objects of :mod:`mplearn.dmp`
(:class:`~mplearn.dmp.ELMFeatures`, :class:`~mplearn.dmp.GaussianBasis`), whose
``states(s)`` maps phases (n,) to hidden states (n, R).
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import Seed
from mplearn.dmp import ELMFeatures, GaussianBasis
from mplearn.elm import draw_hidden_layer

__all__ = ["ENCODINGS", "REGULARISATION", "elm_encoding", "gbf_encoding", "make_encoding"]

ENCODINGS = ("elm", "gbf")

#: Ridge regularisation of the read-out, "regression parameter 10^-10" (Fig. 6.7). The
#: thesis gives no other value for the GBF encoding, so both use it.
REGULARISATION = 1e-10


def _n_features(n_features) -> int:
    if isinstance(n_features, bool) or int(n_features) != n_features or n_features < 2:
        raise MplearnValueError(f"n_features must be an integer >= 2, got {n_features}")
    return int(n_features)


def elm_encoding(n_features: int = 15, *, weight_range: float = 1.0, random_state: Seed = None) -> ELMFeatures:
    """The global encoding: an ELM hidden layer on the phase, Eq. (6.2).

    Parameters
    ----------
    n_features : int, default 15
        ``R`` hidden neurons.
    weight_range : float, default 1
        Input weights and biases are uniform in ``[-weight_range, weight_range]``.
    random_state : int, numpy.random.Generator or None
        Seed of the draw.

    Returns
    -------
    ELMFeatures
        ``states(s)`` of shape (n, R) for phases ``s`` (n,) in ``[0, 1]``.
    """
    n = _n_features(n_features)
    if not np.isfinite(weight_range) or weight_range <= 0:
        raise MplearnValueError(f"weight_range must be a positive number, got {weight_range}")
    return ELMFeatures(draw_hidden_layer(1, n, input_scaling=weight_range,
                                         bias_range=(-weight_range, weight_range),
                                         random_state=random_state))


def gbf_encoding(n_features: int = 15, *, variance: float = 0.1) -> GaussianBasis:
    """The local encoding: normalised Gaussian basis functions, Eq. (6.1).

    Parameters
    ----------
    n_features : int, default 15
        ``R`` Gaussians with centres ``c = linspace(1, 0, R)``.
    variance : float, default 0.1
        Variance of each Gaussian: ``l_j = 1 / (2 variance)`` in ``exp(-l_j (s - c_j)^2)``.

    Returns
    -------
    GaussianBasis
    """
    n = _n_features(n_features)
    if not np.isfinite(variance) or variance <= 0:
        raise MplearnValueError(f"variance must be a positive number, got {variance}")
    return GaussianBasis(np.linspace(1.0, 0.0, n), np.full(n, 1.0 / (2.0 * variance)))


def make_encoding(encoding: str, n_features: int = 15, random_state: Seed = None) -> ELMFeatures | GaussianBasis:
    """``elm_encoding`` or ``gbf_encoding`` by name (``"elm"`` or ``"gbf"``)."""
    if encoding == "elm":
        return elm_encoding(n_features, random_state=random_state)
    if encoding == "gbf":
        return gbf_encoding(n_features)
    raise MplearnValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
