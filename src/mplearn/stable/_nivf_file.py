"""NiVF's file format: the model's JSON metadata and arrays (:mod:`mplearn._persist`).

:func:`nivf_document` writes what :func:`nivf_from_document` reads back, checking every
array's shape and every metadata value's type and range; files of earlier versions keep
loading (the candidate's hyperparameters once kept on NiVF, one L_ELM network before the
ensemble default, no saved ``epsilon``).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._limits import check_limit, limit
from mplearn._persist import array_entry, check_params, meta_number, saved_params
from mplearn.elm import HiddenLayer
from mplearn.stable._candidates import (
    LYAPUNOV_CANDIDATES,
    ELMCandidate,
    FixedCandidate,
    PQuadraticCandidate,
)
from mplearn.stable._lyapunov import ELMLyapunov, QuadraticLyapunov
from mplearn.stable._nivf_passes import default_epsilon
from mplearn.stable._workspace import Box

if TYPE_CHECKING:
    from mplearn.stable._nivf import NiVF

__all__ = ["nivf_document", "nivf_from_document"]


def nivf_document(model: NiVF) -> tuple[dict, dict]:
    """The versioned model format (JSON metadata + arrays, no pickle)."""
    learner = model.candidate_learner_
    if model.constraint_region is not None or isinstance(learner, FixedCandidate):
        warnings.warn("constraint_region and fixed candidates are not saved; the "
                      "loaded model keeps the learned field and candidate", RuntimeWarning,
                      stacklevel=2)
    params = saved_params(model)
    del params["constraint_region"]
    params["lyapunov"] = learner.kind if learner.kind in LYAPUNOV_CANDIDATES else model.lyapunov_.kind
    params["outlier_ratio"] = float(model.outlier_ratio or 0.0)  # None (off) is saved as 0 (off)
    candidate_params = learner.get_params() if not isinstance(learner, FixedCandidate) else {}
    meta = {"params": params, "candidate": model.lyapunov_.kind, "candidate_params": candidate_params,
            "stats": {"violation": model.violation_, "n_constraints": model.n_constraints_,
                      "sampling": model.sampling_, "train_seconds": model.train_seconds_,
                      "verification": model.verification_, "stable": model.stable_,
                      "speed_scale": model.speed_scale_, "sim_dt": model.sim_dt_,
                      "sim_steps": model.sim_steps_, "epsilon": model.epsilon_,
                      "lyapunov_info": _jsonable(model.lyapunov_info_)}}
    arrays = {**{f"field_{k}": v for k, v in model.layer_.to_arrays().items()},
              "coef": model.coef_, "target": model.target_, "box_low": model.box_.low,
              "box_high": model.box_.high, **model.lyapunov_.to_arrays()}
    return meta, arrays

def nivf_from_document(cls: type[NiVF], meta: dict, arrays: dict) -> NiVF:
    """A model written by :meth:`~mplearn.stable.NiVF.save`; a corrupt or foreign file raises ValueError.

    Every array's shape and every metadata value's type and range are checked before
    use (hyperparameters of their defaults' types, ``sim_dt > 0``, ``sim_steps`` within
    the limit ``STEPS``, the hidden layer within ``N_HIDDEN``).
    """
    params, learner = _candidate_params(meta)
    params = {**check_params(cls, params), "lyapunov": learner}
    for key in ("bias_range", "slope"):
        if isinstance(params.get(key), list):
            params[key] = tuple(params[key]) if key == "bias_range" else np.asarray(params[key], dtype=float)
    model = cls(**params)
    model.candidate_learner_ = learner
    model.layer_ = HiddenLayer.from_arrays({k[len("field_"):]: v for k, v in arrays.items()
                                            if k.startswith("field_")})
    d = check_limit("DIMS", model.layer_.n_inputs, "the number of dimensions")
    check_limit("N_HIDDEN", model.layer_.n_hidden, "the number of hidden neurons")
    if model.layer_.n_hidden != model.n_hidden:
        raise MplearnValueError(f"the hidden layer has {model.layer_.n_hidden} neurons, n_hidden says {model.n_hidden}")
    model.n_dims_ = d
    model.coef_ = array_entry(arrays, "coef", (model.layer_.n_hidden, d))
    model.target_ = array_entry(arrays, "target", (d,))
    model.box_ = Box(array_entry(arrays, "box_low", (d,)), array_entry(arrays, "box_high", (d,)))
    model.workspace_ = Box(model.box_.low + model.target_, model.box_.high + model.target_)
    if model.workspace is not None:
        workspace = np.asarray(model.workspace, dtype=float)
        if workspace.shape != (2, d):
            raise MplearnValueError(f"parameter 'workspace' must be [low, high] with {d} coordinates each")
        model.workspace = (workspace[0], workspace[1])
    if meta.get("candidate") == "elm":
        model.lyapunov_ = ELMLyapunov.from_arrays(arrays)
        if model.lyapunov_.layer.n_inputs != d:
            raise MplearnValueError(f"the Lyapunov network has {model.lyapunov_.layer.n_inputs} inputs, expected {d}")
        check_limit("N_HIDDEN", model.lyapunov_.layer.n_hidden, "the Lyapunov network's hidden neurons")
    elif meta.get("candidate") in ("quadratic", "pquadratic"):
        model.lyapunov_ = QuadraticLyapunov(array_entry(arrays, "lyapunov_matrix", (d, d)))
    else:
        raise MplearnValueError(f"unknown Lyapunov candidate {meta.get('candidate')!r}")
    stats = meta["stats"]
    model.violation_ = meta_number(stats, "violation", 0)
    model.n_constraints_ = {key: meta_number(stats["n_constraints"], key, 0, integer=True)
                            for key in ("lyapunov", "border")}
    for key in ("sampling", "verification"):
        if not isinstance(stats.get(key), dict):
            raise MplearnValueError(f"metadata {key!r} must be a JSON object")
    model.sampling_, model.verification_ = dict(stats["sampling"]), dict(stats["verification"])
    model.train_seconds_ = meta_number(stats, "train_seconds", 0)
    if not isinstance(stats.get("stable"), bool):
        raise MplearnValueError(f"metadata 'stable' must be true or false, got {stats.get('stable')!r}")
    model.stable_ = stats["stable"]
    model.speed_scale_ = meta_number(stats, "speed_scale", positive=True)
    model.sim_dt_ = meta_number(stats, "sim_dt", positive=True)
    model.sim_steps_ = meta_number(stats, "sim_steps", 1, limit("STEPS"), integer=True)
    if "epsilon" in stats:
        model.epsilon_ = meta_number(stats, "epsilon", positive=True)
    else:  # a file from before epsilon_ was saved, and before the default knew flat demos
        model.epsilon_ = default_epsilon(d) if model.epsilon is None else float(model.epsilon)
    model.lyapunov_info_ = dict(stats.get("lyapunov_info", {}))
    model.constraint_points_ = {}
    return model


#: hyperparameters of the candidate that files before the candidate learners kept on NiVF
_LEGACY_CANDIDATE = {"alpha": (PQuadraticCandidate, "alpha"),
                     "lyapunov_hidden": (ELMCandidate, "n_hidden"),
                     "lyapunov_epsilon": (ELMCandidate, "epsilon"),
                     "lyapunov_input_scaling": (ELMCandidate, "input_scaling")}


def _candidate_params(meta: dict) -> tuple[dict, object]:
    """NiVF's parameters from a model file, and its candidate learner with the saved parameters.

    Reads ``candidate_params`` and, from older files, the candidate's parameters kept
    on NiVF (``alpha``, ``lyapunov_hidden``, ...).
    """
    if not isinstance(meta.get("params"), dict):
        raise MplearnValueError("metadata 'params' must be a JSON object")
    params = dict(meta["params"])
    legacy = {}
    for old, (owner, new) in _LEGACY_CANDIDATE.items():
        if old in params:        # checked by its learner's defaults, kept if it is this file's learner
            legacy[owner, new] = check_params(owner, {new: params.pop(old)})[new]
    name = params.get("lyapunov", "pquadratic")
    if not isinstance(name, str) or name not in LYAPUNOV_CANDIDATES:
        raise MplearnValueError(f"parameter 'lyapunov' must be one of {tuple(LYAPUNOV_CANDIDATES)}, got {name!r}")
    learner = LYAPUNOV_CANDIDATES[name]
    saved = meta.get("candidate_params", {})
    if not isinstance(saved, dict):
        raise MplearnValueError("metadata 'candidate_params' must be a JSON object")
    known = {new: value for (owner, new), value in legacy.items() if owner is learner}
    if learner is ELMCandidate and "n_members" not in saved:
        known["n_members"] = 1  # a file from before the ensemble default holds one network
    return params, learner(**check_params(learner, {**known, **saved}))


def _jsonable(info: dict) -> dict:
    out = {}
    for key, value in info.items():
        if isinstance(value, (bool, int, float, str)) or value is None:
            out[key] = value
        elif isinstance(value, dict):
            out[key] = _jsonable(value)
        elif isinstance(value, (list, tuple, np.ndarray)):
            out[key] = np.asarray(value, dtype=float).tolist()
        else:
            out[key] = float(value)
    return out
