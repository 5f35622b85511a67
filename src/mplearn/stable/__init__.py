"""Stable vector fields (Ch. 3): NiVF, Lyapunov candidates, constraint sampling, checks, measures."""

from mplearn.stable._candidates import (
                                        ELMCandidate,
                                        FixedCandidate,
                                        PQuadraticCandidate,
                                        QuadraticCandidate,
                                        lyapunov_learner,
)
from mplearn.stable._control import Rollout, controlled_velocity, rollout
from mplearn.stable._lyapunov import ELMLyapunov, QuadraticLyapunov, fit_pquadratic, learn_elm_lyapunov, violation
from mplearn.stable._measures import (
                                        evaluate_field,
                                        integrate_field,
                                        lyapunov_violation,
                                        reproduce,
                                        simulation_settings,
                                        stability_ratio,
                                        training_rmse,
                                        trajectory_error,
                                        velocity_error,
)
from mplearn.stable._nivf import LYAPUNOV_CANDIDATES, NiVF, UnstableModelError
from mplearn.stable._verify import convergence_share, verify_field
from mplearn.stable._workspace import Box, lies_flat, relative_spread, workspace_box

__all__ = ["Box", "ELMCandidate", "ELMLyapunov", "FixedCandidate",
           "LYAPUNOV_CANDIDATES", "NiVF", "PQuadraticCandidate", "QuadraticCandidate",
           "QuadraticLyapunov", "Rollout", "UnstableModelError",
           "controlled_velocity", "convergence_share", "evaluate_field",
           "fit_pquadratic", "integrate_field", "learn_elm_lyapunov", "lies_flat", "lyapunov_learner", "lyapunov_violation",
           "relative_spread", "reproduce", "rollout", "simulation_settings", "stability_ratio",
           "training_rmse", "trajectory_error", "velocity_error", "verify_field", "violation",
           "workspace_box"]
