#pragma once
/// \file
/// CPU-time clocks for the benchmarks' own timers. The machine is shared: wall time includes
/// the time other processes hold the cores, CPU time counts only the time spent on our work.
/// Google Benchmark's "CPU" column is the benchmark thread's CPU time; these match it.

#include <time.h>

namespace hydrosteer::bench {

/// CPU seconds consumed by the calling thread.
[[nodiscard]] inline double thread_cpu_s() noexcept {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// CPU seconds consumed by all threads of the process (the TBB workers included).
[[nodiscard]] inline double process_cpu_s() noexcept {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace hydrosteer::bench
