"""Speed of the co-articulation loops: 100 epochs x 10 roll-outs, vectorised vs one roll-out at a time.

The expected-cost loop (``ExpectedCostRefinement``) is timed beside it: 100 epochs x 10
candidate read-outs x 10 noisy roll-outs each, all of an epoch's 100 roll-outs in one
batch. Each loop runs at its own default noise.

Both variants run the same loop (same seed, same maths); the looped one integrates the
M roll-outs of an epoch one after another instead of as one batch. Runs in the default
environment (the loop's fit and roll-outs limit BLAS to one thread themselves). Prints seconds (best of three) and ratios
measured side by side in one run.
"""

from __future__ import annotations

import time

import numpy as np

from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement, noisy_rollouts

TASK = [[-1.0, 0.0], [0.6510, -0.4276], [0.0, 0.0]]


class Looped(Coarticulation):
    def _rollouts(self, theta, n_rollouts, random_state=None):
        rng = self._rng if random_state is None else random_state
        parts = [noisy_rollouts(self.features_, self.coef_, self.points_[0], self.points_[-1], theta, 1,
                                n_steps=self.n_steps, duration=self.duration, stiffness=self.stiffness,
                                random_state=rng) for _ in range(n_rollouts)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts], axis=1)


def best(cls, encoding, repeats=3):
    times = []
    for _ in range(repeats):
        clock = time.perf_counter()
        model = cls(encoding, n_epochs=100, n_rollouts=10, random_state=0).fit(TASK)  # each loop's default noise
        times.append(time.perf_counter() - clock)
    return min(times), model.history_[-1]["r2_min_jerk"]


def main():
    print("| encoding | text loop, vectorised (s) | looped (s) | ratio | R^2 | expected loop (s) | R^2 |")
    print("|---|---|---|---|---|---|---|")
    for encoding in ("elm", "gbf"):
        fast, r2 = best(Coarticulation, encoding)
        slow, _ = best(Looped, encoding)
        search, r2_search = best(ExpectedCostRefinement, encoding)
        print(f"| {encoding} | {fast:.3f} | {slow:.3f} | {slow / fast:.1f} | {r2:.4f} | {search:.3f} | "
              f"{r2_search:.4f} |")


if __name__ == "__main__":
    main()
