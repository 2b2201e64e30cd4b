#pragma once
// SIGINT and SIGTERM, for the commands that stop cleanly when asked (`campaign`: after the
// batch in flight; `plant-server`: after the session in progress): while a StopOnSignals
// lives, either signal sets stop_requested() (a lock-free atomic, the handler's only work:
// async-signal-safe); the previous handlers come back when it is destroyed. The real-time loop
// has its own (rt::StopOnSignals, inside app::run_realtime).

#include <atomic>
#include <csignal>

namespace hydrosteer::cli {

/// The flag the handler sets; pipelines take it as their `stop` request field.
inline std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
  return flag;
}

// C linkage is one namespace for the whole program: the name says whose handler it is
// (rt has its own for the loop).
extern "C" inline void hydrosteer_cli_stop_signal(int) {
  stop_requested().store(true, std::memory_order_relaxed);
}

class StopOnSignals {
 public:
  StopOnSignals() {
    stop_requested().store(false);
    struct sigaction action {};
    action.sa_handler = hydrosteer_cli_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace hydrosteer::cli
