"""mplearn: learning movement primitives from demonstrations.

Stable vector fields (NiVF), dynamic movement primitives with ELM forcing terms, a
benchmark of motion generators, and the decomposition and bootstrapping of primitive
libraries from complex trajectories.
"""

from typing import TYPE_CHECKING, Any

from mplearn._errors import MissingExtraError, MplearnError, MplearnTypeError, MplearnValueError

if TYPE_CHECKING:
    from mplearn._blocks import set_scan_threads
    from mplearn.trajectory import Trajectory

__version__ = "0.1.0"
__all__ = ["MissingExtraError", "MplearnError", "MplearnTypeError", "MplearnValueError", "Trajectory", "__version__",
           "set_scan_threads"]
#: Names imported on first use: ``import mplearn`` stays cheap (no numpy), so that the
#: console script (:mod:`mplearn._entry`) installs its signal handler before the heavy imports.
_LAZY = {"Trajectory": "mplearn.trajectory", "set_scan_threads": "mplearn._blocks"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'mplearn' has no attribute {name!r}")
