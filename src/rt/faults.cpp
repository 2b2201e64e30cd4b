#include "hydrosteer/rt/faults.hpp"

#include <cmath>
#include <stdexcept>

namespace hydrosteer::rt {

std::vector<FaultWindow> fault_windows(const std::vector<FaultSpec>& faults, double period_s) {
  if (faults.size() > kMaxFaults) {
    throw std::invalid_argument("at most 32 entries in [faults]");
  }
  std::vector<FaultWindow> windows;
  for (const auto& f : faults) {
    FaultWindow w;
    w.first_tick = static_cast<std::int64_t>(std::llround(f.start_s / period_s));
    if (f.duration_s > 0.0) {
      w.end_tick = w.first_tick +
                   std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(f.duration_s / period_s)));
    }
    windows.push_back(w);
  }
  return windows;
}

}  // namespace hydrosteer::rt
