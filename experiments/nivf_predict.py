"""Does ``NiVF.predict`` converge from wherever a user calls it? (issue 33, item 3)

A robot loop integrates ``predict`` from the robot's position, wherever it is. For each
of the 26 single-pattern LASA shapes, each Lyapunov candidate (L_P, L_ELM) and seeds
0-9, one NiVF is fitted (NiVF's defaults) and Euler-integrated (Eq. 3.3, the model's own
``sim_dt_`` and ``sim_steps_``) from two sets of 100 starts drawn with a seed the fit
never used:

* *in Omega*: uniform in the workspace box (where the fit verifies 100 starts of its own);
* *around Omega*: uniform in the box three times as wide about the target, so that most
  starts lie outside the workspace (a robot placed anywhere on the table).

Each start is integrated under ``predict`` (the default since issue 33: Alg. 4.3's
controlled field, the learned field inside Omega and the field at the projection outside)
and under ``predict(x, raw=True)`` (the network everywhere, the default before). A start
has reached when it ends within ``radius`` (1 mm) of the target. Run::

    python experiments/nivf_predict.py [--seeds 10]

and it writes ``docs/results/nivf_predict.md``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from _results import write
from mplearn.data import LASA_SINGLE_SHAPES, load
from mplearn.stable import NiVF
from mplearn.stable._verify import convergence_share
from mplearn.stable._workspace import Box

CANDIDATES = {"L_P": "pquadratic", "L_ELM": "elm"}
START_SEED = 1000           # the fit's own verification uses seeds 0-10
# read from this run's tables and from a look at the fits that miss (Leaf_1, L_P, seeds 3 and 8)
READING = (
    "In Omega, the region the fit verifies (by a grid and 100 random starts of its own), `predict` reache"
    "s the target from all new starts in all fits but one, where the raw field loses starts in 52 fits, s"
    "tarts whose motion leaves Omega. Around Omega the raw field is an extrapolation: most of its fits lo"
    "se starts. `predict` carries a start outside Omega to the border and on as a start there; where it s"
    "till misses, the border did not bring the start home in time: at Leaf_1, L_P, seed 8, 36 starts beyo"
    "nd the top-left corner move as the corner point, where the field is (0.013, -0.017) mm/s, the inward"
    " speed the border constraint demands and no more (Eq. 3.12 as imposed: n^T v <= -0.001 of the median"
    " demonstrated speed, here 16.7 mm/s), so they creep and had not arrived when the roll-out ended; at "
    "seed 3 the field at (-18, -10.5), between the constraint's samples on the lower border, points outwa"
    "rds by 0.01 mm/s and 2 starts stay there. What would close it: an inward speed at the border that is"
    " a useful fraction of the demonstrated one, and the fit's repair of stuck roll-outs and its check ex"
    "tended to starts outside Omega, so that `stable_` covers the space around it as well."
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    seeds = range(parser.parse_args().seeds)
    started = time.perf_counter()
    rows, stable = {}, {}
    for shape in LASA_SINGLE_SHAPES:
        demos = load(f"lasa:{shape}")
        for name, candidate in CANDIDATES.items():
            for seed in seeds:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    model = NiVF(candidate, random_state=seed).fit(demos)
                rows[(shape, name, seed)] = shares(model, seed)
                stable[(shape, name, seed)] = model.stable_
        print(shape, f"{time.perf_counter() - started:.0f} s", flush=True)
    keys = [(region, field) for region in ("in Omega", "around Omega") for field in ("predict", "raw")]
    n = len(seeds)
    lines = ["# Does `NiVF.predict` converge from wherever a user calls it?", "",
             f"From `experiments/nivf_predict.py` (26 single-pattern LASA shapes x 2 candidates x {n} seeds, "
             f"NiVF's defaults; {time.perf_counter() - started:.0f} s on 2 cores, one process, a plain shell). "
             "100 starts per fit and region, drawn with seed 1000 + the fit's seed (the fit's own check uses "
             "seeds 0-10); *in Omega*: uniform in the workspace box; *around Omega*: uniform in the box three "
             "times as wide about the target (most starts outside the workspace). Euler steps (Eq. 3.3) of the "
             "model's `sim_dt_` for `sim_steps_`; reached: within 1 mm of the target. `predict` is the default "
             "since issue 33 (Alg. 4.3's controlled field); `raw` is `predict(x, raw=True)`, the network "
             "everywhere (the default before).", "",
             "## Summary", "",
             "| candidate | fits | stable_ | " + " | ".join(f"{f} {r}: fits reaching 100 % (worst share)"
                                                       for r, f in keys) + " |",
             "|---|---|---|" + "---|" * len(keys)]
    for name in CANDIDATES:
        fits = [key for key in rows if key[1] == name]
        cells = []
        for key in keys:
            values = np.array([rows[fit][key] for fit in fits])
            cells.append(f"{np.sum(values == 1.0)} / {len(fits)} ({100 * values.min():.0f} %)")
        lines.append(f"| {name} | {len(fits)} | {sum(stable[fit] for fit in fits)} | " + " | ".join(cells) + " |")
    lines += ["", "## Per shape: mean share over seeds (worst seed), %", "",
              "| shape | candidate | " + " | ".join(f"{f} {r}" for r, f in keys) + " |",
              "|---|---|" + "---|" * len(keys)]
    for shape in LASA_SINGLE_SHAPES:
        for name in CANDIDATES:
            values = np.array([[rows[(shape, name, seed)][key] for key in keys] for seed in seeds])
            lines.append(f"| {shape} | {name} | " + " | ".join(
                f"{100 * values[:, k].mean():.0f} ({100 * values[:, k].min():.0f})" for k in range(len(keys))) + " |")
    lines += ["", "## Reading", "", READING]
    write("nivf_predict", lines)


if __name__ == "__main__":
    main()
