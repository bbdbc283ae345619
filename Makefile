# MILAbot: the two commands of the README, and the steps they are made of.
#   make demo   set up this machine, build, and run the main job on the built-in default
#   make test   set up this machine, build, and run every test (CTest, pytest, ruff, the
#               embedded compile check, the browser tests)
.PHONY: all setup build demo test test-native test-python test-browser lint embedded-check bench fuzz clean

BUILD_DIR ?= build
VENV := .venv
PY := $(VENV)/bin/python
JOBS ?= $(shell nproc)

all: build

setup:
	@bash tools/setup.sh

build: setup
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@MILABOT_BUILD_DIR=$(abspath $(BUILD_DIR)) $(VENV)/bin/milabot demo

test: build
	@$(MAKE) --no-print-directory test-native test-python lint embedded-check test-browser

test-native:
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

test-python:
	@MILABOT_BUILD_DIR=$(abspath $(BUILD_DIR)) $(PY) -m pytest -q host/tests

lint:
	@$(VENV)/bin/ruff check host
	@$(VENV)/bin/ruff format --check host

# The twin's browser tests (headless Debian Chromium through playwright-core); the live test runs
# the milabot-sim of this build.
test-browser:
	@MILABOT_BUILD_DIR=$(abspath $(BUILD_DIR)) MILABOT_PYTHON=$(abspath $(PY)) npm test --prefix host/twin

embedded-check: setup
	@$(PY) tools/embedded_check.py

# Every benchmark, each printing its own figures (meshes from ../shared/meshes unless MILABOT_MESHES).
bench: build
	@set -e; for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b; done

# libFuzzer + ASan/UBSan run of the bus frame decoders (FUZZ_SECONDS, default 30; tools/fuzz_bus.sh).
fuzz:
	@bash tools/fuzz_bus.sh $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD_DIR)
