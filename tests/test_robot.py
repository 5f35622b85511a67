"""The robotic application of Sec. 8.4: arm kinematics, the simulated teach-in, the skill."""

import json

import numpy as np
import pytest

from mplearn.robot import Arm, FishingSkill, fishing_demonstration, path_rmse
from mplearn.robot._teach import REST_POSE


@pytest.fixture(scope="module")
def demo():
    return fishing_demonstration(0)


@pytest.fixture(scope="module")
def skill(demo):
    return FishingSkill(random_state=0).fit(demo)


def test_forward_kinematics_is_batched_and_keeps_link_lengths():
    arm = Arm()
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.lower, arm.upper, size=(4, 3, 5))
    hand, direction = arm.forward(q)
    assert hand.shape == direction.shape == (4, 3, 3)
    one_by_one = np.array([arm.forward(qi)[0] for qi in q.reshape(-1, 5)]).reshape(4, 3, 3)
    np.testing.assert_allclose(hand, one_by_one, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(direction, axis=-1), 1.0, atol=1e-12)
    reach = arm.upper_arm + arm.forearm + arm.hand
    assert np.all(np.linalg.norm(hand, axis=-1) <= reach + 1e-12)
    stretched = arm.forward(np.zeros(5))[0]          # the zero pose hangs straight down
    np.testing.assert_allclose(stretched, [0.0, 0.0, -reach], atol=1e-12)


def test_inverse_kinematics_reaches_poses_the_arm_can_take():
    arm = Arm()
    rng = np.random.default_rng(1)
    q_true = np.clip(REST_POSE + rng.normal(0.0, 0.05, size=(25, 5)).cumsum(axis=0) * 0.3,
                     arm.lower, arm.upper)
    q = arm.inverse(arm.task(q_true), REST_POSE)
    np.testing.assert_allclose(arm.hook(q), arm.hook(q_true), atol=1e-4)


@pytest.mark.parametrize("call, needle", [
    (lambda arm: arm.forward(np.zeros(4)), "shape"),
    (lambda arm: arm.forward(np.full(5, np.nan)), "NaN"),
    (lambda arm: arm.inverse(np.zeros((3, 5)), REST_POSE), "shape"),
    (lambda arm: arm.inverse(np.zeros((1, 6)), REST_POSE), "zero vector"),
])
def test_arm_rejects_bad_input(call, needle):
    with pytest.raises(ValueError, match=needle):
        call(Arm())


def test_teach_in_is_seeded_and_records_what_the_arm_did(demo):
    again = fishing_demonstration(0)
    np.testing.assert_array_equal(demo.marker, again.marker)
    assert not np.allclose(fishing_demonstration(1).marker, demo.marker)
    residual = demo.marker - Arm().hook(demo.q)      # only the tracker noise (1 mm)
    assert 0.0007 < residual.std() < 0.0013
    np.testing.assert_allclose(demo.q[0], REST_POSE, atol=1e-3)   # starts at rest
    with pytest.raises(ValueError, match="tremor"):
        fishing_demonstration(0, tremor=-1.0)


def test_path_rmse_ignores_timing_and_sees_offsets():
    u = np.linspace(0.0, 1.0, 200)
    path = np.column_stack([u, np.sin(3 * u)])
    warped = np.column_stack([u**2, np.sin(3 * u**2)])      # same path, other timing
    assert path_rmse(path, warped) < 1e-3
    assert path_rmse(path, path + [0.0, 0.01]) == pytest.approx(0.01, rel=1e-6)


def test_bootstrapping_makes_the_skill_compact_and_the_arm_follows_it(skill):
    result = skill.evaluate()
    assert result["n_segments"] < result["n_segments_initial"]
    assert result["n_library"] >= 2
    assert result["tracking_rmse"] < 4.0            # task expansion + IK, mm
    assert result["hook_rmse"] < 25.0               # against a 124 mm wide jerky demonstration
    run = skill.execute()
    assert run["q"].shape == (len(skill.demo_.t), 5)
    assert np.all((run["q"] >= np.array(Arm().lower) - 1e-12) & (run["q"] <= np.array(Arm().upper) + 1e-12))


def test_skill_must_be_fitted_and_given_a_demonstration():
    with pytest.raises(ValueError, match="not fitted"):
        FishingSkill().execute()
    with pytest.raises(TypeError, match="KinestheticDemo"):
        FishingSkill().fit(np.zeros((10, 3)))


def test_robot_fish_cli(cli, tmp_path):
    status, out, err = cli("robot", "fish", "--iterations", "2", "--plot", tmp_path / "fish.png", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert {"n_segments_initial", "n_segments", "hook_rmse", "tracking_rmse"} <= set(document)
    assert (tmp_path / "fish.png").stat().st_size > 0
    for bad, needle in ((["--iterations", "0"], "--iterations"), (["--error-margin", "-1"], "error_margin"),
                        (["--seed", "-1"], "--seed")):
        status, out, err = cli("robot", "fish", *bad)
        assert status == 2 and out == "" and needle in err and len(err.strip().splitlines()) == 1


def test_a_recording_is_checked_and_needs_no_intended_path(demo):
    from mplearn.robot import KinestheticDemo
    with pytest.raises(ValueError, match="marker must have shape"):
        KinestheticDemo(demo.t, demo.q, demo.marker[:, :2])
    with pytest.raises(ValueError, match="strictly increasing"):
        KinestheticDemo(demo.t[::-1], demo.q, demo.marker)
    with pytest.raises(ValueError, match="NaN"):
        KinestheticDemo(demo.t, demo.q, np.where(demo.marker > 0.2, np.nan, demo.marker))
    recorded = KinestheticDemo(demo.t, demo.q, demo.marker)          # a real recording: no intended path
    result = FishingSkill(iterations=1, random_state=0).fit(recorded).evaluate()
    assert "intended_rmse" not in result and result["hook_rmse"] > 0
