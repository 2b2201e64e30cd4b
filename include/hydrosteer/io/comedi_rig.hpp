#pragma once
/// \file
/// Loads a comedi rig file (rt::ComediRig: device, channels, ranges, calibration). Validated
/// once, here: unknown keys, types, bounds, and the four channel tables [position],
/// [pressure1], [pressure2], [valve] must all be given (a rig never drives a channel by
/// default). Errors are io::InputError with file:line:column and the key.

#include <filesystem>
#include <string>
#include <string_view>

#include "hydrosteer/rt/comedi_config.hpp"

namespace hydrosteer::io {

[[nodiscard]] rt::ComediRig load_comedi_rig(const std::filesystem::path& file);
[[nodiscard]] rt::ComediRig parse_comedi_rig(std::string_view toml_text,
                                             const std::string& source_name);

}  // namespace hydrosteer::io
