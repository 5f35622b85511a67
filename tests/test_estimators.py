"""The scikit-learn estimator contract, checked for every mplearn estimator.

scikit-learn's own ``check_estimator`` runs in full on :class:`ELMRegressor`, an
ordinary ``(X, y)`` regressor (only ``check_array_api_input`` is skipped by
scikit-learn itself when SciPy's array API is not enabled). The trajectory estimators
(``fit(demos)`` on lists of :class:`~mplearn.trajectory.Trajectory`, a path, or
via points) cannot take scikit-learn's random ``(X, y)`` tables, so the checks that
fit and predict on those are skipped for them; they get every check that needs no
data (constructor, ``get_params``/``set_params`` invariance, ``clone``, ``repr``,
tags) and the fitted-state checks here: fitting keeps the parameters, a clone of a
fitted estimator is unfitted, methods of an unfitted one raise ``NotFittedError``
naming it, and the same ``random_state`` gives the same model.
"""

import io
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.utils import estimator_checks as checks
from sklearn.utils.estimator_checks import parametrize_with_checks

from mplearn.baselines import CLFDM, SEDS, TPGMM
from mplearn.bootstrap import BootstrapLibrary, Bootstrapper, three_parabolas
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement
from mplearn.data import load
from mplearn.decompose import Decomposer, PrimitiveLibrary, mjm7
from mplearn.dmp import DMP, PrimitiveNetwork
from mplearn.elm import ELMRegressor
from mplearn.robot import FishingSkill, ReachingSkill
from mplearn.stable import ELMCandidate, NiVF, PQuadraticCandidate, QuadraticCandidate

TASK = [[0.0, 0.0], [0.5, 0.4], [1.0, 0.0]]


@pytest.fixture(scope="module")
def angle():
    return load("lasa:Angle")[:2]


def _fits(angle):
    """Cheap fits of every trajectory estimator, with an unfitted call each."""
    path = three_parabolas(n_steps=120)
    return {
        "NiVF": (NiVF("quadratic", n_hidden=15, n_candidates=200, refine_rounds=0, verify=False,
                      random_state=0), lambda m: m.fit(angle), lambda m: m.predict(angle[0].x)),
        "SEDS": (SEDS(n_components=2, max_iter=10, random_state=0), lambda m: m.fit(angle),
                 lambda m: m.predict(angle[0].x)),
        "CLFDM": (CLFDM(n_components=2, max_iter=10, random_state=0), lambda m: m.fit(angle),
                  lambda m: m.predict(angle[0].x)),
        "TPGMM": (TPGMM(n_components=2, n_iter=5, random_state=0), lambda m: m.fit(angle),
                  lambda m: m.reference(angle[0].start, angle[0].goal, [0.5])),
        "DMP": (DMP(n_basis=10, random_state=0), lambda m: m.fit(angle), lambda m: m.reproduce(angle)),
        "PrimitiveNetwork": (PrimitiveNetwork(n_hidden=20, random_state=0), lambda m: m.fit([angle]),
                             lambda m: m.reproduce(0, angle)),
        "Coarticulation": (Coarticulation(n_epochs=1, random_state=0), lambda m: m.fit(TASK),
                           lambda m: m.rollout()),
        "ExpectedCostRefinement": (ExpectedCostRefinement(n_epochs=1, random_state=0),
                                   lambda m: m.fit(TASK), lambda m: m.refine(1)),
        "Decomposer": (Decomposer("mjm7"), lambda m: m.fit(path), None),
        "Bootstrapper": (Bootstrapper(1, polish_rounds=0, random_state=0), lambda m: m.fit(path),
                         lambda m: m.decompose(path)),
    }


ESTIMATORS = [NiVF(), SEDS(), CLFDM(), TPGMM(), DMP(), PrimitiveNetwork(), Coarticulation(),
              ExpectedCostRefinement(), Decomposer(), Bootstrapper(), ELMRegressor(),
              QuadraticCandidate(), PQuadraticCandidate(), ELMCandidate(), NiVF(ELMCandidate()),
              Bootstrapper(decomposer=Decomposer(precision=40.0)), FishingSkill(), ReachingSkill()]

#: scikit-learn's checks that need no data: all of them run on every estimator
API_CHECKS = ["check_no_attributes_set_in_init", "check_parameters_default_constructible",
              "check_get_params_invariance", "check_set_params", "check_estimator_cloneable",
              "check_estimator_repr", "check_do_not_raise_errors_in_init_or_set_params",
              "check_estimator_tags_renamed", "check_valid_tag_types", "check_mixin_order"]


@parametrize_with_checks([ELMRegressor(n_hidden=20, random_state=0)])
def test_elm_regressor_passes_scikit_learn_check_estimator(estimator, check):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", np.exceptions.ComplexWarning)
        check(estimator)


@pytest.mark.parametrize("check", API_CHECKS)
@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_every_estimator_passes_the_data_free_checks(estimator, check):
    getattr(checks, check)(type(estimator).__name__, estimator)


def test_the_issue_example_clones_a_dmp():
    model = DMP(n_basis=30, random_state=3)
    copy = clone(model)
    assert copy is not model and copy.get_params() == model.get_params()


def test_random_state_is_a_parameter_of_every_estimator_that_draws():
    deterministic = (Decomposer, QuadraticCandidate, PQuadraticCandidate, ELMCandidate)
    for estimator in ESTIMATORS:
        if not isinstance(estimator, deterministic):
            assert "random_state" in estimator.get_params(), type(estimator).__name__


def test_fitting_keeps_params_and_clones_are_unfitted_and_reproducible(angle):
    for name, (model, fit, call) in _fits(angle).items():
        params = {k: repr(v) for k, v in model.get_params().items()}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if call is not None:
                with pytest.raises(NotFittedError, match=f"{name} is not fitted"):
                    call(clone(model))
            fit(model)
            assert {k: repr(v) for k, v in model.get_params().items()} == params, name
            again = fit(clone(model))
        fitted = [k for k in vars(model) if k.endswith("_") and not k.startswith("_")]
        assert fitted, name
        public = [k for k in vars(model) if not k.startswith("_") and k not in params]
        assert set(public) == set(fitted), name                  # fitted state ends in "_"
        assert not any(hasattr(clone(model), k) for k in fitted), name
        if "random_state" in params:
            first = next(k for k in ("coef_", "A_", "means_", "P0_", "library_") if hasattr(model, k))
            a, b = getattr(model, first), getattr(again, first)
            if first == "library_":
                a, b = a.primitives.stacked(20), b.primitives.stacked(20)
            assert np.array_equal(a, b), name


def test_nested_candidate_parameters_and_string_shortcuts():
    model = NiVF(ELMCandidate(n_hidden=30))
    assert model.get_params()["lyapunov__n_hidden"] == 30
    copy = clone(model).set_params(lyapunov__n_hidden=20, lyapunov__input_scaling=2.0)
    assert copy.lyapunov.n_hidden == 20 and model.lyapunov.n_hidden == 30
    assert NiVF("elm").get_params()["lyapunov"] == "elm"
    with pytest.raises(ValueError, match="lyapunov must be one of"):
        NiVF("cubic").validate_params()


def _round_trips(model):
    """The model through a stream and through arrays in memory, no file on disk."""
    stream = io.BytesIO()
    model.save(stream)
    stream.seek(0)
    yield type(model).load(stream)
    yield type(model).from_arrays(model.to_arrays())


def test_models_serialise_in_memory(angle):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nivf = NiVF(ELMCandidate(n_hidden=20), n_hidden=15, n_candidates=200, refine_rounds=0,
                    verify=False, workspace=([-60.0, -20.0], [20.0, 60.0]), random_state=0).fit(angle)
        models = {"DMP": DMP(n_basis=10, random_state=0).fit(angle), "NiVF": nivf,
                  "SEDS": SEDS(n_components=2, max_iter=10, random_state=0).fit(angle),
                  "network": PrimitiveNetwork(n_hidden=20, random_state=0).fit([angle]),
                  "ELM": ELMRegressor(n_hidden=10, random_state=0).fit(angle[0].x, angle[0].v)}
    x = angle[0].x[::50]
    outputs = {"DMP": lambda m: m.reproduce(angle)[0].x, "NiVF": lambda m: m.predict(x),
               "SEDS": lambda m: m.predict(x), "network": lambda m: m.reproduce(0, angle)[0].x,
               "ELM": lambda m: m.predict(x)}
    for name, model in models.items():
        for loaded in _round_trips(model):
            assert np.allclose(outputs[name](loaded), outputs[name](model)), name
    arrays = nivf.to_arrays()
    loaded = NiVF.from_arrays(arrays)
    arrays["coef"][:] = 0.0                                           # copies, not views
    assert np.any(nivf.coef_ != 0) and np.any(loaded.coef_ != 0)
    assert loaded.lyapunov.get_params() == nivf.lyapunov.get_params()
    assert np.array_equal(loaded.workspace[0], [-60.0, -20.0])       # NiVF.save kept workspace


def test_composite_libraries_serialise_in_memory():
    library = mjm7()
    for loaded in _round_trips(library):
        assert loaded.ids == library.ids
        assert np.array_equal(loaded.stacked(20), library.stacked(20))
    learned = Bootstrapper(1, polish_rounds=0, random_state=0).fit(three_parabolas(n_steps=120)).library_
    assert len(learned) > 1
    for loaded in _round_trips(learned):
        assert isinstance(loaded, BootstrapLibrary) and loaded.ids == learned.ids
        for id in learned.ids:
            dmp, again = learned.dmps[id], loaded.dmps[id]
            assert (dmp is None) == (again is None)
            if dmp is not None:
                assert np.array_equal(dmp.coef_, again.coef_)
    assert isinstance(PrimitiveLibrary.from_arrays(learned.to_arrays()), PrimitiveLibrary)


def test_foreign_or_damaged_arrays_fail_clearly(angle):
    arrays = DMP(n_basis=10, random_state=0).fit(angle).to_arrays()
    with pytest.raises(ValueError, match="holds a 'DMP' model, expected 'NiVF'"):
        NiVF.from_arrays(arrays)
    with pytest.raises(ValueError, match="NaN or infinite"):
        DMP.from_arrays({**arrays, "coef": np.full_like(arrays["coef"], np.nan)})
    with pytest.raises(ValueError, match="no metadata"):
        DMP.from_arrays({k: v for k, v in arrays.items() if k != "__meta__"})
    with pytest.raises(ValueError, match="damaged DMP"):
        DMP.from_arrays({k: v for k, v in arrays.items() if k != "coef"})


def test_nivf_files_from_before_the_candidate_learners_still_load(angle):
    # older files kept the candidate's settings on NiVF (alpha, lyapunov_hidden, ...)
    import json
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = NiVF("elm", n_hidden=15, n_candidates=200, refine_rounds=0, verify=False,
                     random_state=0).fit(angle)
    arrays = model.to_arrays()
    meta = json.loads(str(arrays["__meta__"]))
    del meta["candidate_params"]
    old = {"alpha": 0.2, "lyapunov_hidden": 100, "lyapunov_epsilon": 1e-6, "lyapunov_input_scaling": 3.0}
    meta["params"].update(old)
    loaded = NiVF.from_arrays({**arrays, "__meta__": np.array(json.dumps(meta))})
    assert loaded.lyapunov.get_params() == {"n_hidden": 100, "epsilon": 1e-6, "input_scaling": 3.0,
                                            "targets": "direction", "n_members": 1}  # older files: one network
    meta["params"]["lyapunov"] = "pquadratic"
    assert NiVF.from_arrays({**arrays, "__meta__": np.array(json.dumps(meta))}).lyapunov.alpha == 0.2
    meta["params"]["lyapunov_hidden"] = "abc"
    with pytest.raises(ValueError, match="lyapunov_hidden|n_hidden"):
        NiVF.from_arrays({**arrays, "__meta__": np.array(json.dumps(meta))})
