"""Tab. 6.1: when the primitive passes the via point, per noise level and encoding.

Single via-point task of Sec. 6.3.2 (see ``fig6_5_6_single_via_point.py``), 1000 epochs x
10 roll-outs, five seeds per cell. The "estimated" via point is the sample of the
noise-free primitive closest to B; its time over the duration is reported as mean +- std
over the seeds (the initial strokes and the minimum-jerk baseline pass B at 0.5). Writes
``docs/results/tab6_1_via_timing.md``. ``MPLEARN_QUICK=1``: 100 epochs, two seeds.
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from _fig6 import NOISE_LEVELS, TASK, quick, write
from mplearn.coarticulation import Coarticulation

EPOCHS = 100 if quick() else 1000
SEEDS = range(2 if quick() else 5)
THESIS = {"elm": ("0.45 +- 0.004", "", "", ""),  # the thesis's table lost the other ELM cells
          "gbf": ("0.43 +- 0.053", "0.35 +- 0.006", "0.35 +- 0.006", "0.36 +- 0.006")}


def main():
    cells, r2 = {}, {}
    with threadpool_limits(1, user_api="blas"):
        for encoding in ("elm", "gbf"):
            for sigma in NOISE_LEVELS:
                timing, fit = [], []
                for seed in SEEDS:
                    model = Coarticulation(encoding, noise=sigma, n_epochs=EPOCHS, random_state=seed).fit(TASK)
                    timing.append(model.history_[-1]["via_timing"][0])
                    fit.append(model.history_[-1]["r2_min_jerk"])
                cells[encoding, sigma], r2[encoding, sigma] = np.array(timing), np.array(fit)
                print(encoding, sigma, timing, flush=True)
    lines = ["# Tab. 6.1: when the via point is passed (fraction of the duration)", "",
             f"Made by `experiments/tab6_1_via_timing.py`: single via-point task, {EPOCHS} epochs x 10",
             f"roll-outs, seeds {list(SEEDS)}, harvest = 'rollout'; time of the sample of the noise-free",
             "primitive closest to B, mean +- std over the seeds. Initial timing 0.5.", "",
             "| model | " + " | ".join(f"sigma = {s}" for s in NOISE_LEVELS) + " |",
             "|---|" + "---|" * len(NOISE_LEVELS)]
    for encoding in ("elm", "gbf"):
        lines.append(f"| DMP + {encoding.upper()} (ours) | " + " | ".join(
            f"{cells[encoding, s].mean():.3f} +- {cells[encoding, s].std():.3f}" for s in NOISE_LEVELS) + " |")
        lines.append(f"| DMP + {encoding.upper()} (thesis) | " + " | ".join(v or "n/a" for v in THESIS[encoding]) + " |")
    lines += ["", "R^2 to the minimum-jerk trajectory at the end of the same runs (mean +- std):", "",
              "| model | " + " | ".join(f"sigma = {s}" for s in NOISE_LEVELS) + " |",
              "|---|" + "---|" * len(NOISE_LEVELS)]
    for encoding in ("elm", "gbf"):
        lines.append(f"| DMP + {encoding.upper()} | " + " | ".join(
            f"{r2[encoding, s].mean():.4f} +- {r2[encoding, s].std():.4f}" for s in NOISE_LEVELS) + " |")
    write("tab6_1_via_timing", lines + ["", *COMMENT])


COMMENT = [
    'Beside the thesis: as there, the GBF primitive passes the via point earlier than the ELM one',
    'at every noise level, and the timing hardly depends on the seed. The values differ: our ELM',
    "passes B late (0.55-0.65 instead of 0.45), our GBF at 0.44-0.55 instead of 0.35. The thesis's",
    'table lost three of its four ELM cells. The expected-cost loop (the extension) passes B at about',
    'half the duration with either encoding, because its cost asks for B at t = 0.5 (via timing in',
    '[fig6_9](fig6_9_expected_cost.md)): there the earlier GBF of the thesis does not appear.',
]

if __name__ == "__main__":
    main()
