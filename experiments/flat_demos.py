"""NiVF on demonstrations that lie flat: a straight stroke in 2-D, a planar motion in 3-D.

Off the line (or plane) of such demonstrations no sample constrains the read-out, and
with the thesis's ridge regularisation (epsilon = 1e-8, Tab. 4.2) the QP is free to push
the field there to speeds far above the demonstrated ones; Euler runs then overshoot
Omega and the fit fails its own check, at the cost of up to 100 s of roll-outs in the
repairs and redraws. NiVF's default since then (``mplearn.stable.lies_flat``): epsilon
1e-4 for the field and 1e-5 for L_ELM's candidate when the demonstrations lie flat in
at most three dimensions; LASA (smallest relative spread 0.16, Line) keeps 1e-8.

Cases (straight minimum-jerk strokes, ``synthetic:stroke``: 1 unit, 1 s, 101 samples):
the stroke along x; the same 100 times larger (mm, as LASA); the stroke at 45 degrees;
three collinear strokes of different lengths to one goal; a via-point stroke in a tilted
plane of 3-D. Each with L_P and L_ELM, seeds 0-4, under the thesis's epsilon and the
default; per row: the share of fits that pass their own check (every one of 100 random
starts within the radius), the lowest stability ratio, the draws NiVF made (a draw that
fails its check is redone, at most twice), the median fit time, the mean E_traj (Eq.
3.22) and the median of the largest speed in Omega over the largest demonstrated speed.

Run: ``python experiments/flat_demos.py`` (two processes); writes docs/results/flat_demos.md.
"""

from __future__ import annotations

import multiprocessing
import statistics
import time

import numpy as np

from _nivf_common import shell
from _results import write
from mplearn.data import load
from mplearn.data._lasa import LASA_SINGLE_SHAPES
from mplearn.metrics import trajectory_error
from mplearn.stable import ELMCandidate, NiVF, lies_flat
from mplearn.stable._candidates import FLAT_CANDIDATE_EPSILON
from mplearn.stable._measures import finite_reproductions
from mplearn.stable._nivf import FLAT_EPSILON
from mplearn.trajectory import Trajectory

SEEDS = range(5)
NOISE = 1e-3  # units: 0.1 % of the stroke
MODELS = {"L_P": "pquadratic", "L_ELM": "elm"}
#: (label, NiVF's epsilon, L_ELM candidate's epsilon): None is the default
SETTINGS = (("thesis: 1e-8, 1e-8", 1e-8, 1e-8), ("default", None, None))


def cases() -> dict[str, list[Trajectory]]:
    stroke = load("synthetic:stroke")[0]
    turn = np.array([[np.cos(np.pi / 4), np.sin(np.pi / 4)], [-np.sin(np.pi / 4), np.cos(np.pi / 4)]])
    via = load("synthetic:via-point")[0]
    tilted = np.column_stack([via.x, 0.5 * via.x[:, 0] - 0.25 * via.x[:, 1]])  # the plane z = x/2 - y/4
    return {"stroke along x": [stroke],
            "stroke x 100 (mm)": [Trajectory(stroke.t, 100 * stroke.x)],
            "stroke at 45 degrees": [Trajectory(stroke.t, stroke.x @ turn)],
            "3 collinear strokes": [Trajectory(stroke.t, (1.0 - 0.15 * j) * stroke.x) for j in range(3)],
            "via-point stroke in a 3-D plane": [Trajectory(via.t, tilted)],
            "stroke along x, 0.1 % noise (not flat)": [Trajectory(stroke.t, stroke.x + NOISE * np.random.default_rng(0)
                                                                  .standard_normal(stroke.x.shape))]}


def relative_spread(demos) -> float:
    """Smallest over largest singular value of the demos' centred positions (what
    ``lies_flat`` compares with ``FLAT_SPREAD``)."""
    X = np.vstack([d.x for d in demos])
    values = np.linalg.svd(X - X.mean(axis=0), compute_uv=False)
    return float(values[-1] / values[0]) if len(values) == X.shape[1] else 0.0


def fit(job) -> dict:
    case, model, setting, seed = job
    demos = cases()[case]
    _, epsilon, candidate_epsilon = next(s for s in SETTINGS if s[0] == setting)
    lyapunov = ELMCandidate(epsilon=candidate_epsilon) if MODELS[model] == "elm" else MODELS[model]
    field = NiVF(lyapunov=lyapunov, epsilon=epsilon, random_state=seed, on_unstable="ignore").fit(demos)
    speeds = np.linalg.norm(field.predict(field.workspace_.sample_interior(np.random.default_rng(0), 2000)), axis=1)
    paths = finite_reproductions(field.control, demos, tolerance=field.radius)
    return {"job": job, "stable": bool(field.stable_), "share": field.verification_["convergence_share"],
            "attempts": field.sampling_["attempts"], "seconds": field.train_seconds_, "epsilon": field.epsilon_,
            "e_traj": float(trajectory_error(paths, demos)) if paths is not None else float("inf"),
            "speed_ratio": float(speeds.max() / max(np.linalg.norm(d.v, axis=1).max() for d in demos))}


def main() -> None:
    started = time.perf_counter()
    names = list(cases())
    flat = {name: lies_flat(np.vstack([d.x for d in demos])) for name, demos in cases().items()}
    jobs = [(case, model, setting, seed) for case in names for model in MODELS for setting, _, _ in SETTINGS
            for seed in SEEDS]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        outs = pool.map(fit, jobs, chunksize=1)
    lines = ["# NiVF on demonstrations that lie flat", "",
             f"Generated by {shell('python experiments/flat_demos.py')}, two fits at once, "
             f"{time.perf_counter() - started:.0f} s in all. Seeds {SEEDS[0]}-{SEEDS[-1]} per row; "
             "the strokes are `synthetic:stroke` (1 unit, 1 s, 101 samples) and `synthetic:via-point`, "
             "moved as named; the check radius is NiVF's default (1 unit).", "",
             "| case | model | epsilon (field, L_ELM candidate) | fits passing their check | lowest stability "
             "| draws (mean) | median time [s] | mean E_traj | median max speed / demo's |",
             "|---|---|---|---|---|---|---|---|---|"]
    for case in names:
        for model in MODELS:
            for setting, _, _ in SETTINGS:
                rows = [o for o in outs if o["job"][:3] == (case, model, setting)]
                label = setting
                if setting == "default":
                    label = (f"default: {FLAT_EPSILON:g}, {FLAT_CANDIDATE_EPSILON:g}" if flat[case]
                             else "default: 1e-8, 1e-8 (not flat)")
                lines.append(
                    f"| {case} | {model} | {label} | {sum(o['stable'] for o in rows)}/{len(rows)} | "
                    f"{min(o['share'] for o in rows):.2f} | {statistics.mean(o['attempts'] for o in rows):.1f} | "
                    f"{statistics.median(o['seconds'] for o in rows):.1f} | "
                    f"{statistics.mean(o['e_traj'] for o in rows):.4f} | "
                    f"{statistics.median(o['speed_ratio'] for o in rows):.0f} |")
    flat_cases = [name for name in names if flat[name]]
    thesis = [o for o in outs if o["job"][2] == SETTINGS[0][0] and o["job"][0] in flat_cases]
    default = [o for o in outs if o["job"][2] == "default" and o["job"][0] in flat_cases]
    lasa = [load(f"lasa:{shape}") for shape in LASA_SINGLE_SHAPES]
    lines += ["", "Flat by `lies_flat`: " + ", ".join(f"{name} {'yes' if flat[name] else 'no'}" for name in names)
              + ".", "", "## Reading", "",
              f"- On the flat cases, with the thesis's epsilon {sum(o['stable'] for o in thesis)} of {len(thesis)} "
              f"fits pass their own check and the slowest takes {max(o['seconds'] for o in thesis):.0f} s (the "
              "repairs' and redraws' roll-outs of a field that drives its runs out of Omega); with the default "
              f"{sum(o['stable'] for o in default)} of {len(default)} pass, the slowest in "
              f"{max(o['seconds'] for o in default):.0f} s.",
              f"- Mean E_traj on the flat cases: {statistics.mean(o['e_traj'] for o in thesis):.4f} under the "
              f"thesis's epsilon, {statistics.mean(o['e_traj'] for o in default):.4f} with the default.",
              "- Data that do not lie flat keep the thesis's 1e-8: the smallest relative spread (smallest over "
              f"largest singular value) of a LASA shape is {min(relative_spread(d) for d in lasa):.3f}, of a single "
              f"LASA demonstration {min(relative_spread([x]) for d in lasa for x in d):.4f}, of the stroke with "
              f"{100 * NOISE:g} % noise {relative_spread(cases()[names[-1]]):.4f}, against "
              "`FLAT_SPREAD` = 1e-6.", ""]
    write("flat_demos", lines)


if __name__ == "__main__":
    main()
