"""The robot applications: a chain from a URDF, IK, teach-ins and recordings, Sec. 3.6 and 8.4 on the iCub."""

import json

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("icub_models")

from mplearn.robot import (
    ICUB_ROD,
    FishingSkill,
    KinestheticDemo,
    ReachingSkill,
    Robot,
    fishing_demonstration,
    follow_path,
    load_recording,
    obstacle_demonstrations,
    rest_posture,
    save_recording,
)

# A planar arm of two revolute joints (0.3 m and 0.2 m links about z) and a fixed hand
# link; the second joint says no speed limit, the first a real one.
TWO_LINKS = """<?xml version="1.0"?>
<robot name="two_links">
  <link name="base"/><link name="upper"/><link name="lower"/><link name="hand"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" velocity="2.0" effort="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="0.1" upper="2.5" velocity="0" effort="1"/></joint>
  <joint name="wrist" type="fixed"><parent link="lower"/><child link="hand"/><origin xyz="0.2 0 0"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def two_links(tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "two_links.urdf"
    path.write_text(TWO_LINKS)
    return path


@pytest.fixture(scope="module")
def icub():
    return Robot()


@pytest.fixture(scope="module")
def fishing():
    demo = fishing_demonstration(0)
    return demo, FishingSkill(random_state=0).fit(demo)


def test_any_urdf_loads_as_a_chain_with_its_kinematics(two_links):
    robot = Robot(two_links)
    assert robot.name == "two_links" and robot.chain == "base:hand" and robot.joint_names == ["shoulder", "elbow"]
    q = np.array([[0.4, 1.1], [-0.3, 0.2]])
    expected = np.column_stack([0.3 * np.cos(q[:, 0]) + 0.2 * np.cos(q.sum(1)),
                                0.3 * np.sin(q[:, 0]) + 0.2 * np.sin(q.sum(1)), np.zeros(2)])
    np.testing.assert_allclose(robot.forward(q), expected, atol=1e-12)
    np.testing.assert_allclose(robot.velocity, [2.0, np.deg2rad(100)])   # 0 in the URDF: the default
    tool = Robot(two_links, "base:hand", tool=[0.1, 0.0, 0.0])
    np.testing.assert_allclose(tool.forward(q[0]),
                               expected[0] + 0.1 * np.array([np.cos(q[0].sum()), np.sin(q[0].sum()), 0.0]), atol=1e-12)
    assert Robot(two_links, "upper:hand").joint_names == ["elbow"]


@pytest.mark.parametrize("chain, needle", [("base", "BASE:TIP"), ("base:nowhere", "no link 'nowhere'"),
                                           ("hand:base", "not on the path"), ("hand:hand", "no joint")])
def test_a_bad_chain_is_named(two_links, chain, needle):
    with pytest.raises(ValueError, match=needle):
        Robot(two_links, chain)


def test_bad_robots_are_refused(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        Robot(tmp_path / "missing.urdf")
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="not a readable URDF"):
        Robot(tmp_path / "broken.urdf")
    with pytest.raises(ValueError, match="tool"):
        Robot(tool=[0.1, 0.2])


def test_meshes_of_a_urdf_are_read_from_stl_and_follow_the_joints(tmp_path, two_links):
    from mplearn.robot._meshes import read_stl
    triangle = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]])
    ascii_stl = "solid t\nfacet normal 0 0 1\nouter loop\n" + "".join(
        f"vertex {x} {y} {z}\n" for x, y, z in triangle) + "endloop\nendfacet\nendsolid t\n"
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "hand.stl").write_text(ascii_stl)
    binary = b"\0" * 80 + np.uint32(1).tobytes() + np.zeros(3, "<f4").tobytes() + \
        (triangle * 1000).astype("<f4").tobytes() + b"\0\0"
    (tmp_path / "meshes" / "upper.stl").write_bytes(binary)
    np.testing.assert_allclose(read_stl(tmp_path / "meshes" / "hand.stl"), [triangle])
    urdf = TWO_LINKS.replace('<link name="hand"/>', '<link name="hand"><visual><geometry><mesh '
                             'filename="meshes/hand.stl"/></geometry></visual></link>')
    urdf = urdf.replace('<link name="upper"/>', '<link name="upper"><visual><origin xyz="0 0 0.5"/><geometry>'
                        '<mesh filename="package://meshes/upper.stl" scale="0.001 0.001 0.001"/></geometry>'
                        '</visual></link>')
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "with_meshes.urdf").write_text(urdf)
    (tmp_path / "robot" / "meshes").symlink_to(tmp_path / "meshes")
    robot = Robot(tmp_path / "robot" / "with_meshes.urdf")
    triangles = robot.visual_meshes(cell=0.001)
    at_zero, turned = triangles([0.0, 0.5]), triangles([np.pi / 2, 0.5])
    assert at_zero.shape == (2, 3, 3)
    np.testing.assert_allclose(at_zero[0], triangle + [0, 0, 0.5], atol=1e-6)      # upper: offset only
    np.testing.assert_allclose(turned[0][:, :2], (triangle @ np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]))[:, :2],
                               atol=1e-6)                                          # turned by the shoulder
    assert Robot(two_links).visual_meshes() is None                                # no meshes: links only


def test_the_icub_chain_is_torso_and_right_arm_and_its_jacobian_is_exact(icub):
    assert icub.name == "iCubGazeboV2_5" and icub.n_joints == 10
    assert icub.joint_names[:3] == ["torso_pitch", "torso_roll", "torso_yaw"] and icub.joint_names[-1] == "r_wrist_yaw"
    q = rest_posture(icub)
    _, _, J = icub.kinematics(q)
    step = 1e-6 * np.eye(10)
    numeric = np.stack([(icub.forward(q + d) - icub.forward(q - d)) / 2e-6 for d in step], axis=1)
    np.testing.assert_allclose(J[:3], numeric, atol=1e-8)
    rod = Robot(tool=ICUB_ROD)
    hand, rotation = icub.pose(q)
    np.testing.assert_allclose(rod.forward(q), hand + rotation @ ICUB_ROD, atol=1e-12)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 10\)"):
        icub.forward(np.zeros(7))


def test_ik_follows_a_feasible_path_within_the_limits(icub):
    rng = np.random.default_rng(0)
    rest = rest_posture(icub)
    q_true = np.clip(rest + np.cumsum(rng.normal(0, 0.004, (80, 10)), axis=0), icub.lower, icub.upper)
    pose = icub.pose(q_true)
    run = follow_path(icub, pose[0], q_true[0], dt=0.01, rotations=pose[1])
    assert run["position_error"].max() < 1e-5 and run["rotation_error"].max() < 1e-4
    assert run["limit_margin"] >= 0 and run["range_used"] <= 1 + 1e-12
    # Too fast for the speed limits: the path is kept, its execution takes longer.
    fast = follow_path(icub, pose[0], q_true[0], dt=1e-4, rotations=pose[1])
    assert fast["time_scaling"] > 1 and fast["speed_used"] <= 1 + 1e-9
    assert fast["position_error"].max() < 1e-5
    far = follow_path(icub, [[5.0, 0.0, 0.0]], rest, dt=0.01)       # out of reach: within limits all the same
    assert far["position_error"][0] > 4 and far["limit_margin"] >= 0
    with pytest.raises(ValueError, match="positions"):
        follow_path(icub, np.zeros((3, 2)), rest, dt=0.01)
    with pytest.raises(ValueError, match="dt"):
        follow_path(icub, np.zeros((3, 3)), rest, dt=0.0)


def test_teach_ins_are_seeded_and_record_what_the_robot_did(icub):
    demos = obstacle_demonstrations(0, rate=25.0)
    assert [len(d.t) for d in demos] == [136, 148, 161]
    again = obstacle_demonstrations(0, rate=25.0)
    np.testing.assert_array_equal(demos[1].marker, again[1].marker)
    residual = demos[0].marker - icub.forward(demos[0].q)       # only the tracker noise (1 mm)
    assert 0.0007 < residual.std() < 0.0013
    assert all(icub.limit_margin(d.q).min() >= 0 for d in demos)
    with pytest.raises(ValueError, match="tremor"):
        fishing_demonstration(0, tremor=-1.0)


def test_a_recording_round_trips_and_a_marker_only_one_gets_joints(icub, tmp_path):
    demos = obstacle_demonstrations(1, rate=20.0)
    path = save_recording(tmp_path / "teach.csv", demos, icub)
    loaded = load_recording(path, icub)
    assert len(loaded) == 3
    np.testing.assert_allclose(loaded[2].q, demos[2].q, atol=1e-7)
    np.testing.assert_allclose(loaded[2].marker, demos[2].marker, atol=1e-6)
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    keep = [header.index(c) for c in ("t", "x", "y", "z")]
    marker_only = tmp_path / "marker.csv"
    marker_only.write_text("\n".join(",".join(line.split(",")[i] for i in keep) for line in lines[:100]) + "\n")
    demo = load_recording(marker_only, icub)[0]
    assert np.abs(icub.forward(demo.q) - demo.marker).max() < 1e-4
    joints_only = tmp_path / "joints.csv"
    joints_only.write_text("\n".join(",".join(line.split(",")[:-3]) for line in lines[:50]) + "\n")
    np.testing.assert_allclose(load_recording(joints_only, icub)[0].marker, icub.forward(demos[0].q[:49]),
                               atol=1e-7)


@pytest.mark.parametrize("edit, needle", [
    (lambda h, r: (h.replace("t,", "time,", 1), r), "unknown columns"),
    (lambda h, r: (h.replace(",r_elbow", ",elbow"), r), "unknown columns"),
    (lambda h, r: (",".join(c for c in h.split(",") if c != "r_elbow"), [",".join(v for i, v in enumerate(row.split(","))
                   if i != h.split(",").index("r_elbow")) for row in r]), r"\['r_elbow'\] are missing"),
    (lambda h, r: (h, [",".join(str(float(v) * 57.3) if 1 < i < 12 else v for i, v in enumerate(row.split(",")))
                       for row in r]), "radians, not degrees"),
    (lambda h, r: (h, [",".join(str(float(v) * 1000) if i >= 12 else v for i, v in enumerate(row.split(",")))
                       for row in r]), "metres, not millimetres"),
    (lambda h, r: (h, [row.replace(",", ",abc", 1) for row in r]), "not a number"),
])
def test_a_wrong_recording_gets_a_clear_error(icub, tmp_path, edit, needle):
    demo = obstacle_demonstrations(2, rate=10.0)[0]
    lines = save_recording(tmp_path / "good.csv", demo, icub).read_text().splitlines()
    header, rows = edit(lines[0], lines[1:])
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([header, *rows]) + "\n")
    with pytest.raises(ValueError, match=needle):
        load_recording(bad, icub)


def test_bootstrapping_makes_the_skill_compact_and_the_icub_follows_it(fishing):
    demo, skill = fishing
    result = skill.evaluate()
    assert result["n_segments"] < result["n_segments_initial"] and result["n_library"] >= 2
    assert result["ik_rmse_mm"] < 1.0                # the iCub follows the expanded hand pose
    assert result["expansion_rmse_mm"] < 10.0
    assert result["hook_rmse_mm"] < 25.0             # against a 120 mm wide jerky demonstration
    assert result["joint_limit_margin_rad"] >= 0 and result["joint_speed_used"] <= 1 + 1e-9
    run = skill.execute()
    assert run["ik"]["q"].shape == (len(demo.t), 10)
    recorded = KinestheticDemo(demo.t, demo.q, demo.marker)          # a real recording: no intended path
    assert "intended_rmse_mm" not in FishingSkill(iterations=1, random_state=0).fit(recorded).evaluate()


def test_skills_must_be_fitted_and_given_recordings():
    from sklearn.exceptions import NotFittedError
    with pytest.raises(NotFittedError, match="FishingSkill is not fitted"):
        FishingSkill().execute()
    with pytest.raises(TypeError, match="KinestheticDemo"):
        FishingSkill().fit(np.zeros((10, 3)))
    with pytest.raises(NotFittedError, match="ReachingSkill is not fitted"):
        ReachingSkill().reproduce()
    with pytest.raises(TypeError, match="KinestheticDemo"):
        ReachingSkill().fit([np.zeros((10, 3))])


def test_reaching_around_the_obstacle_converges_and_the_icub_executes_it(tmp_path):
    skill = ReachingSkill("pquadratic", n_starts=6, random_state=0).fit(obstacle_demonstrations(0, rate=25.0))
    result = skill.evaluate()
    assert result["stability_ratio"] == 1.0 and result["e_traj"] < 0.1
    assert result["ik_rmse_mm"] < 1.0 and result["joint_limit_margin_rad"] >= 0
    assert result["joint_speed_used"] <= 1 + 1e-9
    # the saved skill runs the same motion on the robot
    skill.save(tmp_path / "reach.npz")
    loaded = ReachingSkill.load(tmp_path / "reach.npz")
    starts = skill.demos_[0].x[:1]
    np.testing.assert_array_equal(loaded.model_.predict(starts), skill.model_.predict(starts))
    path = skill.reproduce()[0][0]
    np.testing.assert_array_equal(loaded.execute(path)["q"], skill.execute(path)["q"])
    from mplearn._persist import saved_params
    assert saved_params(loaded) == saved_params(skill) and len(loaded.demos_) == len(skill.demos_)
    own = ReachingSkill(robot=skill.robot_)
    own.__dict__.update({k: v for k, v in vars(skill).items() if k.endswith("_")})
    with pytest.raises(ValueError, match="robot of one's own cannot be saved"):
        own.save(tmp_path / "own.npz")


def test_robot_cli(cli, tmp_path, two_links, icub):
    recording = save_recording(tmp_path / "teach.csv", obstacle_demonstrations(3, rate=10.0), icub)
    status, out, err = cli("robot", "kinesthetic", "--recording", recording, "--lyapunov", "quadratic",
                           "--starts", "2", "--json")
    assert status == 0, err
    assert json.loads(out)["n_samples"] == [54, 59, 64]
    status, out, err = cli("robot", "kinesthetic", "--lyapunov", "quadratic", "--starts", "3", "--rate", "25",
                           "--json")
    assert status == 0, err
    document = json.loads(out)
    assert document["robot"] == "iCubGazeboV2_5" and document["chain"] == "root_link:r_hand"
    assert document["n_joints"] == 10 and document["n_samples"] == [136, 148, 161]
    assert {"e_traj", "stability_ratio", "ik_rmse_mm", "joint_limit_margin_rad", "seconds"} <= set(
        document["candidates"][0])
    status, out, err = cli("robot", "fish", "--iterations", "1", "--plot", tmp_path / "fish.png", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert document["robot"] == "iCubGazeboV2_5" and document["n_joints"] == 10
    assert {"hook_rmse_mm", "ik_rmse_mm", "expansion_rmse_mm", "joint_limit_margin_rad"} <= set(document)
    assert (tmp_path / "fish.png").stat().st_size > 0 and (tmp_path / "fish_robot.png").stat().st_size > 0
    for bad, needle in ((["fish", "--iterations", "0"], "--iterations"), (["fish", "--error-margin", "-1"],
                                                                           "--error-margin"),
                        (["fish", "--seed", "-1"], "--seed"), (["fish", "--chain", "root_link"], "BASE:TIP"),
                        (["fish", "--urdf", tmp_path / "none.urdf"], "no such file"),
                        (["fish", "--urdf", two_links, "--tool", "1,2"], "--tool"),
                        (["kinesthetic", "--lyapunov", "cubic"], "--lyapunov"),
                        (["kinesthetic", "--rate", "0"], "rate"),
                        (["kinesthetic", "--recording", tmp_path / "none.csv"], "no such recording")):
        status, out, err = cli("robot", *bad)
        assert status == 2 and out == "" and needle in err and len(err.strip().splitlines()) == 1, (bad, err)
