"""The public API is annotated (``py.typed``): every parameter and return of what the packages export."""

import importlib
import inspect

import pytest

#: the modules whose exports are checked (everything reachable from a package's ``__all__``): every
#: package of mplearn
MODULES = ["mplearn", "mplearn.io", "mplearn.plot", "mplearn.data", "mplearn._extras", "mplearn.trajectory",
           "mplearn.metrics", "mplearn.demo", "mplearn.baselines", "mplearn.benchmark", "mplearn.bootstrap",
           "mplearn.decompose", "mplearn.dmp", "mplearn.elm", "mplearn.robot", "mplearn.serve", "mplearn.coarticulation", "mplearn.stable"]


def _unannotated(function, name):
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):  # a builtin or a C function
        return []
    missing = [f"{name}({parameter})" for parameter, value in signature.parameters.items()
               if parameter not in ("self", "cls") and value.annotation is inspect.Parameter.empty]
    if signature.return_annotation is inspect.Signature.empty and not name.endswith("__init__"):
        missing.append(f"{name} -> ?")
    return missing


def _exported(module):
    for name in module.__all__:
        value = getattr(module, name)
        if inspect.isclass(value) and value.__module__.startswith("mplearn"):
            for attribute, member in vars(value).items():
                function = member.fget if isinstance(member, property) else getattr(member, "__func__", member)
                if (not attribute.startswith("_") or attribute == "__init__") and inspect.isfunction(function):
                    yield f"{name}.{attribute}", function
        elif inspect.isfunction(value):
            yield name, value


@pytest.mark.parametrize("module", MODULES)
def test_every_exported_function_and_method_is_annotated(module):
    module = importlib.import_module(module)
    missing = [entry for name, function in _exported(module) for entry in _unannotated(function, name)]
    assert missing == []


def test_every_package_is_checked():
    import pkgutil

    import mplearn
    packages = {f"mplearn.{info.name}" for info in pkgutil.iter_modules(mplearn.__path__)
                if info.ispkg and info.name != "cli"}       # the CLI's commands are typer functions
    assert packages <= set(MODULES)


def test_the_package_says_it_is_typed():
    from pathlib import Path

    import mplearn
    assert (Path(inspect.getfile(mplearn)).parent / "py.typed").is_file()
