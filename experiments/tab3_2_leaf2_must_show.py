"""Issue 16's "must show": ``mplearn nivf fit --data lasa:Leaf_2 --lyapunov elm --seed S --json``
for S = 0 .. 9, with E_traj's std over the seeds within 15 % of its mean.

Runs the CLI as a user would (one process per seed) and tabulates what each prints:
E_traj (Eq. 3.22, reproduction -> demonstration, reproductions over the whole horizon),
its reverse, the stability ratio, the model's own verdict, the fit time and the draws
NiVF needed (``sampling.attempts``: a draw that fails its check or leaves one demo is
redone). Run in a plain shell::

    python experiments/tab3_2_leaf2_must_show.py   # writes docs/results/tab3_2_leaf2_must_show.md
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from _nivf_common import shell
from _results import write

SEEDS = range(10)
COMMAND = "mplearn nivf fit --data lasa:Leaf_2 --lyapunov elm --seed {seed} --json"
SPREAD_TARGET = 0.15


def fit(seed: int) -> dict:
    """The CLI's JSON object for one seed."""
    cli = Path(sys.executable).with_name("mplearn")
    args = COMMAND.format(seed=seed).split()[1:]
    done = subprocess.run([str(cli), *args], capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def main() -> None:
    rows = {seed: fit(seed) for seed in SEEDS}
    e = np.array([rows[s]["e_traj"] for s in SEEDS])
    spread = float(e.std() / e.mean())
    lines = ["# Must show (issue 16): `mplearn nivf fit` on Leaf_2 with L_ELM, seeds 0-9", "",
             shell("python experiments/tab3_2_leaf2_must_show.py") + f"; each row is `{COMMAND}`, "
             "its JSON as printed. E_traj: Eq. 3.22 (reproduction -> demonstration, reproductions "
             "over the whole horizon); E_rev: demonstration -> reproduction; S: stability ratio (100 "
             "random starts in Omega); draws: fits NiVF made (a draw that fails its own check or "
             "leaves one demo is redone); t: fit seconds on the shared machine.", "",
             "| seed | E_traj | E_rev | S | stable | draws | t [s] |", "|---|---|---|---|---|---|---|"]
    for s in SEEDS:
        r = rows[s]
        lines.append(f"| {s} | {r['e_traj']:.4f} | {r['e_traj_reverse']:.4f} | {r['stability_ratio']:.2f} | "
                     f"{r['stable']} | {r['sampling']['attempts']} | {r['train_seconds']:.2f} |")
    lines += ["", "| check | measured | target | met |", "|---|---|---|---|",
              f"| E_traj over seeds | {e.mean():.4f} ± {e.std():.4f} (min {e.min():.4f}, max {e.max():.4f}) | "
              f"- | - |",
              f"| std / mean of E_traj | {spread:.3f} | <= {SPREAD_TARGET} | "
              f"{'yes' if spread <= SPREAD_TARGET else 'NO'} |",
              f"| stability ratio, every seed | {min(rows[s]['stability_ratio'] for s in SEEDS):.2f} (min) | 1 | "
              f"{'yes' if all(rows[s]['stability_ratio'] == 1 for s in SEEDS) else 'NO'} |",
              "", "Thesis, Tab. 3.2: L_ELM over the LASA set, 10 initialisations per shape, E_traj "
              ".0145 ± .0004 (Leaf_2 is not detailed there)."]
    write("tab3_2_leaf2_must_show", lines)


if __name__ == "__main__":
    main()
