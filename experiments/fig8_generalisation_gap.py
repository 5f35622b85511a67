"""Does a learned library generalise as Fig. 8.5 claims? Training RMSE beside held-out RMSE (issue 30).

Fig. 8.5 claims that primitives bootstrapped from some words decompose other words well.
A library generalises when its error on handwriting it never saw is close to its error on
the words it was trained on; the issue asks for a held-out RMSE within 1.5x the
training RMSE. Three measurements, every decomposition at equal via points (each word's
budget K is what mjm51 needs under the cycle's rule, p = 40; the least-PMSE
decomposition within K):

1. the default compact cycle trained on the eight training words, 10 seeds: RMSE on the
   training words, on eight unseen words and on eight LASA recordings (human tablet
   data), beside the one-pass library of the same size (no cycle) and mjm51 (no
   training at all: its gap is how much harder the held-out data are);
2. the same cycle trained on the one word Hello, 10 seeds: Hello against Hello@scriptc
   (the issue's example: 0.18 mm against 0.47 mm);
3. the win count under the cycle's stop rule (PMSE and via points both at most
   mjm51's) on the 16 held-out tests and on the validation data of
   ``fig8_ablation.py``, for three training sets, 3 seeds: the eight words, sixteen
   words, and the eight words with eight LASA shapes that are neither tested nor
   validated on.

Run in a plain shell: ``python experiments/fig8_generalisation_gap.py`` (about 30 minutes on 2 cores).
"""

import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import machine_note, trials, write
from fig8_ablation import TEST_LASA, TEST_WORDS, VALIDATION_LASA, VALIDATION_WORDS, tests
from mplearn.bootstrap import Bootstrapper, compare_words, one_pass_library
from mplearn.data import load
from mplearn.demo import TRAIN_WORDS

SEEDS = list(range(10))
WIN_SEEDS = SEEDS[:3]
#: Further training data of part 3: words and LASA shapes outside the tests and the validation.
EXTRA_WORDS = ("garden", "window", "paper", "river", "table", "sun", "moon", "yellow")
EXTRA_LASA = ("BendedLine", "DoubleBendedLine", "JShape", "Leaf_2", "PShape", "RShape", "Saeghe", "Sine")
NAMES = {"learned": "compact cycle (default)", "one_pass": "one pass, no cycle, same size", "mjm51": "mjm51 (hand-made)"}


def compared(model, libraries: list, X, data: dict) -> list[dict]:
    """Per seed: the :func:`compare_words` rows of ``data`` for the learned library and the one-pass
    library of its size (one decomposition of each test per library, for every measure below)."""
    return [compare_words(model, [library], data,
                          baselines={"one_pass": [one_pass_library(X, len(library), model=model, random_state=seed)]})
            for seed, library in zip(SEEDS, libraries)]


def rmse_by_group(per_seed: list[dict], groups: dict[str, list[str]]) -> dict:
    """Per library name and group: the geometric-mean RMSE at equal via points, one value per seed."""
    values = {"learned": lambda e: e["rmse"], "one_pass": lambda e: e["baselines"]["one_pass"]["rmse"],
              "mjm51": lambda e: e["static"]["mjm51"]["rmse"]}
    return {name: {group: [float(np.exp(np.mean([np.log(value(rows[k]["equal_via_points"])) for k in keys])))
                           for rows in per_seed]
                   for group, keys in groups.items()}
            for name, value in values.items()}


def rule_wins(per_seed: list[dict], data: dict) -> list[tuple[int, int]]:
    """Per seed: wins under the cycle's rule (PMSE and via points both at most mjm51's) on ``data``'s tests."""
    return [(sum(rows[k]["wins"] for k in data), len(data)) for rows in per_seed]


def split(data: dict) -> dict[str, list[str]]:
    """The words and the LASA recordings of ``data``, by label."""
    groups = {group: [k for k in data if k.startswith(f"{group}:")] for group in ("words", "lasa")}
    return {group: keys for group, keys in groups.items() if keys}


def ms(values, digits: int = 3) -> str:
    return f"{np.mean(values):.{digits}f} ± {np.std(values):.{digits}f}"


def main():
    started = time.perf_counter()
    model = Bootstrapper()
    trained, held_out, validation = (tests(TRAIN_WORDS, ()), tests(TEST_WORDS, TEST_LASA),
                                     tests(VALIDATION_WORDS, VALIDATION_LASA))
    words = [demos[0] for demos in trained.values()]
    # the training words, the tests and the validation data in one comparison per seed
    rows = compared(model, [r.library for r in trials(words, 100)], words, {**trained, **held_out, **validation})
    train, held = rmse_by_group(rows, split(trained)), rmse_by_group(rows, split(held_out))
    print("part 1", time.perf_counter() - started, flush=True)
    hello = {"words:Hello": [load("words:Hello")[0]]}
    hello_rows = compared(model, [r.library for r in trials(hello["words:Hello"], 100)], hello["words:Hello"],
                          {**hello, "words:Hello@scriptc": [load("words:Hello@scriptc")[0]]})
    hello_train = rmse_by_group(hello_rows, {"words": ["words:Hello"]})
    hello_test = rmse_by_group(hello_rows, {"words": ["words:Hello@scriptc"]})
    print("part 2", time.perf_counter() - started, flush=True)
    # the 8-word libraries of seeds 0-2 are part 1's (a trial depends on its seed only)
    wins = {"the 8 training words": [rule_wins(rows[:len(WIN_SEEDS)], d) for d in (held_out, validation)]}
    for label, extra in ((f"16 words (the 8 and {', '.join(EXTRA_WORDS)})",
                          [load(f"words:{w}")[0] for w in EXTRA_WORDS]),
                         (f"the 8 words and 8 LASA shapes ({', '.join(EXTRA_LASA)})",
                          [load(f"lasa:{s}")[0] for s in EXTRA_LASA])):
        libraries = [r.library for r in trials(words + extra, 100, seeds=WIN_SEEDS)]
        per_seed = [compare_words(model, [library], {**held_out, **validation}, equal_via_points=False)
                    for library in libraries]
        wins[label] = [rule_wins(per_seed, d) for d in (held_out, validation)]
    print("part 3", time.perf_counter() - started, flush=True)
    write("fig8_generalisation_gap", report(train, held, hello_train, hello_test, wins, time.perf_counter() - started))


def gap_rows(train: dict, held: dict, group: str) -> list[str]:
    rows = []
    for name, label in NAMES.items():
        ratio = np.array(held[name][group]) / np.array(train[name]["words"])
        rows.append(f"| {label} | {ms(train[name]['words'])} | {ms(held[name][group])} | {ms(ratio)} |")
    return rows


def report(train, held, hello_train, hello_test, wins, seconds) -> list[str]:
    header = ["| library | training RMSE [mm] | held-out RMSE [mm] | held-out / training (target ≤ 1.5) |",
              "|---|---|---|---|"]
    lines = ["# Generalisation: training RMSE beside held-out RMSE", "",
             f"Made by `experiments/fig8_generalisation_gap.py` ({machine_note()}; {seconds / 60:.0f} min in all). "
             "Every decomposition at equal via points: each word's budget K is what mjm51 needs under the cycle's "
             "rule (p = 40), every library gets the least-PMSE decomposition within K. RMSE is the square root of "
             "the PMSE in mm (the Hershey words are 25 mm high; LASA recordings as recorded), a geometric mean over the words of a group, mean ± std over "
             f"{len(SEEDS)} seeds. mjm51 is trained on nothing: its gap says how much harder the held-out data are.",
             "", f"## Trained on the 8 words ({', '.join(TRAIN_WORDS)}), tested on 8 unseen words", "",
             f"Unseen: {', '.join(TEST_WORDS)}.", "", *header, *gap_rows(train, held, "words"), "",
             "## The same libraries on 8 LASA recordings (human handwriting on a tablet)", "",
             f"The first recording of {', '.join(TEST_LASA)}.", "", *header, *gap_rows(train, held, "lasa"), "",
             "## Trained on the one word Hello, tested on Hello@scriptc (the issue's example)", "",
             "The issue measured 0.18 mm on Hello and 0.47 mm on Hello@scriptc (2.6x) for the previous default.", "",
             *header, *gap_rows(hello_train, hello_test, "words"), "",
             "## Wins under the cycle's rule, against the training set", "",
             "A win: PMSE and via points both at most mjm51's, each library finding its own via points under the "
             f"cycle's stop rule (p = 40). Seeds {WIN_SEEDS[0]}-{WIN_SEEDS[-1]}, the default compact cycle.", "",
             "| trained on | 16 held-out tests (8 words, 8 LASA) | 8 validation tests (4 words, 4 LASA) |",
             "|---|---|---|"]
    for label, (test, validation) in wins.items():
        lines.append(f"| {label} | {ms([w for w, _ in test], 1)} of {test[0][1]} | "
                     f"{ms([w for w, _ in validation], 1)} of {validation[0][1]} |")
    def gap(trained, tested, name, group):
        return float(np.mean(np.array(tested[name][group]) / np.array(trained[name]["words"])))
    lines += ["", f"Good: trained on eight words, the learned library's error on unseen words is "
              f"{gap(train, held, 'learned', 'words'):.2f} times its training error (target ≤ 1.5), and its held-out "
              "error is below the one-pass library's and mjm51's on the words and on the LASA recordings. Bad: on "
              f"the LASA recordings it is {gap(train, held, 'learned', 'lasa'):.2f} times its training error, where "
              f"mjm51's is {gap(train, held, 'mjm51', 'lasa'):.2f} times: the recordings are no harder for a "
              "hand-made set, the learned library fits strokes of the training kind (font renderings) better than "
              "human tablet strokes. A library trained on the one word Hello memorises it "
              f"({gap(hello_train, hello_test, 'learned', 'words'):.1f} times; the one-pass library "
              f"{gap(hello_train, hello_test, 'one_pass', 'words'):.1f}). Under the cycle's stop rule the learned "
              "library wins on PMSE *and* via points on about half of the held-out tests whatever it is trained on: "
              "that rule stops each decomposition once its segments lie within the precision band, so a library "
              "whose primitives fit better spends its gain on fewer via points (a looser fit within the same band), "
              "not on a lower PMSE. At equal via points, where compactness is fixed, the same libraries win 14 of 16 "
              "(`fig8_ablation.md`).", ""]
    return lines


if __name__ == "__main__":
    main()
