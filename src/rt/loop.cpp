#include "hydrosteer/rt/loop.hpp"

namespace hydrosteer::rt {

std::string_view policy_name(OverrunPolicy policy) noexcept {
  switch (policy) {
    case OverrunPolicy::kContinue: return "continue";
    case OverrunPolicy::kSkip: return "skip";
    case OverrunPolicy::kStopSafely: return "stop_safely";
  }
  return "unknown";
}

std::string_view stop_reason_name(StopReason reason) noexcept {
  switch (reason) {
    case StopReason::kNone: return "none";
    case StopReason::kDurationReached: return "duration_reached";
    case StopReason::kSignal: return "signal";
    case StopReason::kControlCommand: return "ctl_stop";
    case StopReason::kOverrunPolicy: return "overrun_policy";
  }
  return "unknown";
}

}  // namespace hydrosteer::rt
