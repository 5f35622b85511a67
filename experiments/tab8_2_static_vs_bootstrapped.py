"""Tab. 8.2: ``Hello`` with the static mjm51 set against the bootstrapped library.

Bootstrapping: G = 100 iterations at most, 10 trials (seeds 0-9), from the straight
primitive alone, with the default cycle (:class:`mplearn.bootstrap.Bootstrapper`, the
compact cycle: it stops once its training objective stalls, then refines the used
primitives against the demonstration, ``polish_rounds=3``), the same without that
refinement (``polish_rounds=0``), the
previous default (``CYCLES["payoff"]``: the grow cycle with chunks cut from the
demonstration and that refinement) and the cycle as the text reads (``CYCLES["thesis"]``).
Every library and mjm51 decompose ``Hello`` under identical
settings: the cycle's own (precision p = 1 / epsilon = 40, intersection stop rule,
reach 2, PMSE criterion; :meth:`Bootstrapper.decomposer`). A second table holds the
compact cycle's libraries without the final polish and mjm51 to other identical settings (p = 60, 100, the
max-error stop rule, and equal via points: the least-PMSE decomposition within mjm51's
number of via points), so that the comparison does not hinge on one tolerance.

Run in a plain shell: ``python experiments/tab8_2_static_vs_bootstrapped.py``.
"""

import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import machine_note, mean_std, trials, write
from mplearn.bootstrap import CYCLES, Bootstrapper
from mplearn.data import load
from mplearn.decompose import Decomposer, compare_libraries

ITERATIONS = 100
#: (label, Bootstrapper parameters) of the cycles compared.
#: (label, Bootstrapper parameters, seeds) of the cycles compared; the ablations on fewer seeds.
SEEDS = list(range(10))
VARIANTS = [("default: the compact cycle + refinement against the demonstration (`polish_rounds=3`)", {}, SEEDS),
            ("the compact cycle without that refinement (`polish_rounds=0`)", {"polish_rounds": 0}, SEEDS),
            ("previous default (`--cycle payoff`): grow cycle, demonstration chunks + refinement", CYCLES["payoff"],
             SEEDS),
            ("thesis text: reproduction chunks, no refinement (`--cycle thesis`)", CYCLES["thesis"], SEEDS)]
#: Other identical settings for the default cycle's libraries and mjm51.
SETTINGS = [("p = 60", {"precision": 60}), ("p = 100", {"precision": 100}),
            ("max error 0.025, p = 40", {"precision": 40, "max_error": 0.025})]


def variant_row(label, runs, static, seconds) -> tuple[str, np.ndarray]:
    ratios = np.array([r.pmse for r in runs]) / static["pmse"]
    row = (f"| {label} | {mean_std([r.pmse for r in runs])} | **{ratios.mean():.2f}** ± {ratios.std():.2f} | "
           f"{int(np.sum(ratios <= 0.5))}/{len(ratios)} | {mean_std([len(r.library) for r in runs])} | "
           f"{mean_std([r.iterations for r in runs])} | {mean_std([r.n_via_points for r in runs])} | "
           f"{np.mean([r.seconds for r in runs]):.0f} ({seconds:.0f} wall) |")
    return row, ratios


def main():
    hello = load("words:Hello")[0]
    decomposer = Bootstrapper().decomposer_for("mjm51")
    static = compare_libraries([hello], ["mjm51"], decomposer)[0]
    rows, per_seed, default_runs = [], [], None
    for label, params, seeds in VARIANTS:
        started = time.perf_counter()
        runs = trials(hello, ITERATIONS, seeds=seeds, **params)
        row, ratios = variant_row(label, runs, static, time.perf_counter() - started)
        rows.append(row)
        per_seed.append(ratios)
        if params == {"polish_rounds": 0}:          # the sweep below holds the unpolished libraries
            default_runs = runs
    sweep = []
    budget = int(static["n_via_points"])
    for label, kw in [*SETTINGS, (f"at most {budget} via points (mjm51's at p = 40), p = 40",
                                  {"precision": 40, "via_points": budget})]:
        fixed = Decomposer(reach=2, **kw)
        mjm = compare_libraries([hello], ["mjm51"], fixed)[0]
        learned = [compare_libraries([hello], [r.library], fixed)[0] for r in default_runs]
        lp = [row["pmse"] for row in learned]
        sweep.append(f"| {label} | {mjm['pmse']:.4f} | {mean_std(lp)} | **{np.mean(lp) / mjm['pmse']:.2f}** | "
                     f"{mjm['n_via_points']:g} | {mean_std([row['n_via_points'] for row in learned])} |")
    seeds = "; ".join(f"{i}: " + " / ".join(f"{ratios[i]:.2f}" for ratios in per_seed if i < len(ratios))
                      for i in SEEDS)
    default = per_seed[0]
    lines = [
        "# Tab. 8.2: static mjm51 set against the bootstrapped library (`Hello`)",
        "",
        f"Made by `experiments/tab8_2_static_vs_bootstrapped.py` ({machine_note()}). `words:Hello` is the "
        "Hershey rendering (25 mm letters), so PMSE is in mm²; the thesis does not state its unit, so "
        "compare ratios, not values.",
        f"Every library (10 trials, seeds 0-9; G = {ITERATIONS}, at most for the compact cycle; from the "
        "straight primitive alone) and "
        f"mjm51 decompose `Hello` under identical settings: p = {static['settings']['precision']:g}, stop "
        f"rule '{static['settings']['stop_rule']}', reach 2, PMSE criterion. mjm51 there: PMSE "
        f"{static['pmse']:.4f} mm² with {static['n_via_points']:g} via points "
        f"({static['iterations']:g} decomposition iterations).",
        "",
        "| cycle | PMSE [mm²] | learned / mjm51 | trials ≤ 0.5 | #primitives | #iterations | #via points | "
        "s per trial |",
        "|---|---|---|---|---|---|---|---|",
        *rows,
        "| thesis, static mjm51 (Tab. 8.2) | 6.9984 | | | 51 | 25 | 21 | |",
        "| thesis, learned (Tab. 8.2) | 3.65 ± 1.92 | 0.52 | | 52.10 ± 11.59 | 16.9 ± 1.66 | 14.2 ± 1.4 | |",
        "",
        f"**Target** (issues 12, 30): learned PMSE ≤ 0.5 × mjm51's with fewer via points, at most 102 "
        "primitives. Default cycle: "
        f"**{default.mean():.2f} ± {default.std():.2f}** over 10 seeds, {int(np.sum(default <= 0.5))} of 10 "
        "trials at or below 0.5.",
        "",
        f"Per seed, learned / mjm51 PMSE (in the order of the rows): {seeds}.",
        "",
        "## What each departure buys",
        "",
        "- *The compact cycle* (the default; `docs/results/fig8_ablation.md`): candidates from every segment "
        "and pair of the library's own segmentation compete with its primitives, and a least-PMSE "
        "decomposition at a via-point budget keeps the 100 most used. It optimises accuracy at a budget, so "
        "on `Hello` it is judged at equal via points (second table) as well as under the stop rule here.",
        "- *Chunks from the demonstration* (Sec. 8.2.1 and Fig. 8.2 say the *reproduced* trajectory): a new "
        "primitive learns the handwriting between two segmentation points, not the library's current "
        "reproduction of it, so the library holds pieces of the word itself. That the thesis's numbers "
        "(0.52×, 14.2 via points, 16.9 iterations) match this reading and not the text's suggests, without "
        "proving, that its implementation cut the chunks this way.",
        "- *Refinement against the demonstration* (`mplearn.bootstrap.polish`; not in the text, which "
        "consolidates by deletion only): after the G cycles each used primitive is refitted to the pieces of "
        "the word it explains in the final decomposition, by a DMP whose ELM input weights and biases are "
        "uniform in [-10, 10] instead of Tab. 8.1's [-1, 1]. On the phase mapped onto [-1, 1], weights in "
        "[-1, 1] leave the 15 sigmoids nearly linear; probe (the 47 chunks of mjm51's decomposition of "
        "`Hello`, each fitted alone): path error median 0.41 → 0.04 thicknesses, 90th percentile 2.4 → "
        "0.36. Used *inside* the cycle, the sharper layer made the library worse (probe, seeds 0-1: "
        "1.39× with 17 via points): exact copies of chunks let the decomposition stop at longer, looser "
        "segments. Used once at the end, it fits the segmentation the cycle settled on.",
        "",
        "The rows of the grow cycle are those of the previous default; the probes above were made on it.",
        "",
        "## The compact cycle's libraries (without the final polish) under other identical settings",
        "",
        "| setting | mjm51 PMSE | learned PMSE | learned / mjm51 | mjm51 via points | learned via points |",
        "|---|---|---|---|---|---|",
        *sweep,
    ]
    write("tab8_2_static_vs_bootstrapped", lines)


if __name__ == "__main__":
    main()
