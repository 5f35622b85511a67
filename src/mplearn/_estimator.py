"""The estimator contract every mplearn model follows: scikit-learn's.

Each estimator derives from :class:`BaseEstimator` (scikit-learn's, with one way to check
hyperparameters, :meth:`BaseEstimator.validate_params`), so its parameters are
the keyword arguments of ``__init__`` (``get_params``, ``set_params`` and
:func:`sklearn.base.clone` work, sub-estimators included), ``__init__`` only stores
them, ``fit`` learns attributes with a trailing underscore and returns ``self``, and
``random_state`` seeds every random draw. A method that needs a fitted model calls
:func:`check_fitted`, which raises :class:`sklearn.exceptions.NotFittedError` (a
``ValueError`` and an ``AttributeError``) naming the estimator.

``partial_fit`` means one thing everywhere, scikit-learn's: learn from *more data*
given as its argument, on top of what was learned (the DMP and ELM refine their
read-out by OS-ELM, Eq. 5.10-5.13). Running *more iterations* on the data already
given is not ``partial_fit``: the co-articulation loop, whose batches are its own
roll-outs, calls that :meth:`~mplearn.coarticulation.Coarticulation.refine`.
"""

from __future__ import annotations

import numbers
from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator as _SklearnEstimator
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from mplearn._params import validate

__all__ = ["BaseEstimator", "NotFittedError", "check_fitted", "clone", "is_real"]


class BaseEstimator(_SklearnEstimator):
    """scikit-learn's estimator with one way to check its hyperparameters.

    A subclass declares what each parameter accepts in ``_constraints``
    (:mod:`mplearn._params`) and the relations between parameters in
    ``_check_relations``; :meth:`validate_params` checks both, and ``fit`` calls it first.
    """

    _constraints: ClassVar[dict[str, list]] = {}

    def validate_params(self):
        """Check the hyperparameters without fitting; returns ``self``.

        Raises
        ------
        MplearnValueError
            Naming the first parameter out of its range or at odds with another.
        """
        validate(self, self._constraints)
        self._check_relations()
        return self

    def _check_relations(self) -> None:
        """Checks that involve several parameters (or a sub-estimator); none by default."""


def check_fitted(estimator, attributes, call: str = "fit") -> None:
    """Raise :class:`~sklearn.exceptions.NotFittedError` unless ``estimator`` is fitted.

    Parameters
    ----------
    estimator : BaseEstimator
    attributes : str or sequence of str
        Fitted attributes (trailing underscore) that must all exist.
    call : str, default "fit"
        What the message tells the user to call first.
    """
    check_is_fitted(estimator, attributes,
                    msg=f"this %(name)s is not fitted yet; call {call} first")


def is_real(value: object) -> bool:
    """Whether ``value`` is one real number (int, float or numpy scalar; not a bool, string or array).

    What a numeric parameter must be before it is compared; unlike ``np.isscalar`` it
    does not narrow the value's static type to numpy's scalar union.
    """
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
