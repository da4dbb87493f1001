# geomech-dem: LIGGGHTS-PUBLIC 3.8.0 + src_ext (creep and bonded-particle contact physics).
#   make            set-up + build: apt packages, .venv, LIGGGHTS source, patches, build/bin/liggghts
#   make test       the test suite (what CI runs); make test-robustness: the full 3x-overload matrix
#   make run        the main job on its embedded default (specimen deck + porosity/coordination report)
#   make validate   the validation loop (CI scale; SCALE=paper for the papers' sizes;
#                   CASE=path.toml your own case, CHECK=1 schema check only, OUT=dir report folder)
#   make hidden-study  hidden-effect study on the external-truth sets (not CI; SETS=S01,S02 a subset,
#                   BUDGET_MIN=n start no set after n minutes): validation/results/hidden_study.md
#   make bench      benchmarks (ratios measured side by side in one run)
#   make decks      re-render every deck from templates/
# Variables: LIGGGHTS_SRC=/path/to/LIGGGHTS-PUBLIC (own checkout), NP (MPI ranks), SCALE=ci|paper.
SHELL   := /bin/bash
BUILD   ?= build
PY      := .venv/bin/python
NP      ?= 2
# the validation decks are small: one rank each (their run cache is keyed by the rank count)
VALIDATE_NP ?= 1
SCALE   ?= ci
LIGGGHTS_SRC ?=
JOBS    ?= $(shell nproc)
WITH_VTK ?= 1
APT_PKGS := build-essential openmpi-bin libopenmpi-dev ccache rsync patch xz-utils python3-venv python3-dev \
            $(if $(filter 1,$(WITH_VTK)),libvtk9-dev,)
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

.PHONY: all deps venv source tree liggghts test test-fast test-robustness run decks validate hidden-study bench clean distclean

all: liggghts venv

# ---- system packages (apt-get, only what is missing) ----
$(BUILD)/stamps/apt:
	@mkdir -p $(dir $@)
	@missing=""; for p in $(APT_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "make: installing system packages:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q --no-install-recommends $$missing >$(BUILD)/apt-install.log 2>&1 \
	    || { echo "make: ERROR: apt-get install$$missing failed (see $(BUILD)/apt-install.log)"; exit 1; }; \
	fi
	@touch $@
deps: $(BUILD)/stamps/apt

# ---- Python environment ----
.venv/stamp: requirements.txt pyproject.toml | $(BUILD)/stamps/apt
	@test -x .venv/bin/python || python3 -m venv .venv || { echo "make: ERROR: python3 -m venv failed (is python3-venv installed?)"; exit 1; }
	@.venv/bin/pip install -q --upgrade pip >/dev/null
	@.venv/bin/pip install -q -r requirements.txt || { echo "make: ERROR: pip install -r requirements.txt failed"; exit 1; }
	@.venv/bin/pip install -q --no-deps -e . || { echo "make: ERROR: pip install -e . (tools package) failed"; exit 1; }
	@touch $@
venv: .venv/stamp

# ---- LIGGGHTS source (pristine, verified) ----
$(BUILD)/stamps/source: | $(BUILD)/stamps/apt
	@mkdir -p $(dir $@)
	@BUILD=$(BUILD) LIGGGHTS_SRC="$(LIGGGHTS_SRC)" bash src_ext/build/fetch_liggghts.sh
	@touch $@
source: $(BUILD)/stamps/source

# ---- compile tree: pristine + patches + src_ext overlay (content-synced, always checked) ----
# (serialized with flock: several shells may call make at once)
liggghts: $(BUILD)/stamps/source
	@flock $(BUILD)/.build.lock bash -c 'BUILD=$(BUILD) WITH_VTK=$(WITH_VTK) bash src_ext/build/prepare_tree.sh && \
	  $(MAKE) --no-print-directory -f src_ext/build/liggghts.mk -j$(JOBS) BUILD=$(BUILD) WITH_VTK=$(WITH_VTK)'
tree: liggghts

# ---- tests, main job, validation, benchmarks ----
test: all
	@bash tests/run_tests.sh

test-fast: venv
	@$(PY) -m pytest -q -m "not slow" tests

test-robustness: all
	@$(PY) -m pytest -q -m overload tests/test_robustness.py

run: all
	@$(PY) -m tools run specimen --scale $(SCALE) --np $(NP)

decks: venv
	@$(PY) -m tools deck render-all

validate: all
	@$(PY) -m tools validate $(if $(filter command line environment,$(origin SCALE)),--scale $(SCALE),) --np $(VALIDATE_NP) $(if $(CASE),--case $(CASE),) $(if $(CHECK),--check,) $(if $(OUT),--out $(OUT),)
	@# seed 000 blind predictions of the calibrated CI model (validation/results/seed000_calibration.json)
	@if [ -z "$(CASE)" ] && [ -z "$(CHECK)" ] && [ "$(SCALE)" = "ci" ]; then $(PY) -m tools.direct_shear predict; fi

hidden-study: all
	@nice $(PY) -m tools.validation.study $(if $(SETS),--only $(SETS),) $(if $(BUDGET_MIN),--budget-min $(BUDGET_MIN),)

bench: all
	@$(PY) -m tools bench

clean:
	rm -rf $(BUILD)/obj $(BUILD)/bin $(BUILD)/stage $(BUILD)/src runs

distclean:
	rm -rf $(BUILD) .venv runs
