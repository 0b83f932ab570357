# pegrl: every target depends on the virtual environment, so a fresh clone needs only
# `make test` or `make train-insert`. A file target (results/...) has it as an order-only
# prerequisite (`| $(STAMP)`): the venv is made first when missing, but a stamp newer than
# a committed result never makes it stale, so a fresh clone never rewrites its own results.
# Python 3.11 only (pyproject.toml's requires-python): with another `python3`, pass one,
# e.g. `make PY=python3.11 test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export MUJOCO_GL ?= egl
export WANDB_MODE ?= offline

.PHONY: install test test-fast lint train-insert train-search train-smoke seeds bench clean

install: $(STAMP)

# Idempotent: re-runs pip only when pyproject.toml changes. pip, not uv: uv (measured)
# ignored the torch wheel pip's find-links point to and downloaded several GB. $(PY) is
# checked first, so a wrong interpreter stops with one line instead of leaving a .venv
# that pip cannot fill; a .venv of another Python (made before this check) is recreated.
PY_311 := import sys; sys.exit(sys.version_info[:2] != (3, 11))
$(STAMP): pyproject.toml
	@$(PY) -c '$(PY_311)' 2>/dev/null || { echo "pegrl needs Python 3.11, but PY=$(PY) is \
	$$($(PY) --version 2>&1 | head -n 1); pass a 3.11 interpreter: make PY=python3.11 \
	$(or $(MAKECMDGOALS),install)" >&2; exit 1; }
	@$(BIN)/python -c '$(PY_311)' 2>/dev/null || $(PY) -m venv --clear $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/pytest -q

# The quick subset: every test not marked slow (a slow one trains, renders or rolls out
# many episodes); `make test` runs them all.
test-fast: $(STAMP)
	$(BIN)/pytest -q -m "not slow"

lint: $(STAMP)
	$(BIN)/ruff check pegrl tests investigations
	$(BIN)/ruff format --check pegrl tests investigations

# The shipped insert agent (models/insert): recipes/insert.yaml, written out whole
# (randomised scenes with the rim law as teacher, a GRU memory over the last 16
# observations, a 75 mm/s insert tool, a tilt hold on the arm's own tilt, a third of the
# updates, a stop once two annealing tests in a row are perfect; docs/robustness.md). `pegrl export runs/insert --out
# models/insert` ships a run. Its predecessors are in recipes/history/ (e.g.
# INSERT_RECIPE=recipes/history/insert-memory.yaml, the same agent for a 50 mm/s tool), the
# paper's experiment is recipes/paper/insert.yaml.
INSERT_RECIPE ?= recipes/insert.yaml
train-insert: $(STAMP)
	$(BIN)/pegrl train $(INSERT_RECIPE) $(ARGS)

train-search: $(STAMP)
	$(BIN)/pegrl train recipes/search.yaml $(ARGS)

train-smoke: $(STAMP)
	$(BIN)/pegrl train recipes/smoke.yaml $(ARGS)

# What `make train-insert` trains, on 5 seeds (7-11 min each here; resumable: rerun to go
# on), each evaluated on the same 100 held-out seeds beside the guide: results/seeds/<recipe
# file name>/ (results/seeds/insert/ for the shipped recipe).
SEED_RECIPE ?= $(INSERT_RECIPE)
SEED_LIST   ?= 0 1 2 3 4
seeds: $(STAMP)
	$(BIN)/pegrl seeds $(SEED_RECIPE) --seeds $(SEED_LIST) $(ARGS)

bench: $(STAMP)
	$(BIN)/pegrl bench physics
	$(BIN)/pegrl bench env

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache

# ---- The paper's experiments, docs/method.md §7 (pegrl.experiments.ablations, robustness, report) --
# `make ablations` trains every variant x seed of recipes/ablations/ (all on
# recipes/paper/insert.yaml; hours; resumable: rerun to continue) and copies each finished
# run into results/<run>/, which is committed: runs already in results/ are skipped, so
# the matrix completes over several sessions on different machines (`JOBS=2`: two runs at
# a time). `make report` only reads results/ (and runs/) and writes docs/report.md +
# docs/figures/*.png.
SEEDS        ?= 0 1 2
VARIANTS     ?=
JOBS         ?= 1
# Extra recipe overrides for every fresh ablation run, e.g. a shorter budget (the report
# then says "reduced budget" instead of a verdict):
# make ablations ABLATION_SET="train.collector.total_frames=16000 train.replay.batch_size=256"
ABLATION_SET ?=
EVAL_EPISODES ?= 20
# Each kind at two levels (the paper gives none: a base level and a higher one). Control
# noise in normalised action units; `ft` sets the force (N) and the torque (N m) noise to
# the same number (a torque bias of 0.1 N m already tilts the compliant insert guide by
# ~2 deg/s, so `ft` bias levels stay small; `force` and `torque` set one group each).
ROBUST_NOISE ?= gaussian:control:0.1 gaussian:control:0.3 uniform:control:0.1 \
	uniform:control:0.3 bias:control:0.05 bias:control:0.1 gaussian:ft:0.5 gaussian:ft:1 \
	uniform:ft:0.5 uniform:ft:1 bias:ft:0.05 bias:ft:0.1

.PHONY: ablations ablations-dry guide-eval main-robustness robustness report reproduce

# RAY=auto (or local, or HEAD:6379): every run a Ray task on that cluster (docs/scaling.md)
RAY          ?=
ABLATION_ARGS = --seeds $(SEEDS) --jobs $(JOBS) $(if $(VARIANTS),--variants $(VARIANTS)) \
	$(if $(RAY),--ray $(RAY)) $(if $(ABLATION_SET),--set $(ABLATION_SET))

ablations: $(STAMP)
	$(BIN)/pegrl ablations $(ABLATION_ARGS)

ablations-dry: $(STAMP)
	$(BIN)/pegrl ablations $(ABLATION_ARGS) --dry-run

# The guide alone on the paper's recipe: the reference line of the steps-to-complete plots,
# kept in results/guide-insert (skipped when its JSON is there; delete it to redo it), on
# GUIDE_EPISODES seeds (100, the figure docs/report.md compares; fewer for a quick check).
guide-eval: results/guide-insert/robustness/guide.json

GUIDE_EPISODES ?= 100
results/guide-insert/robustness/guide.json: | $(STAMP)
	$(BIN)/pegrl eval recipes/paper/insert.yaml --guide --episodes $(GUIDE_EPISODES) \
		--out runs/guide-insert \
		--noise $(ROBUST_NOISE)
	$(BIN)/pegrl results collect runs/guide-insert

# The learned-vs-guide table of the report: the matrix's full-method seed 0 (its exported
# actor, results/$(MAIN_RUN)/policy: no run folder needed, so any machine can redo it) and
# the guide on the same GUIDE_EPISODES (100) seeds, with and without noise; kept in
# results/main-insert (skipped when its JSON is there; delete it to redo it). ~1 h here on
# one core.
MAIN_RUN ?= abl-full-s0
main-robustness: results/main-insert/robustness/actor.json

results/main-insert/robustness/actor.json: | $(STAMP)
	$(BIN)/pegrl eval results/$(MAIN_RUN)/policy --episodes $(GUIDE_EPISODES) \
		--out results/main-insert \
		--noise $(ROBUST_NOISE)

# Noise robustness of each finished full-method run (Figs. 9-10), then its copy in results/
# refreshed; runs whose results/ copy has robustness/actor.json are skipped unless FORCE=1.
# It needs the run folder (its checkpoint), i.e. the machine that trained the run.
NO_FULL_RUNS := robustness: no runs/abl-full-s* folder here, nothing to evaluate (it needs \
	the machine that trained them: make ablations)
robustness: $(STAMP)
	@for d in runs/abl-full-s*; do \
		[ -d "$$d" ] || { echo "$(NO_FULL_RUNS)"; break; }; \
		n=$$(basename "$$d"); \
		if [ -f "results/$$n/robustness/actor.json" ] && [ -z "$(FORCE)" ]; then \
			echo "robustness: skip $$n (results/$$n has robustness/actor.json; FORCE=1 redoes it)"; \
		elif [ -f "$$d/final_eval.json" ]; then \
			$(BIN)/pegrl eval "$$d" --episodes $(EVAL_EPISODES) --noise $(ROBUST_NOISE) \
				&& $(BIN)/pegrl results collect "$$d" || exit $$?; \
		else echo "robustness: skip $$d (unfinished)"; fi; \
	done

# `make report FORCE=1` replaces docs/report.md even when runs of the matrix are missing or
# below their recipe's budget (refused otherwise; a report of the whole matrix at its
# budget replaces it without FORCE).
report: $(STAMP)
	$(BIN)/pegrl report $(if $(FORCE),--force)

reproduce: ablations guide-eval main-robustness robustness report
