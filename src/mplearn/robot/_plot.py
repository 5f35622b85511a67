"""Figures of the robotic application: Fig. 8.8 (decompositions) and Fig. 8.9 (library)."""

from __future__ import annotations

__all__ = ["plot_skill"]


def plot_skill(skill, run=None):
    """Fig. 8.8 (a) and (b), the executed hook path and the library of Fig. 8.9.

    Parameters
    ----------
    skill : FishingSkill
        Fitted.
    run : dict, optional
        ``skill.execute()`` if already computed.

    Returns
    -------
    matplotlib Figure
    """
    from mplearn.decompose import plot_decomposition, plot_library
    from mplearn.plot import _pyplot
    run = skill.execute() if run is None else run
    figure, axes = _pyplot().subplots(2, 2, figsize=(10, 7))
    plane = skill.plane_path_
    plot_decomposition(skill.initial_, plane, axes[0, 0],
                       title="(a) straight primitive only (PCA plane, m)")
    plot_decomposition(skill.decomposition_, plane, axes[0, 1],
                       title=f"(b) after {skill.iterations} bootstrapping iterations")
    executed = skill.pca_.transform(run["hook"])
    axes[1, 0].plot(plane[:, 0], plane[:, 1], color="0.6", linewidth=1.0, label="demonstrated marker")
    axes[1, 0].plot(executed[:, 0], executed[:, 1], color="tab:red", linewidth=1.4,
                    label="hook, executed by the arm")
    axes[1, 0].set_aspect("equal", adjustable="datalim")
    axes[1, 0].set_title("(c) the skill executed: task expansion + IK", fontsize=9)
    axes[1, 0].legend(fontsize=7)
    axes[1, 0].tick_params(labelsize=7)
    plot_library(skill.bootstrapper_.library_.primitives, axes[1, 1], columns=4,
                 title=f"(d) library ({len(skill.bootstrapper_.library_)} primitives, Fig. 8.9)")
    axes[0, 0].legend(fontsize=7)
    figure.tight_layout()
    return figure
