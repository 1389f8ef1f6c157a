# MonoFrontier — quick start: `make demo`, `make test`.
# Debian 12 packages only, installed by `make deps` (idempotent).

BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DEMO_METHODS ?= crf,sparse_map

PACKAGES := build-essential cmake ninja-build pkg-config \
  libopencv-dev libopencv-contrib-dev libeigen3-dev \
  libosmesa6-dev libegl-dev libegl1-mesa-dev libgl-dev libglm-dev \
  libassimp-dev libembree-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev \
  libgtest-dev libgmock-dev libbenchmark-dev libceres-dev chromium \
  python3-numpy python3-opencv pybind11-dev python3-pytest python3-matplotlib \
  clang-14 libfuzzer-14-dev

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

# `make sanitize`: the whole test suite (unit tests, and the GL tests on both
# backends, osmesa and egl) built with AddressSanitizer and
# UndefinedBehaviorSanitizer (clang-14) in its own build folder; any report
# fails. The same build holds the libFuzzer targets of fuzz/ (every library
# also carries libFuzzer's coverage instrumentation), so `make fuzz` after
# `make sanitize` only links and runs them: one instrumented build, not two.
SANITIZE_DIR ?= build-sanitize
SANITIZE_CXX ?= clang++-14
# Extra ctest arguments, e.g. SANITIZE_CTEST_ARGS='-E example_external' for a subset.
SANITIZE_CTEST_ARGS ?=
SANITIZE_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
SANITIZE_CONFIGURE := cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_COMPILER=$(SANITIZE_CXX) \
  -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only -fno-omit-frame-pointer -DNDEBUG" \
  -DMONOFRONTIER_SANITIZE=ON -DMONOFRONTIER_FUZZ=ON $(CMAKE_FLAGS)
# `make fuzz`: every libFuzzer target of fuzz/ for FUZZ_SECONDS each, after
# replaying the inputs that once crashed (fuzz/README.md).
FUZZ_SECONDS ?= 60

.PHONY: all deps blender build python test demo overview bench soak sanitize fuzz fuzz-ci fuzz-runs realism clean

all: build

deps:
	@missing=$$(for p in $(PACKAGES); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; \
	  done); \
	if [ -z "$$missing" ]; then echo "deps: all Debian packages present"; exit 0; fi; \
	echo "deps: installing:" $$missing; \
	if [ "$$(id -u)" != 0 ] && ! command -v sudo >/dev/null; then \
	  echo "deps: not root and no sudo; run as root:"; \
	  echo "  apt-get update && apt-get install -y $$missing"; exit 1; fi; \
	$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing || \
	{ echo "deps: apt failed; install by hand:"; echo "  apt-get install -y $$missing"; exit 1; }

$(BUILD_DIR)/build.ninja:
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: deps $(BUILD_DIR)/build.ninja
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The Python module `monofrontier` (python/, README "Python") into
# $(BUILD_DIR)/python; `make build` builds it too.
python: deps $(BUILD_DIR)/build.ninja
	cmake --build $(BUILD_DIR) -j $(JOBS) --target monofrontier_python

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The main job: the paper's experiment (DESIGN §6) — 240 runs rendered,
# labelled, detected, scored — printed as the paper's Tables 1 and 2 beside
# the sparse-map baseline; report in out/paper/report.html.
demo: build
	$(BUILD_DIR)/bin/monofrontier suite scenarios/paper.yaml --out out/paper --jobs $(JOBS) \
	  --methods $(DEMO_METHODS)
	@echo "tables: out/paper/table.md   report: out/paper/report.html"

# Every canonical world rendered into one contact sheet, and one scenario
# through the detector (`monofrontier demo`).
overview: build
	$(BUILD_DIR)/bin/monofrontier demo --worlds worlds --out out/demo \
	  --scenario scenarios/corridor_30deg_2m.yaml

bench: build
	@for w in corridor_t corridor_l door_open door_closed desk window office; do \
	  for gl in osmesa egl; do \
	    printf '%-12s %-7s ' $$w $$gl; \
	    $(BUILD_DIR)/bin/monofrontier bench render worlds/$$w.yaml --gl $$gl --frames 500 | tail -n 1; \
	  done; \
	done
	@$(BUILD_DIR)/bin/monofrontier dataset scenarios/corridor_30deg_2m.yaml --out out/bench --resume > /dev/null
	@for flow in dis farneback deepflow; do \
	  printf 'detect %-10s ' $$flow; \
	  $(BUILD_DIR)/bin/monofrontier bench detect out/bench/corridor_30deg_2m --flow $$flow --frames 60 | tail -n 3 | tr '\n' ' '; echo; \
	done

# 50 000 frames through one detector: resident memory and open file
# descriptors at the start and the end (README "Soak").
soak: build
	@$(BUILD_DIR)/bin/monofrontier dataset scenarios/corridor_30deg_2m.yaml --out out/bench --resume > /dev/null
	$(BUILD_DIR)/bin/monofrontier bench soak out/bench/corridor_30deg_2m --frames 50000

sanitize: deps
	$(SANITIZE_CONFIGURE)
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	cd $(SANITIZE_DIR) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS) $(SANITIZE_CTEST_ARGS)

fuzz: deps
	$(SANITIZE_CONFIGURE)
	cmake --build $(SANITIZE_DIR) -j $(JOBS) --target fuzzers
	fuzz/run.sh $(SANITIZE_DIR) $(FUZZ_SECONDS)

# CI's fuzz step: the same targets and replays, then FUZZ_CI_SECONDS (60)
# per target with libFuzzer's -seed=1 from a fresh corpus of the seeds.
# `make fuzz-runs`: the same, bounded by a fixed number of executions per
# target instead of time (fuzz/run.sh).
FUZZ_CI_SECONDS ?= 60
fuzz-ci: deps
	$(SANITIZE_CONFIGURE)
	cmake --build $(SANITIZE_DIR) -j $(JOBS) --target fuzzers
	FUZZ_CI_SECONDS=$(FUZZ_CI_SECONDS) fuzz/run.sh $(SANITIZE_DIR) ci

fuzz-runs: deps
	$(SANITIZE_CONFIGURE)
	cmake --build $(SANITIZE_DIR) -j $(JOBS) --target fuzzers
	fuzz/run.sh $(SANITIZE_DIR) runs

# Blender (Cycles), the path-traced reference of `make realism`; only that
# target installs it, never `make deps` (it is ~300 MB with its dependencies).
blender:
	@if command -v blender >/dev/null; then echo "blender: present"; exit 0; fi; \
	echo "blender: installing Debian's blender"; \
	if [ "$$(id -u)" != 0 ] && ! command -v sudo >/dev/null; then \
	  echo "blender: not root and no sudo; run as root:"; \
	  echo "  apt-get update && apt-get install -y blender"; exit 1; fi; \
	$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends blender || \
	{ echo "blender: apt failed; install by hand:"; echo "  apt-get install -y blender"; exit 1; }

# Every canonical world (realistic variant) at its start pose and two more,
# ours against Blender Cycles (README "Checked against a path tracer"): a
# reference missing from tests/data/realism/ or stale is rendered (niced)
# and cached there; the figures of each pose end with luminance_error=.
REALISM_WORLDS ?= corridor_t corridor_l door_open door_closed desk window office
REALISM_ARGS ?=
realism: build blender
	@for w in $(REALISM_WORLDS); do \
	  for p in $$($(BUILD_DIR)/bin/monofrontier bench realism worlds/realistic/$$w.yaml --list-poses); do \
	    echo "== $$w $$p"; \
	    $(BUILD_DIR)/bin/monofrontier bench realism worlds/realistic/$$w.yaml --pose $$p $(REALISM_ARGS) || exit 1; \
	  done; \
	done

clean:
	rm -rf $(BUILD_DIR) $(SANITIZE_DIR)
