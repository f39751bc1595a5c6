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

# The robot's Python (Ubuntu 24.04): the core tests (but the closed loops marked slow,
# judged over several seeds: pure logic, about 3 minutes) and one end-to-end node test
# run on it too (.ci/run does when it is here). pybullet has no wheel for it on this
# index: pip builds it (~5 min).
PYTHON312 ?= $(shell for p in python3.12 $$(pyenv root 2>/dev/null)/versions/3.12*/bin/python3.12; do \
	"$$p" -c 'import sys; assert sys.version_info[:2] == (3, 12)' 2>/dev/null && echo "$$p" && break; done)
VENV312 ?= .venv312
DEPS312 := $(VENV312)/.dependencies
STAMP312 := $(VENV312)/.installed
# .ci/run builds the 3.12 dependencies in the background (at nice 19) while make test runs;
# this file exists meanwhile.
BUILDING312 := .venv312.building
CORE_TESTS := $(wildcard test/test_*.py) test/bench test/mppi test/physics test/planning
E2E_312 := test/nodes/test_end_to_end.py::test_hallway_goal_reached_by_pushing_the_light_box

.PHONY: demo test test-older test-py312 python312 venv venv312-dependencies lock clean

# Every Python dependency, direct and transitive, installs at the exact version in
# constraints.txt: the versions the tests and the stored benchmarks ran with. `make lock`
# regenerates it on purpose (a fresh venv, newest releases, then pip freeze).
CONSTRAINTS := constraints.txt
# setuptools at Ubuntu 24.04's python3-setuptools (what colcon builds with on the robot);
# a venv's own copy differs per Python (3.11 bundles 65.5, which does not import on 3.12).
SETUPTOOLS := setuptools==68.1.2
PIP_PINNED = python -m pip install --quiet -c $(abspath $(CONSTRAINTS))

$(STAMP): setup.py setup.cfg package.xml requirements-dev.txt $(CONSTRAINTS) Makefile
	$(PYTHON) -m venv $(VENV)
	$(BIN)/$(PIP_PINNED) --upgrade pip setuptools
	$(BIN)/$(PIP_PINNED) -r requirements-dev.txt
	$(BIN)/$(PIP_PINNED) -e .
	touch $(STAMP)

lock:
	rm -rf .venv-lock
	$(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip $(SETUPTOOLS)
	.venv-lock/bin/python -m pip install --quiet -r requirements-dev.txt -e .
	{ echo '# Exact versions of every Python dependency (make lock wrote it on $(shell date -u +%F),'; \
	  echo '# $(shell $(PYTHON) -V)); make installs with it. Regenerate on purpose: make lock.'; \
	  .venv-lock/bin/python -m pip freeze --all --exclude-editable | grep -v '^svg.mppi.ros'; } > $(CONSTRAINTS)
	rm -rf .venv-lock
	@echo "make: wrote $(CONSTRAINTS); rm -rf $(VENV) $(VENV312) to reinstall with it"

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
	$(BIN)/python -m pytest -q --durations=8 test --ignore=test/nodes
	$(BIN)/python -m pytest -q --durations=8 test/nodes

# The slow part (pybullet from source), without touching the source tree: the editable
# install, which writes svg_mppi_ros.egg-info here, comes after.
$(DEPS312): requirements-dev.txt $(CONSTRAINTS) Makefile
	@test -n "$(PYTHON312)" || { echo "make: no Python 3.12 here"; exit 2; }
	$(PYTHON312) -m venv $(VENV312)
	$(VENV312)/bin/$(PIP_PINNED) --upgrade pip setuptools
	$(VENV312)/bin/$(PIP_PINNED) -r requirements-dev.txt pybullet
	touch $(DEPS312)

venv312-dependencies: $(DEPS312)

# The whole suite on the previous releases of the two libraries the physics depends on,
# in a venv of its own: make test-older. numpy one minor older; pybullet's previous
# release, built from source (its wheel was built against numpy 1 and does not import
# under numpy 2; 3.1.9, one minor older, is a source archive only), about 5 minutes.
OLDER_PINS := numpy==2.3.5 pybullet==3.2.6
constraints-older.txt: $(CONSTRAINTS)
	sed $(foreach p,$(OLDER_PINS),-e 's/^$(firstword $(subst ==, ,$(p)))==.*/$(p)/') $< > $@

test-older: constraints-older.txt
	PIP_NO_BINARY=pybullet $(MAKE) test VENV=.venv-older CONSTRAINTS=constraints-older.txt

$(STAMP312): $(DEPS312) setup.py setup.cfg package.xml
	$(VENV312)/bin/$(PIP_PINNED) -e .
	touch $(STAMP312)

test-py312: $(STAMP312)
	PATH=$(abspath $(VENV312)/bin):$$PATH $(VENV312)/bin/python -m pytest -q -m 'not slow' \
		$(CORE_TESTS) $(E2E_312)

python312:
	@echo $(PYTHON312)

clean:
	rm -rf $(VENV) $(VENV312) .venv-older constraints-older.txt $(BUILDING312) build install log out .pytest_cache *.egg-info
