# DP simulator: one entry point for set-up, demo, tests and benchmarks.
# `make demo` and `make test` bootstrap everything on a fresh machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
# DDS stays on loopback unless the user says otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export RMW_IMPLEMENTATION ?= rmw_fastrtps_cpp
export MPLBACKEND ?= Agg

# Package metadata and the config files the packages install into share/.
PKG_FILES := $(wildcard */package.xml */setup.py */setup.cfg src/*/package.xml src/*/setup.py src/*/setup.cfg config/*/*.yaml)

.PHONY: setup demo test bench experiments tune fidelity capability robustness lint format clean

setup: $(VENV)/.deps-stamp install/.build-stamp

$(VENV)/.deps-stamp: requirements.txt
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt
	@# ROS wheels ship package.xml files: keep colcon's crawl out of the venv.
	@touch $(VENV)/COLCON_IGNORE
	@touch $@

# colcon builds every package of the repository: the ROS packages at the top level,
# the pure-Python ones under src/ and config/ (dp_config); symlink install: edits to
# Python sources need no rebuild, only package metadata changes trigger one.
install/.build-stamp: $(VENV)/.deps-stamp $(PKG_FILES)
	mkdir -p log && source $(VENV)/bin/activate && colcon --log-base log build \
		--symlink-install --event-handlers console_cohesion- summary+ > log/colcon-build.txt 2>&1 \
		|| { cat log/colcon-build.txt; exit 1; }
	@tail -n 2 log/colcon-build.txt
	@# The console scripts on the venv's PATH (dp-analyze, dp-bag, dp-batch, dp-campaign,
	@# dp-capability): the installed scripts, run in the
	@# workspace environment (what `ros2 run dp_analysis dp-analyze` runs on a ROS install).
	@for pe in dp_analysis:dp-analyze dp_analysis:dp-bag dp_core:dp-batch dp_core:dp-campaign dp_core:dp-capability; do pkg=$${pe%%:*}; exe=$${pe#*:}; \
		printf '#!/usr/bin/env bash\nexport AMENT_PREFIX_PATH="%s$${AMENT_PREFIX_PATH:+:$$AMENT_PREFIX_PATH}"\nsource "%s/install/setup.bash"\nexec "%s/install/%s/lib/%s/%s" "$$@"\n' \
			"$(CURDIR)/$(VENV)" "$(CURDIR)" "$(CURDIR)" "$$pkg" "$$pkg" "$$exe" > $(VENV)/bin/$$exe; \
		chmod +x $(VENV)/bin/$$exe; done
	@touch $@

# Commands run inside the workspace environment (what `source install/setup.bash` gives).
WS := source $(VENV)/bin/activate && export AMENT_PREFIX_PATH="$$VIRTUAL_ENV$${AMENT_PREFIX_PATH:+:$$AMENT_PREFIX_PATH}" \
	&& source install/setup.bash &&
DEMO_DURATION ?= 500
DEMO_RTF ?= 10

demo: setup
	$(WS) python -m dp_vessel_sim.graph config/scenarios/exp6_full_environment_noise.yaml \
		--duration $(DEMO_DURATION) --rtf $(DEMO_RTF) --analyze

# Two pytest-xdist workers: the graph tests (real-time node graphs) one after another on
# one, the rest beside them (test/graph/conftest.py).
TEST_WORKERS ?= 2
test: setup
	$(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadgroup

MODE ?= batch
experiments: setup
	$(WS) python tools/experiments.py --mode $(MODE)

# LQG vs PID tuned alike on seeds 101-110, compared on held-out seeds 201-220 (2 workers).
tune: setup
	$(PY) tools/tune.py --workers 2

# Project vs reference (ShipX, Blendermann, strip theory) -> results/fidelity.{md,json}
fidelity: setup
	$(PY) tools/fidelity.py

# Storm population (exp5/exp6, 500 held-out seeds each, 600 s runs incl. the 300 s warm-up,
# resumable campaigns under runs/robustness/) and the exp6 fault cases -> results/robustness.{md,json};
# ROBUSTNESS_ARGS+=--graph adds the node-graph fault rows (sourced workspace, rtf 10)
ROBUSTNESS_ARGS ?= --seeds 500 --first 1001 --duration 600 --workers 2
robustness: setup
	$(WS) python tools/robustness.py $(ROBUSTNESS_ARGS)

# DP capability (Level 1 static, Level 3 time domain) of the rated and the thesis azimuths
CAPABILITY_ARGS ?=
capability: setup
	$(VENV)/bin/dp-capability config/capability/supply_rated.yaml --out results/capability $(CAPABILITY_ARGS)
	$(VENV)/bin/dp-capability config/capability/supply_thesis.yaml --out results/capability/thesis \
		$(CAPABILITY_ARGS)

bench: setup
	$(WS) python bench/batch_speed.py
	$(WS) python bench/batch_profile.py
	$(WS) python bench/graph_rtf.py
	$(WS) python bench/campaign_speed.py
	$(WS) python bench/recorder_crash.py
	$(WS) python bench/foxglove_cost.py

lint: setup
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .

format: setup
	$(VENV)/bin/ruff format . && $(VENV)/bin/ruff check --fix .

clean:
	rm -rf build install log
