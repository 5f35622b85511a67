"""
The benchmark, with a model of your own
=======================================

The benchmark of Ch. 4 trains every participant on each LASA shape, runs it in the
feedback loop of Fig. 4.1 under four scenarios (generalisation from new starts, a
push, a continuous push, a moved target; Sec. 4.4) and scores the reproductions with
the measures of Tab. 4.1. A participant is any importable factory
``package.module:factory`` (or a name registered with
:func:`~mplearn.benchmark.register`, or an entry point in the group
``mplearn.participants``); here ``_my_participant.py`` beside this script, against two
built-in participants, on one shape with 3 draws per scenario (the thesis: 30 shapes, 100 draws).
"""

import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from mplearn.benchmark import load_results, register, run_benchmark

try:
    here = Path(__file__).resolve().parent
except NameError:  # the gallery runs this script without __file__, from its own folder
    here = Path.cwd()
sys.path.insert(0, str(here))   # where _my_participant.py lives
register("nearest", "_my_participant:nearest_velocity", "nearest demonstrated velocity")

models = ["linear", "nivf-p", "nearest"]
with tempfile.TemporaryDirectory() as tmp:
    run_benchmark(Path(tmp) / "bench", models=models, shapes=["Angle"], draws=3, n_jobs=1)
    table = load_results(Path(tmp) / "bench")   # tidy: one row per model, shape, scenario, draw, measure
means = table.groupby(["measure", "scenario", "model"])["value"].mean()
print(means.loc["goal_distance"].unstack().round(2))

scenarios = ["generalization", "push", "cont-push", "target"]
measures = {"path_r2": "path R^2 to the demonstrations (unitless)", "goal_distance": "distance to the goal at the end [mm]"}
fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
width = 0.8 / len(models)
for ax, (measure, label) in zip(axes, measures.items()):
    for k, model in enumerate(models):
        values = [means.loc[(measure, scenario, model)] for scenario in scenarios]
        ax.bar(np.arange(len(scenarios)) + (k - 1) * width, values, width, label=model)
    ax.set_xticks(np.arange(len(scenarios)), scenarios)
    ax.set(xlabel="scenario (Sec. 4.4)", ylabel=label, title=f"{measure}, lasa:Angle, mean of 3 draws")
axes[0].set_ylim(0, 1.3)
axes[0].legend(fontsize=8, title="participant", title_fontsize=8, ncol=3, loc="upper center")
fig.tight_layout()
