#pragma once
/// \file
/// The grid of configure-time scans over a horizon (the feasibility demand scan, the peak
/// scaling of multi-sine references and random forces). A scan has a finest step; over a
/// horizon that would need more than kMaxScanIntervals of them the step grows so the scan
/// stays bounded (about a second of work: issue 9, `check` on the longest admissible scenario
/// returns in seconds), and the grid says so, so callers can report the coarser resolution.
/// Times come from integer indices, t_k = start + k * step, never from a running sum.

#include <cmath>
#include <cstdint>

namespace hydrosteer::sim {

inline constexpr std::int64_t kMaxScanIntervals = 10'000'000;

struct ScanGrid {
  double start_s = 0.0;
  double end_s = 0.0;
  double step_s = 0.0;
  std::int64_t intervals = 0;  ///< samples are k = 0..intervals; the last is end_s
  bool coarsened = false;      ///< step_s is larger than the finest step asked for
  [[nodiscard]] double time(std::int64_t k) const noexcept {
    const double t = start_s + static_cast<double>(k) * step_s;
    return t < end_s ? t : end_s;
  }
};

/// A grid over [start_s, end_s] (finite, end >= start) with steps of at most `finest_step_s`,
/// or coarser when that would exceed kMaxScanIntervals.
[[nodiscard]] inline ScanGrid make_scan_grid(double start_s, double end_s,
                                             double finest_step_s) noexcept {
  ScanGrid grid{start_s, end_s, finest_step_s, 0, false};
  const double span = end_s - start_s;
  if (!(span > 0.0) || !(finest_step_s > 0.0)) return grid;
  const double needed = std::ceil(span / finest_step_s);
  if (needed > static_cast<double>(kMaxScanIntervals)) {
    grid.intervals = kMaxScanIntervals;
    grid.step_s = span / static_cast<double>(kMaxScanIntervals);
    grid.coarsened = true;
  } else {
    grid.intervals = static_cast<std::int64_t>(needed);
  }
  return grid;
}

}  // namespace hydrosteer::sim
