#pragma once
/// \file
/// Proportional position controller u = k_p (r - y), limited to the valve's range. The simplest
/// closed loop, used as a smoke test of the simulator and for identification runs.

#include <array>
#include <cstdint>
#include <string_view>

#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::control {

struct ProportionalGains {
  static constexpr std::string_view kTypeName = "proportional";  ///< `type` in [controller]
  double proportional_V_per_m = 400.0;  ///< k_p, V/m
  double output_limit_V = 10.0;         ///< |u| <= limit, V
};

class Proportional {
 public:
  static constexpr std::array<std::string_view, 1> kSignalNames{"error_m"};

  /// Throws std::invalid_argument for a negative or non-finite gain, a non-positive limit or
  /// a non-positive control period (the law is static; the period is its contract with the
  /// loop that runs it).
  Proportional(const ProportionalGains& gains, double control_period_s,
               const MeasurementRange& range = {});

  void reset() noexcept {
    error_m_ = 0.0;
    last_command_ = {};
    dropped_samples_ = 0;
  }
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] std::array<double, 1> signals() const noexcept { return {error_m_}; }
  [[nodiscard]] const ProportionalGains& gains() const noexcept { return gains_; }
  [[nodiscard]] double control_period_s() const noexcept { return period_s_; }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return dropped_samples_; }

  /// The law is static: no memory (controller_state.hpp).
  static constexpr std::size_t kStateSize = 0;
  [[nodiscard]] std::array<double, kStateSize> state() const noexcept { return {}; }
  void set_state(const std::array<double, kStateSize>&) noexcept {}

 private:
  ProportionalGains gains_;
  double period_s_;
  MeasurementRange range_;
  double error_m_ = 0.0;
  Command last_command_{};  ///< held on a dropped sample
  std::int64_t dropped_samples_ = 0;
};

}  // namespace hydrosteer::control

namespace hydrosteer {

template <>
struct Describe<control::ProportionalGains> {
  using S = control::ProportionalGains;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(proportional_V_per_m, "V/m", kNonNegative,
                       "Proportional gain k_p of u = k_p (r - y)."),
      HYDROSTEER_FIELD(output_limit_V, "V", kPositive,
                       "Command limit |u| <= output_limit_V (the valve amplifier's range)."),
  };
};

}  // namespace hydrosteer
