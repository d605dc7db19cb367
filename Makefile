# Two entry points on a fresh machine with python3: `make study` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: study test bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: $(BIN)/python setup.cfg pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test]"
	@# byte-compile the package: an editable install under PYTHONDONTWRITEBYTECODE (set on
	@# this machine) would otherwise compile its 13 000 lines again at every start
	$(BIN)/python -m compileall -q exu_bicycle
	@# and the test modules as pytest rewrites their asserts: it reads its cached rewrite under
	@# PYTHONDONTWRITEBYTECODE but writes none, so each test worker rewrote all of them at
	@# every run (~2.5 s of its collection); a test module edited since is rewritten as before
	-PYTHONDONTWRITEBYTECODE= $(BIN)/python -m pytest --collect-only -q -p no:cacheprovider > /dev/null
	touch $@

STUDY := scenarios/critical.toml scenarios/under.toml scenarios/over.toml

## study: set up; run every scenario in scenarios/, then the study (theory, comparison,
## figures, reconciliation) into output/ with output/report.md
study: $(VENV)/.installed
	$(BIN)/exu-bicycle run scenarios/*.toml --out output
	$(BIN)/exu-bicycle report $(STUDY) --sweep scenarios/sweeps/cog.toml --out output

## test: set up and run the test suite on TEST_WORKERS processes (pytest-xdist; the tests that
## share the study's report run on one of them)
TEST_WORKERS ?= 2
test: $(VENV)/.installed
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadgroup

## bench: solve time, sweep throughput, the frequency methods, the driver, the animation
## (figures for the README and docs/performance.md)
bench: $(VENV)/.installed
	$(BIN)/python -m benchmarks.bench_solve --repeat 15
	$(BIN)/python -m benchmarks.bench_sweep --points 1000
	$(BIN)/python -m benchmarks.bench_frequency
	$(BIN)/python -m benchmarks.bench_driver
	$(BIN)/python -m benchmarks.bench_animate

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
