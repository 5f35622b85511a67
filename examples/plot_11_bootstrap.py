"""
Bootstrapping a library from one straight primitive
===================================================

The text's cycle of Fig. 8.1 (``CYCLES["thesis"]``; the default compact cycle keeps instead
the primitives that a decomposition at a budget of via points uses most): decompose the
demonstration with the current library, cut it
into chunks at the segmentation points, and let each chunk either refine the
primitive it resembles (R^2 of Eq. 8.1 at least ``theta``, OS-ELM update of Eq.
8.4-8.5) or become a new primitive (Eq. 8.2-8.3); primitives that are not used lose
life and are deleted (Sec. 8.2.3). Here on the three parabolas of Fig. 8.3, 20
iterations: the library grows, then the decomposition needs fewer, better primitives.
"""

import matplotlib.pyplot as plt

from mplearn.bootstrap import CYCLES, Bootstrapper, plot_learning_curves, three_parabolas
from mplearn.decompose import plot_decomposition, plot_library

toy = three_parabolas()
model = Bootstrapper(iterations=20, random_state=0, **CYCLES["thesis"]).fit(toy)
result = model.result_
print(f"{len(result.library)} primitives learned, final RMSE {result.history[-1]['rmse']:.3g} (units of the chord)")

fig = plt.figure(figsize=(11, 6.4))
grid = fig.add_gridspec(2, 2)
ax_decomposition = fig.add_subplot(grid[0, 0])
plot_decomposition(result.decompositions[0], toy.x, ax=ax_decomposition,
                   title=f"after 20 iterations: {result.decompositions[0].n_segments} segments")
ax_decomposition.set(xlabel="x (unitless)", ylabel="y (unitless)")
ax_decomposition.legend(fontsize=7)
counts, rmse = fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
plot_learning_curves([result.history], axes=(counts, rmse), title="learning curves (one trial)")
plot_library(result.library.snapshot(), ax=fig.add_subplot(grid[0, 1]), columns=5,
             title=f"the learned library ({len(result.library)} primitives, normalised)")
fig.tight_layout()
