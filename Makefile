# polywear_ros: every target sets itself up on a fresh machine (venv, pinned ROS 2 Jazzy wheels,
# CMake path rewrite, colcon build) and is a no-op for the set-up when nothing changed.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
PYTHON ?= python3
VENV := .venv
VENV_STAMP := $(VENV)/.polywear-installed
BUILD_STAMP := install/.polywear-built
ENV := source tools/env.sh &&
PIP_QUIET := --disable-pip-version-check --no-input -q
BUILD_INPUTS := $(wildcard msg/*.msg) msg/CMakeLists.txt msg/package.xml package.xml setup.py \
	setup.cfg $(wildcard config/*.yaml) $(wildcard launch/*.yaml) $(wildcard resource/*)

.PHONY: all venv build check test fuzz demo bench soak lint clean distclean
all: build

$(VENV_STAMP): requirements/lock.txt tools/fix_cmake_paths.py
	@test -x $(VENV)/bin/python || { echo "bootstrap: creating $(VENV)"; $(PYTHON) -m venv $(VENV); }
	@echo "bootstrap: installing the pinned requirements (requirements/lock.txt)"
	@$(VENV)/bin/python -m pip install $(PIP_QUIET) -r requirements/lock.txt 2>&1 | grep -v "is ignored: it is neither" || true
	@$(VENV)/bin/python -c "import rclpy, rosbags, numba, scipy" 
	@$(VENV)/bin/python tools/fix_cmake_paths.py $(VENV)
	@touch $@

$(BUILD_STAMP): $(VENV_STAMP) $(BUILD_INPUTS)
	@echo "bootstrap: colcon build --base-paths . msg --symlink-install"
	@mkdir -p log
	@$(ENV) colcon build --base-paths . msg --symlink-install \
		--event-handlers console_cohesion- console_stderr+ > log/colcon-build.txt 2>&1 \
		|| { tail -n 60 log/colcon-build.txt; exit 1; }
	@# The polywear command on the venv's PATH (the node executables stay in lib/polywear_ros).
	@ln -sf ../../install/polywear_ros/lib/polywear_ros/polywear $(VENV)/bin/polywear
	@touch $@

# The venv alone: the underlay of a ws/src workspace here (README, For ROS users).
venv: $(VENV_STAMP)

build: $(BUILD_STAMP)

# tools/test_services.sh installs (apt-get, when missing) and starts what the tests need: a
# throw-away PostgreSQL server on loopback (POLYWEAR_TEST_PG_URL) and Debian's chromium.
# The monitoring kernels go into the numba cache first (about 30 s cold, 4 s warm): a node
# started by a test would otherwise compile them while the replayed blocks wait, and lag, and
# two tests compiling at once on 2 cores overran a 60 s timeout. numba keys its cache by the
# source path, and the package is imported from two: install/ (the `polywear` command, the
# nodes) and the source tree (pytest, `python -m`); both are warmed, side by side.
test: $(BUILD_STAMP)
	@$(ENV) echo "test: the monitoring kernels into the numba cache (analyze data/demo_bag)" \
		&& { polywear analyze data/demo_bag > /dev/null & \
		python -m polywear_ros.cli.main analyze data/demo_bag > /dev/null & wait -n && wait -n; }
	@$(ENV) POLYWEAR_REQUIRE_ROS=1 POLYWEAR_REQUIRE_PG=1 tools/test_services.sh \
		python -m pytest -n 2 --dist loadgroup

# The fuzz targets (test/test_fuzz_*.py, docs/decisions.md D49) run longer than in make test:
# FUZZ_EXAMPLES examples each (make test: 40-60), fresh random ones every run (hypothesis'
# explore profile; a failing example is kept in .hypothesis/ and replayed first next time).
FUZZ_EXAMPLES ?= 2000
fuzz: $(BUILD_STAMP)
	@$(ENV) POLYWEAR_REQUIRE_ROS=1 POLYWEAR_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) \
		HYPOTHESIS_PROFILE=explore python -m pytest -m fuzz -p no:cacheprovider \
		--hypothesis-show-statistics -o addopts="" --timeout=0 test/test_fuzz_*.py

demo: $(BUILD_STAMP)
	@$(ENV) polywear demo

bench: $(BUILD_STAMP)
	@$(ENV) for script in bench/bench_*.py; do echo "== $$script"; python "$$script"; done

# The demo suite for an hour at 5x (not part of bench: bench/soak_suite.py --duration-s S).
soak: $(BUILD_STAMP)
	@$(ENV) python bench/soak_suite.py

# The gates CI runs before the tests (.ci/run): lint, formatting, the layer contracts, types.
LINT_PATHS := polywear_ros test bench tools
check: $(VENV_STAMP)
	@$(ENV) echo "check: ruff check" && ruff check $(LINT_PATHS)
	@$(ENV) echo "check: ruff format --check" && ruff format --check $(LINT_PATHS)
	@$(ENV) echo "check: lint-imports (.importlinter)" && lint-imports --no-cache
	@$(ENV) echo "check: mypy (setup.cfg)" && mypy polywear_ros

lint: check

# Also the numba kernel cache (NUMBA_CACHE_DIR of tools/env.sh) and any cache numba wrote beside
# the sources when run without it.
clean:
	rm -rf build install log .cache
	find polywear_ros -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
