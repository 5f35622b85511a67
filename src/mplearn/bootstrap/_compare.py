"""Learned libraries beside the static sets, on the same words under the cycle's settings (Tab. 8.2)."""

from __future__ import annotations

import numpy as np

from mplearn.decompose import compare_libraries

__all__ = ["STATIC_LIBRARIES", "compare_with_static"]

#: The hand-made sets of Ch. 7 that a learned library is judged against.
STATIC_LIBRARIES = ("mjm7", "mjm51")


def compare_with_static(model, libraries, demos) -> dict:
    """Decompose ``demos`` with each learned library and with the static sets, identically.

    Parameters
    ----------
    model : Bootstrapper
        Its decomposition settings (:meth:`Bootstrapper.decomposer`) are used for all.
    libraries : sequence of BootstrapLibrary
        One per trial.
    demos : sequence of Trajectory or array-like, shape (n_steps, 2)

    Returns
    -------
    dict
        ``pmse, rmse, n_via_points`` (means over the trials, each a mean over the demos)
        with their ``_std``; ``static``: the same for ``mjm7`` and ``mjm51``;
        ``pmse_ratio_mjm51``; ``wins``: the learned PMSE is at most mjm51's with no more
        via points.
    """
    decomposer = model.decomposer(libraries[0])
    learned = [compare_libraries(demos, [library], decomposer)[0] for library in libraries]
    static = compare_libraries(demos, STATIC_LIBRARIES, decomposer)
    row = {}
    for key in ("pmse", "rmse", "n_via_points"):
        values = [entry[key] for entry in learned]
        row[key], row[f"{key}_std"] = float(np.mean(values)), float(np.std(values))
    row["static"] = {entry["library"]: {key: entry[key] for key in ("pmse", "rmse", "n_via_points")}
                     for entry in static}
    mjm51 = row["static"]["mjm51"]
    row["pmse_ratio_mjm51"] = row["pmse"] / max(mjm51["pmse"], 1e-300)
    row["wins"] = bool(row["pmse"] <= mjm51["pmse"] and row["n_via_points"] <= mjm51["n_via_points"])
    return row
