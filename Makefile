# Quick start: `make run` (set up what the main job needs, then compare the study's three
# strategies on the defaults) and `make test` (set up everything, then lint, type-check,
# build the docs site and run the tests).
VENV ?= .venv
PY := $(VENV)/bin/python
RUN_EXTRAS := render
TEST_EXTRAS := render,train,study,distributed,rllib,dev,docs
LINT_EXTRAS := dev
# The pinned dev and CI stack (pip constraints): every install below reads it;
# `make lock` refreshes it deliberately.
LOCK := constraints.txt
PIP_PIN = $(PY) -m pip install -c $(LOCK)
PIP_VERSION := 26.3.1
# Extra pip arguments for torch, e.g. PyTorch's CPU-only index on a machine without a GPU
# (see README.md): make test TORCH_PIP_ARGS="--index-url $TORCH_CPU_INDEX"
TORCH_PIP_ARGS ?=
PYTEST_WORKERS ?= 2

.PHONY: setup setup-run setup-lint run test lint lint-imports docs bench lock

# The venv itself, with a current pip.
$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install pip==$(PIP_VERSION)

# What `make run` needs: the package and the render extra (no torch, Ray or pandas).
setup-run: $(VENV)/.installed-run

$(VENV)/.installed-run: pyproject.toml $(LOCK) | $(PY)
	if [ $(VENV)/.installed -nt pyproject.toml ] && [ $(VENV)/.installed -nt $(LOCK) ]; then :; \
	else $(PIP_PIN) -e ".[$(RUN_EXTRAS)]"; fi
	touch $@

# What `make lint` needs: the package and the dev tools (no torch or Ray).
setup-lint: $(VENV)/.installed-lint

$(VENV)/.installed-lint: pyproject.toml $(LOCK) | $(PY)
	if [ $(VENV)/.installed -nt pyproject.toml ] && [ $(VENV)/.installed -nt $(LOCK) ]; then :; \
	else $(PIP_PIN) -e ".[$(LINT_EXTRAS)]"; fi
	touch $@

# Everything (`make test`): torch first, then the package with every extra.
setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml $(LOCK) | $(PY)
	# torch 2.13.0 first: a plain `torch` requirement would pull whatever build pip finds.
	$(PIP_PIN) torch==2.13.0 $(TORCH_PIP_ARGS)
	$(PIP_PIN) -e ".[$(TEST_EXTRAS)]"
	touch $@

run: setup-run
	$(VENV)/bin/swarm-decision compare

lint: setup-lint
	$(PY) -m ruff check .
	$(PY) -m mypy
	$(MAKE) --no-print-directory lint-imports

# The layers contract of pyproject.toml. import-linter reads a package from one
# folder, so it runs on the tree a wheel installs: the package folder with
# baselines/ and training/ inside it (their .py files, copied).
LINT_TREE := $(VENV)/lint-tree
lint-imports: setup-lint
	rm -rf $(LINT_TREE)
	mkdir -p $(LINT_TREE)
	find swarm_decision_env -name '*.py' -exec cp --parents {} $(LINT_TREE)/ \;
	for d in baselines training; do \
	  mkdir -p $(LINT_TREE)/swarm_decision_env/$$d; \
	  (cd $$d && find . -name '*.py' -exec cp --parents {} $(abspath $(LINT_TREE))/swarm_decision_env/$$d/ \;); \
	done
	cd $(LINT_TREE) && PYTHONPATH=. $(abspath $(VENV))/bin/lint-imports --no-logo --no-cache \
	  $(abspath pyproject.toml)

docs: setup
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict --quiet --site-dir $(VENV)/site

# setup first, so that lint and docs run on the whole stack.
test: setup lint docs
	$(PY) -m pytest -n $(PYTEST_WORKERS) --durations=10

bench: setup
	$(PY) benchmarks/step_throughput.py

# Refresh the lock on purpose: a fresh venv, every extra at its newest allowed
# version (torch 2.13.0), then pip freeze into $(LOCK). Review the diff, run
# `make test`, commit both.
lock:
	rm -rf .venv-lock
	python3 -m venv .venv-lock
	.venv-lock/bin/python -m pip install pip==$(PIP_VERSION)
	.venv-lock/bin/python -m pip install torch==2.13.0 $(TORCH_PIP_ARGS)
	.venv-lock/bin/python -m pip install -e ".[$(TEST_EXTRAS)]"
	{ sed -n '/^#/p' $(LOCK); .venv-lock/bin/python -m pip freeze --exclude-editable \
	  | sed 's/^torch==2.13.0+.*/torch==2.13.0/'; } > $(LOCK).new
	mv $(LOCK).new $(LOCK)
	rm -rf .venv-lock
