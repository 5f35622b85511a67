"""Does the bootstrapping cycle earn its keep? Learned libraries against libraries cut once (issue 30).

Every library decomposes handwriting it never saw: eight unseen words (Hershey renderings)
and the first LASA recording of eight shapes (human handwriting on a tablet), each at
equal via points (each test's budget K is the number mjm51 needs under the cycle's rule,
p = 40, and every library gets the least-PMSE decomposition within K) and under the
cycle's stop rule. Libraries, all learned from the same eight training words:

* the compact cycle (the default, :class:`mplearn.bootstrap.Bootstrapper`, with its final
  polish, ``polish_rounds=3``), 10 seeds, and the same without that polish;
* the text's grow cycle (``--cycle thesis``) and the previous default (``--cycle payoff``);
* without a cycle, of the same size and encoding as each learned library (seeded like it):
  the one-pass library (every single and pair chunk cut once at mjm51's segmentation
  points, each encoded as the cycle encodes a primitive, a random subset) and chunks cut
  at random points; and all one-pass chunks.

The library size N of the default is chosen on validation data that is neither trained on
nor tested (four other words, four other LASA shapes): the curve of held-out PMSE
against N for the compact cycle and the one-pass library.

Run in a plain shell: ``python experiments/fig8_ablation.py`` (about 45 minutes on 2 cores).
"""

import os
import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import machine_note, write
from mplearn.bootstrap import (
    CYCLES,
    Bootstrapper,
    compare_words,
    one_pass_library,
    random_cut_library,
    run_trials,
)
from mplearn.data import load
from mplearn.demo import TRAIN_WORDS

SEEDS = list(range(10))
TEST_WORDS = ("quiet", "minimum", "lemma", "Amarsi", "dog", "Hello@scriptc", "zebra", "kitchen")
TEST_LASA = ("Sshape", "Leaf_1", "Snake", "WShape", "heee", "Khamesh", "NShape", "Spoon")
VALIDATION_WORDS = ("the", "python", "motion", "robot")
VALIDATION_LASA = ("Angle", "CShape", "GShape", "Worm")
#: Library sizes of the validation curve, and its seeds.
SIZES = (26, 51, 76, 101, 151)
CURVE_SEEDS = SEEDS[:3]
#: The grow cycles' iterations (the issue's measurement ran G = 100 at 1 400 s a run; G = 20
#: is where their library size and PMSE have settled, Fig. 8.4c).
GROW_ITERATIONS = 20
#: The thesis's Tab. 8.2 and the issue's measurement of the grow cycle at G = 100 (seed 0).
ISSUE_ROWS = {"payoff (G = 100, issue 30, seed 0)": (244, 0.74, 0.49, 1.10)}


def tests(words, shapes) -> dict:
    out = {f"words:{word}": [load(f"words:{word}")[0]] for word in words}
    out.update({f"lasa:{shape}": [load(f"lasa:{shape}")[0]] for shape in shapes})
    return out


def evaluate(model, libraries: dict, data: dict) -> dict:
    """Per library name: one ratio dict per seed (geometric means per group) from one compare_words per seed."""
    names = [name for name in libraries if name != "learned"]
    per_seed = []
    for t in range(len(libraries["learned"])):
        rows = compare_words(model, [libraries["learned"][t]], data,
                             baselines={name: [libraries[name][t]] for name in names})
        per_seed.append(rows)
    groups = {"words": [k for k in data if k.startswith("words:")], "lasa": [k for k in data if k.startswith("lasa:")]}
    out = {}
    for name in ["learned", *names]:
        values = []
        for rows in per_seed:
            ratios = {}
            for label, row in rows.items():
                equal = row["equal_via_points"]
                mjm51, rule_mjm51 = equal["static"]["mjm51"], row["static"]["mjm51"]
                mine, rule = ((equal, row) if name == "learned" else (equal["baselines"][name], row["baselines"][name]))
                ratios[label] = {"ratio": mine["pmse"] / mjm51["pmse"], "win_equal": mine["pmse"] <= mjm51["pmse"],
                                 "win_rule": rule["pmse"] <= rule_mjm51["pmse"]
                                 and rule["n_via_points"] <= rule_mjm51["n_via_points"],
                                 "rmse": float(np.sqrt(mine["pmse"]))}
            gm = {g: float(np.exp(np.mean([np.log(ratios[k]["ratio"]) for k in keys]))) for g, keys in groups.items()}
            gm["all"] = float(np.exp(np.mean([np.log(r["ratio"]) for r in ratios.values()])))
            gm["wins_equal"] = sum(r["win_equal"] for r in ratios.values())
            gm["wins_rule"] = sum(r["win_rule"] for r in ratios.values())
            gm["per_test"] = ratios
            values.append(gm)
        out[name] = values
    return out


def same_size(X, learned, seeds, model) -> dict:
    return {"learned": learned,
            "one_pass": [one_pass_library(X, len(lib), model=model, random_state=s) for lib, s in zip(learned, seeds)],
            "random_cuts": [random_cut_library(X, len(lib), model=model, random_state=s)
                            for lib, s in zip(learned, seeds)],
            "one_pass_all": [one_pass_library(X, model=model, random_state=s) for s in seeds]}


def ms(values, key) -> str:
    v = np.array([x[key] for x in values], dtype=float)
    return f"{v.mean():.2f} ± {v.std():.2f}"


def table(label: str, sizes, evaluated: dict, n_tests: int) -> list[str]:
    names = {"learned": label, "one_pass": "one pass, no cycle, same size (mjm51 cuts, each chunk a DMP)",
             "random_cuts": "chunks at random cuts, same size", "one_pass_all": "all one-pass chunks"}
    lines = []
    for name, values in evaluated.items():
        n = sizes[name]
        lines.append(f"| {names[name]} | {np.mean(n):.0f} ± {np.std(n):.0f} | {ms(values, 'all')} | "
                     f"{ms(values, 'words')} | {ms(values, 'lasa')} | {ms(values, 'wins_equal')} of {n_tests} | "
                     f"{ms(values, 'wins_rule')} of {n_tests} |")
    return lines


def versus_one_pass(evaluated: dict) -> dict:
    """Per seed, the learned library's geometric-mean PMSE over the one-pass library's of the same size."""
    out = {}
    for group in ("all", "words", "lasa"):
        ratios = [a[group] / b[group] for a, b in zip(evaluated["learned"], evaluated["one_pass"])]
        out[group] = (float(np.mean(ratios)), float(np.std(ratios)))
    return out


def curve(X, model_params: dict, data: dict):
    """Held-out (validation) PMSE / mjm51's against N, compact cycle (``model_params``) and one-pass library."""
    points = {"compact cycle (without the final polish)": [], "one pass, no cycle": [], "random cuts": []}
    for n in SIZES:
        runs = run_trials(X, CURVE_SEEDS, 100, n_jobs=os.cpu_count(), **{**model_params, "n_primitives": n})
        learned = [r.library for r in runs]
        evaluated = evaluate(Bootstrapper(), same_size(X, learned, CURVE_SEEDS, Bootstrapper()), data)
        for key, name in (("compact cycle (without the final polish)", "learned"), ("one pass, no cycle", "one_pass"),
                          ("random cuts", "random_cuts")):
            sizes = [len(lib) for lib in learned]
            points[key].append((float(np.mean(sizes)), [v["all"] for v in evaluated[name]]))
        print(f"N = {n}: {points['compact cycle (without the final polish)'][-1]}  "
              f"{points['one pass, no cycle'][-1]}", flush=True)
    return points


def plot(points: dict, presets: dict):
    from mplearn.plot import _pyplot
    figure, ax = _pyplot().subplots(figsize=(7.2, 4.4), constrained_layout=True)
    for (label, values), (colour, marker) in zip(points.items(), (("tab:green", "o"), ("tab:blue", "s"),
                                                                   ("tab:orange", "^"))):
        x = [p[0] for p in values]
        mean = np.array([np.mean(p[1]) for p in values])
        std = np.array([np.std(p[1]) for p in values])
        ax.errorbar(x, mean, yerr=std, marker=marker, color=colour, capsize=3, label=f"{label} (mean ± std, "
                    f"{len(CURVE_SEEDS)} seeds)")
    for (label, (size, value)), colour in zip(presets.items(), ("tab:purple", "tab:brown")):
        ax.scatter([size], [value], marker="x", s=60, color=colour, label=f"{label} (on the 16 tests)")
    ax.scatter([51], [1.0], marker="*", s=120, color="0.3", label="hand-made mjm51 (the reference)")
    ax.axvline(102, color="0.6", ls=":", lw=1, label="2 x mjm51's size (the issue's cap)")
    ax.set_xlabel("library size N [primitives, the straight one included]")
    ax.set_ylabel("held-out PMSE / mjm51's at equal via points\n(geometric mean; lower is better)")
    ax.set_title("Validation data (4 unseen words, 4 LASA shapes): library size against accuracy", fontsize=10)
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    return figure


def main():
    started = time.perf_counter()
    X = [load(f"words:{word}")[0] for word in TRAIN_WORDS]
    data = tests(TEST_WORDS, TEST_LASA)
    validation = tests(VALIDATION_WORDS, VALIDATION_LASA)
    sections, presets = {}, {}
    for label, params, iterations in (("compact cycle without the final polish (polish_rounds=0)",
                                       {"polish_rounds": 0}, 100),
                                      ("compact cycle, the default (with the final polish, polish_rounds=3)", {}, 100),
                                      (f"payoff preset (G = {GROW_ITERATIONS})", CYCLES["payoff"], GROW_ITERATIONS),
                                      (f"thesis preset (G = {GROW_ITERATIONS})", CYCLES["thesis"], GROW_ITERATIONS)):
        t0 = time.perf_counter()
        runs = run_trials(X, SEEDS, iterations, n_jobs=os.cpu_count(), **params)
        seconds = [r.seconds for r in runs]
        preset = Bootstrapper(iterations, **params)
        libraries = same_size(X, [r.library for r in runs], SEEDS, preset)
        evaluated = evaluate(preset, libraries, data)
        sizes = {name: [len(lib) for lib in libs] for name, libs in libraries.items()}
        sections[label] = (evaluated, sizes, seconds, [len(r.history) for r in runs])
        presets[f"{label.split(' (')[0]}, G = {iterations}"] = (float(np.mean(sizes["learned"])),
                                                             float(np.mean([v["all"] for v in evaluated["learned"]])))
        print(f"{label}: {time.perf_counter() - t0:.0f} s", versus_one_pass(evaluated), flush=True)
    points = curve(X, {"polish_rounds": 0}, validation)
    write("fig8_ablation", report(sections, points, time.perf_counter() - started, len(data)),
          plot(points, {k: v for k, v in presets.items() if not k.startswith("compact")}))


def report(sections: dict, points: dict, seconds: float, n_tests: int) -> list[str]:
    header = (f"| library | primitives | all {n_tests}: PMSE / mjm51's | {len(TEST_WORDS)} unseen words | "
              f"{len(TEST_LASA)} LASA recordings | wins at equal via points | wins on PMSE and via points, "
              "cycle's rule |")
    lines = ["# Does the cycle earn its keep? Learned libraries against libraries cut once", "",
             f"Made by `experiments/fig8_ablation.py` ({machine_note()}; {seconds / 60:.0f} min in all).",
             f"Training: the {len(TRAIN_WORDS)} words {', '.join(TRAIN_WORDS)} (Hershey renderings). Tests, "
             f"never trained on: the words {', '.join(TEST_WORDS)} and the first LASA recording of "
             f"{', '.join(TEST_LASA)} (human handwriting on a tablet). Each test at equal via points: K is the "
             "number mjm51 needs under the cycle's rule (p = 40), and every library gets the least-PMSE "
             "decomposition within K. A value is the geometric mean over the tests of the library's PMSE over "
             f"mjm51's, mean ± std over {len(SEEDS)} seeds (each baseline seeded like its learned library); "
             "lower is better, below 1 beats the hand-made set. The thesis compares no library without a cycle; "
             "its only comparison is Tab. 8.2 (`Hello`, 0.52 x mjm51's PMSE with fewer via points).", ""]
    for label, (evaluated, sizes, secs, iterations) in sections.items():
        gain = versus_one_pass(evaluated)
        lines += [f"## {label}", "",
                  f"Fit {np.median(secs):.0f} s median ({np.min(secs):.0f}-{np.max(secs):.0f} s, two fits at once "
                  f"on 2 cores), {np.mean(iterations):.1f} iterations on average. Learned / one-pass library of "
                  f"the same size, per seed: all {gain['all'][0]:.2f} ± {gain['all'][1]:.2f}, words "
                  f"{gain['words'][0]:.2f} ± {gain['words'][1]:.2f}, LASA {gain['lasa'][0]:.2f} ± "
                  f"{gain['lasa'][1]:.2f} (target ≤ 0.8).", "", header, "|---|---|---|---|---|---|---|",
                  *table(label, sizes, evaluated, n_tests), ""]
    lines += ["## The grow cycle at G = 100, as the issue measured it (seed 0; not rerun here)", "",
              "| library | primitives | all 16 | 8 words | 8 LASA |", "|---|---|---|---|---|",
              *[f"| {k} | {v[0]} | {v[1]:.2f} | {v[2]:.2f} | {v[3]:.2f} |" for k, v in ISSUE_ROWS.items()], ""]
    lines += ["## Library size, chosen on validation data", "",
              f"Validation (neither trained on nor tested): the words {', '.join(VALIDATION_WORDS)} and LASA "
              f"{', '.join(VALIDATION_LASA)}; seeds {CURVE_SEEDS[0]}-{CURVE_SEEDS[-1]}; geometric mean of PMSE / "
              "mjm51's at equal via points.", "",
              "| N asked | " + " | ".join(points) + " |", "|---" * (len(points) + 1) + "|"]
    for i, n in enumerate(SIZES):
        lines.append(f"| {n} | " + " | ".join(f"{np.mean(v[i][1]):.2f} ± {np.std(v[i][1]):.2f} ({v[i][0]:.0f})"
                                              for v in points.values()) + " |")
    lines += ["", "![held-out PMSE against library size](fig8_ablation.png)", "",
              "Good: the compact cycle lies below the libraries without a cycle at every size, and below mjm51 "
              "from about 51 primitives on. Bad: the held-out PMSE still falls beyond 100 primitives, so the "
              "default N = 100 is the cap of twice mjm51's size, not the curve's minimum. The crosses (the grow "
              "presets) are their values on the 16 tests, not on the validation data.", ""]
    return lines


if __name__ == "__main__":
    main()
