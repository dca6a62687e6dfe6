# Quick start: `make run` (set up, then compare the study's three strategies on the
# defaults) and `make test` (set up, then lint, type-check and run the tests).
VENV ?= .venv
PY := $(VENV)/bin/python
EXTRAS := render,train,study,distributed,dev

.PHONY: setup run test lint bench

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	# CPU build of torch first: a plain `torch` requirement would pull a CUDA build.
	$(PY) -m pip install torch==2.13.0
	$(PY) -m pip install -e ".[$(EXTRAS)]"
	touch $@

run: setup
	$(VENV)/bin/swarm-decision compare

lint: setup
	$(PY) -m ruff check .
	$(PY) -m mypy

test: lint
	$(PY) -m pytest

bench: setup
	$(PY) benchmarks/step_throughput.py
