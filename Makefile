# Quick start: `make demo` and `make test` both set up .venv themselves.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# torch first, pinned: this version's CPU wheel is on the machine; anything else pulls CUDA.
TORCH_SPEC ?= torch==2.13.0
DEMO_OUT ?= out/demo

.PHONY: demo test lint format figures gallery bench maps graphs baselines clean need-data

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

# numba compiles the kernels once into __pycache__: at set-up, not in a timed run
$(VENV)/.core: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e .
	$(BIN)/python -m topo_gym.warm
	touch $@

$(VENV)/.dev: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q "$(TORCH_SPEC)"
	$(BIN)/pip install -q -e ".[dev,train,plots,ray]"
	$(BIN)/python -m topo_gym.warm
	touch $(VENV)/.core $@

demo: $(VENV)/.core
	mkdir -p $(DEMO_OUT)
	$(BIN)/topo-extract office -o $(DEMO_OUT)/office.graph --json $(DEMO_OUT)/office.json --png $(DEMO_OUT)/office.png
	$(BIN)/python -m topo_gym.demo --map office --agents 2 --horizon 300 -o $(DEMO_OUT)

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

# Regenerate the bundled maps and their graphs
maps: $(VENV)/.core
	$(BIN)/python -m extraction.floorplan
	$(BIN)/python -m extraction.bundled --rebuild

clean:
	rm -rf $(VENV) out .pytest_cache
