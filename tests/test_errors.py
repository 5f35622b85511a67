"""mplearn's error classes: the built-in a caller catches still works, and every check in src uses them."""

import importlib.util
import sys
from pathlib import Path

import pytest

import mplearn
from mplearn._extras import EXTRAS, require_extra

ROOT = Path(__file__).resolve().parent.parent


def test_each_error_is_also_the_builtin_a_caller_would_catch():
    assert issubclass(mplearn.MplearnValueError, ValueError) and issubclass(mplearn.MplearnValueError,
                                                                            mplearn.MplearnError)
    assert issubclass(mplearn.MplearnTypeError, TypeError) and issubclass(mplearn.MplearnTypeError,
                                                                          mplearn.MplearnError)
    assert issubclass(mplearn.MissingExtraError, ImportError)
    with pytest.raises(ValueError, match="n_basis"):
        from mplearn.dmp import DMP
        DMP(n_basis=1).validate_params()


def test_every_check_in_src_raises_an_mplearn_error():
    spec = importlib.util.spec_from_file_location("mplearn_errors", ROOT / ".ci" / "mplearn_errors.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    left = {str(path.relative_to(ROOT)): count for path, count in script.pending(ROOT).items()}
    assert left == {}, f"run '{sys.executable} .ci/mplearn_errors.py' to convert {left}"


def test_require_extra_names_the_extra_and_the_missing_module():
    require_extra("bench", "mplearn bench run", "numpy")  # installed: nothing happens
    with pytest.raises(mplearn.MissingExtraError, match=r"needs the 'robot' extra: pip install 'mplearn\[robot\]' "
                                                        r"\(missing: no_such_module_x\)"):
        require_extra("robot", "mplearn robot fish", "no_such_module_x")
    with pytest.raises(ValueError, match="extra must be one of"):
        require_extra("gpu", "x")


def test_every_extra_of_the_code_is_an_extra_of_the_package():
    import tomllib
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert set(EXTRAS) <= set(declared)
    (everything,) = declared["all"]
    assert set(EXTRAS) <= set(everything.removeprefix("mplearn[").removesuffix("]").split(","))
