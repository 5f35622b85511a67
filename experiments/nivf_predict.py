"""Does ``NiVF.predict`` converge from wherever a user calls it? (issue 33, item 3)

A robot loop integrates ``predict`` from the robot's position, wherever it is. For each
of the 26 single-pattern LASA shapes, each Lyapunov candidate (L_P, L_ELM) and seeds
0-9, one NiVF is fitted with each border margin (``border_margin`` 0.001, the value
before issue 33, and 0.1, the default since; NiVF's defaults otherwise) and Euler-integrated (Eq. 3.3, the model's own
``sim_dt_`` and ``sim_steps_``) from two sets of 100 starts drawn with a seed the fit
never used:

* *in Omega*: uniform in the workspace box (where the fit verifies 100 starts of its own);
* *around Omega*: uniform in the box three times as wide about the target, so that most
  starts lie outside the workspace (a robot placed anywhere on the table).

Each start is integrated under ``predict`` (the default since issue 33: Alg. 4.3's
controlled field, the learned field inside Omega and the field at the projection outside)
and under ``predict(x, raw=True)`` (the network everywhere, the default before). A start
has reached when it ends within ``radius`` (1 mm) of the target. Beside the shares: the
reproductions' E_traj (Eq. 3.22) and the fit time, so that the margin's cost shows. Run::

    python experiments/nivf_predict.py [--seeds 10] [--jobs 2]

and it writes ``docs/results/nivf_predict.md``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
import warnings

import numpy as np

from _results import write
from mplearn.data import LASA_SINGLE_SHAPES, load
from mplearn.stable import NiVF, reproduce, trajectory_error
from mplearn.stable._verify import convergence_share
from mplearn.stable._workspace import Box

CANDIDATES = {"L_P": "pquadratic", "L_ELM": "elm"}
MARGINS = (0.001, 0.1)       # border_margin before issue 33, and the default since
START_SEED = 1000           # the fit's own verification uses seeds 0-10
# read from this run's tables and from a look at the fits that miss (Leaf_1, L_P, seeds 3 and 8, margin 0.001;
# Khamesh, L_ELM, seeds 2 and 5, margin 0.1)
READING = (
    "In Omega, the region the fit verifies (by a grid and 100 random starts of its own), `predict` reache"
    "s the target from every new start in 519 of 520 fits with either border margin, the raw field in 468"
    " (0.001) and 470 (0.1): it loses starts whose motion leaves Omega. Around Omega the raw field is an "
    "extrapolation: 58 of 520 fits bring every start home. `predict` carries a start outside Omega to the"
    " border and on as a start there. With the border margin of 0.001 the start crept along the border: a"
    "t Leaf_1, L_P, seed 8, 36 starts beyond the top-left corner moved at (0.013, -0.017) mm/s, the margi"
    "n's speed (0.001 of the median demonstrated 16.7 mm/s), and had not arrived when the roll-out ended;"
    " at seed 3 the field between the border's samples pointed outwards by 0.01 mm/s. With the default 0."
    "1, 511 of 520 fits bring every start around Omega home within the model's own horizon (`sim_steps_`;"
    " 467 with 0.001), at the same E_traj (0.0221 for L_P, 0.0133 for L_ELM) and fit time. The 9 fits tha"
    "t still miss are slow, not stuck where we looked: at Khamesh, L_ELM, seeds 2 and 5, every start arri"
    "ves within 5 times the horizon; at the horizon the late ones were inside Omega, moving at 0.2 to 25 "
    "mm/s (the median demonstrated speed is 22 mm/s). What would close the rest: a horizon for the check "
    "that grows with the distance from the target, and the fit's check of starts outside Omega, so that `"
    "stable_` covers the space around it."
)


def shares(model, seed: int) -> dict:
    """Shares of starts reaching the target, per field and start region."""
    low, high, target = model.workspace_.low, model.workspace_.high, model.target_
    around = Box(target + 3 * (low - target), target + 3 * (high - target))
    out = {}
    for region, box in (("in Omega", model.workspace_), ("around Omega", around)):
        for field, velocity in (("predict", model.predict),
                                ("raw", lambda x: model.predict(x, raw=True))):
            share, _ = convergence_share(velocity, box, target, dt=model.sim_dt_, n_steps=model.sim_steps_,
                                         n_starts=100, radius=model.radius, random_state=START_SEED + seed)
            out[(region, field)] = share
    return out


def one_fit(task) -> tuple:
    """Fit one shape, candidate, seed and border margin; its shares, E_traj and fit time."""
    shape, name, seed, margin = task
    demos = load(f"lasa:{shape}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = NiVF(CANDIDATES[name], border_margin=margin, random_state=seed).fit(demos)
    row = shares(model, seed)
    row["e_traj"] = trajectory_error(reproduce(model.predict, demos), demos)
    row["seconds"], row["stable"] = model.train_seconds_, model.stable_
    return task, row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    seeds = range(parser.parse_args().seeds)
    jobs = parser.parse_args().jobs
    started = time.perf_counter()
    tasks = [(shape, name, seed, margin) for shape in LASA_SINGLE_SHAPES for name in CANDIDATES
             for seed in seeds for margin in MARGINS]
    with multiprocessing.get_context("spawn").Pool(jobs) as pool:
        rows = dict(pool.imap_unordered(one_fit, tasks, chunksize=4))
    keys = [(region, field) for region in ("in Omega", "around Omega") for field in ("predict", "raw")]
    n = len(seeds)
    lines = ["# Does `NiVF.predict` converge from wherever a user calls it?", "",
             f"From `experiments/nivf_predict.py` (26 single-pattern LASA shapes x 2 candidates x {n} seeds x 2 "
             f"border margins, NiVF's defaults otherwise; {time.perf_counter() - started:.0f} s on 2 cores, "
             f"{jobs} fits at a time, a plain shell). 100 starts per fit and region, drawn with seed 1000 + the "
             "fit's seed (the fit's own check uses seeds 0-10); *in Omega*: uniform in the workspace box; "
             "*around Omega*: uniform in the box three times as wide about the target (most starts outside the "
             "workspace). Euler steps (Eq. 3.3) of the model's `sim_dt_` for `sim_steps_`; reached: within 1 mm "
             "of the target. `predict` is the default since issue 33 (Alg. 4.3's controlled field); `raw` is "
             "`predict(x, raw=True)`, the network everywhere (the default before). `border_margin` is the inward "
             "speed the workspace constraints demand on Omega's border (Eq. 3.12), in units of the median "
             "demonstrated speed: 0.001 before issue 33, 0.1 the default since. E_traj (Eq. 3.22): "
             "reproductions from the demonstrations' starts against the demonstrations, mean over the fits.", "",
             "## Summary", "",
             "| candidate | border margin | fits | stable_ | " + " | ".join(f"{f} {r}: fits reaching 100 % (worst)"
                                                                     for r, f in keys)
             + " | E_traj | median fit s |",
             "|---|---|---|---|" + "---|" * len(keys) + "---|---|"]
    for name in CANDIDATES:
        for margin in MARGINS:
            fits = [key for key in rows if key[1] == name and key[3] == margin]
            cells = []
            for key in keys:
                values = np.array([rows[fit][key] for fit in fits])
                cells.append(f"{np.sum(values == 1.0)} / {len(fits)} ({100 * values.min():.0f} %)")
            e_traj = np.mean([rows[fit]["e_traj"] for fit in fits])
            seconds = np.median([rows[fit]["seconds"] for fit in fits])
            lines.append(f"| {name} | {margin:g} | {len(fits)} | {sum(rows[fit]['stable'] for fit in fits)} | "
                         + " | ".join(cells) + f" | {e_traj:.4f} | {seconds:.2f} |")
    lines += ["", "## Per shape, the default border margin: mean share over seeds (worst seed), %", "",
              "| shape | candidate | " + " | ".join(f"{f} {r}" for r, f in keys) + " | around Omega, margin 0.001 |",
              "|---|---|" + "---|" * len(keys) + "---|"]
    for shape in LASA_SINGLE_SHAPES:
        for name in CANDIDATES:
            values = np.array([[rows[(shape, name, seed, MARGINS[-1])][key] for key in keys] for seed in seeds])
            before = np.array([rows[(shape, name, seed, MARGINS[0])][("around Omega", "predict")] for seed in seeds])
            lines.append(f"| {shape} | {name} | " + " | ".join(
                f"{100 * values[:, k].mean():.0f} ({100 * values[:, k].min():.0f})" for k in range(len(keys)))
                + f" | {100 * before.mean():.0f} ({100 * before.min():.0f}) |")
    lines += ["", "## Reading", "", READING]
    write("nivf_predict", lines)


if __name__ == "__main__":
    main()
