# The two commands a newcomer needs: `make demo` and `make test`. Both set up what is missing.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
BUILD := build/py
JOBS ?= 2
EXTRAS ?= test
APT_PACKAGES := g++ cmake ninja-build libeigen3-dev libfcl-dev libccd-dev liborocos-kdl-dev \
                liburdfdom-dev libgtest-dev xvfb xdotool \
                libgl1-mesa-dri
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
export CMAKE_BUILD_PARALLEL_LEVEL := $(JOBS)

.PHONY: setup system-deps venv install test test-fast test-cpp test-py demo sanitize bench clean

setup: system-deps venv install

# Debian packages: apt-get update once, and only when something is missing.
system-deps:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y $$missing; \
	fi

$(VENV)/.stamp: pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.22"
	touch $@

venv: $(VENV)/.stamp

# Editable install with a persistent build dir: a second run only rebuilds what changed.
install: venv
	$(PY) -m pip install --quiet --no-build-isolation -e ".[$(EXTRAS)]" \
	  --config-settings=build-dir=$(BUILD) \
	  --config-settings=cmake.define.GCO_BUILD_TESTS=ON \
	  --config-settings=build.verbose=false

test-cpp: setup
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

test-py: setup
	$(PY) -m pytest -q

test: test-cpp test-py

# The quick loop while working: no physics-heavy, subprocess or GUI tests (under a minute).
test-fast: setup
	$(PY) -m pytest -q -m "not slow and not gui"

demo: setup
	$(VENV)/bin/gco demo --out out

# C++ tests under AddressSanitizer and UBSan, in a build of their own.
sanitize: system-deps
	cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGCO_SANITIZE=ON \
	  -DGCO_BUILD_PYTHON=OFF -DGCO_BUILD_TESTS=ON
	cmake --build build/sanitize -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=0 ctest --test-dir build/sanitize --output-on-failure -j$(JOBS) -E downstream

# The benchmarks; bench/peers.py needs the `bench` extra and Debian's python3-pykdl.
BENCH_APT := python3-pykdl
bench: setup
	@dpkg-query -W -f='$${Status}' $(BENCH_APT) 2>/dev/null | grep -q "ok installed" || \
	  { $(SUDO) apt-get update && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y $(BENCH_APT); }
	$(MAKE) install EXTRAS=test,bench
	for b in bench/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf build out
