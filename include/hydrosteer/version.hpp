#pragma once
/// \file
/// Which hydrosteer made an output: every output file records both (summary.json, the trace
/// headers, the .mat settings, the report, the real-time log) and `hydrosteer --version` prints
/// them. Part of hydrosteer::model, the lowest component, so every layer may include it.

#include <string_view>

namespace hydrosteer {

/// The release, CMake's project version (e.g. "0.1.0").
[[nodiscard]] std::string_view version() noexcept;

/// The git commit the library was built from (40 hex digits), followed by "-dirty" when tracked
/// files differed from that commit at build time; "unknown" when built outside a git checkout.
/// Stamped at every build (cmake/write_version.cmake), not only at configure time.
[[nodiscard]] std::string_view git_commit() noexcept;

}  // namespace hydrosteer
