#include "hydrosteer/rt/session.hpp"

#include <csignal>

namespace hydrosteer::rt {

namespace {
std::atomic<LoopControl*> g_signal_target{nullptr};
struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

extern "C" void on_stop_signal(int) {
  if (LoopControl* control = g_signal_target.load(std::memory_order_acquire)) {
    control->request_stop(StopReason::kSignal);
  }
}
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<std::uint32_t>::is_always_lock_free,
              "the signal handler needs lock-free atomics");
}  // namespace

StopOnSignals::StopOnSignals(LoopControl& control) {
  g_signal_target.store(&control, std::memory_order_release);
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  g_signal_target.store(nullptr, std::memory_order_release);
}

}  // namespace hydrosteer::rt
