"""The optional parts of mplearn and the packages each needs (the extras of ``pyproject.toml``).

``pip install mplearn`` installs the core: trajectories, LASA and the handwriting data,
NiVF, DMPs, the ELM, decomposition, bootstrapping, co-articulation, the plots and the
CLI. The rest comes with an extra: ``pip install 'mplearn[bench]'`` (the benchmark of
Ch. 4: tables, DTW/Frechet, the GMR participant, Dask sweeps), ``[robot]`` (URDF
kinematics and the iCub's models), ``[serve]`` (the drawing pad), ``[fast]`` (the compiled
nearest-sample search of E_traj on long curves; without it a KD-tree does the same, slowly),
``[all]`` (every one).
"""

from __future__ import annotations

import importlib.util

from mplearn._errors import MissingExtraError, MplearnValueError

__all__ = ["EXTRAS", "require_extra"]

#: the modules that each extra installs (import names, not distribution names)
EXTRAS: dict[str, tuple[str, ...]] = {
    "bench": ("pandas", "pyarrow", "similaritymeasures", "gmr", "dask"),
    "robot": ("pinocchio", "icub_models"),
    "serve": ("fastapi", "uvicorn"),  # pydantic, also in the extra, comes with the core (typer)
    "fast": ("numba",),
}


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent package missing, or a broken installation
        return False


def require_extra(extra: str, feature: str, *modules: str) -> None:
    """Check that the modules of ``extra`` are installed, or say which extra installs them.

    Parameters
    ----------
    extra : str
        A key of :data:`EXTRAS`: ``bench``, ``robot`` or ``serve``.
    feature : str
        What needs them, for the message, e.g. ``"mplearn bench run"``.
    *modules : str
        The modules ``feature`` needs; default all of the extra's.

    Raises
    ------
    MissingExtraError
        An ``ImportError`` (and :class:`mplearn.MplearnError`): ``"<feature> needs the
        '<extra>' extra: pip install 'mplearn[<extra>]' (missing: <modules>)"``.
    """
    if extra not in EXTRAS:
        raise MplearnValueError(f"extra must be one of {sorted(EXTRAS)}, got {extra!r}")
    missing = [module for module in modules or EXTRAS[extra] if not _installed(module)]
    if missing:
        raise MissingExtraError(f"{feature} needs the '{extra}' extra: pip install 'mplearn[{extra}]' "
                                f"(missing: {', '.join(missing)})", name=missing[0])
