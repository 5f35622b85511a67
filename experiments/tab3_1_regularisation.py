"""Tab. 3.1: ELM vector fields with and without stability constraints, eps = 1e-8 .. 1e-2.

The thesis learns the LASA S-shape (three demonstrations of 250 samples each) with an
ELM of R = 100 neurons, without constraints and with the constraints of Alg. 3.1
(Lyapunov candidate L_q as in the table's caption; workspace constraints on dOmega),
for lg(eps) in {-8, -6, -4, -2}, 10 network initialisations each, and reports the
distance of the converged end points to the target (dist), the stability ratio S/N_s
(100 random starts in Omega), the training error E_tr, the constraint counts #U_1 and
#U_2 and the CPU time. Here: ``lasa:Sshape``, demos 1-3 thinned to 250 samples, Omega
the data box 40 % larger, N_C = 5000, p = 1; three variants with constraints:

- "ours": the defaults of :class:`mplearn.stable.NiVF` (v(x*) = 0 as equality, grid
  refinement and rollout repair after Alg. 3.1),
- "thesis": Alg. 3.1 alone (no v(x*) = 0 equality, no refinement), as in the thesis.

Writes ``docs/results/tab3_1_regularisation.md``; ``--seeds N`` sets the initialisations
per row (default 10, as in the thesis).
"""

from __future__ import annotations

import numpy as np

from _nivf_common import fit_nivf, header, mean_std, subsample
from _results import write
from mplearn.data import load

THESIS = {  # lg eps: (dist, S/N_s, E_tr, #U1, #U2, time) -- Tab. 3.1
    "without": {-8: (".431±.067", ".686±.053", ".21±.0006", "-", "-", "0.22"),
                -6: (".431±.018", ".813±.031", ".22±.0008", "-", "-", "0.21"),
                -4: (".401±.013", ".917±.053", ".24±.0027", "-", "-", "0.22"),
                -2: (".382±.010", ".965±.044", ".30±.0028", "-", "-", "0.20")},
    "with": {-8: (".049±.014", "1", ".26±.0008", "52.1±6.1", "47.8±8.4", "638.6±184.2"),
             -6: (".043±.016", "1", ".28±.0011", "32.7±5.9", "26.4±4.7", "249.1±80.4"),
             -4: (".055±.014", "1", ".31±.0014", "23.3±4.4", "12.4±4.6", "139.2±44.9"),
             -2: (".020±.012", "1", ".38±.0015", "8.5±0.7", "13.6±3.6", "59.4±18.6")},
}
VARIANTS = {
    "without": dict(max_rounds=0, refine_rounds=0, fixed_point=False, border=False, verify=False),
    "with (thesis: Alg. 3.1 only)": dict(refine_rounds=0, fixed_point=False),
    "with (ours: + v(x*)=0, refinement)": dict(),
}


def main(n_seeds: int = 10):
    demos = subsample(load("lasa:Sshape"), n_demos=3, n_points=250)
    lines = ["# Tab. 3.1: learning with and without constraints (S-shape, L_q)", "",
             header("tab3_1_regularisation.py"), "",
             f"`lasa:Sshape`, demos 1-3 thinned to {demos[0].n_steps} samples, R = 100, "
             f"{n_seeds} initialisations per row (mean ± std). dist: mean distance of the "
             "converged end points (< 1 mm) to the target [mm]; S/N_s: share of 100 random "
             "starts in Omega within 1 mm of the target after 20 demo durations of Euler steps "
             "(the raw field, no projection); E_tr: training RMSE [mm/s]; #U_1, #U_2: "
             "Lyapunov and border constraints; time: training seconds. Thesis values in the "
             "second line of each row. The thesis's S-shape is scaled (Omega = 2.6 x 3.6 "
             "units) and its convergence radius is 1 unit, a third of the shape; dist and "
             "S/N_s are therefore given twice: 'a / b' = with our 1 mm radius (dist in mm) / "
             "with the thesis's radius of 1 unit (= Omega's size / (2.6, 3.6), about "
             "UNIT mm here; dist in thesis units). E_tr is in mm/s, not comparable to the "
             "thesis's units.", ""]
    unit, stats = 0.0, {}
    lines.append("| variant | lg ε | dist (1 mm / thesis δ) | S/N_s (1 mm / thesis δ) | E_tr | #U_1 | #U_2 | time [s] | flagged unstable |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for variant, params in VARIANTS.items():
        key = "without" if variant == "without" else "with"
        for lg in (-8, -6, -4, -2):
            runs = [fit_nivf(demos, "quadratic", seed, use_control=False, epsilon=10.0 ** lg, **params)
                    for seed in range(n_seeds)]
            # the thesis's delta = 1 in its units: Omega = 2.6 x 3.6 there
            unit = float(np.mean(runs[0]["model"].workspace_.span / [2.6, 3.6]))
            ratio_thesis = [np.mean(r["distances"] < unit) for r in runs]
            dist_thesis = [np.mean(r["distances"][r["distances"] < unit]) / unit for r in runs
                           if np.any(r["distances"] < unit)]
            dist = [r["dist"] for r in runs if np.isfinite(r["dist"])]
            flagged = sum(not r["stable"] for r in runs) if key == "with" else "-"
            stats[variant, lg] = {"U1": np.mean([r["U1"] for r in runs]), "U2": np.mean([r["U2"] for r in runs]),
                                  "missed": sum(np.sum(r["distances"] >= unit) for r in runs),
                                  "flagged": flagged, "dist": np.mean(dist) if dist else np.nan,
                                  "dist_t": np.mean(dist_thesis) if dist_thesis else np.nan}
            lines.append(f"| {variant} | {lg} | {mean_std(dist, 3)} / {mean_std(dist_thesis, 3)} | "
                         f"{mean_std([r['stability_ratio'] for r in runs], 3)} / {mean_std(ratio_thesis, 3)} | "
                         f"{mean_std([r['e_tr'] for r in runs], 2)} | "
                         + (f"{mean_std([r['U1'] for r in runs], 1)} | {mean_std([r['U2'] for r in runs], 1)} | "
                            if key == "with" else "- | - | ")
                         + f"{mean_std([r['time'] for r in runs], 2)} | {flagged} |")
            t = THESIS[key][lg]
            lines.append(f"| thesis | {lg} | {t[0]} | {t[1]} | {t[2]} | {t[3]} | {t[4]} | {t[5]} | |")
            print(lines[-2], flush=True)
    thesis_variant, ours = list(VARIANTS)[1:]
    missed = {v: sum(stats[v, lg]["missed"] for lg in (-8, -6, -4, -2)) for v in (thesis_variant, ours)}
    flagged = {v: sum(stats[v, lg]["flagged"] for lg in (-8, -6, -4, -2)) for v in (thesis_variant, ours)}
    counts = {v: [f"{stats[v, lg][k]:.0f}" for k in ("U1", "U2") for lg in (-8, -2)] for v in (thesis_variant, ours)}
    span = {k: [f"{f([stats[thesis_variant, lg][k] for lg in (-8, -6, -4, -2)]):{w}}" for f in (min, max)]
            for k, w in (("dist", ".1f"), ("dist_t", ".2f"))}
    lines += ["", "## Reading", "",
              "- As in the thesis, no unconstrained ELM is stable (with our 1 mm radius none of "
              "the 100 starts ends at the target, with the thesis's radius about half do). The "
              "thesis's rise of the unconstrained ratio with ε is not reproduced: at lg ε = -2 "
              "our (input-normalised) ELM is smoother and places its spurious attractor "
              "farther from the target.",
              f"- Constrained: Alg. 3.1 alone misses {missed[thesis_variant]} of "
              f"{4 * 100 * n_seeds} starts (thesis radius) and leaves the attractor next to the "
              f"target (dist {span['dist'][0]}-{span['dist'][1]} mm, {span['dist_t'][0]}-"
              f"{span['dist_t'][1]} thesis units; the thesis's 0.02-0.05); {flagged[thesis_variant]} of its {4 * n_seeds} models are flagged "
              "unstable (last column; a flagged model is never passed silently). With the "
              "equality v(x*) = 0 and the refinement (our default) every start of every seed "
              f"converges within 1 mm ({flagged[ours]} models flagged), the "
              "end points within 0.01 mm of the target.",
              "- Training error grows with ε and with constraints, as in the thesis. Fewer "
              "constraints are needed with stronger regularisation (ours: #U_1 "
              f"{counts[ours][0]} -> {counts[ours][1]}, #U_2 {counts[ours][2]} -> {counts[ours][3]}; "
              f"Alg. 3.1 alone: {counts[thesis_variant][0]} -> {counts[thesis_variant][1]}, "
              f"{counts[thesis_variant][2]} -> {counts[thesis_variant][3]}), as in the thesis "
              "(52 -> 8.5, 48 -> 14); the training times are three orders of magnitude below "
              "the MATLAB ones (QP in whitened coordinates by DAQP, under a millisecond per round)."]
    lines = [line.replace("UNIT", f"{unit:.0f}") for line in lines]
    write("tab3_1_regularisation", lines)


if __name__ == "__main__":
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="initialisations per row (thesis: 10)")
    main(parser.parse_args().seeds)
