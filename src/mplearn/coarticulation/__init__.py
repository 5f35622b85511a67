"""Creation and refinement of movement primitives by co-articulation (Ch. 6).

A DMP (Park's system, ``K = 7``) learned from straight strokes through via points is
refined on its own roll-outs, which are perturbed by signal-dependent noise on the
hidden states (Eq. 6.4): the semi-supervised loop of Fig. 6.2. The thesis reports that
with the global ELM encoding (Eq. 6.2-6.3) the primitive co-articulates the strokes into
one smooth motion close to the minimum-jerk trajectory (Eq. 6.5, R^2 up to 0.98) and
with the local GBF encoding (Eq. 6.1) it does not. Measured with this implementation
(``docs/results/fig6_6_learning_curves.md``): the roll-outs' spread and the distance to
the goal shrink as in the thesis, but R^2 to the minimum-jerk trajectory stays near that
of the initial fit (ELM 0.84-0.96, GBF 0.94-0.96 after 10 000 epochs).
"""

from mplearn.coarticulation._encoding import (ENCODINGS, REGULARISATION, elm_encoding, gbf_encoding,
                                              make_encoding)
from mplearn.coarticulation._loop import (HARVESTS, Coarticulation, forcing_targets, integrate_forcing,
                                          noisy_rollouts)
from mplearn.coarticulation._measures import r2_score, target_distance, via_timing
from mplearn.coarticulation._noise import noise_scale, signal_dependent_noise
from mplearn.coarticulation._search import LOOPS, NOISE_MODELS, ExpectedCostRefinement, task_cost

__all__ = ["Coarticulation", "ENCODINGS", "ExpectedCostRefinement", "HARVESTS", "LOOPS", "NOISE_MODELS", "REGULARISATION", "elm_encoding",
           "forcing_targets", "gbf_encoding", "make_encoding", "noise_scale", "noisy_rollouts",
           "r2_score", "signal_dependent_noise", "target_distance", "task_cost", "via_timing",
           "integrate_forcing"]
