# Quick start: `make demo` and `make test` both set up .venv themselves.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# torch first, pinned: this version's CPU wheel is on the machine; anything else pulls CUDA.
TORCH_SPEC ?= torch==2.13.0
DEMO_OUT ?= out/demo

.PHONY: demo test lint format figures gallery bench maps graphs baselines study train-all clean need-data

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

# numba compiles the kernels once into __pycache__: at set-up, not in a timed run
$(VENV)/.core: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e .
	$(BIN)/python -m topo_gym.warm
	touch $@

# what loading and training an SB3 model needs (the train extra), torch pinned first
$(VENV)/.train: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q "$(TORCH_SPEC)"
	$(BIN)/pip install -q -e ".[train,plots]"
	$(BIN)/python -m topo_gym.warm
	touch $(VENV)/.core $@

$(VENV)/.dev: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q "$(TORCH_SPEC)"
	$(BIN)/pip install -q -e ".[dev,train,plots,ray]"
	$(BIN)/python -m topo_gym.warm
	touch $(VENV)/.core $(VENV)/.train $@

# extract the office map, evaluate every strategy and models/generalist.zip on it, record
# the learned team, write $(DEMO_OUT)/report.md (agents/demo.py)
demo: $(VENV)/.train
	$(BIN)/python -m agents.demo -o $(DEMO_OUT)

test: $(VENV)/.dev
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest

lint: $(VENV)/.dev
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(VENV)/.dev
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

# Targets that read the data root (patrolling_sim's maps and the dev robot maps, not ours to
# ship; docs/data.md says what they are and where they come from) check it first.
need-data:
	@test -d "$(ANCHORS)/maps" -a -d "$(DATA)/maps" || { echo "make: this target needs the data root $(DATA) (patrolling_sim's maps in anchors/patrolling_sim, the dev robot maps in maps/): set TOPOPATROL_DATA; docs/data.md says where they come from" >&2; exit 2; }

# Overlays of the patrolling_sim anchor maps (not ours to commit): out/figures/
figures: $(VENV)/.dev need-data
	$(BIN)/python benchmarks/figures.py --anchors $(ANCHORS) -o out/figures

# The five dev robot maps at the defaults, with their quality figures: out/gallery/
gallery: $(VENV)/.dev need-data
	TOPOPATROL_DATA=$(DATA) $(BIN)/python benchmarks/real_maps.py --png-dir out/gallery

# every benchmark runs; the target fails at the end if one missed its target
bench: $(VENV)/.dev need-data
	@fail=0; \
	$(BIN)/python benchmarks/extraction_speed.py || fail=1; \
	$(BIN)/python benchmarks/env.py || fail=1; \
	$(BIN)/python benchmarks/agents.py || fail=1; \
	exit $$fail

# The data root (patrolling_sim's anchors, the dev maps; docs/data.md): TOPOPATROL_DATA,
# else the folder shared beside the checkout
DATA := $(if $(TOPOPATROL_DATA),$(TOPOPATROL_DATA),$(abspath $(CURDIR)/../shared))
ANCHORS ?= $(DATA)/anchors/patrolling_sim
SUITE_MAPS := grid example cumberland 1r5 broughton DIAG_labs DIAG_floor1

# Our own graphs of patrolling_sim's maps (for configs/eval/extracted.yaml)
graphs: $(VENV)/.core need-data
	mkdir -p out/graphs
	for m in $(SUITE_MAPS); do $(BIN)/topo-extract $(ANCHORS)/maps/$$m/$$m.yaml --config configs/maps/$$m.yaml -o out/graphs/$$m.graph || exit 1; done

# The baseline tables (docs/baselines.md is written from out/eval/patrolling_sim)
baselines: $(VENV)/.dev need-data graphs
	$(BIN)/topo-eval --config configs/eval/patrolling_sim.yaml -o out/eval/patrolling_sim --resume
	$(BIN)/topo-eval --config configs/eval/extracted.yaml -o out/eval/extracted --resume
	$(BIN)/python -m agents.evaluation.publish out/eval/patrolling_sim --compare out/eval/extracted -o docs/baselines.md

# The learned-vs-heuristic study of the committed models/*.zip (make train-all trains them):
# runs in out/study (resumed), then docs/results.md and docs/results/*.png
study: $(VENV)/.dev need-data
	TOPOPATROL_DATA=$(DATA) $(BIN)/python -m agents.study

# Retrain every committed model from its config (configs/train/NAME.yaml) and publish it
# into models/ (NAME.zip, .yaml, .csv, .json; models/README.md): out/train/NAME
MODELS := office cumberland example grid generalist
train-all: $(VENV)/.dev need-data
	for m in $(MODELS); do \
	  rm -rf out/train/$$m; \
	  TOPOPATROL_DATA=$(DATA) $(BIN)/topo-train configs/train/$$m.yaml -o out/train/$$m || exit 1; \
	  $(BIN)/python -m agents.training.models out/train/$$m $$m || exit 1; \
	done

# Regenerate the bundled maps and their graphs
maps: $(VENV)/.core
	$(BIN)/python -m extraction.floorplan
	$(BIN)/python -m extraction.bundled --rebuild

clean:
	rm -rf $(VENV) out .pytest_cache
