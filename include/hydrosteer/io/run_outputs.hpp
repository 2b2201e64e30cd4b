#pragma once
/// \file
/// Writes a run's outputs into a directory: trace.csv, trace.mat, summary.json. All three are
/// written to temporaries first and renamed into place together (atomic_file.hpp): either the
/// directory gets the complete set or (on an exception) none of them.
///
/// Policy (docs/cli.md): a run that diverged or went non-finite is a completed simulation with
/// a failure status. Its outputs are written (the trace up to the failure, the summary's
/// run.status saying what happened) and the CLI exits with 1. Invalid input (bad config, bad
/// CSV, rejected gains) is detected before anything is run or written: no file, exit code 2.

#include <filesystem>
#include <string>
#include <vector>

#include "hydrosteer/io/scenario_runner.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

/// A further text file of the same set (the real-time runtime's rt_stats.json, rt_trace.csv).
struct ExtraOutput {
  std::string file_name;
  std::string content;
};

/// Creates `directory` if needed and writes the three files (and `extra`, in the same
/// all-or-nothing set); returns their paths. Throws io::OutputError (and leaves no new file) if
/// any cannot be written.
std::vector<std::filesystem::path> write_run_outputs(const std::filesystem::path& directory,
                                                     const sim::Scenario& scenario,
                                                     const RunOutcome& outcome,
                                                     MatVersion mat_version = MatVersion::kV5,
                                                     const std::vector<ExtraOutput>& extra = {});

}  // namespace hydrosteer::io
