# Two commands do all the set-up on a fresh machine:
#   make demo   - the main job (plan and drive through the hallway world; out/demo)
#   make test   - the whole test suite
# Each creates .venv/ on first use and installs ROS 2 Jazzy's rclpy and messages from
# PyPI, the package (editable) and its test tools.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

# Every process that may join a ROS graph stays on this machine.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 57
export OPENBLAS_NUM_THREADS ?= 1
export MPLBACKEND := Agg
export PATH := $(abspath $(BIN)):$(PATH)

.PHONY: demo test venv clean

$(STAMP): setup.py setup.cfg package.xml requirements-dev.txt Makefile
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade --quiet pip
	$(BIN)/python -m pip install --quiet -r requirements-dev.txt
	$(BIN)/python -m pip install --quiet -e .
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	mkdir -p out/demo
	$(BIN)/svg-mppi plan config/worlds/hallway.yaml --planner svg --png out/demo/plan_hallway_svg.png --json | tee out/demo/plan_hallway_svg.json
	$(BIN)/svg-mppi scenario --seed 7 --out out/demo/random_7.yaml --png out/demo/random_7_svg.png
	$(BIN)/svg-mppi run config/worlds/hallway.yaml --method svg-mppi --png out/demo/run_hallway.png --gif out/demo/run_hallway.gif | tee out/demo/run_hallway.json
	@echo "demo: pictures, run and animation in out/demo/"

test: $(STAMP)
	$(BIN)/python -m pytest -q test

clean:
	rm -rf $(VENV) build install log out .pytest_cache *.egg-info
