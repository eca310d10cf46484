# tlpgen: two commands on a fresh machine, `make sim` and `make test`.
PYTHON ?= python3
OUT    ?= out
# extra arguments of the long targets (the test suite runs each with short settings)
PAPER_ARGS ?=
MODEL_TESTS_ARGS ?=
BENCH_ARGS ?=
HYDRO_ARGS ?=
VENV   := .venv
PY     := $(VENV)/bin/python
# what is installed into the venv, once per pyproject change: the runtime alone (make sim and the
# studies), or with the derivation's and the tests' extras (make test, derive, bench)
RUNTIME := $(VENV)/.installed-runtime
FULL    := $(VENV)/.installed-test

.PHONY: setup derive test sim bench paper model-tests hydro clean

setup: $(FULL)

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(RUNTIME): pyproject.toml | $(VENV)/bin/python
	$(PY) -m pip install --quiet -e .
	touch $(RUNTIME)

$(FULL): pyproject.toml | $(VENV)/bin/python
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(RUNTIME) $(FULL)

## Regenerate generated/ (C sources, manifest, DERIVATION.md) from derivation/; rewrites only what changed.
derive: $(FULL)
	$(PY) -m derivation

## Run the test suite.
test: $(FULL)
	$(PY) -m pytest

## The default job: model 1, load case 2, 1000 s; outputs into out/, summary printed.
sim: $(RUNTIME)
	$(PY) -m tlpgen sim --model 1 --load-case 2 --duration 1000 --out $(OUT)/sim

## The paper's nine cases and out/paper/REPORT.md against Tables 4-6.
paper: $(RUNTIME)
	$(PY) -m tlpgen paper --out $(OUT)/paper $(PAPER_ARGS)

## The 1:135 model tests: out/model_tests/MODEL_TESTS.md (Tables 7, 9, 10).
model-tests: $(RUNTIME)
	$(PY) -m tlpgen model-tests --out $(OUT)/model_tests $(MODEL_TESTS_ARGS)

## Speed and accuracy benchmarks (not tests; the baselines need the derive extra); prints a table and writes out/bench.json.
bench: $(FULL)
	OPENBLAS_NUM_THREADS=1 $(PY) -m tlpgen.studies.bench --out $(OUT)/bench.json $(BENCH_ARGS)

## The presets' hull coefficients (Capytaine BEM, a few minutes) into tlpgen/data/hydro, shipped with tlpgen.
hydro: $(FULL)
	OPENBLAS_NUM_THREADS=1 $(PY) -m tlpgen.hydro.presets $(HYDRO_ARGS)

clean:
	rm -rf out .tlpgen-cache .pytest_cache build *.egg-info
