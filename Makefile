# weldgen: `make demo` and `make test` set everything up on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
export PYTHONHASHSEED := 0

.PHONY: setup derive derive-check test lint demo bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

setup: $(STAMP)

## derive: re-derive everything with SymPy and rewrite generated/, REPORT.md included (about 60 s)
derive: $(STAMP)
	$(BIN)/python -m derive

## derive-check: fail if generated/ is not what `make derive` would write
derive-check: $(STAMP)
	$(BIN)/python -m derive --check

lint: $(STAMP)
	$(BIN)/ruff check .

## test: lint, then the whole suite (includes the golden diff of generated/)
test: $(STAMP) lint
	$(BIN)/python -m pytest -q

## demo: the main job: plan the paper's skewed-pipe example into out/skewed_pipe
demo: $(STAMP)
	$(BIN)/python -m derive --check 2>/dev/null || $(BIN)/python -m derive
	$(BIN)/weldgen plan examples/skewed_pipe.toml -o out/skewed_pipe --force
	@echo "see out/skewed_pipe/: trajectory.csv, cell.json, report.json, fig*.png"

## bench: timings (arm kernels as ratios measured in one run; the coordinator per sample
## for generated/REPORT.md, written to benchmarks/report_timing.json: `make derive` after)
bench: $(STAMP)
	$(BIN)/python benchmarks/bench_arm.py
	$(BIN)/python benchmarks/bench_report.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache .hypothesis
