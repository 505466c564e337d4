# One entry point for a fresh machine with nothing but Python 3.11+.
#   make test       set up .venv (locked versions) and run the test suite (what CI runs)
#   make train      set up .venv and run the default experiment (experiments/quickstart.py)
#   make test-slow  the learning tests (not in CI)
#   make lint       ruff check + ruff format --check
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
LOCK   := requirements/ci.lock
# XLA's persistent compilation cache. It lives outside the checkout so that fresh clones on the
# same machine (CI clones afresh every run) reuse it; override to keep it in ./.cache instead.
export JAX_COMPILATION_CACHE_DIR ?= $(HOME)/.cache/hebijax/jax
export MUJOCO_GL ?= egl
PYTEST_ARGS ?= -n 2 --dist loadgroup
WORKDIR ?= runs/quickstart

.PHONY: setup test test-slow lint format train clean

setup: $(STAMP)

$(STAMP): pyproject.toml $(LOCK)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# --no-compile: byte-compile only what is imported, on first import (install 137 s -> 67 s on
	# the 2-core CI machine, warm pip cache, 2026-12-17)
	$(PY) -m pip install -q --no-compile -c $(LOCK) -e '.[dev]'
	touch $(STAMP)

test: $(STAMP)
	mkdir -p $(JAX_COMPILATION_CACHE_DIR)
	$(PY) -m pytest $(PYTEST_ARGS)

test-slow: $(STAMP)
	$(PY) -m pytest -m slow -o addopts='-ra --strict-markers'

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff check --fix .
	$(VENV)/bin/ruff format .

train: $(STAMP)
	$(PY) -m hebijax.train --config=experiments/quickstart.py --workdir=$(WORKDIR)

clean:
	rm -rf $(VENV) .cache .pytest_cache .ruff_cache
