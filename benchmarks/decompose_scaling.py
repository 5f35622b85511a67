"""How the decomposition time (Ch. 7) grows with trajectory length and library size.

Measures, in one run and on this machine:

1. ``words:Amarsi`` with ``mjm51`` end to end (library built, decomposition), the
   target being at most 1 s on 2 cores;
2. longer trajectories: the word repeated 1, 2, 4, 8 times (more features, so more
   segments and iterations), and the same word sampled more finely (same features,
   more samples);
3. larger libraries: minimum-jerk grids of 7 to 255 primitives on ``words:Amarsi``.

For each sweep it prints the median time of ``--repeats`` runs and the exponent ``b``
of a least-squares fit ``time ~ size^b`` on log-log axes. Run:
``python benchmarks/decompose_scaling.py [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mplearn.data import load
from mplearn.decompose import Decomposer, PrimitiveLibrary, minimum_jerk_curve, mjm51
from mplearn.trajectory import arc_length_path


def timed(function, repeats: int):
    times, result = [], None
    for _ in range(repeats):
        started = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - started)
    return float(np.median(times)), result


def exponent(sizes, times) -> float:
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def grid_library(n_curves: int) -> PrimitiveLibrary:
    """The line and ``n_curves - 1`` minimum-jerk curves on a grid of via points."""
    pairs = (n_curves - 1) // 2
    n_a = max(1, int(round(np.sqrt(pairs / 2))))
    n_h = int(np.ceil(pairs / n_a))
    library = PrimitiveLibrary(precision=100, name=f"grid{n_curves}")
    library.add(minimum_jerk_curve(0.5, 0.0), "line")
    via = [(a, h) for h in np.linspace(0.04, 0.6, n_h) for a in np.linspace(0.2, 0.8, n_a)][:pairs]
    for a, h in via:
        for sign in (1, -1):
            library.add(minimum_jerk_curve(a, sign * h), f"a{a:.3f}_h{sign * h:+.3f}")
    return library


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    amarsi = load("words:Amarsi")[0]

    total, result = timed(lambda: Decomposer(mjm51()).fit(amarsi).result_, args.repeats)
    print(f"words:Amarsi with mjm51: {total * 1000:.0f} ms end to end (library included), "
          f"{result.seconds * 1000:.0f} ms in the algorithm; {result.n_segments} segments, "
          f"{result.iterations} iterations; target <= 1000 ms -> "
          f"{'met' if total <= 1.0 else 'MISSED'}")

    library = mjm51()
    library.stacked(100), library.reach_envelope()          # built once, outside the timing
    print("\ntrajectory length (the word repeated; mjm51):")
    print(f"{'word':>26} {'n_steps':>8} {'segments':>9} {'iter':>5} {'ms':>8} {'ms/iter':>8}")
    sizes, times = [], []
    for repeat in (1, 2, 4, 8):
        demo = load("words:" + "Amarsi" * repeat)[0]
        seconds, result = timed(lambda: Decomposer(library).fit(demo).result_, args.repeats)
        sizes.append(demo.n_steps)
        times.append(seconds)
        print(f"{'Amarsi x ' + str(repeat):>26} {demo.n_steps:>8} {result.n_segments:>9} "
              f"{result.iterations:>5} {seconds * 1000:>8.1f} {seconds * 1000 / max(result.iterations, 1):>8.2f}")
    print(f"  time ~ n_steps^{exponent(sizes, times):.2f}")

    print("\nsampling density (the same word, more samples; mjm51):")
    print(f"{'n_steps':>8} {'segments':>9} {'iter':>5} {'ms':>8}")
    sizes, times = [], []
    for n in (500, 1000, 2000, 4000, 8000):
        x = arc_length_path(amarsi.x, n)
        seconds, result = timed(lambda: Decomposer(library).fit(x).result_, args.repeats)
        sizes.append(n)
        times.append(seconds)
        print(f"{n:>8} {result.n_segments:>9} {result.iterations:>5} {seconds * 1000:>8.1f}")
    print(f"  time ~ n_steps^{exponent(sizes, times):.2f}")

    print("\nlibrary size (words:Amarsi, p = 100):")
    print(f"{'primitives':>10} {'segments':>9} {'iter':>5} {'ms':>8} {'ms/iter':>8}")
    sizes, times, per_iteration = [], [], []
    for n_curves in (7, 15, 31, 63, 127, 255):
        grid = grid_library(n_curves)
        grid.stacked(100), grid.reach_envelope()
        seconds, result = timed(lambda: Decomposer(grid).fit(amarsi).result_, args.repeats)
        sizes.append(len(grid))
        times.append(seconds)
        per_iteration.append(seconds / max(result.iterations, 1))
        print(f"{len(grid):>10} {result.n_segments:>9} {result.iterations:>5} {seconds * 1000:>8.1f} "
              f"{per_iteration[-1] * 1000:>8.2f}")
    print(f"  time ~ K^{exponent(sizes, times):.2f}; time per iteration ~ K^"
          f"{exponent(sizes, per_iteration):.2f}")


if __name__ == "__main__":
    main()
