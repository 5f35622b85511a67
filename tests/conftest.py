"""Shared fixtures of the test suite."""

import pytest

from mplearn.cli import main


@pytest.fixture
def cli(capsys):
    """Run the ``mplearn`` CLI in-process: ``cli(*argv) -> (exit status, stdout, stderr)``."""

    def run(*argv):
        try:
            main([str(arg) for arg in argv])
            status = 0
        except SystemExit as stop:
            status = stop.code
        captured = capsys.readouterr()
        return status, captured.out, captured.err

    return run


# hypothesis: a few examples per property in `make test`, many in `make fuzz`
# (HYPOTHESIS_PROFILE=fuzz); no deadline, since the machine may be shared.
try:
    import os

    from hypothesis import HealthCheck, settings
except ImportError:  # hypothesis is a dev dependency
    pass
else:
    _common = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large],
               "derandomize": True}
    settings.register_profile("default", max_examples=25, **_common)
    settings.register_profile("fuzz", max_examples=3000, **{**_common, "derandomize": False})
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
