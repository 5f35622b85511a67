"""Fig. 3.8: per LASA shape, M of L_q against L_P, constraints needed, training error, time.

(a) the violation M (Eq. 3.17) of L_q and of the fitted L_P; with L_P and
eps in {1e-8, 1e-5, 1e-2}: (b) constraints needed without border constraints, (c) with
border constraints (#U_1 + #U_2), (d) the training error E_tr, (e) the training time
with both constraint types. The thesis shows 20 shapes of the earlier dataset release;
here the 26 single-pattern shapes, ``--seeds N`` initialisations each (default 10, as
the thesis's Sec. 3.5.3; mean ± std over seeds, bars with the std as error bars), fitted
on two processes. The stability ratio is each model's own ex-post check (100 random starts
in Omega, :func:`~mplearn.stable.verify_field`). Writes
``docs/results/fig3_8_lasa_shapes.md`` and ``.png``.
"""

from __future__ import annotations

import multiprocessing
import time
import warnings

import numpy as np

from _nivf_common import RESULTS, header, mean_std
from _results import write
from mplearn.data import LASA_SINGLE_SHAPES, load
from mplearn.plot import _pyplot, save_figure
from mplearn.stable import NiVF, QuadraticLyapunov, training_rmse, violation

EPSILONS = (1e-8, 1e-5, 1e-2)


def _fit(demos, seed, **params) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = NiVF("pquadratic", random_state=seed, on_unstable="ignore", **params).fit(demos)
    return {"U": model.n_constraints_["lyapunov"] + model.n_constraints_["border"], "M": model.violation_,
            "S": model.verification_["convergence_share"], "time": model.train_seconds_,
            "e_tr": training_rmse(model.predict, demos)}


def shape_seed(job) -> dict:
    """Every measure of one shape and seed: M of L_q and L_P, and per epsilon the fits
    without and with border constraints."""
    shape, seed = job
    demos = load(f"lasa:{shape}")
    X = np.vstack([d.x for d in demos]) - np.mean([d.goal for d in demos], axis=0)
    V = np.vstack([d.v for d in demos])
    rms_speed = float(np.sqrt(np.mean(np.sum(V ** 2, axis=1))))
    row = {"M_q": violation(QuadraticLyapunov.identity(2), X, V)}
    for eps in EPSILONS:
        no_border, both = _fit(demos, seed, epsilon=eps, border=False), _fit(demos, seed, epsilon=eps)
        row["M_P"] = both["M"]
        row[eps] = {"n_no_border": no_border["U"], "S_no_border": no_border["S"], "n_both": both["U"],
                    "e_tr": both["e_tr"] / rms_speed, "time": both["time"], "S": both["S"]}
    return row


def main(n_seeds: int = 10):
    started = time.perf_counter()
    jobs = [(shape, seed) for shape in LASA_SINGLE_SHAPES for seed in range(n_seeds)]
    with multiprocessing.get_context("fork").Pool(2) as pool:
        fits = dict(zip(jobs, pool.map(shape_seed, jobs)))
    rows = {}
    for shape in LASA_SINGLE_SHAPES:
        runs = [fits[shape, seed] for seed in range(n_seeds)]
        pick = lambda f: np.array([f(r) for r in runs], dtype=float)
        rows[shape] = {"M_q": pick(lambda r: r["M_q"]), "M_P": pick(lambda r: r["M_P"]),
                       **{eps: {key: pick(lambda r, k=key, e=eps: r[e][k]) for key in runs[0][eps]}
                          for eps in EPSILONS}}
        print(shape, rows[shape]["M_q"].mean().round(3), rows[shape]["M_P"].mean().round(3), flush=True)
    plt = _pyplot()
    figure, axes = plt.subplots(5, 1, figsize=(11, 13), sharex=True)
    x = np.arange(len(LASA_SINGLE_SHAPES))
    axes[0].bar(x - 0.2, [rows[s]["M_q"].mean() for s in LASA_SINGLE_SHAPES], 0.4, label="L_q")
    axes[0].bar(x + 0.2, [rows[s]["M_P"].mean() for s in LASA_SINGLE_SHAPES], 0.4, yerr=[rows[s]["M_P"].std() for s in LASA_SINGLE_SHAPES],
                label="L_P")
    axes[0].set_ylabel("(a) M")
    axes[0].legend(fontsize=8)
    for k, (key, label) in enumerate((("n_no_border", "(b) #U, no border"), ("n_both", "(c) #U1+#U2"),
                                      ("e_tr", "(d) E_tr / rms speed"), ("time", "(e) time [s]")), start=1):
        for j, eps in enumerate(EPSILONS):
            axes[k].bar(x + (j - 1) * 0.27, [rows[s][eps][key].mean() for s in LASA_SINGLE_SHAPES], 0.27,
                        yerr=[rows[s][eps][key].std() for s in LASA_SINGLE_SHAPES], label=f"ε={eps:g}")
        axes[k].set_ylabel(label)
        axes[k].set_ylim(bottom=0)  # a std above the mean (a fit slowed by the shared machine) stays on the axis
    axes[1].legend(fontsize=8)
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels(LASA_SINGLE_SHAPES, rotation=60, fontsize=8)
    save_figure(figure, RESULTS / "fig3_8_lasa_shapes.png")

    lines = ["# Fig. 3.8: L_q against L_P on every LASA shape", "", header("fig3_8_lasa_shapes.py"), "",
             f"{n_seeds} initialisations (seeds 0 .. {n_seeds - 1}) per shape, mean ± std over them; made in "
             f"{time.perf_counter() - started:.0f} s on two processes of the shared 2-core machine. The "
             "thesis's Fig. 3.8 is a bar chart of 20 shapes without numbers: the page compares its "
             "statements (Reading).", "",
             "![fig](fig3_8_lasa_shapes.png)", "",
             "| shape | M(L_q) | M(L_P) | " + " | ".join(
                 f"#U no border ε={e:g} | #U1+#U2 ε={e:g} | rel. E_tr ε={e:g} | time ε={e:g}" for e in EPSILONS) + " | min S/N_s with border | min S/N_s no border |",
             "|---|---|---|" + "---|" * (4 * len(EPSILONS)) + "---|---|"]
    for s in LASA_SINGLE_SHAPES:
        r = rows[s]
        cells = [f"{r['M_q'].mean():.3f}", mean_std(r["M_P"], 3)]
        for e in EPSILONS:
            cells += [mean_std(r[e]["n_no_border"], 1), mean_std(r[e]["n_both"], 1), mean_std(r[e]["e_tr"], 3),
                      mean_std(r[e]["time"], 2)]
        cells += [f"{min(r[e][key].min() for e in EPSILONS):.2f}" for key in ("S", "S_no_border")]
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    mean = lambda f: np.mean([np.mean(f(rows[s])) for s in LASA_SINGLE_SHAPES])
    m_p = [rows[s]["M_P"].mean() for s in LASA_SINGLE_SHAPES]
    corr = np.corrcoef(m_p, [rows[s][1e-8]["n_both"].mean() for s in LASA_SINGLE_SHAPES])[0, 1]
    corr_e = np.corrcoef(m_p, [rows[s][1e-8]["e_tr"].mean() for s in LASA_SINGLE_SHAPES])[0, 1]
    min_s, min_free = _min_stability(rows, "S"), _min_stability(rows, "S_no_border")
    lines += ["", f"Means: M(L_q) = {mean(lambda r: r['M_q']):.3f}, M(L_P) = {mean(lambda r: r['M_P']):.3f}; "
              + "; ".join(f"ε={e:g}: #U (no border) {mean(lambda r: r[e]['n_no_border']):.1f}, "
                          f"#U1+#U2 {mean(lambda r: r[e]['n_both']):.1f}, rel. E_tr {mean(lambda r: r[e]['e_tr']):.3f}, "
                          f"time {mean(lambda r: r[e]['time']):.2f} s" for e in EPSILONS) + ".",
              f"Correlation over shapes (ε = 1e-8) of M(L_P) with the constraints needed: {corr:.2f}, "
              f"with the training error: {corr_e:.2f}.", "",
              "## Reading", "",
              "- As in Fig. 3.8(a), L_P relaxes the violation of L_q on most shapes (Angle, RShape, "
              "Sine to 0; Sharpc 0.31 -> 0.06, CShape 0.35 -> 0.09), while shapes whose demos turn around the target "
              "(BendedLine, Leaf_1/2, JShape_2, ...) stay violated: no quadratic form fits them.",
              "- As in (b), (c), (e): difficult shapes (high M) need more constraints "
              "(correlation above), stronger regularisation needs fewer constraints and trains "
              "faster. (d) is the training RMSE relative to the shape's RMS speed; see the "
              "correlation above for how far the thesis's 'high M, high training error' holds "
              "here. Our M values are higher than the thesis's throughout (see "
              "tab3_2_violation_check.md).",
              f"- With both constraint types (our default), {'every' if min_s == 1 else 'NOT every'} model "
              f"is stable for every ε and seed (smallest stability ratio {min_s:.2f}; below 1: "
              f"{_unstable(rows, 'S')}). Without the border constraints (b), runs may leave Omega, and "
              f"some seeds do not converge (smallest {min_free:.2f}; below 1: {_unstable(rows, 'S_no_border')}); "
              "the thesis shows only the constraint counts of that setting. Stability ratio: the model's "
              "own check, 100 random starts in Omega under the run-time control (Alg. 4.3)."]
    write("fig3_8_lasa_shapes", lines)


def _min_stability(rows, key) -> float:
    return min(r[e][key].min() for r in rows.values() for e in EPSILONS)


def _unstable(rows, key) -> str:
    """``shape (min S)`` of every shape with a fit below S = 1, or "none"."""
    low = {s: min(r[e][key].min() for e in EPSILONS) for s, r in rows.items()}
    return ", ".join(f"{s} ({v:.2f})" for s, v in low.items() if v < 1) or "none"


if __name__ == "__main__":
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="initialisations per shape (thesis: 10)")
    main(parser.parse_args().seeds)
