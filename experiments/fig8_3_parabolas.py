"""Fig. 8.3: bootstrapping on three concatenated parabolas (20 iterations, 10 trials).

Panels: (a) the decomposition after 20 iterations (trial 0), (b) its library, (c) the
used primitives, library size and RMSE per iteration (mean ± std over 10 trials).
Run in a plain shell (no thread variable: mplearn keeps its fits on one BLAS thread).
"""

import sys

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import mean_std, trials, write
from mplearn.bootstrap import CYCLES, plot_learning_curves, three_parabolas
from mplearn.bootstrap._toy import PARABOLAS
from mplearn.decompose import plot_decomposition, plot_library
from mplearn.plot import _pyplot


def main():
    toy = three_parabolas()
    results = trials(toy, 20, **CYCLES["payoff"])
    figure = _pyplot().figure(figsize=(11, 6.5))
    grid = figure.add_gridspec(2, 2)
    ax = figure.add_subplot(grid[0, 0])
    plot_decomposition(results[0].decompositions[0], toy.x, ax,
                       title=f"(a) after 20 iterations (trial 0): {results[0].decompositions[0].n_segments} primitives")
    ax.legend(fontsize=6)
    plot_library(results[0].library.snapshot(), figure.add_subplot(grid[0, 1]), columns=5,
                 title=f"(b) library of trial 0 ({len(results[0].library)} primitives)")
    plot_learning_curves([r.history for r in results], (figure.add_subplot(grid[1, 0]), figure.add_subplot(grid[1, 1])),
                         title="(c) 10 trials")
    first = [r.history[0] for r in results]
    last = [r.history[-1] for r in results]
    peak = [max(h["n_library"] for h in r.history) for r in results]
    lines = [
        "# Fig. 8.3: bootstrapping on three concatenated parabolas",
        "",
        "Made by `experiments/fig8_3_parabolas.py`: `mplearn.bootstrap.three_parabolas()` "
        f"(chord, angle [deg], height/chord of each arch: {PARABOLAS}), the grow cycle of Fig. 8.1 (`--cycle payoff`, the default before issue 30: Tab. 8.1 with the departures of Tab. 8.2), "
        "20 iterations, 10 trials (seeds 0-9).",
        "",
        "![Fig. 8.3](fig8_3_parabolas.png)",
        "",
        "| | iteration 1 | iteration 20 |",
        "|---|---|---|",
        f"| primitives in the library | {mean_std([h['n_library'] for h in first])} | {mean_std([h['n_library'] for h in last])} |",
        f"| used primitives (segments) | {mean_std([h['n_used'] for h in first])} | {mean_std([h['n_used'] for h in last])} |",
        f"| RMSE (units of the chord) | {mean_std([h['rmse'] for h in first])} | {mean_std([h['rmse'] for h in last])} |",
        "",
        f"Largest library during a trial: {mean_std(peak)}; final library {mean_std([len(r.library) for r in results])} "
        f"(thesis: 7 shapes after 20 iterations, 3 of them used).",
        "",
        "As in the thesis, the library first grows quickly and then shrinks as unused primitives "
        "lose their life counter; the number of used primitives falls from the many straight pieces "
        "to a few learned arches. Unlike the thesis's panel (c), our RMSE does not fall: the "
        "decomposition stops splitting when the demonstration stays within the primitive's "
        "thickness (epsilon = 0.025 of the drawing size), so with the straight primitive it already "
        "reaches that accuracy by using many segments; learning trades those segments for a few "
        "learned primitives at an RMSE that stays within the same tolerance.",
    ]
    write("fig8_3_parabolas", lines, figure)


if __name__ == "__main__":
    main()
