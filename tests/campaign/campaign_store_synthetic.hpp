#pragma once
// Synthetic campaign runs, a pure function of the run index, shared by the store's tests, the
// writer they kill (campaign_store_writer.cpp) and the store benchmark: whoever reads a row
// back can tell whether it is exactly what was written.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "hydrosteer/campaign/store.hpp"

namespace hydrosteer::testing {

/// Parameter keys and metric names chosen to need quoting: dots, an embedded double quote, a
/// space and an SQL keyword.
inline campaign::CampaignLayout synthetic_layout(std::size_t run_count) {
  campaign::CampaignLayout layout;
  layout.name = "synthetic";
  layout.run_count = run_count;
  layout.parameter_keys = {"plant.load.mass_kg", "valve \"bandwidth\" Hz", "select"};
  layout.metric_names = {"after_transient_rmse_m", "whole_run_peak_abs_error_m"};
  layout.controllers = {"ctrl-a", "ctrl-b"};  // not real controllers: synthetic figures
  return layout;
}

inline constexpr std::string_view kSyntheticConfig =
    "[campaign]\nname = \"synthetic\"\nruns = 1\n\n[sampling]\nseed = 7\n";

/// Run `index` of synthetic_layout: every value exactly representable, seeds spread over the
/// whole uint64 range (about half above 2^63), a NaN and an infinite metric now and then (both
/// stored as NULL), every status (about 14 % of the runs fail).
inline campaign::CampaignRunRecord synthetic_run(std::size_t index) {
  campaign::CampaignRunRecord run;
  run.run_index = index;
  run.sample_index = index / 2;
  run.controller_index = index % 2;
  run.seed = 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(index) + 1);
  const auto x = static_cast<double>(index);
  run.parameters = {100.0 + 0.5 * x, -x, 0.25 * x};
  run.status = index % 13 == 5   ? "diverged"
               : index % 29 == 3 ? "faulted"
               : index % 31 == 30 ? "rejected"
                                  : "completed";
  if (run.status != "completed") run.message = "run " + std::to_string(index) + " did not complete";
  // Not monotone in the index, so that quantiles and "worst runs" queries have work to do.
  const auto spread = static_cast<double>((index * 7919) % 1000);
  run.metrics = {index % 7 == 0 ? std::numeric_limits<double>::quiet_NaN()
                                : 1.0e-6 * (500.0 + spread) * (run.controller_index == 0 ? 1.0 : 0.8),
                 index % 11 == 0 ? std::numeric_limits<double>::infinity() : 2.0e-6 * spread};
  run.wall_time_s = 1.0e-3 * x;
  return run;
}

}  // namespace hydrosteer::testing
