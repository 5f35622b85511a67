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
formats. Run with OPENBLAS_NUM_THREADS=1 (small problems; thread pools only add
overhead)::

    OPENBLAS_NUM_THREADS=1 nice -n 10 python benchmarks/nivf_speed.py --seeds 10 --out docs/results/nivf_speed.md
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))

from _nivf_common import seed_stats, sweep  # noqa: E402
from mplearn.data import LASA_SHAPES  # noqa: E402

SINGLE = [s for s in LASA_SHAPES if not s.startswith("Multi_Models")]
MODELS = ("L_P", "L_ELM", "SEDS")
KEYS = (("time", "t[s]", 2), ("stability", "S", 2), ("e_traj", "E_traj", 4),
        ("e_traj_reverse", "E_rev", 4), ("M", "M", 3))


def _cell(results, model, shape, seeds, key, digits):
    mean, std = seed_stats(results, model, shape, seeds, key)
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def summary(results, shapes, seeds) -> list[str]:
    """The summary table and the target checks (Markdown lines)."""
    def values(model, key):  # (n_shapes, n_seeds)
        return np.array([[results[(model, s, int(k))][key] for k in seeds] for s in shapes], dtype=float)

    lines = ["## Summary (mean over shapes of the seed means; ± std over seeds of the shape means; time: median of all fits)", "",
             "| model | median time [s] | min stability | fits with S=1 | mean E_traj | mean E_traj reverse | mean E_velo | mean M | worst std/mean of E_traj |",
             "|---|---|---|---|---|---|---|---|---|"]
    for m in MODELS:
        e = values(m, "e_traj")
        cv = e.std(axis=1) / e.mean(axis=1)
        lines.append(f"| {m} | {np.median(values(m, 'time')):.2f} | {values(m, 'stability').min():.2f} | "
                     f"{int(np.sum(values(m, 'stability') == 1.0))}/{e.size} | "
                     f"{e.mean():.4f} ± {e.mean(axis=0).std():.4f} | {values(m, 'e_traj_reverse').mean():.4f} | "
                     f"{values(m, 'e_velo').mean():.3f} | {np.nanmean(values(m, 'M')):.4f} | "
                     f"{cv.max():.2f} ({shapes[int(np.argmax(cv))]}) |")
    e = values("L_ELM", "e_traj")
    cv = e.std(axis=1) / e.mean(axis=1)
    checks = [(f"min stability ratio {m}", values(m, "stability").min(), 1.0, ">=") for m in MODELS]
    checks.append(("mean E_traj L_ELM vs thesis 0.0145", e.mean(), 0.0145, "<="))
    for shape, thesis in (("Angle", 0.0066), ("JShape_2", 0.0079)):
        if shape in shapes:
            checks.append((f"E_traj L_ELM {shape} vs thesis {thesis}", e[shapes.index(shape)].mean(), thesis, "<="))
    checks.append(("shapes with L_ELM std/mean <= 0.15", float(np.sum(cv <= 0.15)), float(len(shapes)), ">="))
    checks.append(("worst L_ELM std/mean of E_traj", cv.max(), 0.15, "<="))
    checks.append(("median time L_P [s]", np.median(values("L_P", "time")), 0.5, "<="))
    checks.append(("median time L_ELM [s]", np.median(values("L_ELM", "time")), 1.0, "<="))
    lines += ["", "## Targets (issue 16)", "", "| check | measured | target | ratio | met |",
              "|---|---|---|---|---|"]
    for name, value, target, how in checks:
        met = value >= target if how == ">=" else value <= target
        lines.append(f"| {name} | {value:.4g} | {how} {target:.4g} | {value / target:.3f} | {'yes' if met else 'NO'} |")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", nargs="*", default=SINGLE)
    parser.add_argument("--seeds", type=int, default=10, help="initialisations 0 .. N-1 per shape")
    parser.add_argument("--jobs", type=int, default=2, help="processes (at most 2)")
    parser.add_argument("--out", default=None, help="Also write the tables as Markdown here.")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    warnings.simplefilter("ignore")
    seeds = range(args.seeds)
    results = sweep(MODELS, args.shapes, seeds, jobs=args.jobs)
    table = ["| shape | model | " + " | ".join(label for _, label, _ in KEYS) + " |",
             "|---|---|" + "---|" * len(KEYS)]
    for shape in args.shapes:
        for m in MODELS:
            table.append(f"| {shape} | {m} | " + " | ".join(
                _cell(results, m, shape, seeds, key, digits) for key, _, digits in KEYS) + " |")
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    text = ["# nivf_speed: NiVF (L_P, L_ELM) and SEDS on the single-pattern LASA shapes", "",
            f"`OPENBLAS_NUM_THREADS={threads} python benchmarks/nivf_speed.py --seeds {args.seeds}` "
            f"({len(args.shapes)} shapes, seeds 0-{args.seeds - 1}, {platform.machine()}, "
            f"{os.cpu_count()} cores shared with other jobs: times are wall-clock and inflated "
            "by the load; two fits ran at once). Per shape: mean ± std over seeds. E_traj: Eq. 3.22 "
            "(reproduction -> demonstration); E_rev: demonstration -> reproduction; M: violation of the "
            "model's Lyapunov function (SEDS: |x|^2).", "", *summary(results, args.shapes, seeds), "",
            "## Per shape", "", *table]
    print("\n".join(text))
    if args.out:
        from mplearn._atomic import atomic_write
        with atomic_write(args.out, "w") as stream:
            stream.write("\n".join(text) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
