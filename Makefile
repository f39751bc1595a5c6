# Two commands do all the set-up on a fresh machine:
#   make demo   - the main job: the whole ROS graph (mock_vicon, planner, controller,
#                 monitor) drives the hallway world; bag, picture and JSON in out/demo
#   make test   - the whole test suite
# Each creates .venv/ on first use and installs ROS 2 Jazzy's rclpy and messages from
# PyPI, the package (editable) and its test tools.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# ROS 2 Jazzy's launch system is not on PyPI: where its sources are at hand, the tests run
# the launch files with it; elsewhere those tests skip and say why.
LAUNCH_SRC ?= ../shared/ros2_launch
LAUNCH_STAMP := $(VENV)/.launch-installed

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

$(LAUNCH_STAMP): $(STAMP)
	@if [ -x $(LAUNCH_SRC)/install.sh ]; then $(LAUNCH_SRC)/install.sh $(BIN)/python && touch $@; \
	else echo "make: no ROS 2 launch sources here; the launch-file tests will skip"; fi

venv: $(STAMP)

demo: $(STAMP)
	mkdir -p out/demo
	$(BIN)/svg-mppi plan config/worlds/hallway.yaml --planner svg --png out/demo/plan_hallway_svg.png --json | tee out/demo/plan_hallway_svg.json
	$(BIN)/svg-mppi bringup --sim --world config/worlds/hallway.yaml --until-goal --timeout 150 \
		--record out/demo/hallway_bag_$(shell date +%Y%m%d_%H%M%S) --png out/demo/run_hallway_ros.png \
		| tee out/demo/run_hallway_ros.json
	@echo "demo: the ROS graph drove the hallway; plan, run picture, bag and JSON in out/demo/"

test: $(STAMP) $(LAUNCH_STAMP)
	$(BIN)/python -m pytest -q test

clean:
	rm -rf $(VENV) build install log out .pytest_cache *.egg-info
