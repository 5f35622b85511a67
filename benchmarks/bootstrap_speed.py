"""Speed of the main job (Ch. 8, issue 30): ``mplearn bootstrap`` on the eight training words.

Measures, in one run on this machine (a plain shell; the fits limit BLAS themselves):

1. the default cycle (compact) with ``--iterations 100`` on the eight words of ``make demo``
   (at most 100 iterations: it stops once its training objective stalls), in this process,
   with the share spent in decompositions; target: at most 120 s on 2 cores;
2. the previous default (``CYCLES["payoff"]``, the grow cycle) on the same words for
   ``--baseline-iterations`` iterations, the baseline of the ratio per iteration;
3. one compact run with its decompositions on a Dask ``LocalCluster`` of 2 worker
   processes (``--scheduler``), against the same run here.

Run: ``python benchmarks/bootstrap_speed.py [--iterations 100] [--baseline-iterations 20]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from mplearn.bootstrap import CYCLES, Bootstrapper
from mplearn.data import load
from mplearn.demo import TRAIN_WORDS

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _jobs import timed_decompositions


def timed(model, words) -> tuple[float, float]:
    with timed_decompositions() as spent:
        started = time.perf_counter()
        model.fit(words)
        return time.perf_counter() - started, spent["decompose"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--baseline-iterations", type=int, default=20)
    args = parser.parse_args()
    words = [load(f"words:{word}")[0] for word in TRAIN_WORDS]
    threads = os.environ.get("OPENBLAS_NUM_THREADS")
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start, "
          f"{'OPENBLAS_NUM_THREADS=' + threads if threads else 'a plain shell (no thread variable)'}; "
          f"training words: {', '.join(TRAIN_WORDS)}")

    model = Bootstrapper(args.iterations, random_state=0)
    total, decomposing = timed(model, words)
    g = len(model.history_)
    print(f"compact cycle (default), --iterations {args.iterations}: {total:.1f} s for the {g} iterations it ran "
          f"({total / g:.2f} s each; target <= 120 s: {'met' if total <= 120 else 'MISSED'}); decompositions "
          f"{decomposing / total:.0%} of it; {len(model.library_)} primitives")

    baseline = Bootstrapper(args.baseline_iterations, random_state=0, **CYCLES["payoff"])
    base_total, _ = timed(baseline, words)
    per = base_total / args.baseline_iterations
    print(f"previous default (payoff, grow cycle), {args.baseline_iterations} iterations: {base_total:.1f} s "
          f"({per:.2f} s each, {len(baseline.library_)} primitives); compact / payoff per iteration "
          f"{total / g / per:.2f}; a 100-iteration payoff run at this rate: about {100 * per:.0f} s")

    try:
        from dask.distributed import LocalCluster
    except ImportError:
        print("dask.distributed not installed: no cluster run")
        return
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        on_cluster = Bootstrapper(args.iterations, random_state=0)
        started = time.perf_counter()
        on_cluster.fit(words, scheduler=cluster.scheduler_address)
        seconds = time.perf_counter() - started
    same = on_cluster.library_.ids == model.library_.ids
    print(f"the same run with its decompositions on a LocalCluster of 2 worker processes: {seconds:.1f} s "
          f"({len(on_cluster.history_)} iterations; {seconds / total:.2f}x the in-process run; same library: {same})")


if __name__ == "__main__":
    main()
