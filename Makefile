# hydrosteer: the two commands a newcomer needs are `make reproduce` and `make test`.
BUILD_DIR ?= build
ASAN_DIR ?= build-asan
TSAN_DIR ?= build-tsan
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
OUT ?= out/reproduce

.PHONY: all deps configure build test test-asan test-tsan bench reproduce clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: deps $(BUILD_DIR)/CMakeCache.txt

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (benchmarks not built).
test-asan: deps
	cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYDROSTEER_SANITIZE=ON \
	  -DHYDROSTEER_BUILD_BENCH=OFF
	cmake --build $(ASAN_DIR) -j $(JOBS)
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

# The real-time runtime's tests (loop, writer and control-socket threads) under ThreadSanitizer.
test-tsan: deps
	cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYDROSTEER_TSAN=ON \
	  -DHYDROSTEER_BUILD_BENCH=OFF
	cmake --build $(TSAN_DIR) -j $(JOBS) --target rt_tests
	TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 $(TSAN_DIR)/bin/rt_tests

# Medians of 5 repetitions (the machine is shared and noisy); bench/README.md explains each figure.
BENCH_FLAGS ?= --benchmark_repetitions=5 --benchmark_display_aggregates_only=true
bench: build
	$(BUILD_DIR)/bin/hydrosteer_bench --benchmark_counters_tabular=true $(BENCH_FLAGS)

# The paper's experiments (docs/experiments.md): builds only the CLI, runs `hydrosteer reproduce`
# (equal-budget tuning, all controllers x scenarios, sensitivity study, figures) and prints the
# report's path as the last line. REPRODUCE_FLAGS e.g. "--quick" or "--gains FILE".
REPRODUCE_FLAGS ?=
reproduce: configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target hydrosteer_cli
	@$(BUILD_DIR)/bin/hydrosteer reproduce --out $(OUT) $(REPRODUCE_FLAGS)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) $(TSAN_DIR)
