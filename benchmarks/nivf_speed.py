"""NiVF (L_P, L_ELM) against SEDS on the 26 single-pattern LASA shapes, over several seeds.

Per shape and model, mean ± std over ``--seeds`` initialisations (thesis Sec. 3.5.3:
10): training time, stability ratio (100 seeded random starts in Omega, end within 1 mm
of the target), E_traj (Eq. 3.22, reproduction -> demonstration), its reverse
(demonstration -> reproduction) and the violation M; then the targets of issue 16 as
measured / target:

- stability ratio 1.0 for every shape, model and seed,
- L_ELM: mean E_traj <= 0.0145 (the thesis's, Tab. 3.2), A-shape <= 0.0066, J-2-shape
  <= 0.0079, and per shape a std over seeds <= 15 % of its mean,
- median training time <= 0.5 s (L_P) and <= 1 s (L_ELM).

All models see the same demos (all 7 per shape), the same Omega (NiVF's workspace, the
data's bounding box 40 % larger) and the same 100 starts. Training time is the fit
alone (NiVF: candidate + constraint sampling + grid refinement + choice among draws,
without the ex-post verification). Results are cached (``experiments/_nivf_common.py``,
``.cache/ch3/``), so a rerun after ``experiments/tab3_2_lyapunov_candidates.py`` only
formats. Run in a plain shell (mplearn keeps its fits on one BLAS thread itself,
``mplearn._threads``)::

    python benchmarks/nivf_speed.py --seeds 10 --jobs 1 --out docs/results/nivf_speed.md

(``--jobs 1``: one fit at a time, its scans on both cores, as the page was made; the
default, 2, runs two fits at once, faster through the sweep, slower per fit.)
"""

from __future__ import annotations

import argparse
import platform
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))

from _nivf_common import failures, over_shapes, seed_stats, seed_values, seeds_note, shell, sweep
from mplearn.data import LASA_SINGLE_SHAPES

MODELS = ("L_P", "L_ELM", "SEDS")
def time_note(jobs: int) -> str:
    """How the sweep's fit times were taken, for ``jobs`` processes."""
    if jobs == 1:
        return ("- Times: one fit at a time, its block scans on both cores (`mplearn.set_scan_threads`), "
                "as a user fitting one shape gets them; the models take turns (L_ELM, SEDS, L_P for each "
                "shape and seed), so a drift of the host's speed during the sweep slows all three alike; "
                "docs/results/performance.md times single fits, each in a fresh process.")
    return ("- Times: the fits of the sweep share the cores (two at once, see the header's load), so its "
            "medians are above a lone fit's; docs/results/performance.md times single fits, each "
            "in a fresh process.")


NOTES = [
    "- E_traj and E_rev are measured on reproductions that run the whole horizon (5 times the "
    "longest demo; Sec. 3.5 runs its trajectories for N_max steps), the default of "
    "`evaluate_field` since issue 16; the columns 'stop rule' are the same fits with the "
    "reproductions stopped by Alg. 4.3's rule (below 1 mm/s after 40 steps), the reading of "
    "the tables before. Where the field is slow near the demos' starts (they start at rest, "
    "or move against the candidate), whether a run stops there after 40 steps or runs on "
    "depends on the draw, and a stopped run scores well forward because it touches only the "
    "demos' first points: that was most of the spread over seeds on BendedLine, "
    "DoubleBendedLine and Snake. SEDS hardly moves between the two readings.",
    "- L_ELM's field uses input scaling 2 (NiVF's default for L_ELM): with 1, the logistic "
    "features are nearly linear on the data and Leaf_2's reproductions from some demo starts "
    "cut straight to the target.",
    "- A fit that fails its own stability check is redone with the next draw (at most twice); "
    "so is, once, a fit whose reproduction of one demo is more than 5 times as far from it "
    "(E_traj per demo) as the median demo's (`outlier_ratio`, since issue 16). Such a draw "
    "follows all demos but one, which it leaves where the candidate disagrees with that demo "
    "(Leaf_2: one demo starts slowly against the candidate, and the field leaves its start at "
    "a draw-dependent angle; LShape: one demo is left mid-way); a larger inward margin, "
    "epsilon 1e-5 or 1e-3 and 200 hidden neurons do not remove it "
    "(docs/results/tab3_2_seed_spread.md: LShape std/mean 0.25, Leaf_2 0.18 without the redraw). "
    "The check is one reproduction from the demos' starts per fit, the redraw a second fit.",
    "- L_ELM's candidate is the mean of 3 networks, each learned by Alg. 3.2 from its own "
    "draw (`ELMCandidate(n_members=3)`, the default since issue 16; the thesis learns one). "
    "Most of the spread left after the redraw was the candidate's draw: with seed 0's single "
    "candidate for every seed, std/mean is 0.02-0.11 on BendedLine, DoubleBendedLine, heee, "
    "LShape, Leaf_2 and Khamesh, against 0.15-0.25 with it drawn "
    "(docs/results/tab3_2_seed_spread.md), and neither the candidate's M nor its fit to the "
    "demos tells good draws from bad. The mean of three keeps the mean E_traj and brings every "
    "shape to std/mean <= 0.15 (docs/results/tab3_2_ensemble_all.md), for three candidate fits "
    "and a field sampled against 300 candidate neurons: L_ELM fits about 1.6 times as long.",
]
KEYS = (("time", "t[s]", 2), ("stability", "S", 2), ("e_traj", "E_traj", 4),
        ("e_traj_reverse", "E_rev", 4), ("e_traj_stop", "E_traj stop rule", 4),
        ("e_traj_reverse_stop", "E_rev stop rule", 4), ("M", "M", 3))


def _cell(results, model, shape, key, digits):
    mean, std, _ = seed_stats(results, model, shape, key)
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def summary(results, shapes) -> list[str]:
    """The summary table and the target checks (Markdown lines)."""
    def every(model, key):  # all fits of all shapes
        return np.concatenate([seed_values(results, model, s, key) for s in shapes])

    def means(model, key="e_traj"):
        return np.array([seed_stats(results, model, s, key)[0] for s in shapes])

    def cvs(model, key="e_traj"):
        return np.array([seed_stats(results, model, s, key)[1] / seed_stats(results, model, s, key)[0]
                         for s in shapes])

    lines = ["## Summary", "",
             "Mean over shapes of the per-shape means over seeds (± std over the seeds that every "
             "shape has of the mean over shapes); time: median of all fits.", "",
             "| model | median time [s] | min stability | fits with S=1 | mean E_traj | mean E_traj reverse | "
             "mean E_velo | mean M | worst std/mean of E_traj | shapes with std/mean <= 0.15 | "
             "same, stop rule: mean E_traj, shapes with std/mean <= 0.15 |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in MODELS:
        stability, cv = every(m, "stability"), cvs(m)
        mean, std = over_shapes(results, m, shapes)
        lines.append(f"| {m} | {np.median(every(m, 'time')):.2f} | {np.nanmin(stability):.2f} | "
                     f"{int(np.sum(stability == 1.0))}/{len(stability)} | {mean:.4f} ± {std:.4f} | "
                     f"{means(m, 'e_traj_reverse').mean():.4f} | {means(m, 'e_velo').mean():.3f} | "
                     f"{np.nanmean(means(m, 'M')):.4f} | {cv.max():.2f} ({shapes[int(np.argmax(cv))]}) | "
                     f"{int(np.sum(cv <= 0.15))}/{len(shapes)} | {means(m, 'e_traj_stop').mean():.4f}, "
                     f"{int(np.sum(cvs(m, 'e_traj_stop') <= 0.15))}/{len(shapes)} |")
    e, cv = means("L_ELM"), cvs("L_ELM")
    checks = [(f"min stability ratio {m}", np.nanmin(every(m, "stability")), 1.0, ">=") for m in MODELS]
    checks.append(("mean E_traj L_ELM vs thesis 0.0145", e.mean(), 0.0145, "<="))
    for shape, thesis in (("Angle", 0.0066), ("JShape_2", 0.0079)):
        if shape in shapes:
            checks.append((f"E_traj L_ELM {shape} vs thesis {thesis}", e[shapes.index(shape)], thesis, "<="))
    checks.append(("shapes with L_ELM std/mean <= 0.15", float(np.sum(cv <= 0.15)), float(len(shapes)), ">="))
    checks.append(("worst L_ELM std/mean of E_traj", cv.max(), 0.15, "<="))
    checks.append(("shapes with L_ELM std/mean <= 0.15, reproductions stopped by Alg. 4.3 (before)",
                   float(np.sum(cvs("L_ELM", "e_traj_stop") <= 0.15)), float(len(shapes)), ">="))
    checks.append(("median time L_P [s]", np.median(every("L_P", "time")), 0.5, "<="))
    checks.append(("median time L_ELM [s]", np.median(every("L_ELM", "time")), 1.0, "<="))
    lines += ["", "## Targets (issue 16)", "", "| check | measured | target | ratio | met |",
              "|---|---|---|---|---|"]
    for name, value, target, how in checks:
        met = value >= target if how == ">=" else value <= target
        lines.append(f"| {name} | {value:.4g} | {how} {target:.4g} | {value / target:.3f} | {'yes' if met else 'NO'} |")
    lines.append("")
    for key, reading in (("e_traj", "whole horizon"), ("e_traj_stop", "stop rule")):
        over = [f"{s} {c:.2f}" for s, c in zip(shapes, cvs("L_ELM", key)) if c > 0.15]
        lines.append(f"- L_ELM shapes with std/mean of E_traj above 0.15, {reading}: "
                     + (", ".join(over) or "none") + ".")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", nargs="*", default=LASA_SINGLE_SHAPES)
    parser.add_argument("--seeds", type=int, default=10, help="initialisations 0 .. N-1 per shape")
    parser.add_argument("--jobs", type=int, default=2, help="processes (at most 2)")
    parser.add_argument("--cached", action="store_true",
                        help="only report the fits already in the cache (a sweep cut short)")
    parser.add_argument("--out", default=None, help="Also write the tables as Markdown here.")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    warnings.simplefilter("ignore")
    seeds = range(args.seeds)
    # the sweep interleaves the models: one cut short (reported with --cached) has all three
    # for its first shapes
    results = sweep(("L_ELM", "SEDS", "L_P"), args.shapes, seeds, jobs=args.jobs, compute=not args.cached)
    table = ["| shape | model | " + " | ".join(label for _, label, _ in KEYS) + " |",
             "|---|---|" + "---|" * len(KEYS)]
    for shape in args.shapes:
        for m in MODELS:
            table.append(f"| {shape} | {m} | " + " | ".join(
                _cell(results, m, shape, key, digits) for key, _, digits in KEYS) + " |")
    jobs = min(args.jobs, 2)
    command = (f"python benchmarks/nivf_speed.py --seeds {args.seeds}{f' --jobs {jobs}' if jobs != 2 else ''}"
               f"{' --cached' if args.cached else ''}")
    at_once = "one fit at a time" if jobs == 1 else f"{jobs} fits at once"
    text = ["# nivf_speed: NiVF (L_P, L_ELM) and SEDS on the single-pattern LASA shapes", "",
            f"{shell(command)}, {len(args.shapes)} shapes, {seeds_note(results, MODELS, args.shapes)}, "
            f"{platform.machine()}; times are wall-clock, {at_once}. Per shape: mean ± std over seeds. E_traj: Eq. 3.22 "
            "(reproduction -> demonstration); E_rev: demonstration -> reproduction; M: violation of the "
            "model's Lyapunov function (SEDS: |x|^2).", "", *summary(results, args.shapes), "",
            "## Notes", "", time_note(jobs), *NOTES, "",
            "## Failed fits (raised instead of returning a model)", "",
            *(failures(results) or ["none"]), "", "## Per shape", "", *table]
    print("\n".join(text))
    if args.out:
        from mplearn._atomic import atomic_write
        with atomic_write(args.out, "w") as stream:
            stream.write("\n".join(text) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
