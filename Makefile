# weldgen: `make demo` and `make test` set everything up on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
export PYTHONHASHSEED := 0

.PHONY: setup derive derive-check test lint demo bench bench-quick clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

setup: $(STAMP)

## derive: re-derive everything with SymPy and rewrite generated/, REPORT.md and EQUATIONS.md included (about 60 s)
derive: $(STAMP)
	$(BIN)/python -m weldgen_derive

## derive-check: fail if generated/ is not what `make derive` would write
derive-check: $(STAMP)
	$(BIN)/python -m weldgen_derive --check

## lint: ruff, and the import contracts of pyproject.toml (the layers of docs/architecture.md)
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports

## test: lint, then the whole suite (includes the golden diff of generated/)
test: $(STAMP) lint
	$(BIN)/python -m pytest -q

## demo: the main job: plan the paper's skewed-pipe example into out/skewed_pipe
demo: $(STAMP)
	$(BIN)/python -m weldgen_derive --check 2>/dev/null || $(BIN)/python -m weldgen_derive
	$(BIN)/weldgen plan examples/skewed_pipe.toml -o out/skewed_pipe --force
	@echo "see out/skewed_pipe/: trajectory.csv, cell.json, report.json, fig*.png"

BENCH_STAMP := $(VENV)/.bench-stamp
$(BENCH_STAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	touch $(BENCH_STAMP)

## bench: every timing in one pinned process per script (docs/benchmarks.md): the arm
## kernels, the coordinator per sample (benchmarks/report_timing.json, quoted in
## docs/benchmarks.md), weldgen against the pseudoinverse method
## (RMRC), the Robotics Toolbox and Pinocchio with the scaling sweep
## (benchmarks/results.json), the same seven-axis problem on a catalogue arm, the KUKA
## KR 16-2 (benchmarks/results_kr16.json), the layout search (benchmarks/results_layout.json),
## the smooth redundancy method against the paper's rule (benchmarks/results_smooth.json),
## and the clearance check per sample and its share of the plan (benchmarks/results_clearance.json)
bench: $(BENCH_STAMP)
	$(BIN)/python benchmarks/bench_arm.py
	$(BIN)/python benchmarks/bench_report.py
	$(BIN)/python benchmarks/bench_smooth.py
	$(BIN)/python benchmarks/bench_compare.py
	$(BIN)/python benchmarks/bench_compare.py --cell examples/skewed_pipe_kr16.toml \
	    --no-scaling --out benchmarks/results_kr16.json
	$(BIN)/python benchmarks/bench_layout.py
	$(BIN)/python benchmarks/bench_clearance.py

## bench-quick: a fast smoke run of the comparison (ours and RMRC, no peers, no scaling)
bench-quick: $(STAMP)
	$(BIN)/python benchmarks/bench_compare.py --quick --no-peers --no-scaling

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache .hypothesis
