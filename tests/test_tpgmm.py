"""TP-GMM (Calinon et al. 2013): EM fit, product of the frames' Gaussians, reference, spring-damper."""

import io
import zipfile

import numpy as np
import pytest

from mplearn.baselines import TPGMM
from mplearn.benchmark import simulate
from mplearn.benchmark._baselines import tpgmm
from mplearn.data import load


@pytest.fixture(scope="module")
def demos():
    return load("lasa:Sshape")


@pytest.fixture(scope="module")
def model(demos):
    return TPGMM(random_state=0).fit(demos)


def test_reference_reproduces_the_demonstrations(model, demos):
    s = np.linspace(0.0, 1.0, 200)
    starts = np.array([demo.start for demo in demos])
    x, _, _ = model.reference(starts, np.zeros_like(starts), s)
    errors = []
    for i, demo in enumerate(demos):
        at = demo.t[0] + s * demo.duration
        demo_x = np.column_stack([np.interp(at, demo.t, demo.x[:, j]) for j in range(2)])
        errors.append(np.sqrt(np.mean(np.sum((x[:, i] - demo_x) ** 2, axis=1))))
    extent = np.ptp(np.vstack([demo.x for demo in demos]), axis=0).max()
    assert np.mean(errors) < 0.06 * extent          # Sshape spans 51 mm: 2.6 mm measured


def test_product_of_gaussians_matches_the_textbook_formula(model):
    start, goal = np.array([[-30.0, 10.0]]), np.array([[4.0, -2.0]])
    mu, sigma = model._product(start, goal)
    k = 2
    S1, S2 = model.covariances_[0, k], model.covariances_[1, k]
    m1 = model.means_[0, k] + np.r_[0.0, start[0]]
    m2 = model.means_[1, k] + np.r_[0.0, goal[0]]
    S = np.linalg.inv(np.linalg.inv(S1) + np.linalg.inv(S2))
    np.testing.assert_allclose(sigma[k], S, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(mu[0, k], S @ (np.linalg.solve(S1, m1) + np.linalg.solve(S2, m2)), rtol=1e-9)


def test_frames_carry_the_motion_to_new_starts_and_goals(model, demos):
    start, goal = demos[0].start[None], np.zeros((1, 2))
    shift = np.array([[5.0, -5.0]])
    s = np.array([0.0, 1.0])
    x, stiffness, damping = model.reference(start, goal, s)
    moved_start = model.reference(start + shift, goal, s)[0]
    moved_goal = model.reference(start, goal + shift, s)[0]
    # The start frame rules at s = 0, the goal frame at s = 1 (83-102 % of the shift measured).
    np.testing.assert_allclose(moved_start[0] - x[0], shift, atol=1.0)
    np.testing.assert_allclose(moved_goal[1] - x[1], shift, atol=1.0)
    for K in (stiffness, damping):
        np.testing.assert_allclose(K, np.swapaxes(K, -1, -2), atol=1e-9)
    eigen = np.linalg.eigvalsh(stiffness)
    assert np.all(eigen >= 20.0 - 1e-6) and np.all(eigen <= 400.0 + 1e-6)
    np.testing.assert_allclose(eigen[..., -1], 400.0, rtol=1e-9)   # the stiffest direction gets k_max


def test_spring_damper_follows_a_moving_target(demos):
    module = tpgmm(demos, dt=0.01, random_state=0)
    starts = np.array([demos[0].start, demos[1].start])

    def end_offsets(offset):
        r = simulate(module, starts, np.zeros((2, 2)), scenario="target", offset=offset,
                     onset=[1.0, 1.0], length=[2.0, 2.0], dt=0.01, max_duration=12.0)
        assert r.finished.all() and not r.failed.any()
        return r.x[r.n_steps, [0, 1]] - r.target[r.n_steps, [0, 1]]

    still, moving = end_offsets(np.zeros((2, 2))), end_offsets([[2.0, 0.0], [0.0, 2.0]])
    # The target moves 4 mm; a model that ignored it would end 4 mm further off than with a
    # still target. Measured: 1.6 and 0.9 mm.
    assert np.all(np.linalg.norm(moving - still, axis=1) < 2.0)


@pytest.mark.parametrize("kwargs, needle", [
    ({"n_components": 0}, "n_components"),
    ({"stiffness": (50.0, 10.0)}, "stiffness"),
    ({"n_components": 400}, "too few"),
])
def test_bad_parameters_are_refused(demos, kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        TPGMM(**kwargs).fit(demos)


def test_reference_needs_a_fit():
    with pytest.raises(ValueError, match="not fitted"):
        TPGMM().reference([[0.0, 0.0]], [[0.0, 0.0]], [0.5])


def test_a_saved_model_reproduces_the_same_reference_and_a_damaged_file_is_refused(model, demos, tmp_path):
    path = tmp_path / "tpgmm.npz"
    model.save(path)
    loaded = TPGMM.load(path)
    start, goal = demos[0].start[None], demos[0].goal[None]
    s = np.linspace(0.0, 1.0, 50)
    for a, b in zip(loaded.reference(start, goal, s), model.reference(start, goal, s)):
        np.testing.assert_array_equal(a, b)
    assert loaded.get_params() == model.get_params() and loaded.duration_ == model.duration_
    # a covariance that is not positive definite: one clear error naming the file
    with zipfile.ZipFile(path) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    covariances = np.load(io.BytesIO(entries["covariances.npy"]))
    covariances[0, 0] = -np.eye(covariances.shape[-1])
    stream = io.BytesIO()
    np.save(stream, covariances)
    entries["covariances.npy"] = stream.getvalue()
    with zipfile.ZipFile(tmp_path / "bad.npz", "w") as archive:
        for name, data in entries.items():
            archive.writestr(name, data)
    with pytest.raises(ValueError, match="bad.npz is a damaged TPGMM model file"):
        TPGMM.load(tmp_path / "bad.npz")
