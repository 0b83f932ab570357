# pegrl: every target depends on the virtual environment, so a fresh clone needs only
# `make test` or `make train-insert`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export MUJOCO_GL ?= egl
export WANDB_MODE ?= offline

.PHONY: install test lint train-insert train-search train-smoke bench clean

install: $(STAMP)

# Idempotent: re-runs pip only when pyproject.toml changes. pip (not uv) so that the
# torch wheel on this machine's disk is used (STACK.md).
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/pytest -q

lint: $(STAMP)
	$(BIN)/ruff check pegrl tests
	$(BIN)/ruff format --check pegrl tests

train-insert: $(STAMP)
	$(BIN)/pegrl train recipes/insert.yaml $(ARGS)

train-search: $(STAMP)
	$(BIN)/pegrl train recipes/search.yaml $(ARGS)

train-smoke: $(STAMP)
	$(BIN)/pegrl train recipes/smoke.yaml $(ARGS)

bench: $(STAMP)
	$(BIN)/pegrl bench physics
	$(BIN)/pegrl bench env

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
