# The two commands of the README (and `make docs`). Each creates .venv when it is missing and installs into it,
# so a fresh clone with Python 3.11 and make needs nothing else.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test docs bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/wristshock demo -o out

# Two test workers take the two cores: one BLAS thread in each (OpenBLAS would start one a
# core in every process, and four threads fighting over two cores cost CPU for nothing).
test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 \
	  $(BIN)/python -m pytest -n 2 --dist loadgroup --durations=15

# The documentation (docs/_build/html), warnings as errors, after the docstrings' examples;
# the notebooks execute into it with the demo's outputs (made first when out/ has none).
docs: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,docs]'
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -p no:cacheprovider --doctest-modules \
	  recordings ident predict lab wristshock
	test -f out/player.json || $(BIN)/wristshock demo -o out
	WRISTSHOCK_OUT=$(CURDIR)/out $(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html
	@echo "docs: docs/_build/html/index.html"

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf out .pytest_cache docs/_build docs/api/generated
