# hydrosteer: the two commands a newcomer needs are `make reproduce` and `make test`.
BUILD_DIR ?= build
ASAN_DIR ?= build-asan
TSAN_DIR ?= build-tsan
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
OUT ?= out/reproduce

.PHONY: all deps configure build test test-asan test-tsan fuzz bench reproduce clean

all: build

deps:
	@scripts/install-deps.sh

# Configures once; again whenever CMAKE_FLAGS is given (e.g. .ci/run's -DHYDROSTEER_WERROR=ON).
configure: deps
	@if [ ! -f $(BUILD_DIR)/CMakeCache.txt ] || [ -n "$(CMAKE_FLAGS)" ]; then \
	  cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS); fi

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (benchmarks not built).
test-asan: deps
	cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYDROSTEER_SANITIZE=ON \
	  -DHYDROSTEER_BUILD_BENCH=OFF $(CMAKE_FLAGS)
	cmake --build $(ASAN_DIR) -j $(JOBS)
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

# The real-time runtime's tests (loop, writer and control-socket threads) under ThreadSanitizer.
test-tsan: deps
	cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYDROSTEER_TSAN=ON \
	  -DHYDROSTEER_BUILD_BENCH=OFF
	cmake --build $(TSAN_DIR) -j $(JOBS) --target rt_tests
	TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 $(TSAN_DIR)/bin/rt_tests
# libFuzzer targets (fuzz/): a separate clang build with -fsanitize=fuzzer,address,undefined,
# then each target for FUZZ_SECONDS seconds, one after another, seeded with the shipped files.
# The growing corpora and any crash inputs stay in $(FUZZ_DIR)/corpus and $(FUZZ_DIR)/artifacts.
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_FLAGS ?= -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
FUZZ_TARGETS = fuzz_scenario_toml fuzz_csv fuzz_gains_json
seeds_fuzz_scenario_toml = scenarios tests/io/data
seeds_fuzz_csv = scenarios tests/io/data
seeds_fuzz_gains_json = fuzz/seeds/gains_json
fuzz: deps
	CXX=clang++-14 CC=clang-14 cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DHYDROSTEER_FUZZ=ON -DHYDROSTEER_BUILD_TESTS=OFF -DHYDROSTEER_BUILD_BENCH=OFF \
	  -DHYDROSTEER_BUILD_APPS=OFF
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(FUZZ_TARGETS)
	@mkdir -p $(FUZZ_DIR)/artifacts $(addprefix $(FUZZ_DIR)/corpus/,$(FUZZ_TARGETS))
	$(foreach t,$(FUZZ_TARGETS),$(FUZZ_DIR)/bin/$(t) -max_total_time=$(FUZZ_SECONDS) $(FUZZ_FLAGS) \
	  -artifact_prefix=$(FUZZ_DIR)/artifacts/$(t)- $(FUZZ_DIR)/corpus/$(t) $(seeds_$(t)) &&) true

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
	rm -rf $(BUILD_DIR) $(ASAN_DIR) $(TSAN_DIR) $(FUZZ_DIR)
