"""The CLI's contract with the library: defaults read from it, its errors exit 2, bugs exit 70, flags are flags."""

import click
import pytest
import typer

import mplearn
from mplearn.baselines import SEDS
from mplearn.bootstrap import Bootstrapper
from mplearn.cli import BUG_STATUS, app
from mplearn.cli._common import default_of
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement
from mplearn.decompose import Decomposer
from mplearn.dmp import DMP
from mplearn.stable import ELMCandidate, NiVF

COMMAND = typer.main.get_command(app)


def _command(*path):
    command = COMMAND
    for name in path:
        command = command.commands[name]
    return command


def _commands(group=COMMAND, path=()):
    for name, command in group.commands.items():
        if isinstance(command, click.Group):
            yield from _commands(command, path + (name,))
        else:
            yield path + (name,), command


def _default(path, option):
    return next(p.default for p in _command(*path).params if option in p.opts)


@pytest.mark.parametrize("path, option, estimator, parameter", [
    (("dmp", "fit"), "--system", DMP, "system"), (("dmp", "fit"), "--forcing", DMP, "forcing"),
    (("dmp", "fit"), "--n-basis", DMP, "n_basis"),
    (("nivf", "fit"), "--epsilon", NiVF, "epsilon"), (("nivf", "fit"), "--n-candidates", NiVF, "n_candidates"),
    (("nivf", "fit"), "--n-hidden", NiVF, "n_hidden"), (("nivf", "fit"), "--lyapunov", NiVF, "lyapunov"),
    (("nivf", "fit"), "--candidate-members", ELMCandidate, "n_members"),
    (("seds", "fit"), "--components", SEDS, "n_components"), (("seds", "fit"), "--max-iter", SEDS, "max_iter"),
    (("seds", "fit"), "--objective", SEDS, "objective"), (("seds", "fit"), "--restarts", SEDS, "n_restarts"),
    (("seds", "fit"), "--select", SEDS, "select"),
    (("decompose",), "--library", Decomposer, "library"), (("decompose",), "--reach", Decomposer, "reach"),
    (("decompose",), "--deviation", Decomposer, "deviation"), (("decompose",), "--criterion", Decomposer, "criterion"),
    (("bootstrap",), "--iterations", Bootstrapper, "iterations"),
    (("coarticulate",), "--epochs", Coarticulation, "n_epochs"),
    (("coarticulate",), "--samples", ExpectedCostRefinement, "n_samples"),
])
def test_option_defaults_are_the_library_defaults(path, option, estimator, parameter):
    assert _default(path, option) == default_of(estimator, parameter)


def test_dmp_help_names_the_number_of_features_the_dmp_uses(cli):
    status, out, _ = cli("dmp", "fit", "--help")
    assert status == 0 and "200" not in out and f"default {DMP(forcing='elm')._n_basis()}" in out


def test_a_renamed_library_parameter_fails_loudly():
    with pytest.raises(LookupError, match="no parameter 'n_basis_'"):
        default_of(DMP, "n_basis_")


@pytest.mark.parametrize("path", [path for path, _ in _commands()] + [()])
def test_flags_show_no_value_in_help(cli, path):
    status, out, _ = cli(*path, "--help")
    assert status == 0 and "<bool>" not in out and "--help" in out


def test_flags_still_work_and_take_no_value(cli):
    status, out, _ = cli("version", "--json")
    assert status == 0 and out.startswith("{")


def _fail_with(monkeypatch, error):
    import mplearn.cli._data as data

    def describe(uri):
        raise error
    monkeypatch.setattr(data, "_describe", describe)


@pytest.mark.parametrize("error", [mplearn.MplearnValueError("x must be positive, got -1"),
                                   mplearn.MplearnTypeError("x must be a number, got str")])
def test_mplearn_errors_are_bad_input_one_line_exit_2(cli, monkeypatch, error):
    _fail_with(monkeypatch, error)
    status, out, err = cli("data", "show", "lasa:Angle", "--json")
    assert (status, out, err) == (2, "", f"mplearn: error: {error}\n")


@pytest.mark.parametrize("error", [ValueError("operands could not be broadcast"), TypeError("unhashable type"),
                                   KeyError("n_basis")])
def test_other_exceptions_are_bugs_with_the_traceback_behind_debug(cli, monkeypatch, error):
    _fail_with(monkeypatch, error)
    status, out, err = cli("data", "show", "lasa:Angle", "--json")
    assert status == BUG_STATUS != 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "this is a bug, please report it" in err and "--debug" in err and "Traceback" not in err
    status, _, err = cli("--debug", "data", "show", "lasa:Angle")
    assert status == BUG_STATUS and "Traceback" in err and type(error).__name__ in err


def test_a_library_check_reaches_the_user_as_bad_input(cli):
    status, out, err = cli("dmp", "fit", "--data", "lasa:Angle", "--system", "nope", "--json")
    assert status == 2 and out == "" and "system" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv, extra", [(("bench", "report", "somewhere"), "bench"),
                                         (("serve",), "serve"),
                                         (("robot", "fish"), "robot")])
def test_a_missing_extra_names_the_pip_command(cli, monkeypatch, argv, extra):
    import mplearn._extras as extras
    monkeypatch.setattr(extras, "_installed", lambda module: False)
    status, out, err = cli(*argv)
    assert status == 2 and out == "" and f"pip install 'mplearn[{extra}]'" in err
    assert len(err.strip().splitlines()) == 1
