"""The fit's lean ELM control (Alg. 4.3 lines 1-5) and the hidden layer's logistic."""

import warnings

import numpy as np
import pytest

from mplearn import Trajectory
from mplearn.data import load
from mplearn.elm import draw_hidden_layer, logistic
from mplearn.stable import NiVF, convergence_share, reproduce
from mplearn.stable._control import controlled_velocity
from mplearn.stable._elm_field import ELMControl


@pytest.fixture(scope="module")
def model():
    demos = [Trajectory(d.t[::4], d.x[::4], v=d.v[::4]) for d in load("lasa:Angle")[:3]]
    return NiVF("pquadratic", verify=False, outlier_ratio=None, random_state=0).fit(demos), demos


def test_elm_control_is_the_projected_field_toward_the_target(model):
    model, _ = model
    control = model._control
    assert isinstance(control, ELMControl)
    x = np.vstack([model.workspace_.sample_interior(np.random.default_rng(0), 50),
                   model.workspace_.high + [50.0, -3.0], model.workspace_.low - 20.0, model.target_])
    reference = controlled_velocity(model.predict_relative, model.box_, x, model.target_)
    np.testing.assert_allclose(control(x), reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())
    np.testing.assert_allclose(model.control(x), reference, rtol=0, atol=0)
    outside = np.array([[model.workspace_.high[0] + 1e3, model.target_[1]]])
    on_border = np.array([[model.workspace_.high[0], model.target_[1]]])
    np.testing.assert_allclose(control(outside), control(on_border), rtol=1e-15)


def test_fit_checks_with_the_lean_control_equal_those_with_the_public_one(model):
    model, demos = model
    public = lambda x: model.control(x)
    for a, b in zip(reproduce(model._control, demos), reproduce(public, demos)):
        assert a.shape == b.shape  # each run stops at the same step
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    settings = dict(dt=model.sim_dt_, n_steps=model.sim_steps_, n_starts=30, random_state=7)
    share, distances = convergence_share(model._control, model.workspace_, model.target_, **settings)
    assert share == 1.0
    np.testing.assert_allclose(distances, convergence_share(public, model.workspace_, model.target_,
                                                            **settings)[1], rtol=0, atol=1e-9)


def test_logistic_keeps_its_precision_in_the_tails_and_never_overflows():
    z = np.linspace(-40.0, 40.0, 2001)
    np.testing.assert_allclose(logistic(z), 0.5 * (1.0 + np.tanh(0.5 * z)), rtol=0, atol=5e-16)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        far = logistic(np.array([-1e4, -800.0, 800.0, 1e4]))
    assert np.all(far[:2] < 1e-300) and np.all(far[2:] == 1.0)
    # 1 + tanh(z / 2) cancels where h is small (relative error 1e-4 at z = -30); exp does not
    small = logistic(np.array([-30.0, -20.0]))
    exact = np.exp([-30.0, -20.0]) / (1.0 + np.exp([-30.0, -20.0]))
    np.testing.assert_allclose(small, exact, rtol=1e-14)
    layer = draw_hidden_layer(2, 7, input_low=[-1, -1], input_high=[1, 1], random_state=0)
    x = np.random.default_rng(0).uniform(-1, 1, (5, 2))
    np.testing.assert_allclose(layer.states(x), logistic(layer.activations(x)), rtol=1e-15)
