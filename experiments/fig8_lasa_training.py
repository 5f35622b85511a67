"""Bootstrapping from real human handwriting: train on LASA recordings, test on others (issue 30, item 3).

The LASA set holds 7 tablet recordings of each of 30 shapes by a human. A library is
bootstrapped (the compact cycle without its final polish, ``polish_rounds=0``: the default
until the polish was measured to pay on words) from the first recording of eight shapes
(:data:`TRAIN_SHAPES`) and decomposes, at equal via points (each test's K is the number
mjm51 needs under the cycle's rule, p = 40):

* *the training recordings* themselves;
* *held-out recordings of the same shapes*: recordings 2-7 of each training shape;
* *other shapes*: the first recording of eight shapes it never saw (:data:`TEST_SHAPES`);
* *words*: four Hershey words.

Beside it, under the same settings: the one-pass library of the same size (no cycle: the
training recordings cut once at mjm51's segmentation points, each chunk encoded as the
cycle encodes a primitive, a random subset) and the static mjm51. Seeds 0-4.

Run in a plain shell: ``python experiments/fig8_lasa_training.py`` (about 10 minutes on 2 cores).
"""

import os
import sys

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import machine_note, write
from mplearn.bootstrap import Bootstrapper, compare_words, group_totals, run_trials, same_size_one_pass
from mplearn.data import load

SEEDS = list(range(5))
TRAIN_SHAPES = ("Angle", "BendedLine", "CShape", "GShape", "JShape", "Sine", "Worm", "Zshape")
TEST_SHAPES = ("Sshape", "Leaf_1", "Snake", "WShape", "heee", "Khamesh", "NShape", "Spoon")
TEST_WORDS = ("dog", "minimum", "lemma", "zebra")


def groups() -> dict:
    held_out = {f"{shape} #{i + 1}": [demo] for shape in TRAIN_SHAPES
                for i, demo in enumerate(load(f"lasa:{shape}")) if i > 0}
    other = {f"{shape} #1": [load(f"lasa:{shape}")[0]] for shape in TEST_SHAPES}
    words = {word: [load(f"words:{word}")[0]] for word in TEST_WORDS}
    training = {f"{shape} #1": [load(f"lasa:{shape}")[0]] for shape in TRAIN_SHAPES}
    return {"the training recordings": training, "held-out recordings of the training shapes": held_out,
            "other LASA shapes": other, "Hershey words": words}


def main():
    X = [load(f"lasa:{shape}")[0] for shape in TRAIN_SHAPES]
    runs = run_trials(X, SEEDS, 100, n_jobs=os.cpu_count(), polish_rounds=0)
    model = Bootstrapper(polish_rounds=0)
    libraries = [r.library for r in runs]
    baselines = same_size_one_pass(X, libraries, model, SEEDS)
    data = groups()
    lines = ["# Bootstrapping from human handwriting: LASA recordings for training and testing", "",
             f"Made by `experiments/fig8_lasa_training.py` ({machine_note()}). Library: the compact cycle without its "
             "final polish (`polish_rounds=0`). Training: the first recording of "
             f"{', '.join(TRAIN_SHAPES)} (LASA, human handwriting on a tablet, mm). Every library decomposes each "
             "test at equal via points (K = mjm51's number under the cycle's rule, p = 40, the least-PMSE "
             "decomposition within K). A value is the geometric mean over a group's tests of the PMSE over "
             f"mjm51's (or over the one-pass library's), mean ± std over seeds {SEEDS[0]}-{SEEDS[-1]}; lower is "
             f"better. Learned libraries: {np.mean([len(lib) for lib in libraries]):.0f} ± "
             f"{np.std([len(lib) for lib in libraries]):.0f} primitives, "
             f"{np.mean([len(r.history) for r in runs]):.1f} iterations, "
             f"{np.median([r.seconds for r in runs]):.0f} s per fit (median, two fits at once).", "",
             "| test group | tests | learned / mjm51 | one-pass (same size) / mjm51 | learned / one-pass | "
             "learned wins over mjm51 | learned RMSE [mm] |", "|---|---|---|---|---|---|---|"]
    rmse = {}
    for name, tests in data.items():
        per_seed = [compare_words(model, [lib], tests, baselines={"one_pass": [base]})
                    for lib, base in zip(libraries, baselines)]
        totals = [group_totals(rows, {name: list(tests)})[name]["equal_via_points"] for rows in per_seed]
        learned = np.array([t["pmse_ratio_mjm51"] for t in totals])
        gain = np.array([t["pmse_ratio_one_pass"] for t in totals])
        one_pass = learned / gain                  # geometric means: (learned / mjm51) / (learned / one-pass)
        wins = [t["n_wins"] for t in totals]
        errors = [np.mean([np.sqrt(row["equal_via_points"]["pmse"]) for row in rows.values()]) for rows in per_seed]
        lines.append(f"| {name} | {len(tests)} | {np.mean(learned):.2f} ± {np.std(learned):.2f} | "
                     f"{np.mean(one_pass):.2f} ± {np.std(one_pass):.2f} | **{gain.mean():.2f}** ± {gain.std():.2f} | "
                     f"{np.mean(wins):.1f} of {len(tests)} | {np.mean(errors):.3f} ± {np.std(errors):.3f} |")
        rmse[name] = np.array(errors)
        print(lines[-1], flush=True)
    ratio = rmse["held-out recordings of the training shapes"] / rmse["the training recordings"]
    lines += ["", "Good: below 1 in the column learned / one-pass means the cycle bought accuracy that cutting "
              "the training recordings once does not, on recordings and shapes it never saw.", "",
              f"**Generalisation as Fig. 8.5 claims it** (the thesis: similar RMSE on three further recordings of "
              f"the training word): RMSE on the held-out recordings of the training shapes / RMSE on the training "
              f"recordings, per seed: {ratio.mean():.2f} ± {ratio.std():.2f} (target ≤ 1.5; mean RMSE over the "
              "tests of a group, at equal via points)."]
    write("fig8_lasa_training", lines)


if __name__ == "__main__":
    main()
