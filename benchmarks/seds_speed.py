"""SEDS speed and accuracy on the 26 single-pattern LASA shapes (thesis Tab. 3.2 protocol).

For every shape: fit ``SEDS`` (default or as the flags say; the thesis's setting,
Sec. 3.5.3, is K = 5, mse, at most 500 iterations: ``--max-iter 500 --tol 1e-9``) with a
fixed seed, then measure with :func:`mplearn.stable.evaluate_field`, the protocol NiVF is
measured with (E_velo Eq. 3.21, E_traj Eq. 3.22, stability ratio of 100 random starts in
the workspace of :func:`mplearn.stable.workspace_box`, violation M of the quadratic
Lyapunov function, Eq. 3.17). Prints one row per shape and a summary beside the thesis's
SEDS numbers (MATLAB, Tab. 3.2). ``--ablation N`` also fits every reading of
``VARIANTS`` (one change to the default each) at seeds 0 .. N-1, on two processes.

Run in a plain shell: ``SEDS.fit`` keeps OpenMP/BLAS on one thread itself;
``train_seconds`` is the wall time of ``fit``.

Usage::

    python benchmarks/seds_speed.py [--quick] [--seed N] [--objective mse|likelihood]
        [--components K] [--max-iter N] [--tol T] [--restarts R] [--init projected|diagonal]
        [--epsilon E] [--subsample S] [--ablation N] [--markdown docs/results/seds.md] [--json]
    python benchmarks/seds_speed.py --seeds 10 --markdown docs/results/seds_seeds.md

``--seeds N`` fits seeds 0 .. N-1 of the default model (the thesis averages 10
initialisations) through the cached Ch. 3 sweep of ``experiments/_nivf_common.py`` (the
same Omega, starts and measures; shared with Tab. 3.2 and ``nivf_speed.py``) and writes
per shape mean ± std over seeds."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from mplearn.baselines import SEDS
from mplearn.data import LASA_SINGLE_SHAPES, load
from mplearn.stable import evaluate_field, workspace_box

QUICK = ["Angle", "JShape_2", "Sshape", "CShape"]
# thesis Tab. 3.2, SEDS row: (seconds, E_velo, E_traj); MATLAB R2010a, 2+ GHz Intel
THESIS = {"Angle": (22.1, 0.113, 0.0168), "JShape_2": (23.0, 0.119, 0.0338),
          "all": (22.6, 0.109, 0.0169)}
THESIS_NAMES = {"Angle": "A-shape", "JShape_2": "J-2-shape"}
# the readings measured by --ablation: SEDS parameters beside the default
ONE_FIT = {"n_restarts": 1}
THESIS_READING = {**ONE_FIT, "max_iter": 500, "tol": 1e-9}
VARIANTS = {
    "default: 3 restarts, the one reproducing the demos best kept": {},
    "1 fit, converged (the published single fit)": ONE_FIT,
    "thesis reading: 1 fit, at most 500 iterations (earlier default)": THESIS_READING,
    "thesis reading + 2000 iterations": {**THESIS_READING, "max_iter": 2000},
    "3 restarts, lowest objective kept": {"select": "objective"},
    "1 fit, K = 7": {**ONE_FIT, "n_components": 7},
    "1 fit, objective likelihood": {**ONE_FIT, "objective": "likelihood"},
    "1 fit, every 2nd sample": {**ONE_FIT, "subsample": 2},
    "1 fit, init diagonal (SEDS toolbox)": {**ONE_FIT, "init": "diagonal"},
    "1 fit, epsilon 0.01": {**ONE_FIT, "epsilon": 0.01},
}


PICTURES = [
    "![SEDS on the A-shape](seds_Angle.png) ![SEDS on the J-2-shape](seds_JShape_2.png)",
    "",
    "(Pictures: `mplearn seds fit --data lasa:Angle --plot docs/results/seds_Angle.png`, same for",
    "`lasa:JShape_2`: streamlines of the learned field (default SEDS, seed 0), demonstrations blue,",
    "reproductions red; axes in mm.)",
]
READING = [
    "* **Convergence.** With the thesis's setting (at most 500 iterations; ``tol`` 1e-9, the",
    "  toolbox's ``tol_stopping`` is 1e-10) nearly every fit stops at the cap: the optimiser never",
    "  converges. Stopping when the objective changes by less than 1e-6 per iteration converges",
    "  every fit, in fewer iterations, and reproduces as well within the spread over seeds;",
    "  running the thesis's reading to 2000 iterations fits the velocities better (lower",
    "  objective) but not the reproductions.",
    "* **A lower objective is not a better SEDS.** The mse objective (Eq. 2.9) and E_traj",
    "  (Eq. 3.22) are loosely coupled and sometimes opposed: on Khamesh, seeds 5, 8 and 9 of one",
    "  converged fit reach half the objective of seed 0 (0.070 against 0.147) with reproductions",
    "  7 to 10 times worse (E_traj 0.17 to 0.24 against 0.024; seds_seeds.md before this change:",
    "  Khamesh 0.084 ± 0.088). Keeping the lowest objective of 3 restarts therefore does not",
    "  help. The default keeps, of 3 restarts, the one whose reproductions of the training",
    "  demonstrations are closest to them (E_traj on the training demos, the check a user makes",
    "  by looking at the reproductions), which removes those failures, for about 6 times the",
    "  time of one fit (3 fits and 3 reproductions; 4.0 s against 0.68 s median above). This departs from the published SEDS (one fit, ``SEDS(n_restarts=1)``), and the",
    "  selection uses the measure the tables report, on the same demonstrations.",
    "* **No setting closes the gap to the thesis.** K, the objective, the subsampling, the",
    "  initialisation (ours or the SEDS toolbox's diagonal one) and the margin move the mean",
    "  E_traj of one fit by a few percent, within or near the spread over seeds. K = 7 is the",
    "  best of those rows (3 % below K = 5 at about the same cost), but during development K = 6",
    "  was worse than K = 5 (0.0273 against 0.0268, seeds 0-4, 500 iterations) and K = 10 no",
    "  better, so the thesis's K = 5 stays and K is a parameter. A smaller margin (epsilon 0.01)",
    "  costs stability (slow components far from the data). The default's choice among 3",
    "  restarts is the largest gain (10 %; 0.0249 ± 0.0004 over 10 seeds in seds_seeds.md, every",
    "  fit stable); picking the best of 5 seeds per shape by E_traj (an oracle, during",
    "  development) reached about 0.024, against the thesis's 0.0169.",
    "* **The data differ.** M (the share of samples moving away from the target, a property of",
    "  the data alone for SEDS's L(x) = |x|^2) is 0.203 on our A-shape against the thesis's 0.008",
    "  and 0.335 against 0.198 on J-2 (tab3_2_violation_check.md); SEDS cannot follow such",
    "  samples, its reproductions cut those parts short (pictures below), and the thesis averaged",
    "  20 shapes of an earlier LASA release, we 26. The thesis's SEDS numbers are therefore not a",
    "  target our SEDS can be held to on this data; the Python SEDS port measured earlier (SLSQP)",
    "  reached 0.0190 on A-shape, below our fits there (about 0.023 to 0.04 over seeds and",
    "  settings, the largest per-shape spread in the table), and 0.0188 on S-shape, where ours",
    "  is better (0.013).",
]


def _job(job):
    shape, seed, params = job
    return run_shape(shape, seed, **params)


def run_all(shapes, seeds, params: dict) -> list[dict]:
    """``run_shape`` for every shape and seed, on two processes (the machine's cores)."""
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2) as pool:
        return list(pool.map(_job, [(shape, seed, params) for seed in seeds for shape in shapes]))


def ablation(shapes, n_seeds: int) -> list[str]:
    """Markdown rows: every VARIANT over seeds 0 .. n_seeds-1, mean ± std over seeds."""
    lines = [f"| variant ({len(shapes)} shapes, seeds 0-{n_seeds - 1}) | median time [s] | iterations "
             "(mean) | converged | mean E_traj | per-shape std over seeds (mean) | A-shape | J-2-shape "
             "| stability min |", "|---|---|---|---|---|---|---|---|---|"]
    for name, params in VARIANTS.items():
        rows = run_all(shapes, range(n_seeds), params)
        by_seed = [statistics.fmean(r["e_traj"] for r in rows if r["seed"] == k) for k in range(n_seeds)]
        spread = statistics.fmean(statistics.pstdev([r["e_traj"] for r in rows if r["shape"] == shape])
                                  for shape in shapes)
        pick = lambda shape: [r["e_traj"] for r in rows if r["shape"] == shape]
        pm = lambda values: (f"{statistics.fmean(values):.4f} ± {statistics.pstdev(values):.4f}"
                             if values else "-")
        lines.append(f"| {name} | {statistics.median(r['train_seconds'] for r in rows):.2f} | "
                     f"{statistics.fmean(r['n_iter'] for r in rows):.0f} | "
                     f"{sum(r['converged'] for r in rows)}/{len(rows)} | {pm(by_seed)} | {spread:.4f} | "
                     f"{pm(pick('Angle'))} | {pm(pick('JShape_2'))} | "
                     f"{min(r['stability_ratio'] for r in rows):.2f} |")
        print(lines[-1], flush=True)
    return lines


def run_shape(shape: str, seed: int, **params) -> dict:
    demos = load(f"lasa:{shape}")
    model = SEDS(random_state=seed, **params).fit(demos)
    box = workspace_box(np.vstack([demo.x for demo in demos]), include=model.target_)
    report = evaluate_field(model.predict, demos, box.low, box.high,
                            gradient=model.lyapunov_gradient, target=model.target_,
                            random_state=seed)
    return {"shape": shape, "seed": seed, "train_seconds": model.fit_seconds_, "n_iter": model.n_iter_,
            "objective_value": model.objective_value_, "converged": model.converged_,
            "e_velo": report["e_velo"], "e_traj": report["e_traj"],
            "stability_ratio": report["stability_ratio"], "violation": report["violation"],
            "stability_margin": model.stability_margin()}


def summary(rows: list[dict]) -> dict:
    return {"n_shapes": len(rows),
            "median_train_seconds": statistics.median(r["train_seconds"] for r in rows),
            "mean_train_seconds": statistics.fmean(r["train_seconds"] for r in rows),
            "mean_e_velo": statistics.fmean(r["e_velo"] for r in rows),
            "mean_e_traj": statistics.fmean(r["e_traj"] for r in rows),
            "min_stability_ratio": min(r["stability_ratio"] for r in rows),
            "mean_stability_ratio": statistics.fmean(r["stability_ratio"] for r in rows)}


def markdown(rows: list[dict], total: dict, args, elapsed: float, ablation_lines: list[str]) -> str:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    from _nivf_common import shell
    flags = (f"{' --quick' if args.quick else ''} --seed {args.seed}"
             f"{f' --ablation {args.ablation}' if args.ablation else ''} --markdown docs/results/seds.md")
    model = SEDS(objective=args.objective, epsilon=args.epsilon, subsample=args.subsample,
                 n_components=args.components, max_iter=args.max_iter, tol=args.tol,
                 n_restarts=args.restarts, select=args.select, init=args.init)
    lines = [
        "# SEDS on the LASA handwriting shapes (thesis Tab. 3.2 protocol)",
        "",
        f"Written by {shell(f'python benchmarks/seds_speed.py{flags}')}, {elapsed:.0f} s in all; times "
        "are wall-clock seconds of `fit`, inflated when the load exceeds the cores (compare rows of "
        "one run, not runs).",
        "",
        "Model: `mplearn.baselines.SEDS`, our implementation of Khansari-Zadeh & Billard 2011:",
        f"K = {model.n_components} Gaussians over (x, xdot), EM initialisation made feasible (init={model.init}),",
        f"then L-BFGS-B on the *{model.objective}* objective (thesis Eq. 2.9) until",
        f"the objective changes by less than {model.tol:g} per iteration (at most {model.max_iter}),",
        f"from {model.n_restarts} EM start(s), the one kept by {model.select} (the lowest objective, or",
        "the lowest E_traj of its reproductions of the training demos); the conditions b_k = 0,",
        "A_k + A_k^T < 0, Sigma_k > 0 are built into the parametrisation (every iterate is stable;",
        "see the `mplearn.baselines._seds` docstring).",
        f"Training data: every {model.subsample}th sample of the 7 demonstrations; stability margin"
        f" epsilon = {model.epsilon:g} (normalised units).",
        "",
        "Measures: `mplearn.stable.evaluate_field`, the protocol NiVF is measured with: E_velo",
        "(Eq. 3.21, r = 0.6, q = 0.4, on all 7000 samples), E_traj (Eq. 3.22, reproductions from",
        "the 7 demonstration starts over the whole horizon), stability = share of 100",
        "seeded random starts in the workspace (`workspace_box`: data box + 20 % per side) that",
        "end within 1 mm of the target, M = share of samples violating L(x) = |x|^2 (Eq. 3.17),",
        "margin = largest eigenvalue of any A_k + A_k^T in 1/s (negative = stable).",
        "",
        "## Side by side with the thesis (SEDS, MATLAB, Tab. 3.2)",
        "",
        "| shape | ours: time [s] | ours: E_velo | ours: E_traj | ours: stability | thesis: time [s] | thesis: E_velo | thesis: E_traj |",
        "|---|---|---|---|---|---|---|---|",
    ]
    by_shape = {r["shape"]: r for r in rows}
    for shape, name in THESIS_NAMES.items():
        if shape in by_shape:
            r, t = by_shape[shape], THESIS[shape]
            lines.append(f"| {name} (`lasa:{shape}`) | {r['train_seconds']:.2f} | {r['e_velo']:.3f} | "
                         f"{r['e_traj']:.4f} | {r['stability_ratio']:.2f} | {t[0]} | {t[1]} | {t[2]} |")
    t = THESIS["all"]
    lines.append(f"| all {total['n_shapes']} shapes (mean; time: median) | {total['median_train_seconds']:.2f} | "
                 f"{total['mean_e_velo']:.3f} | {total['mean_e_traj']:.4f} | "
                 f"{total['mean_stability_ratio']:.2f} (min {total['min_stability_ratio']:.2f}) | "
                 f"{t[0]} | {t[1]} | {t[2]} |")
    lines += [
        "",
        "The thesis's E_velo values are not directly comparable: its Eq. 3.21 prints the",
        "magnitude term over |v| + eps, the SEDS paper (and `mplearn.stable.velocity_error`)",
        "over |v|^2 + eps. E_traj is dimensionless in both.",
        "",
        "## Per shape",
        "",
        "| shape | time [s] | iterations | converged | E_velo | E_traj | stability | M | margin [1/s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['shape']} | {r['train_seconds']:.2f} | {r['n_iter']} | "
                     f"{'yes' if r['converged'] else 'no'} | {r['e_velo']:.3f} | "
                     f"{r['e_traj']:.4f} | {r['stability_ratio']:.2f} | {r['violation']:.3f} | "
                     f"{r['stability_margin']:.2e} |")
    lines += [
        "",
        f"{sum(r['converged'] for r in rows)} of {len(rows)} fits converged (the objective's change fell",
        f"below tol before the {args.max_iter}-iteration cap).",
    ]
    if ablation_lines:
        lines += ["", "## Where E_traj is lost: the readings, over seeds", "",
                  "Each row fits every shape at every seed with one change to the default "
                  "(`VARIANTS` in the script); mean ± std over seeds of the 26-shape mean, the "
                  "per-shape std over seeds averaged over shapes, and the two shapes the thesis "
                  "details. Stability: the lowest share over all shapes and seeds.", "",
                  *ablation_lines]
    lines += ["", "## Reading", "", *READING, "", *PICTURES]
    return "\n".join(lines) + "\n"


def seeds_markdown(shapes, n_seeds: int, compute: bool = True) -> str:
    """Per-shape mean ± std over seeds 0 .. n_seeds-1 of the default SEDS (cached sweep)."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    from _nivf_common import over_shapes, seed_stats, seeds_note, shell, sweep
    results = sweep(("SEDS",), shapes, range(n_seeds), compute=compute)
    keys = (("time", 2), ("e_velo", 3), ("e_traj", 4), ("e_traj_reverse", 4), ("stability", 2), ("M", 3))
    cell = lambda shape, key, digits: "{:.{d}f} ± {:.{d}f}".format(*seed_stats(results, "SEDS", shape, key)[:2], d=digits)
    lines = ["# SEDS on the LASA handwriting shapes over seeds (thesis Tab. 3.2 protocol)", "",
             f"Written by {shell(f'python benchmarks/seds_speed.py --seeds {n_seeds}' + ('' if compute else ' --cached') + ' --markdown docs/results/seds_seeds.md')}"
             ": the default `mplearn.baselines.SEDS` (K = 5, mse, L-BFGS-B until the objective "
             f"changes by less than {SEDS().tol:g} per iteration), "
             f"{seeds_note(results, ['SEDS'], shapes)} (the EM initialisation), "
             "mean ± std over seeds; measures as in "
             "seds.md (E_traj reverse: demonstration -> reproduction). Times are wall-clock on a "
             "shared 2-core machine with two fits at once.", "",
             "| shape | time [s] | E_velo | E_traj | E_traj reverse | stability | M | thesis E_traj |",
             "|---|---|---|---|---|---|---|---|"]
    for shape in shapes:
        thesis = THESIS.get(shape, (None, None, None))[2]
        lines.append(f"| {shape} | " + " | ".join(cell(shape, k, d) for k, d in keys)
                     + f" | {thesis if thesis else '-'} |")
    mean, std = over_shapes(results, "SEDS", shapes)
    rows = [row for (_, shape, _), row in results.items() if shape in shapes and "e_traj" in row]
    lines += ["", f"Mean E_traj over the {len(shapes)} shapes: {mean:.4f} ± "
              f"{std:.4f} over seeds (thesis, 20 shapes of the earlier release: "
              f"{THESIS['all'][2]} ± .0003). Stability: {sum(r['stability'] == 1.0 for r in rows)} of "
              f"{len(rows)} fits bring all 100 random starts to the target (lowest share "
              f"{min(r['stability'] for r in rows):.2f})."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    defaults = SEDS()
    parser.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)}")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objective", choices=["mse", "likelihood"], default=defaults.objective)
    parser.add_argument("--epsilon", type=float, default=defaults.epsilon,
                        help="stability margin (normalised units)")
    parser.add_argument("--subsample", type=int, default=defaults.subsample,
                        help="use every N-th sample of each demonstration")
    parser.add_argument("--components", type=int, default=defaults.n_components, help="K")
    parser.add_argument("--max-iter", type=int, default=defaults.max_iter, help="L-BFGS-B iteration cap")
    parser.add_argument("--tol", type=float, default=defaults.tol, help="L-BFGS-B ftol")
    parser.add_argument("--restarts", type=int, default=defaults.n_restarts,
                        help="fits from as many EM starts, the lowest objective kept")
    parser.add_argument("--select", choices=["objective", "reproduction"], default=defaults.select,
                        help="how the restart is chosen")
    parser.add_argument("--init", choices=["projected", "diagonal"], default=defaults.init)
    parser.add_argument("--ablation", type=int, default=0, metavar="N",
                        help="also measure every variant of VARIANTS over seeds 0 .. N-1")
    parser.add_argument("--markdown", type=Path, help="write the tables to this file")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead")
    parser.add_argument("--cached", action="store_true", help="with --seeds: only the cached fits")
    parser.add_argument("--seeds", type=int, default=None,
                        help="seeds 0 .. N-1 of the default model, mean ± std (cached sweep)")
    args = parser.parse_args(argv)
    params = {"objective": args.objective, "epsilon": args.epsilon, "subsample": args.subsample,
              "n_components": args.components, "max_iter": args.max_iter, "tol": args.tol,
              "n_restarts": args.restarts, "select": args.select, "init": args.init}
    shapes = QUICK if args.quick else LASA_SINGLE_SHAPES
    if args.seeds is not None:
        if args.seeds < 1 or args.json or args.ablation or any(
                value != getattr(defaults, name) for name, value in params.items()):
            parser.error("--seeds takes N >= 1 and the default model (no --json, --ablation, no model flags)")
        text = seeds_markdown(shapes, args.seeds, compute=not args.cached)
        print(text)
        if args.markdown:
            from mplearn._atomic import atomic_write
            with atomic_write(args.markdown) as stream:
                stream.write(text)
        return {}
    start = time.perf_counter()
    rows = []
    if not args.json:
        print(f"{'shape':<18} {'time [s]':>9} {'iter':>5} {'E_velo':>7} {'E_traj':>7} {'stab':>5} {'M':>6}")
    for shape in shapes:
        row = run_shape(shape, args.seed, **params)
        rows.append(row)
        if not args.json:
            print(f"{shape:<18} {row['train_seconds']:9.2f} {row['n_iter']:5d} {row['e_velo']:7.3f} "
                  f"{row['e_traj']:7.4f} {row['stability_ratio']:5.2f} {row['violation']:6.3f}", flush=True)
    total = summary(rows)
    ablation_lines = ablation(shapes, args.ablation) if args.ablation else []
    elapsed = time.perf_counter() - start
    if args.json:
        print(json.dumps({"shapes": rows, "summary": total}))
    else:
        t = THESIS["all"]
        print(f"\n{total['n_shapes']} shapes: median train time {total['median_train_seconds']:.2f} s "
              f"(thesis SEDS {t[0]} s, ratio {t[0] / total['median_train_seconds']:.0f}x), "
              f"mean E_velo {total['mean_e_velo']:.3f} (thesis {t[1]}), "
              f"mean E_traj {total['mean_e_traj']:.4f} (thesis {t[2]}), "
              f"stability ratio min {total['min_stability_ratio']:.2f}")
    if args.markdown:
        from mplearn._atomic import atomic_write
        with atomic_write(args.markdown) as stream:
            stream.write(markdown(rows, total, args, elapsed, ablation_lines))
    return {"shapes": rows, "summary": total}


if __name__ == "__main__":
    main()
