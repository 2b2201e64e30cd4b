#include "hydrosteer/rt/realtime_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include <fmt/format.h>

namespace hydrosteer::rt {

namespace {

std::string error_text(int error) { return std::strerror(error); }

/// Touches `bytes` of stack so that the pages exist (and, after mlockall, stay) before the
/// first tick; a page fault in a tick would cost tens of microseconds.
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  [[maybe_unused]] volatile unsigned char chunk[kChunk];  // written only to fault pages in
  for (std::size_t i = 0; i < kChunk; i += 64) chunk[i] = 0;
  if (bytes > kChunk) touch_stack(bytes - kChunk);
}

}  // namespace

std::vector<std::string> RealtimeReport::warnings() const {
  std::vector<std::string> out;
  for (const auto& o : options) {
    if (!o.granted) {
      out.push_back(fmt::format("warning: {} ({}) not available: {}; running without it",
                                o.option, o.requested, o.detail));
    }
  }
  return out;
}

RealtimeReport apply_realtime_options(const RealtimeOptions& options) {
  RealtimeReport report;
  if (options.lock_memory) {
    OptionOutcome o{"mlockall", "MCL_CURRENT|MCL_FUTURE", false, ""};
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      o.granted = true;
    } else {
      const int error = errno;
      o.detail = error_text(error) +
                 (error == ENOMEM || error == EPERM
                      ? " (raise RLIMIT_MEMLOCK, e.g. ulimit -l unlimited, or grant CAP_IPC_LOCK)"
                      : "");
    }
    report.options.push_back(o);
  }
  if (options.cpu >= 0) {
    OptionOutcome o{"cpu_affinity", fmt::format("cpu {}", options.cpu), false, ""};
    cpu_set_t set;
    CPU_ZERO(&set);
    if (options.cpu >= CPU_SETSIZE) {
      o.detail = fmt::format("cpu index beyond CPU_SETSIZE ({})", CPU_SETSIZE);
    } else {
      CPU_SET(static_cast<std::size_t>(options.cpu), &set);
      const int error = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      if (error == 0) {
        o.granted = true;
      } else {
        o.detail = error_text(error) + " (is the CPU online and in this process's cpuset?)";
      }
    }
    report.options.push_back(o);
  }
  if (options.fifo_priority > 0) {
    OptionOutcome o{"sched_fifo", fmt::format("priority {}", options.fifo_priority), false, ""};
    sched_param param{};
    param.sched_priority = options.fifo_priority;
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (error == 0) {
      o.granted = true;
    } else {
      o.detail = error_text(error) +
                 (error == EPERM ? " (needs root, CAP_SYS_NICE or an rtprio limit in "
                                   "/etc/security/limits.conf)"
                                 : "");
    }
    report.options.push_back(o);
  }
  if (options.prefault_stack_bytes > 0) {
    OptionOutcome o{"prefault_stack", fmt::format("{} bytes", options.prefault_stack_bytes), true,
                    ""};
    touch_stack(options.prefault_stack_bytes);
    report.options.push_back(o);
  }
  return report;
}

}  // namespace hydrosteer::rt
