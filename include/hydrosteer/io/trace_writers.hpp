#pragma once
/// \file
/// Trace files. Both write straight to the given path; run_outputs.hpp writes them through
/// temporaries so that a failure leaves nothing behind.
///
/// CSV: one header row with the column names (each carries its SI unit as a suffix, e.g.
///   `position_m`, `pressure1_Pa`; `saturated` is 0/1 and `fault_code` the control::Fault
///   value), then one row per control instant. Numbers are written in the shortest form that
///   reads back to the same double.
/// MAT: a single struct variable `trace` whose fields are the columns (same names), each a
///   rows x 1 double vector; e.g. `load trace.mat; plot(trace.time_s, trace.position_m)`.
///   Version 5 (default, readable by MATLAB, Octave and scipy.io.loadmat) or 7.3 (HDF5).

#include <filesystem>

#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::io {

/// Throws io::OutputError if the file cannot be written completely.
void write_trace_csv(const std::filesystem::path& file, const sim::TraceRecorder& trace);

enum class MatVersion { kV5, kV73 };

/// Throws io::OutputError if the file cannot be written completely.
void write_trace_mat(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     MatVersion version = MatVersion::kV5);

}  // namespace hydrosteer::io
