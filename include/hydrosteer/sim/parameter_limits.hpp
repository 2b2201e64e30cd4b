#pragma once
/// \file
/// Bounds shared by the sim layer's parameter tables (Describe<> next to each struct).

#include <cstdint>
#include <limits>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::sim::limits {
/// Largest seed a TOML integer (int64) can carry.
inline constexpr std::uint64_t kMaxSeed = static_cast<std::uint64_t>(
    std::numeric_limits<std::int64_t>::max());
/// Any finite value (infinities excluded by the loader anyway).
inline constexpr Bounds kReal{};
/// A time within a run: [0, 1e6] s (11 days; anything longer is a typo).
inline constexpr Bounds kTime{0.0, 1.0e6};
/// A displacement that fits the 500 mm position sensor's span many times over.
inline constexpr Bounds kLength{-10.0, 10.0};
}  // namespace hydrosteer::sim::limits
