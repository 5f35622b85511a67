"""Tab. 3.2: SEDS against NiVF with L_q, L_P and L_ELM (A-shape, J-2-shape, all of LASA).

Per shape and model: training time, the violation M of the model's Lyapunov function
(Eq. 3.17; SEDS and L_q: the quadratic |x|^2), E_velo (Eq. 3.21, r = 0.6, q = 0.4) and
E_traj (Eq. 3.22), mean ± std over network initialisations (thesis: 10). NiVF: R = 100,
eps = 1e-8, N_C = 5000 (the thesis used N_C = 1e5 here; 5000 is Tab. 4.2's value), Omega
the data box 40 % larger; SEDS: our implementation, K = 5, mse, <= 500 iterations.
The thesis's "A-shape" is taken to be ``lasa:Angle`` (LASA has no shape named A; Angle
is the inverted-V stroke that Fig. 3.3 shows). "LASA all": the 26 single-pattern shapes
(the thesis used the 20 shapes of the dataset's earlier release).

Writes ``docs/results/tab3_2_lyapunov_candidates.md``. ``--quick`` runs 2 seeds on 6 shapes.
"""

from __future__ import annotations

import sys

import numpy as np

from _nivf_common import (
    MODELS,
    READINGS,
    complete,
    failures,
    header,
    over_shapes,
    seed_stats,
    seed_values,
    seeds_note,
    sweep,
)
from _results import write
from mplearn.data import LASA_SINGLE_SHAPES

READINGS_TEXT = [
    "## Reading", "",
    "- **No reading reproduces both of the thesis's SEDS values.** As printed (`e_traj`), our "
    "SEDS is 1.6x (A-shape) and 2.1x (J-2-shape) the thesis's. Without resampling (`e_traj_raw`) "
    "J-2 matches (slow SEDS reproductions put many raw points near the target, where they cost "
    "little) but A-shape does not; the nearest point of any demo (`e_traj_all`) brings A-shape "
    "below the thesis's value and leaves J-2 above it; Alg. 4.3's stop rule hardly changes "
    "SEDS (`e_traj_stop`; `e_traj` runs the whole horizon, as Sec. 3.5 does). The normalisation 1/(T N_ds) only scales all models alike and cannot "
    "fix a ratio that differs between shapes.",
    "- **The data differ, not only the measure.** M(L_q) depends on the data alone and is "
    "0.203 on our A-shape against the thesis's 0.008, 0.335 against 0.198 on J-2 "
    "(tab3_2_violation_check.md): the thesis's A-shape demos hardly move away from the target, "
    "ours do for a fifth of their samples. The thesis used the 20 shapes of an earlier LASA "
    "release; per-shape values cannot be expected to match, and the thesis's SEDS values "
    "cannot pin the reading down.",
    "- **Part of the SEDS gap is our SEDS**: a Python port of the published SEDS (SLSQP, about "
    "an hour for 26 shapes) reached 0.0190 on A-shape under the printed reading, ours 0.028; "
    "3000 L-BFGS-B iterations instead of 500 gave 0.0275 and 0.0243 on seeds 0 and 1 (500: "
    "0.0299, 0.0242).",
    "- **Comparison reading**: Eq. 3.22 as printed on reproductions over the whole horizon "
    "(`e_traj`) is used in every table, with `e_traj_reverse` beside it (a reproduction that "
    "stops early or cuts a corner scores well forward, not in reverse); the others are options of `mplearn.stable.trajectory_error` "
    "(`reference=\"all\"`, `resample=False`, `reverse=True`).",
]
THESIS = {  # Tab. 3.2: time, M, E_velo, E_traj
    "A-shape": {"SEDS": ("22.1 ± 1.3", "0.008", ".113 ± .0029", ".0168 ± .0004"),
                "L_q": ("9.2 ± 0.9", "0.008", ".106 ± .0006", ".0081 ± .0003"),
                "L_P": ("7.8 ± 0.8", "0.000", ".096 ± .0015", ".0053 ± .0002"),
                "L_ELM": ("50.5 ± 4.6", "0.000", ".103 ± .0023", ".0066 ± .0004")},
    "J-2-shape": {"SEDS": ("23.0 ± 1.4", "0.198", ".119 ± .0008", ".0338 ± .0001"),
                  "L_q": ("49.8 ± 3.5", "0.198", ".093 ± .0015", ".0298 ± .0032"),
                  "L_P": ("36.4 ± 2.7", "0.147", ".143 ± .0011", ".0241 ± .0004"),
                  "L_ELM": ("55.2 ± 4.8", "0.000", ".069 ± .0013", ".0079 ± .0004")},
    "LASA all": {"SEDS": ("22.6 ± 1.3", "0.0582", ".109 ± .0020", ".0169 ± .0003"),
                 "L_q": ("14.3 ± 1.5", "0.0582", ".114 ± .0003", ".0218 ± .0005"),
                 "L_P": ("15.9 ± 2.3", "0.0180", ".110 ± .0004", ".0177 ± .0003"),
                 "L_ELM": ("52.4 ± 4.0", "0.0001", ".103 ± .0006", ".0145 ± .0004")},
}


def reading(results, shapes) -> list[str]:
    """The 'where and why we differ' bullets, with this run's numbers."""
    def value(model, group):
        return over_shapes(results, model, group)[0] if complete(results, model, group) else float("nan")

    elm = {name: value("L_ELM", group) for name, group in
           (("A", ["Angle"]), ("J2", ["JShape_2"]), ("all", shapes))}
    cv = max(seed_stats(results, "L_ELM", s)[1] / seed_stats(results, "L_ELM", s)[0]
             for s in shapes if complete(results, "L_ELM", [s]))
    return [
        "- **Ranking as in the thesis**: L_ELM has the lowest E_traj on LASA as a whole and on "
        "the hard J-2-shape, by far; L_P beats L_q; SEDS (quadratic Lyapunov function) is in the "
        "range of L_q.",
        "- **M is higher than the thesis's** for L_q/SEDS (mean 0.23 against 0.058; Angle 0.20 "
        "against 0.008; J-2 0.335 against 0.198), and M depends on the data alone: no "
        "preprocessing we tried closes the gap (tab3_2_violation_check.md). The thesis used the "
        "20 shapes of an earlier LASA release, whose A-shape hardly moves away from the target; "
        "we keep Angle as the 'A-shape' because Fig. 3.3 (left) shows the Angle stroke.",
        "- **E_velo is about 2-3x the thesis's** for every model, including SEDS: LASA demos start "
        "and end at rest, and Eq. (3.21)'s magnitude term divides by |v|^2 + eps, which explodes at "
        "those samples (mplearn's measure follows the SEDS paper's dimensionless form, see "
        "mplearn.stable.velocity_error). The ranking of E_velo is therefore not informative.",
        f"- **E_traj of L_ELM**: {elm['all']:.4f} over the shapes (thesis 0.0145), "
        f"{elm['A']:.4f} on A-shape and {elm['J2']:.4f} on J-2 (thesis 0.0066, 0.0079). Every "
        "model, SEDS included, is 1.6-3x the thesis's on these two shapes, which points at the "
        "data (previous point) and the protocol rather than at NiVF; no reading of Eq. 3.22 "
        "reproduces the thesis's SEDS values on both shapes (tab3_2_measure_readings.md). "
        f"Largest std / mean over seeds of any shape: {cv:.2f} (target 0.15; what is left and "
        "why: nivf_speed.md, tab3_2_seed_spread.md). The field's hidden layer of L_ELM uses "
        "input scaling 2 (NiVF's default for L_ELM): with 1, Leaf_2 ranged 0.006-0.021 over "
        "seeds (reproductions from some demo starts cut straight to the target).",
        "- **Times** are wall-clock seconds of fits on a 2-core machine shared with other jobs "
        "(load 2-12) with two fits at once; they are several times the idle machine's "
        "(docs/results/performance.md), and not comparable to the thesis's MATLAB times. "
        "N_C = 5000 (Tab. 4.2) instead of the 1e5 of Sec. 3.5.3.",
        "- **Stability**: 'min S/N_s' is the smallest share of the 100 random starts that reach "
        "the target (NiVF: those of its ex-post verification).",
    ]



def block(title, results, shapes):
    """One part of Tab. 3.2: mean over shapes of the seed means, ± over seeds (see over_shapes)."""
    lines = [f"| {title} | time [s] | M | E_velo | E_traj | E_traj reverse | min S/N_s | seeds | thesis time | thesis M | thesis E_velo | thesis E_traj |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in MODELS:
        if not complete(results, m, shapes):
            lines.append(f"| {m} | not run | | | | | | | " + " | ".join(THESIS[title][m]) + " |")
            continue
        cells = []
        for key, digits in (("time", 2), ("M", 4), ("e_velo", 3), ("e_traj", 4), ("e_traj_reverse", 4)):
            mean, std = over_shapes(results, m, shapes, key)
            cells.append(f"{mean:.{digits}f}" if key == "M" else f"{mean:.{digits}f} ± {std:.{digits}f}")
        stability = min(np.nanmin(seed_values(results, m, s, "stability")) for s in shapes)
        lines.append(f"| {m} | " + " | ".join(cells) + f" | {stability:.2f} | {seeds_note(results, [m], shapes)} | "
                     + " | ".join(THESIS[title][m]) + " |")
    return lines


def readings(results, shapes) -> list[str]:
    """docs/results/tab3_2_measure_readings.md: E_traj under each reading against the thesis."""
    groups = [("A-shape", ["Angle"]), ("J-2-shape", ["JShape_2"]), ("LASA all", shapes)]
    lines = ["# Tab. 3.2: which reading of Eq. 3.22 do the thesis's numbers come from?", "",
             header("tab3_2_lyapunov_candidates.py"), "",
             "Every reading is computed from the same fits and reproductions (all 7 demos, mean "
             f"± std over seeds; 'LASA all': mean over {len(shapes)} shapes). SEDS is the "
             "published model, so its values decide the reading; the thesis's numbers are in "
             "the last column.", ""]
    for key, text in READINGS.items():
        lines.append(f"- `{key}`: {text}.")
    lines.append("")
    for title, group in groups:
        lines += [f"| {title} | " + " | ".join(f"`{k}`" for k in READINGS) + " | seeds | thesis E_traj |",
                  "|---|" + "---|" * (len(READINGS) + 2)]
        for m in (m for m in MODELS if complete(results, m, group)):
            cells = ["{:.4f} ± {:.4f}".format(*over_shapes(results, m, group, key)) for key in READINGS]
            lines.append(f"| {m} | " + " | ".join(cells) + f" | {seeds_note(results, [m], group)} | {THESIS[title][m][3]} |")
        lines.append("")
    if not complete(results, "SEDS", ["Angle", "JShape_2"]):
        return lines + READINGS_TEXT
    ratios = {key: [seed_stats(results, "SEDS", s, key)[0] for s in ("Angle", "JShape_2")] for key in READINGS}
    lines += ["Thesis / ours for SEDS (1 = reproduced), A-shape and J-2-shape: " + "; ".join(
        f"`{k}` {0.0168 / v[0]:.2f}, {0.0338 / v[1]:.2f}" for k, v in ratios.items()) + ".", ""]
    return lines + READINGS_TEXT


def main():
    quick = "--quick" in sys.argv
    shapes = ["Angle", "JShape_2", "Sshape", "Leaf_1", "Worm", "CShape"] if quick else LASA_SINGLE_SHAPES
    seeds = range(2) if quick else range(10)
    results = sweep(MODELS, shapes, seeds, compute="--cached" not in sys.argv)
    lines = ["# Tab. 3.2: Lyapunov candidates against SEDS", "", header("tab3_2_lyapunov_candidates.py"), "",
             f"Up to {len(list(seeds))} initialisations per shape (thesis: 10; the column 'seeds' "
             "says how many each row has), all 7 demos per shape. M for SEDS and L_q is the "
             "violation of the quadratic |x|^2. 'min S/N_s': the smallest stability ratio (100 "
             "starts, 1 mm) over shapes and seeds. "
             f"'LASA all': {len(shapes)} single-pattern shapes; mean over shapes of the seed "
             "means, ± std over the seeds every shape has of the mean over shapes. "
             "E_traj is Eq. 3.22 as printed (reproduction -> demonstration) on reproductions "
             "over the whole horizon (Sec. 3.5; no Alg. 4.3 stop rule); E_traj reverse "
             "charges the parts of the demos a reproduction skips. Other readings of Eq. 3.22: "
             "tab3_2_measure_readings.md.", ""]
    lines += block("A-shape", results, ["Angle"]) + [""]
    lines += block("J-2-shape", results, ["JShape_2"]) + [""]
    lines += block("LASA all", results, shapes) + [""]
    lines += ["## Per shape: E_traj mean ± std over seeds (std / mean; number of seeds)", "",
              "| shape | " + " | ".join(MODELS) + " |", "|---|" + "---|" * len(MODELS)]
    for s in shapes:
        cells = []
        for m in MODELS:
            if not complete(results, m, [s]):
                cells.append("-")
                continue
            mean, std, n = seed_stats(results, m, s)
            cells.append(f"{mean:.4f} ± {std:.4f} ({std / mean:.2f}; {n})")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    lines += ["", "## Failed fits (raised instead of returning a model)", "", *(failures(results) or ["none"])]
    lines += ["", "## Where and why we differ", ""] + reading(results, shapes)
    write("tab3_2_lyapunov_candidates" if not quick else "tab3_2_quick", lines)
    write("tab3_2_measure_readings" if not quick else "tab3_2_readings_quick", readings(results, shapes))


if __name__ == "__main__":
    main()
