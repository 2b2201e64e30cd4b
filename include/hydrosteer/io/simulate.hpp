#pragma once
/// \file
/// The whole `hydrosteer simulate` pipeline as one function (the CLI only parses arguments):
/// check the output directory, resolve the scenario (file, built-in name, or the nominal
/// built-in), apply a controller override, validate, check the run's budget and the
/// reference's feasibility (a warning, the run goes on), run, write trace.csv / trace.mat /
/// summary.json into the output directory. Input errors are found before anything is created.

#include <filesystem>
#include <functional>
#include <string>

#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

struct SimulateRequest {
  std::string config;              ///< file or built-in name; empty: the built-in "nominal"
  std::filesystem::path out_dir;   ///< created if missing
  std::string controller;          ///< empty: as the scenario says
  MatVersion mat_version = MatVersion::kV5;
  /// Called with each warning as soon as it is known (before the run); may be empty.
  std::function<void(const std::string&)> warn = {};
};

struct SimulateReport {
  int exit_code = 0;  ///< 0 completed, 1 run failed (outputs written), 2 invalid input or
                      ///< unwritable output, 3 unexpected exception (2 and 3: nothing written)
  std::string text;    ///< what to print: a short summary, or the error
  std::string warnings;  ///< every warning (also handed to SimulateRequest::warn), e.g. an
                         ///< infeasible reference
};

/// Never throws for bad input or a failed run: the report says what happened.
[[nodiscard]] SimulateReport simulate(const SimulateRequest& request);

}  // namespace hydrosteer::io
