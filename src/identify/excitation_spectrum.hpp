#pragma once
// Private to the identify component: how far up in frequency a log's command excites the plant.

#include <span>

namespace hydrosteer::identify::detail {

/// The highest frequency at which the command carries power: the highest periodogram bin
/// (Hann window, mean removed) holding at least kSignificantPower of the largest bin's power,
/// Hz. 0 for a constant command.
inline constexpr double kSignificantPower = 1.0e-4;
[[nodiscard]] double excitation_bandwidth_Hz(std::span<const double> command, double period_s);

}  // namespace hydrosteer::identify::detail
