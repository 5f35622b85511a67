"""Generalisation of a bootstrapped library to handwriting it never saw (issue 12, after Fig. 8.5).

Two libraries are bootstrapped with the grow cycle of the ``payoff`` preset (the default
before issue 30; the compact default is measured in ``fig8_ablation.py``, beside libraries
without a cycle): one from ``words:Hello`` alone
(G = 100, as in Tab. 8.2) and one from eight words at once (:data:`WORDS`, G = 40: each
iteration sees eight words). Each then decomposes every test word, beside
the static sets mjm7 and mjm51, under the same settings (the cycle's: p = 40,
intersection stop rule). Test words: the three other Amarsi demonstrations
(:func:`mplearn.bootstrap.amarsi_demonstrations`), ``Hello`` in the Hershey fonts
``scriptc`` and ``timesi`` (``cursive`` renders ``Hello`` exactly as ``scripts`` does),
and words of other letters. A test word is *won* when the learned library's PMSE is at
most mjm51's with no more via points.

Run in a plain shell: ``python experiments/fig8_generalisation.py``.
"""

import sys

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import machine_note, trials, write
from mplearn.bootstrap import CYCLES, Bootstrapper, amarsi_demonstrations, compare_words
from mplearn.data import load

SEEDS = list(range(10))
#: The several-word training set: covers most of the alphabet.
WORDS = ("Hello", "world", "quick", "brown", "fox", "jumps", "over", "lazy")
#: (label, training words, iterations)
LIBRARIES = [("from Hello alone", ("Hello",), 100), (f"from {len(WORDS)} words", WORDS, 40)]
OTHER_WORDS = ("minimum", "lemma", "Amarsi", "dog", "the", "python", "motion", "primitive", "robot",
               "learning", "vexed", "zigzag")
#: Unseen words of the picture of PMSE against the budget of via points.
CURVE_WORDS = ("minimum", "python", "Amarsi 2 (variation)")


#: Why the cycle's stop rule and the comparison at equal via points disagree.
TRANSFER_NOTES = """## Two comparisons, and why they disagree

*Under the cycle's stop rule* (the thesis's decomposition of Ch. 7, first table of each
section) a library wins a word when its PMSE is at most mjm51's with no more via points.
On the words it learned from the learned library wins on both counts. On unseen words it
needs *fewer* via points than mjm51 on almost every word, but its PMSE is larger: the
decomposition finalises a segment as soon as the word stays within the primitives'
thickness, so a library of many handwriting pieces stops at longer, looser segments. It
buys compactness, not accuracy, and the two libraries' PMSE values then answer different
questions. Ten variants of the cycle were probed against this rule (four training words,
G = 20, seed 0, ten unseen words; commit 0516338): the default cycle 2 of 10, no refinement
against the demonstration 2, reproduction chunks with refinement 1, the text's cycle 0, a
precision schedule (learn at p = 60) 2, the max-error stop rule 3, unused primitives dropped
3, only the final decomposition's primitives kept 0, deleting a segmentation point only when
the longer part is as accurate 3, chunks cut at curvature maxima 2 (1). None reached 80 %.

*At equal via points* (second table) every library gets, per word, the number of via
points that mjm51 needs under the cycle's rule, and the least-PMSE decomposition within it
(`Decomposer(via_points=K)`, a dynamic program over the segmentation points: not in the
thesis). The via-point count is then equal by construction and the PMSE compares accuracy
alone. The several-word library wins here; the library of one word's pieces does not: its
29 pieces of `Hello` are too few and too alike to reproduce other words as well as 51
strokes of graded curvature. The picture shows the whole trade-off on three unseen words:
the PMSE against the budget of via points for each library; a curve below another is better
at every compactness."""


def test_words() -> dict:
    amarsi = amarsi_demonstrations()
    words = {f"Amarsi {i + 2} (variation)": demo for i, demo in enumerate(amarsi[1:])}
    words.update({f"Hello@{font}": load(f"words:Hello@{font}")[0] for font in ("scriptc", "timesi")})
    words.update({word: load(f"words:{word}")[0] for word in OTHER_WORDS})
    return words


def table(runs, words: dict, trained: tuple) -> tuple[list[str], dict]:
    """Rows of both comparisons for every word; wins on unseen words under each."""
    results = compare_words(Bootstrapper(), [r.library for r in runs], {name: [demo] for name, demo in words.items()})
    lines, wins = [], {"rule": 0, "equal": 0, "counted": 0}
    for name, row in results.items():
        mjm51, equal = row["static"]["mjm51"], row["equal_via_points"]
        seen = name.split("@")[0] in trained and "@" not in name
        if not seen:
            wins["counted"] += 1
            wins["rule"] += row["wins"]
            wins["equal"] += equal["wins"]
        lines.append(f"| {name}{' (trained)' if seen else ''} | {row['pmse']:.3f} ± {row['pmse_std']:.3f} | "
                     f"{row['n_via_points']:.1f} ± {row['n_via_points_std']:.1f} | {mjm51['pmse']:.3f} | "
                     f"{mjm51['n_via_points']:g} | **{row['pmse_ratio_mjm51']:.2f}** | "
                     f"{'win' if row['wins'] else 'loss'} | {equal['via_points']:g} | "
                     f"{equal['pmse']:.4f} ± {equal['pmse_std']:.4f} | {equal['static']['mjm51']['pmse']:.4f} | "
                     f"{equal['static']['mjm7']['pmse']:.4f} | **{equal['pmse_ratio_mjm51']:.2f}** | "
                     f"{'win' if equal['wins'] else 'loss'} |")
    return lines, wins


def curves(libraries: dict, words: dict):
    """PMSE against the budget of via points, per library, on a few unseen words."""
    from mplearn.decompose import decompose
    from mplearn.plot import _pyplot
    figure, axes = _pyplot().subplots(1, len(CURVE_WORDS), figsize=(4.2 * len(CURVE_WORDS), 3.6),
                                      constrained_layout=True)
    styles = {"mjm51": ("0.35", "s"), "mjm7": ("0.7", "^")}
    below = {label: 0 for label in libraries}
    for ax, word in zip(axes, CURVE_WORDS):
        demo = words[word]
        reference = decompose(demo, "mjm51", precision=40).n_via_points
        values = {}
        budgets = np.unique(np.linspace(max(4, reference // 4), int(1.5 * reference), 7).astype(int))
        for label, library in libraries.items():
            values[label] = pmse = np.array([decompose(demo, library, precision=40, via_points=int(k)).pmse
                                             for k in budgets])
            colour, marker = styles.get(label, (None, "o"))
            ax.plot(budgets, pmse, marker=marker, color=colour, label=label)
        for label in below:
            below[label] += int(np.all(values[label] < values["mjm51"]))
        ax.axvline(reference, color="0.5", lw=0.8, ls=":", label="mjm51's via points (cycle's rule)")
        ax.set_yscale("log")
        ax.set_title(f"{word} (unseen)", fontsize=9)
        ax.set_xlabel("budget of via points K")
        ax.set_ylabel("least PMSE with at most K via points [mm²]")
    axes[0].legend(fontsize=7)
    sentence = "; ".join(f"{label} lies below mjm51 at every budget on {count} of {len(CURVE_WORDS)} words"
                         for label, count in below.items() if label.startswith("learned"))
    return figure, sentence


def main():
    words = test_words()
    sections, trained_libraries = [], {}
    header = ("| word | learned PMSE [mm²] | learned via points | mjm51 PMSE | mjm51 via points | "
              "learned / mjm51 | | K | learned PMSE at K | mjm51 PMSE at K | mjm7 PMSE at K | "
              "learned / mjm51 at K | |")
    for label, trained, iterations in LIBRARIES:
        X = [load(f"words:{word}")[0] for word in trained]
        runs = trials(X, iterations, seeds=SEEDS, **CYCLES["payoff"])
        trained_libraries[f"learned {label} (seed {SEEDS[0]})"] = runs[0].library
        rows, wins = table(runs, {**{w: x for w, x in zip(trained, X)}, **words}, trained)
        counted = wins["counted"]
        sections += [f"## Library {label} (G = {iterations}, {len(SEEDS)} seeds, "
                     f"{np.mean([len(r.library) for r in runs]):.0f} ± {np.std([len(r.library) for r in runs]):.0f} "
                     "primitives)", "",
                     f"Training words: {', '.join(trained)}. Wins on the {counted} unseen words: under the "
                     f"cycle's stop rule **{wins['rule']}** ({100 * wins['rule'] / counted:.0f} %), at equal "
                     f"via points **{wins['equal']}** ({100 * wins['equal'] / counted:.0f} %); target ≥ 80 % "
                     "for the several-word library.", "",
                     header, "|---|---|---|---|---|---|---|---|---|---|---|---|---|", *rows, ""]
    figure, sentence = curves({**trained_libraries, "mjm51": "mjm51", "mjm7": "mjm7"}, words)
    lines = ["# Generalisation of bootstrapped libraries to unseen handwriting", "",
             f"Made by `experiments/fig8_generalisation.py` ({machine_note()}). Every library decomposes "
             "each word under the same settings (p = 40, reach 2): first under the cycle's intersection "
             "stop rule, then at equal via points K (each word's K is the number mjm51 needs under the "
             "first rule; every library gets the least-PMSE decomposition with at most K). PMSE in mm² "
             "(25 mm letters), lower is better; mean ± std over the trials; a word is won when the learned "
             "PMSE is at most mjm51's with no more via points. Thesis: Fig. 8.5 shows only that the RMSE "
             "on three further Amarsi recordings is similar to the training one; it compares no static set "
             "on unseen words.", "", *sections, *TRANSFER_NOTES.splitlines(), "",
             "![PMSE against the budget of via points](fig8_generalisation.png)", "",
             "The picture: each curve is one library's least PMSE for a budget of K via points on a word "
             "none of the libraries learned from; lower is better. Measured: " + sentence + "."]
    write("fig8_generalisation", lines, figure)


if __name__ == "__main__":
    main()
