"""Figures of the robot applications (placeholder while the plots are written)."""

__all__ = ["plot_postures", "plot_reaching", "plot_skill"]


def plot_skill(skill, run=None):
    raise NotImplementedError


def plot_reaching(results):
    raise NotImplementedError


def plot_postures(robot, q):
    raise NotImplementedError
