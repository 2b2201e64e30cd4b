#pragma once
/// \file
/// The paper's published numbers (Ji & Liu 2021, Tables 2 and 3), for side-by-side comparison,
/// and the distance used to say which simulated rig comes closest to them.

#include <array>
#include <span>
#include <string_view>

namespace hydrosteer::analysis {

/// The three controllers the paper compares, in its table order.
enum class PaperController { kPid, kAbc, kAbsmcDo };
inline constexpr std::array<PaperController, 3> kPaperControllers{
    PaperController::kPid, PaperController::kAbc, PaperController::kAbsmcDo};
[[nodiscard]] std::string_view label(PaperController controller) noexcept;  ///< "PID", ...

/// One cell pair of Table 2, in metres (the paper prints millimetres).
struct PeakAndRmse {
  double peak_m;
  double rmse_m;
};

/// Table 2: [controller][scenario] with scenarios no disturbance, +20 kg, external force.
inline constexpr std::array<std::array<PeakAndRmse, 3>, 3> kPaperTable2{{
    {{{3.2e-3, 1.16e-3}, {7.1e-3, 3.32e-3}, {28.2e-3, 10.34e-3}}},  // PID
    {{{3.6e-3, 1.02e-3}, {3.7e-3, 1.33e-3}, {9.1e-3, 4.26e-3}}},    // ABC
    {{{2.3e-3, 0.84e-3}, {2.9e-3, 1.14e-3}, {4.7e-3, 1.62e-3}}},    // ABSMC-DO
}};

/// Table 3 (prototype): RMSE in metres (ABSMC-DO's printed "4.2097" is 4.2097e-3 m) and NRMSE.
struct PrototypeRow {
  double max_signal_m;
  double rmse_m;
  double nrmse;
};
inline constexpr std::array<PrototypeRow, 3> kPaperTable3{{
    {-0.0295, 11.1009e-3, 0.3763},
    {-0.0295, 5.7584e-3, 0.1952},
    {-0.0295, 4.2097e-3, 0.1427},
}};

/// Distance of simulated Table 2 values from the paper's: the root mean square of the natural
/// logarithm of simulated / paper over every cell given (peak and RMSE of each controller and
/// scenario). Scale-free, symmetric in over- and under-estimation: 0 is identical, ln 2 = 0.69
/// means "off by a factor of two on average". Cells with a non-positive or non-finite
/// simulated value count as a factor of 1000 off (ln 1000 = 6.9).
[[nodiscard]] double log_ratio_distance(std::span<const double> simulated,
                                        std::span<const double> paper) noexcept;

}  // namespace hydrosteer::analysis
