"""Why some initialisations of NiVF (L_ELM) are much worse, and what moves it (issue 16).

For the shapes with the largest spread over seeds in ``docs/results/nivf_speed.md``,
every seed is fitted with each configuration of NiVF's parameters (``--configs``;
"default" is NiVF's default) in the same run (``--all-shapes``: all 26 single-pattern
shapes). Per seed: E_traj (Eq. 3.22, reproduction ->
demonstration) with reproductions over the whole horizon (Sec. 3.5, the default of
:func:`~mplearn.stable.evaluate_field`) and stopped by Alg. 4.3's rule (below 1 mm/s
after 40 steps), its reverse (demonstration -> reproduction: charges the parts a
reproduction skips), the length of the reproductions relative to the demos', the
stability ratio of the model's own check and the fit time. Every fit is cached in
``.cache/ch3/<code hash>/`` (as the sweep of ``_nivf_common``), so a run cut short
resumes. Run::

    python experiments/tab3_2_seed_spread.py --seeds 10 --jobs 1 --configs default \
        'L_ELM 2 members' 'L_ELM 3 members' 'L_ELM 3 members x 50 neurons'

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
from mplearn.data import LASA_SINGLE_SHAPES, load
from mplearn.stable import ELMCandidate, NiVF, reproduce, trajectory_error

PAGE = "tab3_2_seed_spread"
SHAPES = ("LShape", "Leaf_2", "heee", "BendedLine", "DoubleBendedLine", "Khamesh")
# name -> NiVF parameters; "lyapunov" names the candidate learner's parameters and
# FIELD_ONLY fixes the candidate. "default" is NiVF's default (the outlier redraw on, the
# candidate the mean of 3 networks since issue 16); "one network" is the default before it
# (Alg. 3.2's single candidate, as in the thesis). The levers on the field and on the
# candidate of the first study are each without the redraw and with one network, the
# ensemble candidates (ELMCandidate(n_members=K)) with the redraw, as the default.
ONE = {"n_members": 1}
CONFIGS = {"default": {}, "one network": {"lyapunov": ONE},
           **{name: {"outlier_ratio": None, **params, "lyapunov": {**ONE, **params.get("lyapunov", {})}}
              for name, params in {
               "no redraw": {}, "lyapunov_margin=0.05": {"lyapunov_margin": 0.05},
               "epsilon=1e-5": {"epsilon": 1e-5}, "epsilon=1e-3": {"epsilon": 1e-3},
               "n_hidden=200": {"n_hidden": 200},
               "L_ELM targets=velocity": {"lyapunov": {"targets": "velocity"}},
               "L_ELM n_hidden=300": {"lyapunov": {"n_hidden": 300}},
               "L_ELM of seed 0": {}}.items()},
           "L_ELM 2 members": {"lyapunov": {"n_members": 2}},
           "L_ELM 3 members": {"lyapunov": {"n_members": 3}},
           "L_ELM 3 members x 50 neurons": {"lyapunov": {"n_members": 3, "n_hidden": 50}},
           "L_ELM 3 members x 70 neurons": {"lyapunov": {"n_members": 3, "n_hidden": 70}}}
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


def _summary(rows, shapes, configs) -> list[str]:
    """Per configuration, over the shapes: mean of the per-shape means, spread, stability, time."""
    lines = ["## Summary", "", "Per configuration: mean over shapes of the per-shape means over seeds; "
             "worst and count of per-shape std/mean of E_traj; stability and time over all fits.", "",
             "| configuration | mean E_traj | mean E_rev | worst std/mean | shapes with std/mean <= 0.15 | "
             "min S | fits with S=1 | median t [s] |", "|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for name in configs:
        per = {shape: np.array([r["e_traj"] for r in rows if r["shape"] == shape and r["config"] == name])
               for shape in shapes}
        cv = {shape: e.std() / e.mean() for shape, e in per.items()}
        worst = max(cv, key=cv.get)
        sel = [r for r in rows if r["config"] == name]
        stability = np.array([r["stability"] for r in sel])
        lines.append(f"| {name} | {np.mean([e.mean() for e in per.values()]):.4f} | "
                     f"{np.mean([np.mean([r['e_rev'] for r in sel if r['shape'] == s]) for s in shapes]):.4f} | "
                     f"{cv[worst]:.2f} ({worst}) | {sum(c <= 0.15 for c in cv.values())}/{len(shapes)} | "
                     f"{stability.min():.2f} | {int(np.sum(stability == 1.0))}/{len(sel)} | "
                     f"{np.median([r['time'] for r in sel]):.2f} |")
        within = sum(c <= 0.15 for c in cv.values())
        met = within == len(shapes) and stability.min() == 1.0
        verdicts.append(f"{name} {'meets' if met else 'misses'} it ({within}/{len(shapes)} shapes, "
                        f"lowest S {stability.min():.2f})")
    return lines + ["", "Target (issue 16): E_traj's std/mean over seeds <= 0.15 on every shape, and "
                    "stability 1 on every fit. " + "; ".join(verdicts) + "."]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", nargs="*", default=list(SHAPES))
    parser.add_argument("--all-shapes", action="store_true",
                        help="the 26 single-pattern LASA shapes instead of --shapes")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--configs", nargs="*", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--jobs", type=int, default=2, help="processes (at most 2)")
    parser.add_argument("--page", default=PAGE,
                        help="write docs/results/<page>.md (the reading below the tables only on the default)")
    args = parser.parse_args(argv)
    shapes = LASA_SINGLE_SHAPES if args.all_shapes else args.shapes
    jobs = [(shape, seed, name) for shape in shapes for name in args.configs
            for seed in range(args.seeds)]
    rows = []
    with multiprocessing.get_context("fork").Pool(max(1, min(args.jobs, 2))) as pool:
        for row in pool.imap_unordered(run, jobs):  # a run cut short resumes from the cache
            rows.append(row)
            print(f"{len(rows)}/{len(jobs)} {row['shape']} seed {row['seed']} {row['config']}", flush=True)
    command = ("python experiments/tab3_2_seed_spread.py "
               + ("--all-shapes " if args.all_shapes else
                  "" if args.shapes == list(SHAPES) else f"--shapes {' '.join(args.shapes)} ")
               + f"--seeds {args.seeds}"
               + ("" if args.configs == list(CONFIGS) else " --configs " + " ".join(f"'{c}'" for c in args.configs))
               + ("" if args.jobs == 2 else f" --jobs {args.jobs}")
               + ("" if args.page == PAGE else f" --page {args.page}"))
    title = ("spread over seeds on all 26 single-pattern shapes" if args.all_shapes
             else "spread over seeds, and what moves it")
    lines = [f"# Tab. 3.2, L_ELM: {title} (issue 16)", "",
             shell(command) + f", {len(shapes)} shapes; times are wall-clock, {min(max(args.jobs, 1), 2)} "
             "fit(s) at once. All "
             "configurations in the same run, seeds 0 .. N-1; mean ± std over seeds. E_traj, "
             "E_rev: reproductions over the whole horizon (Sec. 3.5; the default); 'stop rule': "
             "the same fits, reproductions stopped by Alg. 4.3 (below 1 mm/s after 40 steps). "
             "Length: reproduction path length / demo path length (mean over the demos); "
             "S: the model's own stability check; t: the fit (NiVF's train_seconds_, redraws "
             "included, without the ex-post verification).", "",
             *_summary(rows, shapes, args.configs), "", "## Per shape", "",
             "| shape | configuration | E_traj | std/mean | E_rev | E_traj stop rule | std/mean | "
             "E_rev stop rule | length stop rule | min S | t [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for shape in shapes:
        for name in args.configs:
            sel = [r for r in rows if r["shape"] == shape and r["config"] == name]
            e, es = (np.array([r[k] for r in sel]) for k in ("e_traj", "e_traj_stop"))
            lines.append(
                f"| {shape} | {name} | {_cell(e)} | {e.std() / e.mean():.2f} | "
                f"{_cell([r['e_rev'] for r in sel])} | {_cell(es)} | {es.std() / es.mean():.2f} | "
                f"{_cell([r['e_rev_stop'] for r in sel])} | {_cell([r['length_stop'] for r in sel], 2)} | "
                f"{min(r['stability'] for r in sel):.2f} | {_cell([r['time'] for r in sel], 1)} |")
    lines += ["", "## Per seed (E_traj / E_rev, whole horizon)", "",
              "| shape | configuration | " + " | ".join(str(s) for s in range(args.seeds)) + " |",
              "|---|---|" + "---|" * args.seeds]
    for shape in shapes:
        for name in args.configs:
            sel = sorted((r for r in rows if r["shape"] == shape and r["config"] == name),
                         key=lambda r: r["seed"])
            lines.append(f"| {shape} | {name} | "
                         + " | ".join(f"{r['e_traj']:.4f} / {r['e_rev']:.3f}" for r in sel) + " |")
    write(args.page, lines + (["", *READING] if args.page == PAGE else []))
    return 0


READING = [
    "## Reading",
    "",
    "- The ensemble candidate (`ELMCandidate(n_members=K)`: the mean of K candidates, each "
    "learned by Alg. 3.2 from its own draw; Eq. 3.19 is linear in L, so the mean is again a "
    "candidate, one network of K x 100 neurons) with NiVF's defaults otherwise (the outlier "
    "redraw on, as 'one network', the default when this was written): K = 3 brings std/mean of E_traj to 0.03-0.13 on all six "
    "shapes (BendedLine 0.21 -> 0.13, DoubleBendedLine 0.22 -> 0.07, heee 0.15 -> 0.08, "
    "LShape 0.15 -> 0.03) at the same or lower means (mean over the six 0.0218 -> 0.0214), "
    "stability 1.0 on every fit, and 1.45 times the median fit time here. Over all 26 "
    "single-pattern shapes (docs/results/tab3_2_ensemble_all.md, same script, `--all-shapes`, "
    "same cache): mean E_traj 0.0142 -> 0.0141, shapes with std/mean <= 0.15 23 -> 26 (worst "
    "0.13, BendedLine), 260/260 fits with S = 1, median fit 1.63 -> 2.71 s (1.66 times; this "
    "machine fits 3 to 4 times slower than the one of nivf_speed.md, whose median is 0.51 s: "
    "a lone Angle fit takes 1.2 s here against 0.36 s in performance.md). Of the extra time "
    "on Angle (1.2 -> 2.3 s), 0.3 s are the two more candidate fits and 0.8 s the field's "
    "sampling, which evaluates the gradient of a 300-neuron candidate on every round's "
    "5000 candidates.",
    "- What the average does: it removes the worst candidate draws and the best alike. heee: "
    "E_traj 0.023-0.030 over the seeds against 0.020-0.033 with one candidate; "
    "DoubleBendedLine: the seed that left all demos (9: 0.055) gives 0.035; BendedLine "
    "still has two kinds of draws (seeds 3, 5, 7 cut to the target, E_rev 0.15-0.17), "
    "fewer apart in E_traj. K = 2 is not enough: DoubleBendedLine 0.26 (seed 9 keeps 0.059), "
    "BendedLine 0.16. Three members of 50 neurons (fit time as one of 100 here) are "
    "narrow on the six shapes (0.03-0.09) but less able: BendedLine cuts to the target for "
    "every seed (E_rev 0.132 against 0.090), heee skips parts (E_rev 0.036 against 0.030), "
    "and over 26 shapes the mean rises to 0.0149 with GShape at std/mean 0.29 (seeds 0-2 "
    "at 0.025-0.030 against 0.012).",
    "- The rest of this reading is the previous study on this page (`--configs 'no redraw' "
    "'L_ELM targets=velocity' 'L_ELM of seed 0'`, all with the outlier redraw off; those "
    "rows are not in this run's tables).",
    "- Rows 'L_ELM of seed 0' take seed 0's candidate for every seed and draw only the "
    "field (its hidden layer and constraint samples) anew: E_traj's std/mean falls to "
    "0.02-0.11 on every shape here (BendedLine 0.20 -> 0.04, DoubleBendedLine 0.23 -> 0.02, "
    "heee 0.15 -> 0.09, LShape 0.25 -> 0.04). Most of the spread over seeds is the "
    "candidate's draw (L_ELM's random network, Alg. 3.2), not the field's; a fixed "
    "candidate is no remedy (which one is fixed decides the level: heee with seed 4's "
    "candidate gives 0.029-0.034 for every field draw, with seed 0's 0.020-0.025).",
    "- What the candidate's draw decides differs by shape. heee: where the reproductions "
    "round the big lower loop, some candidates' level sets push them inside it (E_traj "
    "0.029-0.033 against 0.020-0.022, every demo alike); the candidate's violation M on "
    "the demos (0.03-0.07) does not tell the good draws from the bad (correlation with "
    "E_traj -0.01 over 10 seeds), nor does its fit to the demo directions. BendedLine: "
    "the demos first move almost straight away from the target (cosine of x and v 0.97 on "
    "the violated samples, 42 % of the samples move outward), against condition (d) of "
    "Eq. 3.19 (L grows along every ray), which every candidate must meet; M stays at "
    "0.23-0.27 whatever the draw, and about one draw in three lets the reproductions cut "
    "straight to the target (E_rev 0.17 against 0.04-0.10; seeds 3, 7, 9), which scores "
    "lower forward: the spread is two kinds of draws. DoubleBendedLine: the same conflict "
    "for every draw (E_rev 4 times E_traj), and one seed (9) whose field and candidate "
    "together leave all demos (E_traj 0.055; its candidate with other fields gives "
    "0.030-0.037).",
    "- Eq. 3.18 as printed (targets=velocity: the samples weigh by their speed, so the "
    "slow starts count less) narrows BendedLine (0.20 -> 0.18) and DoubleBendedLine "
    "(0.23 -> 0.15) but widens Leaf_2 (0.18 -> 0.55) and Khamesh (0.05 -> 0.30, mean "
    "0.015 -> 0.050); the default stays 'direction' (`ELMCandidate(targets=...)`).",
    "- Tried beside this page, 8-10 seeds each (not tabulated): a candidate of 300 "
    "neurons (DoubleBendedLine std/mean 0.005, heee 0.19, fits 3-4 times slower); "
    "candidate input scaling 2 (heee 0.09, but E_rev 0.030 -> 0.056: the reproductions "
    "skip parts); candidate epsilon 1e-4 (heee 0.11, E_rev 0.070); regression targets "
    "with their outward part removed (condition (d)'s direction): BendedLine M 0.25 -> "
    "0.26, no gain; keeping the best of 3 draws by the geometric mean of E_traj both ways "
    "when M > 0.02 (heee 0.16, BendedLine 0.17, 3 fits each, and slow: the selection "
    "picks shortcuts as often as not).",
    "- The stop rule was the largest source of spread where the demos start at rest or "
    "move against the candidate (stop-rule columns: BendedLine 0.48, DoubleBendedLine "
    "0.70): there the field is slow near the starts, and whether a run stops after 40 "
    "steps or runs on depends on the draw; over the whole horizon (the default) those runs "
    "reach the target and are charged for the path they take.",
    "- Leaf_2 and LShape: one demo left by an otherwise good draw (Leaf_2 seed 1: demo 3 "
    "starts slowly against the candidate; LShape seed 4: demo 3 leaves the others "
    "mid-way). NiVF redoes such a fit once (`outlier_ratio=5`, the default; these rows "
    "switch it off): nivf_speed.md, std/mean LShape 0.25 -> 0.07, Leaf_2 0.18 -> 0.08. "
    "The previous version of this page (same code for these rows) found no field parameter "
    "that removes the spread: lyapunov_margin=0.05 (Leaf_2 std/mean 1.11), epsilon 1e-5 "
    "or 1e-3 and 200 hidden neurons trade one shape's spread for another's.",
]


if __name__ == "__main__":
    raise SystemExit(main())
