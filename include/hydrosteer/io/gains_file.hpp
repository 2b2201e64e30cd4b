#pragma once
/// \file
/// Reading a gains JSON file, as `tune` and `reproduce` write it (analysis::gains_json):
///   {"controllers": [{"type": "pid", "proportional_V_per_m": 1500, ...}, ...]}
/// Each controller object is read through its gains' Describe<> table, the same rows and the
/// same rules as [controller] in a scenario TOML file: keys not given keep the struct's
/// defaults; unknown keys (with did-you-mean), duplicate keys, wrong types, values outside the
/// row's bounds, an unknown `type`, syntax errors, trailing garbage and numbers beyond a double
/// are io::InputError naming file:line:column, the key path (`controllers[1].k1_per_s`) and
/// what would be valid. The cross-field rules of the controllers (control::validate at the
/// control period the gains will run at) are reported the same way.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// Which documents are accepted.
enum class GainsLayout {
  kList,          ///< {"controllers": [ ... ]} only (what tune writes; reproduce --gains)
  kListOrSingle,  ///< also one controller object {"type": ..., ...} (ctl set-gains)
};

/// Parses gains JSON text; `source` names the file in errors. The controllers are checked for
/// a run at `control_period_s` (s).
[[nodiscard]] std::vector<control::ControllerConfig> parse_gains_json(
    std::string_view text, const std::string& source, double control_period_s,
    GainsLayout layout = GainsLayout::kList);

/// Reads `file` with read_text_file (regular file, at most kMaxGainsFileBytes, UTF-8 text)
/// and parses it.
[[nodiscard]] std::vector<control::ControllerConfig> load_gains_file(
    const std::filesystem::path& file, double control_period_s,
    GainsLayout layout = GainsLayout::kList);

/// The controller for `scenario` from a gains file (read for its control period): the one of
/// the scenario's type, or the file's only controller (whose type it then sets, closing an
/// open loop). `simulate --gains` and `check gains --gains` use it. Throws InputError when
/// the file has several controllers and none of the scenario's type.
void apply_gains_file(sim::Scenario& scenario, const std::filesystem::path& file);

}  // namespace hydrosteer::io
