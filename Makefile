# `make demo` and `make test` work on a fresh machine with only Python 3.11+:
# each creates .venv when missing and (re)installs the project only when
# pyproject.toml changed since the last install.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test fuzz bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[all,dev,docs]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/mplearn demo --out out

# lint (ruff), types of the public API (mypy, see pyproject.toml), then the tests
test: $(STAMP)
	$(BIN)/python -m ruff check .
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest -n auto --dist loadfile

# property and fuzz tests with thousands of examples each (a few in `make test`), and the two
# generated corpora of hostile inputs with the orphan tests (also in `make test`)
fuzz: $(STAMP)
	HYPOTHESIS_PROFILE=fuzz $(BIN)/python -m pytest tests/test_fuzz_loaders.py tests/test_properties.py \
		tests/test_reliability.py tests/test_orphans.py

# every main job in the default environment (no thread variable), ratios measured in one run:
# docs/results/performance.md (+ .png), about 9 minutes; BENCH_ARGS=--quick for a shorter run
bench: $(STAMP)
	$(BIN)/python benchmarks/performance.py $(BENCH_ARGS)

# the documentation site (Sphinx, numpydoc, sphinx-gallery; the `docs` extra, which the tests of
# the reference need too), built offline with warnings as errors: docs/_build/html/index.html
.PHONY: docs

docs: $(STAMP)
	$(BIN)/python -m sphinx -b html -W --keep-going -q -d docs/_build/doctrees docs docs/_build/html

clean:
	rm -rf $(VENV) out .pytest_cache docs/_build docs/gallery docs/api/generated
