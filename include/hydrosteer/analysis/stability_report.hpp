#pragma once
/// \file
/// The text of `hydrosteer check gains`: the Lyapunov certificate of ABSMC-DO (paper Section
/// 3.3, as corrected in docs/controllers.md) -- Q with its eigenvalues, condition (30), and the
/// observer-error requirement on eps -- and whether it passes.

#include <optional>
#include <string>
#include <string_view>

#include "hydrosteer/control/absmc_do.hpp"

namespace hydrosteer::analysis {

struct StabilityReport {
  std::string text;  ///< the rendered certificate, ending with "Result: PASS" or "Result: FAIL"
  bool pass = false;  ///< Q positive definite, condition (30), and eps sufficient when rho given
};

/// Checks the gains against their table (throws std::invalid_argument naming the key and its
/// valid range) and certifies them; `disturbance_rate_bound_m_per_s4` (rho >= 0, else
/// std::invalid_argument) adds the observer-error check on eps. `source` names the gains in the
/// title ("the paper's gains", "from FILE").
[[nodiscard]] StabilityReport absmc_do_stability_report(
    const control::AbsmcDoGains& gains, std::optional<double> disturbance_rate_bound_m_per_s4,
    std::string_view source);

}  // namespace hydrosteer::analysis
