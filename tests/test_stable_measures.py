import numpy as np
import pytest

from mplearn import Trajectory
from mplearn.data import load
from mplearn.stable import (
    integrate_field,
    lyapunov_violation,
    stability_ratio,
    training_rmse,
    trajectory_error,
    velocity_error,
)


def straight_demos():
    t = np.linspace(0, 1, 50)
    return [Trajectory(t, np.outer(1 - t, start), v=np.outer(-np.ones(50), start))
            for start in ([10.0, 0.0], [0.0, 20.0])]


def test_velocity_error_is_zero_for_the_data_and_two_for_reversed_velocities():
    demos = straight_demos()
    lookup = lambda sign: (lambda x: sign * np.vstack([d.v for d in demos]))
    assert velocity_error(lookup(1.0), demos) == pytest.approx(0.0, abs=1e-6)
    # opposite direction: r (1 - (-1))^2 + q |2v|^2/|v|^2 = 4 (r + q) = 4
    assert velocity_error(lookup(-1.0), demos) == pytest.approx(2.0, rel=1e-6)
    assert training_rmse(lookup(1.0), demos) == pytest.approx(0.0)


def test_trajectory_error_measures_distance_relative_to_demo_length():
    demos = straight_demos()
    same = [demo.x for demo in demos]
    assert trajectory_error(same, demos) == pytest.approx(0.0, abs=1e-12)
    shifted = [demo.x + [0.0, 0.0] + np.array([0.0, 1.0]) * (i == 0) + np.array([1.0, 0.0]) * (i == 1)
               for i, demo in enumerate(demos)]
    assert trajectory_error(shifted, demos) == pytest.approx(1.0 / 15.0, rel=1e-6)
    with pytest.raises(ValueError, match="reproductions for 2 demos"):
        trajectory_error(same[:1], demos)


def test_trajectory_error_both_ways_charges_a_skipped_part_only_in_reverse():
    demos = straight_demos()
    half = [demo.x[25:] for demo in demos]  # starts halfway: every point lies on its demo
    assert trajectory_error(half, demos) < 0.01  # resampling between demo points only
    reverse = trajectory_error(half, demos, reverse=True)
    # the first half of each demo is charged its distance to the halfway point: mean
    # distance about a quarter of the length, over the mean length 15
    expected = np.mean([np.linalg.norm(d.x[:25] - d.x[25], axis=1).sum() for d in demos]) * 2 / (15.0 * 100)
    assert reverse == pytest.approx(expected, rel=0.05) and reverse > 0.1
    # the nearest point of any demo: a reproduction on the other demo's line costs nothing
    swapped = [demos[1].x, demos[0].x]
    assert trajectory_error(swapped, demos) > 0.1
    assert trajectory_error(swapped, demos, reference="all") < 0.01  # resampling error only
    # raw points: a reproduction with twice the points, each on its demo, costs nothing
    dense = [np.repeat(demo.x, 2, axis=0) for demo in demos]
    assert trajectory_error(dense, demos, resample=False) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="reference"):
        trajectory_error(half, demos, reference="mine")
    with pytest.raises(ValueError, match="dimensions"):
        trajectory_error([d.x[:, :1] for d in demos], demos)


def test_trajectory_error_of_a_long_demo_uses_little_memory():
    t = np.linspace(0.0, 1.0, 100_000)
    demo = Trajectory(t, np.c_[np.cos(3 * t), np.sin(3 * t)] * 100.0)
    offset = demo.x[::7] * 1.01
    # 100 000 x 14 286 distances would need 11 GB as a matrix
    assert trajectory_error([offset], [demo]) == pytest.approx(1.0 / 300.0, rel=0.02)


def test_stability_ratio_of_a_stable_and_an_unstable_field():
    ratio, distances = stability_ratio(lambda x: -x, [-50, -50], [50, 50], dt=0.1, n_steps=200,
                                       random_state=0)
    assert ratio == 1.0 and distances.max() < 1e-3
    ratio, _ = stability_ratio(lambda x: x, [-50, -50], [50, 50], dt=0.1, n_steps=200, random_state=0)
    assert ratio == 0.0
    with pytest.raises(ValueError, match="low < high"):
        stability_ratio(lambda x: -x, [0, 0], [0, 1], dt=0.1, n_steps=10)


def test_integration_stop_rule_freezes_slow_runs():
    path = integrate_field(lambda x: -x, [[1.0, 0.0], [100.0, 0.0]], dt=0.5, n_steps=40, tolerance=0.1,
                     min_steps=5)
    assert np.allclose(path[-1], path[-2])
    # x halves each step; a run stops on the step its speed |x| drops below 0.1
    end = np.linalg.norm(path[-1], axis=1)
    assert np.all((end >= 0.025) & (end < 0.05))
    free = integrate_field(lambda x: -x, [[1.0, 0.0], [100.0, 0.0]], dt=0.5, n_steps=40)
    assert np.all(np.linalg.norm(free[-1], axis=1) < 1e-9)


def test_violation_of_lasa_data_by_the_quadratic_candidate():
    assert lyapunov_violation(lambda x: 2 * x, straight_demos()) == 0.0
    # the J-2 shape first moves away from the target: L_q is violated (Fig. 3.8a)
    assert lyapunov_violation(lambda x: 2 * x, load("lasa:JShape_2")) > 0.1
    assert lyapunov_violation(lambda x: 2 * x, load("lasa:Worm")) < 0.05


def test_convergence_share_sets_arrived_runs_aside_and_lets_a_blow_up_stop_only_itself():
    from mplearn.stable import Box, convergence_share
    target = np.array([1.0, -2.0])

    def field(x):  # towards the target where x_0 < 1, away from it (exploding) elsewhere
        u = x - target
        return np.where(u[:, :1] < 0, -u, 500.0 * u)  # inf within 400 steps

    box = Box(target - 10.0, target + 10.0)
    share, distances, ends = convergence_share(field, box, target, dt=0.01, n_steps=5000,
                                               radius=1.0, random_state=3, return_ends=True)
    starts = box.sample_interior(np.random.default_rng(3), 100)
    towards = starts[:, 0] < target[0]
    assert share == np.mean(towards)  # every converging run finished despite the blow-ups
    assert np.all(distances[towards] < 1.0 / 100) and np.all(np.isinf(distances[~towards]))
    assert np.allclose(np.linalg.norm(ends[towards] - target, axis=1), distances[towards])


def test_evaluate_field_reproductions_run_past_a_slow_start_unless_the_stop_rule_is_asked():
    # demos from (10, 0) and (0, 20) straight to the origin; the field crawls (0.5 units/s,
    # below the stop rule's 1) within 0.5 units of each start, then converges as -5 x
    from mplearn.stable import evaluate_field
    demos = straight_demos()
    starts = np.array([d.x[0] for d in demos])

    def field(x):
        slow = np.min(np.linalg.norm(x[:, None, :] - starts[None], axis=2), axis=1) < 0.5
        crawl = -0.5 * x / (np.linalg.norm(x, axis=1, keepdims=True) + 1e-12)
        return np.where(slow[:, None], crawl, -5.0 * x)

    low, high = np.array([-5.0, -5.0]), np.array([15.0, 25.0])
    whole = evaluate_field(field, demos, low, high, n_starts=0)
    stopped = evaluate_field(field, demos, low, high, n_starts=0, tolerance=1.0)
    assert whole["end_distance"] < 0.5 < 8.0 < stopped["end_distance"]
    # the stopped runs lie on the demos' first points: forward E_traj hardly charges them,
    # the reverse one charges the skipped rest
    assert stopped["e_traj"] < 0.01 < 0.1 < stopped["e_traj_reverse"]
    assert whole["e_traj_reverse"] < 0.01
