"""Why some initialisations of NiVF (L_ELM) are much worse, and what moves it (issue 16).

For the shapes with the largest spread over seeds in ``docs/results/nivf_speed.md``,
every seed is fitted with each configuration of NiVF's parameters (``--configs``, the
first is NiVF's default) in the same run. Per seed: E_traj (Eq. 3.22, reproduction ->
demonstration) with reproductions over the whole horizon (Sec. 3.5, the default of
:func:`~mplearn.stable.evaluate_field`) and stopped by Alg. 4.3's rule (below 1 mm/s
after 40 steps), its reverse (demonstration -> reproduction: charges the parts a
reproduction skips), the length of the reproductions relative to the demos', the
stability ratio of the model's own check and the fit time. Every fit is cached in
``.cache/ch3/<code hash>/`` (as the sweep of ``_nivf_common``), so a run cut short
resumes. Run::

    nice -n 10 python experiments/tab3_2_seed_spread.py --seeds 10

and it writes ``docs/results/tab3_2_seed_spread.md``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import warnings

import numpy as np

from _nivf_common import cache_dir, shell
from _results import write
from mplearn.data import load
from mplearn.stable import ELMCandidate, NiVF, reproduce, trajectory_error

SHAPES = ("LShape", "Leaf_2", "heee", "BendedLine", "DoubleBendedLine", "Khamesh")
# name -> NiVF parameters, each without the redraw of a draw that leaves one demo (the
# levers on the field and on the candidate); the first is the default otherwise.
# "lyapunov" names the candidate learner's parameters; FIELD_ONLY fixes the candidate
CONFIGS = {name: {"outlier_ratio": None, **params} for name, params in {
    "no redraw": {}, "lyapunov_margin=0.05": {"lyapunov_margin": 0.05},
    "epsilon=1e-5": {"epsilon": 1e-5}, "epsilon=1e-3": {"epsilon": 1e-3},
    "n_hidden=200": {"n_hidden": 200},
    "L_ELM targets=velocity": {"lyapunov": {"targets": "velocity"}},
    "L_ELM n_hidden=300": {"lyapunov": {"n_hidden": 300}},
    "L_ELM of seed 0": {}}.items()}
FIELD_ONLY = "L_ELM of seed 0"  # every seed's field with seed 0's candidate: the field's share of the spread


def _length(path) -> float:
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def run(job) -> dict:
    """Fit one (shape, seed, configuration) and measure it; cached with the Ch. 3 sweep's code hash."""
    shape, seed, name = job
    path = cache_dir() / f"spread_{shape}_{seed}_{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    row = _measure(shape, seed, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(row))
    return row


def _measure(shape, seed, name) -> dict:
    """E_traj both ways with and without the stop rule, reproduction length, stability and time."""
    demos = load(f"lasa:{shape}")
    params = dict(CONFIGS[name])
    lyapunov = ELMCandidate(**params.pop("lyapunov", {}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if name == FIELD_ONLY:  # seed 0's candidate (the first draw of its generator), the field of `seed`
            lyapunov = NiVF(lyapunov, random_state=0, on_unstable="ignore", **params).fit(demos).lyapunov_
            params["input_scaling"] = 2.0  # NiVF's field scaling for L_ELM, which a fixed candidate does not imply
        model = NiVF(lyapunov, random_state=seed, on_unstable="ignore", **params).fit(demos)
    row = {"shape": shape, "seed": seed, "config": name,
           "stability": float(model.verification_["convergence_share"]),
           "time": float(model.train_seconds_)}
    for suffix, tolerance in (("", 0.0), ("_stop", model.radius)):
        with np.errstate(all="ignore"):
            paths = reproduce(model.control, demos, tolerance=tolerance)
        row.update({f"e_traj{suffix}": trajectory_error(paths, demos),
                    f"e_rev{suffix}": trajectory_error(paths, demos, reverse=True),
                    f"length{suffix}": float(np.mean([_length(p) / d.path_length()
                                                      for p, d in zip(paths, demos)]))})
    return row


def _cell(values, digits=4) -> str:
    values = np.asarray(values, dtype=float)
    return f"{values.mean():.{digits}f} ± {values.std():.{digits}f}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", nargs="*", default=list(SHAPES))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--configs", nargs="*", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    jobs = [(shape, seed, name) for shape in args.shapes for name in args.configs
            for seed in range(args.seeds)]
    rows = []
    with multiprocessing.get_context("fork").Pool(max(1, min(args.jobs, 2))) as pool:
        for row in pool.imap_unordered(run, jobs):  # a run cut short resumes from the cache
            rows.append(row)
            print(f"{len(rows)}/{len(jobs)} {row['shape']} seed {row['seed']} {row['config']}", flush=True)
    lines = ["# Tab. 3.2, L_ELM: spread over seeds, and what moves it (issue 16)", "",
             shell("python experiments/tab3_2_seed_spread.py "
                   + ("" if args.shapes == list(SHAPES) else f"--shapes {' '.join(args.shapes)} ")
                   + f"--seeds {args.seeds}")
             + "; times are wall-clock. All "
             "configurations in the same run, seeds 0 .. N-1; mean ± std over seeds. E_traj, "
             "E_rev: reproductions over the whole horizon (Sec. 3.5; the default); 'stop rule': "
             "the same fits, reproductions stopped by Alg. 4.3 (below 1 mm/s after 40 steps). "
             "Length: reproduction path length / demo path length (mean over the 7 demos); "
             "S: the model's own stability check.", "",
             "| shape | configuration | E_traj | std/mean | E_rev | E_traj stop rule | std/mean | "
             "E_rev stop rule | length stop rule | min S | t [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for shape in args.shapes:
        for name in args.configs:
            sel = [r for r in rows if r["shape"] == shape and r["config"] == name]
            e, es = (np.array([r[k] for r in sel]) for k in ("e_traj", "e_traj_stop"))
            lines.append(
                f"| {shape} | {name} | {_cell(e)} | {e.std() / e.mean():.2f} | "
                f"{_cell([r['e_rev'] for r in sel])} | {_cell(es)} | {es.std() / es.mean():.2f} | "
                f"{_cell([r['e_rev_stop'] for r in sel])} | {_cell([r['length_stop'] for r in sel], 2)} | "
                f"{min(r['stability'] for r in sel):.2f} | {_cell([r['time'] for r in sel], 1)} |")
    lines += ["", f"## Per seed, {args.configs[0]} (E_traj / E_rev, whole horizon)", "",
              "| shape | " + " | ".join(str(s) for s in range(args.seeds)) + " |",
              "|---|" + "---|" * args.seeds]
    for shape in args.shapes:
        sel = sorted((r for r in rows if r["shape"] == shape and r["config"] == args.configs[0]),
                     key=lambda r: r["seed"])
        lines.append(f"| {shape} | " + " | ".join(f"{r['e_traj']:.4f} / {r['e_rev']:.3f}" for r in sel) + " |")
    write("tab3_2_seed_spread", lines + ["", *READING])
    return 0


READING = [
    "## Reading",
    "",
    "- The stop rule was the largest source of spread where the demos start at rest or "
    "move against the candidate (BendedLine, DoubleBendedLine, Snake): there the field is "
    "slow (below 1 mm/s) near the starts, and whether a reproduction stops after 40 steps "
    "or runs on depends on the draw; E_traj as printed credits a stopped run with the few "
    "demo points it touched. Over the whole horizon those runs reach the target and are "
    "charged for the path they take (nivf_speed.md has both readings of every fit).",
    "- What is left is the field leaving a demo where the candidate disagrees with it. "
    "Leaf_2 (seeds 1 and 4 against 0): six of the seven demos are reproduced alike "
    "(E_traj per demo 0.005-0.009); demo 3 starts slowly (about 2 mm/s) in a direction "
    "against the candidate (cosine with -grad L about -0.2, its first 20 samples violate "
    "it), the field leaves its start at a draw-dependent angle (cosine with the demo "
    "0.22-0.60), and that demo's E_traj is 0.016 (seed 0), 0.037 and 0.039. LShape "
    "(seed 4 against 0): demo 3 leaves the others mid-way (0.094 against 0.020) although "
    "its start direction is right (cosine 0.98).",
    "- None of the parameters above removes it: a larger inward margin forces runs toward "
    "the target at the starts (Leaf_2 std/mean 1.11), a smaller or larger epsilon and a "
    "larger hidden layer trade one shape's spread for another's (epsilon 1e-3: heee's mean "
    "0.028 -> 0.015, Leaf_2's 0.008 -> 0.016).",
    "- What does remove it on LShape and Leaf_2 is to notice such a draw and take the next "
    "one: on such a draw the worst demo's E_traj is several times the median demo's "
    "(`NiVF(\"elm\").fit(...).sampling_[\"demo_spread\"]`: LShape seed 4 9.4, Leaf_2 seed 1 "
    "6.4; Angle seed 0 1.7). NiVF now redoes such a fit once (`outlier_ratio=5`, the default; "
    "these rows switch it off); nivf_speed.md measures the default over 26 shapes.",
]


if __name__ == "__main__":
    raise SystemExit(main())
