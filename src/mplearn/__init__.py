"""mplearn: learning movement primitives from demonstrations.

Stable vector fields (NiVF), dynamic movement primitives with ELM forcing terms, a
benchmark of motion generators, and the decomposition and bootstrapping of primitive
libraries from complex trajectories.
"""

from mplearn._blocks import set_scan_threads
from mplearn._errors import MissingExtraError, MplearnError, MplearnTypeError, MplearnValueError
from mplearn.trajectory import Trajectory

__version__ = "0.1.0"
__all__ = ["MissingExtraError", "MplearnError", "MplearnTypeError", "MplearnValueError", "Trajectory", "__version__",
           "set_scan_threads"]
