#pragma once
/// \file
/// Reading a rig log for identification: the CSV columns a rig file's `[identify]` table names,
/// streamed (io::read_csv: any length, memory bounded by the trace memory budget), converted
/// to SI and gauge pressures, and checked: every cell a finite number, time increasing on the
/// rig's control period without gaps, the log at least as long as its experiment
/// (identify.duration_s), positions inside the stroke and pressures that can be the rig's (a
/// column in bar declared as Pa is caught here), a command that is not saturated for most of
/// the log. Every problem is an io::InputError naming the file, the line or column and what
/// would be valid.

#include <filesystem>
#include <string>

#include "hydrosteer/sim/experiment_log.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// At most this fraction of a log may have the command at its limit: beyond it the valve's
/// flow gain is hidden behind the saturation (a plant at full opening tells nothing of it).
inline constexpr double kMaxSaturatedFraction = 0.5;

/// Reads `file` as `rig`'s [identify] table says (rig.identify must be set). `memory_budget_bytes`
/// bounds the values kept and `derived_bytes_per_row` more a row, what the caller derives from
/// each (`derived` says what, for the message) (0: the trace memory budget): a file that cannot
/// fit is refused once its first 1024 rows and its size show how many rows it has
/// (io::CsvReadOptions).
[[nodiscard]] sim::ExperimentLog read_experiment_log(const std::filesystem::path& file,
                                                     const sim::Scenario& rig,
                                                     double memory_budget_bytes = 0.0,
                                                     double derived_bytes_per_row = 0.0,
                                                     std::string derived = {});

}  // namespace hydrosteer::io
