# Quick start: `make run` (set up what the main job needs, then compare the study's three
# strategies on the defaults) and `make test` (set up everything, then lint, type-check,
# build the docs site and run the tests).
VENV ?= .venv
PY := $(VENV)/bin/python
RUN_EXTRAS := render
TEST_EXTRAS := render,train,study,distributed,rllib,dev,docs
# Extra pip arguments for torch, e.g. PyTorch's CPU-only index on a machine without a GPU
# (see README.md): make test TORCH_PIP_ARGS="--index-url $TORCH_CPU_INDEX"
TORCH_PIP_ARGS ?=
PYTEST_WORKERS ?= 2

.PHONY: setup setup-run run test lint docs bench

# The venv itself, with a current pip.
$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install --upgrade pip

# What `make run` needs: the package and the render extra (no torch, Ray or pandas).
setup-run: $(VENV)/.installed-run

$(VENV)/.installed-run: pyproject.toml | $(PY)
	if [ $(VENV)/.installed -nt pyproject.toml ]; then :; \
	else $(PY) -m pip install -e ".[$(RUN_EXTRAS)]"; fi
	touch $@

# Everything (`make test`): torch first, then the package with every extra.
setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml | $(PY)
	# torch 2.13.0 first: a plain `torch` requirement would pull whatever build pip finds.
	$(PY) -m pip install torch==2.13.0 $(TORCH_PIP_ARGS)
	$(PY) -m pip install -e ".[$(TEST_EXTRAS)]"
	touch $@

run: setup-run
	$(VENV)/bin/swarm-decision compare

lint: setup
	$(PY) -m ruff check .
	$(PY) -m mypy

docs: setup
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict --quiet --site-dir $(VENV)/site

test: lint docs
	$(PY) -m pytest -n $(PYTEST_WORKERS) --durations=10

bench: setup
	$(PY) benchmarks/step_throughput.py
