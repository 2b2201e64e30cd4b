#include "hydrosteer/analysis/paper_results.hpp"

#include <cmath>

namespace hydrosteer::analysis {

std::string_view label(PaperController controller) noexcept {
  switch (controller) {
    case PaperController::kPid: return "PID";
    case PaperController::kAbc: return "ABC";
    case PaperController::kAbsmcDo: return "ABSMC-DO";
  }
  return "?";
}

double log_ratio_distance(std::span<const double> simulated,
                          std::span<const double> paper) noexcept {
  const std::size_t n = simulated.size() < paper.size() ? simulated.size() : paper.size();
  if (n == 0) return std::nan("");
  constexpr double kInvalidCellLog = 6.907755278982137;  // ln 1000
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ratio = simulated[i] / paper[i];
    const double l = (std::isfinite(ratio) && ratio > 0.0) ? std::log(ratio) : kInvalidCellLog;
    sum += l * l;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

}  // namespace hydrosteer::analysis
