"""Bootstrapping a primitive library from complex trajectories (Ch. 8).

Starting from one straight primitive (a DMP with ``f = 0``), the cycle of Fig. 8.1
decomposes the demonstrations with the library (Ch. 7), cuts them into ``N = 2J - 1``
chunks (every segment and every consecutive pair, Sec. 8.2.1) and groups the chunks by
the R^2 path similarity of Eq. (8.1). The default, compact cycle
(:mod:`mplearn.bootstrap._select`) makes each group a candidate DMP (Eq. 8.2-8.3) and
keeps the ``N`` primitives that a least-PMSE decomposition at a via-point budget uses
most; the text's grow cycle (``CYCLES["thesis"]``) refines the most similar primitive by
OS-ELM (Eq. 8.4-8.5) and deletes primitives whose life counter drops below one
(Sec. 8.2.3). Every learned library is judged beside the hand-made sets and beside the
libraries without a cycle (:func:`one_pass_library`) of its size.

>>> from mplearn.data import load
>>> from mplearn.bootstrap import bootstrap
>>> result = bootstrap(load("words:Hello")[0], iterations=30, random_state=0)  # doctest: +SKIP
>>> result.history[-1]["rmse"], len(result.library)                           # doctest: +SKIP
"""

from mplearn.bootstrap._baselines import one_pass_library, random_cut_library, same_size_one_pass
from mplearn.bootstrap._chunks import (
                                       CHUNK_SOURCES,
                                       chunk_trajectory,
                                       demonstrated_pieces,
                                       generate_chunks,
                                       reproduced_pieces,
)
from mplearn.bootstrap._compare import STATIC_LIBRARIES, compare_with_static, compare_words, group_totals
from mplearn.bootstrap._cycle import (
                                       CYCLES,
                                       STOP_RULES,
                                       STRATEGIES,
                                       TAB_8_1,
                                       Bootstrapper,
                                       BootstrapResult,
                                       bootstrap,
                                       margin_decomposer,
)
from mplearn.bootstrap._plot import plot_learning_curves
from mplearn.bootstrap._polish import polish
from mplearn.bootstrap._similarity import assign_chunks, path_r2, r2_scores
from mplearn.bootstrap._state import STRAIGHT, BootstrapLibrary, PrimitiveState
from mplearn.bootstrap._toy import three_parabolas
from mplearn.bootstrap._trials import HISTORY_KEYS, held_histories, run_trials, trial_history, trial_summary
from mplearn.bootstrap._variants import AMARSI_RECIPES, amarsi_demonstrations, vary_handwriting

__all__ = ["one_pass_library", "random_cut_library", "same_size_one_pass", "group_totals", "STRATEGIES",
           "CHUNK_SOURCES", "CYCLES", "STATIC_LIBRARIES", "compare_with_static", "compare_words", "STOP_RULES", "STRAIGHT", "TAB_8_1", "polish", "BootstrapLibrary", "BootstrapResult", "Bootstrapper",
           "PrimitiveState", "assign_chunks", "bootstrap", "chunk_trajectory", "demonstrated_pieces", "generate_chunks",
           "path_r2", "r2_scores", "reproduced_pieces", "run_trials", "three_parabolas", "AMARSI_RECIPES", "amarsi_demonstrations", "vary_handwriting", "plot_learning_curves",
           "margin_decomposer", "HISTORY_KEYS", "held_histories", "trial_history", "trial_summary"]
