#pragma once
/// \file
/// Writes a run's outputs into a directory: trace.csv, trace.mat, summary.json. All three are
/// written to temporaries first and renamed into place together (atomic_file.hpp): either the
/// directory gets the complete set or (on an exception, a full disk, a signal) it keeps what it
/// held before, byte for byte, and directories this call created are removed again.
///
/// Policy (docs/cli.md): a run that diverged or went non-finite is a completed simulation with
/// a failure status. Its outputs are written (the trace up to the failure, the summary's
/// run.status saying what happened) and the CLI exits with 1. Invalid input (bad config, bad
/// CSV, rejected gains, a run over its budget, an unusable --out) is detected before anything
/// is run or written: no file, exit code 2.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/preflight.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

/// A further text file of the same set (the real-time runtime's rt_stats.json, rt_trace.csv).
struct ExtraOutput {
  std::string file_name;
  std::string content;
};

/// One file of an output set written by `write`, given the temporary path to write to.
struct OutputFile {
  std::string file_name;
  std::function<void(const std::filesystem::path&)> write;
};

/// Writes `files` into `directory` as one all-or-nothing set, as write_run_outputs does (checks
/// the directory first, creates it if needed and removes what it created on failure); returns
/// their paths. A text file's writer may throw io::OutputError or std::exception.
std::vector<std::filesystem::path> write_output_set(const std::filesystem::path& directory,
                                                    const std::vector<OutputFile>& files);
/// An OutputFile whose content is `text`.
[[nodiscard]] OutputFile text_output(std::string file_name, std::string text);

/// trace.csv, trace.mat, summary.json.
[[nodiscard]] const std::vector<std::string>& run_output_names();
/// The files a run with `traces` writes: the selected trace files, then summary.json.
[[nodiscard]] std::vector<std::string> run_output_names(TraceFormat traces);

/// The comment trace.csv starts with: version, commit and the resolved scenario as TOML.
[[nodiscard]] std::string trace_comment(const sim::Scenario& scenario);

/// Checks, before any work, that `directory` can take the outputs `file_names`: it is a
/// writable directory, or can be created in a writable one; each output that exists is a
/// regular file (never a directory, FIFO, socket or device node). Throws io::OutputError.
void check_output_directory(const std::filesystem::path& directory,
                            const std::vector<std::string>& file_names);

/// write_output_set of text files (identify's identified.toml and identification.json, ...).
std::vector<std::filesystem::path> write_output_files(const std::filesystem::path& directory,
                                                      const std::vector<ExtraOutput>& files);

/// Creates `directory` if needed and writes the files of `traces` and summary.json (and `extra`,
/// in the same all-or-nothing set; summary.json with `preflight`'s findings if given); returns
/// their paths. trace.csv starts with trace_comment, trace.mat holds the settings struct.
/// Throws io::OutputError, and leaves the directory as it was, if any cannot be written.
std::vector<std::filesystem::path> write_run_outputs(const std::filesystem::path& directory,
                                                     const sim::Scenario& scenario,
                                                     const analysis::RunOutcome& outcome,
                                                     MatVersion mat_version = MatVersion::kV5,
                                                     const std::vector<ExtraOutput>& extra = {},
                                                     const analysis::Preflight* preflight = nullptr,
                                                     TraceFormat traces = TraceFormat::kAll);

}  // namespace hydrosteer::io
