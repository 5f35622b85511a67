"""Fig. 8.4-8.5: bootstrapping on ``Amarsi`` (100 iterations, 10 trials) and generalisation.

Learn on Amarsi 1 (``words:Amarsi``), test on Amarsi 2-4
(:func:`mplearn.bootstrap.amarsi_demonstrations`: no tablet recordings ship with
mplearn, so these are seeded human-like variations, see that function). Fig. 8.4:
decomposition and library after 100 iterations, learning curves; Fig. 8.5: the four
demonstrations and the RMSE of each, decomposed with the library of every iteration
checkpoint; each beside mjm51 under the cycle's stop rule and at equal via points. Run in
a plain shell: ``python experiments/fig8_4_5_amarsi.py``.
"""

import sys

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import mean_std, trials, write
from mplearn.bootstrap import (
    AMARSI_RECIPES,
    CYCLES,
    Bootstrapper,
    amarsi_demonstrations,
    compare_words,
    plot_learning_curves,
)
from mplearn.decompose import plot_decomposition, plot_library
from mplearn.plot import _pyplot

ITERATIONS = 100


def main():
    demos = amarsi_demonstrations()
    results = trials(demos[0], ITERATIONS, **CYCLES["payoff"])
    model = Bootstrapper(ITERATIONS, **CYCLES["payoff"])
    compared = list(compare_words(model, [r.library for r in results],
                                  {i: [d] for i, d in enumerate(demos)}).values())
    rmse = np.array([[np.sqrt(model.decompose(d, r.library)[0].pmse) for d in demos] for r in results])
    plt = _pyplot()
    figure = plt.figure(figsize=(12, 9), constrained_layout=True)
    grid = figure.add_gridspec(3, 2)
    ax = figure.add_subplot(grid[0, :])
    plot_decomposition(results[0].decompositions[0], demos[0].x, ax,
                       title=f"Fig. 8.4(a): Amarsi 1 after {ITERATIONS} iterations (trial 0)")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(fontsize=6)
    plot_library(results[0].library.snapshot(), figure.add_subplot(grid[1, 0]), columns=8,
                 title=f"Fig. 8.4(b): library of trial 0, {len(results[0].library)} primitives\n"
                       "(normalised; one cell each: `mplearn library show`)")
    ax = figure.add_subplot(grid[1, 1])
    for i, d in enumerate(demos):
        ax.plot(d.x[:, 0], d.x[:, 1] - 32 * i, linewidth=0.8, label=f"Amarsi {i + 1}")
    ax.set_aspect("equal")
    ax.set_title("Fig. 8.5(a): the four demonstrations", fontsize=9)
    ax.axis("off")
    curves = plot_learning_curves([r.history for r in results],
                                  (figure.add_subplot(grid[2, 0]), figure.add_subplot(grid[2, 1])),
                                  title="Fig. 8.4(c): 10 trials")
    curves[1].set_ylabel("RMSE of the reproduction [mm]")
    rows = [f"| Amarsi {i + 1} ({'train' if i == 0 else 'test'}; {font}, seed {seed}, wobble {wobble}) | "
            f"{mean_std(rmse[:, i])} | {rmse[:, i].mean() / rmse[:, 0].mean():.2f} | "
            f"{row['n_via_points']:.1f} | {row['static']['mjm51']['rmse']:.3f} | "
            f"{row['static']['mjm51']['n_via_points']:g} | {row['equal_via_points']['rmse']:.3f} ± "
            f"{row['equal_via_points']['rmse_std']:.3f} | {row['equal_via_points']['static']['mjm51']['rmse']:.3f} |"
            for i, ((font, seed, wobble), row) in enumerate(zip(AMARSI_RECIPES, compared))]
    last = [r.history[-1] for r in results]
    lines = [
        "# Fig. 8.4-8.5: bootstrapping on Amarsi and generalising to three more demonstrations",
        "",
        "Made by `experiments/fig8_4_5_amarsi.py`: the grow cycle of Fig. 8.1 (`--cycle payoff`, the default before issue 30: Tab. 8.1 with the departures of Tab. 8.2: chunks from the demonstration, refinement against it), 100 iterations, 10 trials "
        "(seeds 0-9), trained on Amarsi 1 only.",
        "",
        "No handwritten recordings ship with mplearn. Amarsi 1 is `words:Amarsi` (Hershey "
        "`scripts`); Amarsi 2-4 are made by `mplearn.bootstrap.amarsi_demonstrations()`: a seeded "
        "slant (N(0, 4°)), aspect change (N(0, 4 %) per axis), smooth path wobble (three "
        "sinusoids of arc length per axis, RMS 1.5 % or 3 % of the letter height) and time warp "
        "(±10 % speed); Amarsi 3 uses the Hershey `cursive` font, whose letters are close to "
        "`scripts`.",
        "",
        "![Fig. 8.4-8.5](fig8_4_5_amarsi.png)",
        "",
        "Each library decomposes each demonstration under the cycle's settings (p = 40, intersection stop "
        "rule): its RMSE and via points beside mjm51's; then at equal via points (the number mjm51 needs, "
        "least-PMSE decomposition within it, `Decomposer(via_points=K)`; not in the thesis), so that the "
        "two RMSE values compare accuracy at the same compactness.",
        "",
        "| demonstration | RMSE, learned library [mm] | / training | via points, learned | RMSE, mjm51 [mm] | "
        "via points, mjm51 | RMSE at equal via points, learned [mm] | RMSE at equal via points, mjm51 [mm] |",
        "|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        f"After {ITERATIONS} iterations: {mean_std([h['n_used'] for h in last])} used primitives, "
        f"{mean_std([h['n_library'] for h in last])} in the library at the last decomposition.",
        f"Target (Fig. 8.5's claim): test RMSE within 1.5x of the training RMSE; measured worst ratio "
        f"**{(rmse[:, 1:].mean(axis=0) / rmse[:, 0].mean()).max():.2f}**.",
    ]
    write("fig8_4_5_amarsi", lines, figure)


if __name__ == "__main__":
    main()
