# Google Benchmark suite: `make bench` runs bin/hydrosteer_bench. Built with the same Release
# flags as the library users link (no -march=native), so the figures are what users get.
add_executable(hydrosteer_bench
  support/allocation_meter.cpp
  support/nominal.cpp
  plant_bench.cpp
  controller_bench.cpp
  closed_loop_bench.cpp
  batch_bench.cpp
  campaign_run_bench.cpp
  memory_bench.cpp
  trace_bench.cpp
  hil_bench.cpp
  campaign_bench.cpp
  campaign_store_bench.cpp
  freqresp_bench.cpp
  identify_bench.cpp)
target_include_directories(hydrosteer_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# campaign_bench.cpp loads a shipped campaign file.
target_compile_definitions(hydrosteer_bench PRIVATE
  HYDROSTEER_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hydrosteer_bench PRIVATE hydrosteer::hydrosteer
                      benchmark::benchmark
                      benchmark::benchmark_main hydrosteer_warnings TBB::tbb)

# Real-time runtime: probe vs runtime side by side, and the lossless soak (bench/README.md,
# "Real-time runtime"). Separate executable: it runs in real time (minutes), not in `make bench`.
add_executable(hydrosteer_rt_bench rt_latency_bench.cpp)
target_link_libraries(hydrosteer_rt_bench PRIVATE hydrosteer::rt benchmark::benchmark
                      hydrosteer_warnings)
