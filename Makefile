# hydrosteer: the two commands a newcomer needs are `make reproduce` and `make test`.
BUILD_DIR ?= build
ASAN_DIR ?= build-asan
TSAN_DIR ?= build-tsan
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
OUT ?= out/reproduce

.PHONY: all deps configure build install test test-asan test-tsan fuzz bench reproduce docs clean \
  format format-check tidy

all: build

deps:
	@scripts/install-deps.sh

# Ninja when installed (install-deps.sh installs it): it keeps both cores busy across targets and
# logs each step's time in <build>/.ninja_log. A tree keeps the generator it was configured with.
NINJA := $(shell command -v ninja 2>/dev/null)
generator_for = $(if $(wildcard $(1)/CMakeCache.txt),,$(if $(NINJA),-G Ninja,))

# Configures once; again whenever CMAKE_FLAGS is given (e.g. .ci/run's -DHYDROSTEER_WERROR=ON).
configure: deps
	@if [ ! -f $(BUILD_DIR)/CMakeCache.txt ] || [ -n "$(CMAKE_FLAGS)" ]; then \
	  cmake -S . -B $(BUILD_DIR) $(call generator_for,$(BUILD_DIR)) -DCMAKE_BUILD_TYPE=Release \
	    $(CMAKE_FLAGS); fi

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The CLI (bin/hydrosteer), the scripts it runs (share/hydrosteer/python), the Python module
# (lib/python3.X/dist-packages/hydrosteer, on Debian's path for /usr/local and /usr), the libraries, headers and CMake package, under PREFIX.
# scripts/check_fresh_install.sh checks it from a fresh clone. It builds only what it installs
# (the target hydrosteer_installables), not the test and benchmark suites.
PREFIX ?= /usr/local
install: configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target hydrosteer_installables
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# C++ formatting (.clang-format, clang-format-14): format-check fails on a C++ line changed since
# the formatting base that clang-format would change, and prints the diff (.ci/run runs it
# first); format reformats those lines. `scripts/check_format.sh --all` checks whole files.
format-check: deps
	scripts/check_format.sh
format: deps
	scripts/check_format.sh --fix

# clang-tidy-14 with .clang-tidy over the library's sources (needs a configured $(BUILD_DIR) for its
# compile_commands.json). Advisory: not part of .ci/run (about 10 s a file on this machine).
tidy: configure
	git ls-files 'src/*.cpp' | xargs clang-tidy-14 -p $(BUILD_DIR) --quiet

# The API reference from the headers (Doxygen; any warning fails): $(BUILD_DIR)/docs/api/html.
docs: configure
	cmake --build $(BUILD_DIR) --target docs
	@echo "API reference: $(BUILD_DIR)/docs/api/html/index.html"

# The ASan+UBSan build uses clang: it compiles instrumented code 2-3x faster than GCC (measured on
# src/io/config.cpp and two test files), and one clang ASan+UBSan tree serves both the suite and
# the libFuzzer targets, so CI builds the library with ASan once. -O2, not -O1: at -O1 clang
# leaves Eigen's fixed-size accessors (coeff, coeffRef) as calls in the plant's derivative, which
# made identifying rig A under ASan take 1008 s against 17.5 s in Release (RigA's test alone).
# Measured on this 2-core machine, one tree after the other, ccache off: the build took 452 s at
# -O1 and 470 s at -O2, the suite 852 s and 502 s (RigA 661 s and 273 s of it). The checks are
# the same (UBSan's are inserted before the optimiser runs, ASan's on every access left); line
# tables only keep the traces readable, inlined frames included, without -g's compile time.
SAN_CXX ?= clang++-14
SAN_CC ?= clang-14
SAN_BUILD_FLAGS = -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" -DHYDROSTEER_BUILD_BENCH=OFF
# The ASan tree also holds the fuzz targets (HYDROSTEER_FUZZ instruments for coverage too, except
# what fuzz/coverage_ignorelist.txt.in lists: the code no fuzz input reaches, which the suite runs
# hot); `make fuzz` configures it with the same flags, so after `make test-asan` it only builds
# what is new.
ASAN_CONFIGURE = CXX=$(SAN_CXX) CC=$(SAN_CC) cmake -S . -B $(ASAN_DIR) $(call generator_for,$(ASAN_DIR)) \
  $(SAN_BUILD_FLAGS) -DHYDROSTEER_SANITIZE=ON -DHYDROSTEER_FUZZ=ON $(CMAKE_FLAGS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (benchmarks not built).
test-asan: deps
	$(ASAN_CONFIGURE)
	cmake --build $(ASAN_DIR) -j $(JOBS)
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

# The real-time runtime's tests (loop, writer and control-socket threads) under ThreadSanitizer.
# GCC here: clang's static TSan runtime defines operator new/delete itself, which collides with
# the allocation counter the tests replace them with; GCC's shared libtsan lets them be replaced.
# The rt tests link only the rt component (38 files), so GCC's slower instrumented build is cheap.
test-tsan: deps
	cmake -S . -B $(TSAN_DIR) $(call generator_for,$(TSAN_DIR)) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DHYDROSTEER_BUILD_BENCH=OFF \
	  -DHYDROSTEER_TSAN=ON $(CMAKE_FLAGS)
	cmake --build $(TSAN_DIR) -j $(JOBS) --target rt_tests
	TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 $(TSAN_DIR)/bin/rt_tests
# libFuzzer targets (fuzz/), built in the clang ASan+UBSan tree (-fsanitize=fuzzer on the targets,
# fuzzer-no-link coverage in the library), then each target for FUZZ_SECONDS seconds, one after
# another, seeded with the shipped files. The growing corpora and any crash inputs stay in
# $(FUZZ_DIR)/corpus and $(FUZZ_DIR)/artifacts.
FUZZ_DIR = $(ASAN_DIR)
FUZZ_SECONDS ?= 60
FUZZ_FLAGS ?= -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
FUZZ_TARGETS = fuzz_scenario_toml fuzz_csv fuzz_gains_json
seeds_fuzz_scenario_toml = scenarios tests/io/data
seeds_fuzz_csv = scenarios tests/io/data
seeds_fuzz_gains_json = fuzz/seeds/gains_json
fuzz: deps
	$(ASAN_CONFIGURE)
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(FUZZ_TARGETS)
	@mkdir -p $(FUZZ_DIR)/artifacts $(addprefix $(FUZZ_DIR)/corpus/,$(FUZZ_TARGETS))
	$(foreach t,$(FUZZ_TARGETS),$(FUZZ_DIR)/bin/$(t) -max_total_time=$(FUZZ_SECONDS) $(FUZZ_FLAGS) \
	  -artifact_prefix=$(FUZZ_DIR)/artifacts/$(t)- $(FUZZ_DIR)/corpus/$(t) $(seeds_$(t)) &&) true

# Medians of 5 repetitions (the machine is shared and noisy); bench/README.md explains each figure.
BENCH_FLAGS ?= --benchmark_repetitions=5 --benchmark_display_aggregates_only=true
bench: build
	$(BUILD_DIR)/bin/hydrosteer_bench --benchmark_counters_tabular=true $(BENCH_FLAGS)

# The paper's experiments (docs/experiments.md): builds the CLI and the Python module (what
# `make install` installs: hydrosteer_installables, not the tests), runs `hydrosteer reproduce`
# (equal-budget tuning, all controllers x scenarios, sensitivity study, figures) and prints the
# report's path as the last line; the README's Python example runs right after it
# (PYTHONPATH=$(BUILD_DIR)/python). REPRODUCE_FLAGS e.g. "--quick" or "--gains FILE".
REPRODUCE_FLAGS ?=
reproduce: configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target hydrosteer_installables
	@$(BUILD_DIR)/bin/hydrosteer reproduce --out $(OUT) $(REPRODUCE_FLAGS)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) $(TSAN_DIR)
