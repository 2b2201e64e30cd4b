#pragma once
/// \file
/// The operating-system options of the real-time loop thread: SCHED_FIFO priority, mlockall,
/// CPU affinity and a pre-faulted stack. Each is asked for once, from the loop thread before its
/// first tick. An option the process may not have (no CAP_SYS_NICE, RLIMIT_MEMLOCK too small,
/// CPU not in the allowed set) is not an error: the loop runs without it, the report says why,
/// and the caller prints one warning per option and records it in rt_stats.json.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hydrosteer::rt {

struct RealtimeOptions {
  int fifo_priority = 0;            ///< SCHED_FIFO priority 1..99; 0: keep SCHED_OTHER
  int cpu = -1;                     ///< pin the loop thread to this CPU; -1: no affinity
  bool lock_memory = false;         ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 0;  ///< touch this much stack before the first tick
};

/// One requested option and what became of it.
struct OptionOutcome {
  std::string option;     ///< "sched_fifo", "mlockall", "cpu_affinity", "prefault_stack"
  std::string requested;  ///< e.g. "priority 80", "cpu 1", "262144 bytes"
  bool granted = false;
  std::string detail;     ///< the reason when refused (strerror and a hint)
};

struct RealtimeReport {
  std::vector<OptionOutcome> options;  ///< only the options that were asked for
  /// One line per refused option, for printing as warnings.
  [[nodiscard]] std::vector<std::string> warnings() const;
};

/// Applies `options` to the calling thread. Never throws for a refused option (see above);
/// may allocate (it runs before the first tick).
[[nodiscard]] RealtimeReport apply_realtime_options(const RealtimeOptions& options);

}  // namespace hydrosteer::rt
