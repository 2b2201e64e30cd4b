#pragma once
/// \file
/// Trace files. Both write straight to the given path; run_outputs.hpp writes them through
/// temporaries so that a failure leaves nothing behind.
///
/// CSV: optional leading comment lines (each starting with `# `: what made the file and the
///   resolved scenario; io's CSV reader, numpy.loadtxt and pandas (comment='#') skip them), then
///   one header row with the column names (each carries its SI unit as a suffix, e.g.
///   `position_m`, `pressure1_Pa`; `saturated` is 0/1 and `fault_code` the control::Fault
///   value), then one row per control instant. Numbers are written in the shortest form that
///   reads back to the same double.
/// MAT: a single struct variable `trace` whose fields are the columns (same names), each a
///   rows x 1 double vector; e.g. `load trace.mat; plot(trace.time_s, trace.position_m)`.
///   Version 5 (default, readable by MATLAB, Octave and scipy.io.loadmat) or 7.3 (HDF5).
///   Given settings (JSON object text, e.g. summary.json's "settings"), also a struct variable
///   `settings` (nested structs, one field per key; numbers as doubles, booleans as logicals,
///   strings as char arrays, null as []) and `hydrosteer` with fields `version`, `git_commit`.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::io {

/// Throws io::OutputError if the file cannot be written completely.
/// `comment` (may be empty) is written first, each of its lines prefixed with "# ".
void write_trace_csv(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     std::string_view comment = {});

enum class MatVersion { kV5, kV73 };

/// Throws io::OutputError if the file cannot be written completely.
/// `settings_json` empty: the trace alone.
void write_trace_mat(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     MatVersion version = MatVersion::kV5, std::string_view settings_json = {});

/// Which trace files a run writes (`simulate --trace`); summary.json is always written.
enum class TraceFormat { kNone, kCsv, kMat, kAll };
/// Every TraceFormat, in the order the CLI and the docs list them (the one list of the formats).
inline constexpr std::array<TraceFormat, 4> kTraceFormats{TraceFormat::kNone, TraceFormat::kCsv,
                                                          TraceFormat::kMat, TraceFormat::kAll};
/// "none", "csv", "mat", "all".
[[nodiscard]] std::string_view to_string(TraceFormat format) noexcept;
/// The format whose to_string is `name`, or nullopt.
[[nodiscard]] std::optional<TraceFormat> trace_format_named(std::string_view name) noexcept;
/// to_string of every kTraceFormats entry, e.g. for a command line's choice check.
[[nodiscard]] std::vector<std::string> trace_format_names();

}  // namespace hydrosteer::io
