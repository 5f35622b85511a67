"""The Examples of the main estimators' docstrings run as written (doctest)."""

import doctest
import importlib
import warnings

import pytest

MODULES = ("mplearn.stable._nivf", "mplearn.dmp._dmp", "mplearn.decompose._algorithm", "mplearn.baselines._seds",
           "mplearn.bootstrap._cycle")


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_run(name):
    module = importlib.import_module(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        failed, attempted = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert attempted > 0 and failed == 0
