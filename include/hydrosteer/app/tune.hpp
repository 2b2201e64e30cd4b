#pragma once
/// \file
/// The `hydrosteer tune` pipeline: the fair-comparison tuning on its own. Every paper
/// controller (PID, ABC, ABSMC-DO) gets the same budget of cost evaluations on the nominal
/// scenario (4.2.1) with the same seeded optimiser (analysis/tuning.hpp), or, with a campaign
/// file, each of the campaign's controllers is tuned on all its samples for a statistic of the
/// cost (robust tuning, docs/campaigns.md). The gains go to a JSON file (atomically) that
/// `reproduce --gains`, `simulate --gains` and `ctl set-gains` read. With a scenario (`config`)
/// and a controller type (`controller`) any controller, ARC-LESO included, is tuned on the
/// user's own scenario (issue 24 item 5).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/tuning.hpp"
#include "hydrosteer/app/exit_code.hpp"

namespace hydrosteer::app {

/// progress(stage, done, total): stage names the controller being tuned ("tuning PID").
/// Called from worker threads (serialise inside if needed).
using StageProgress = std::function<void(const std::string& stage, int done, int total)>;

struct TuneRequest {
  std::filesystem::path out = "out/tune/gains.json";  ///< the gains file written
  int evaluations = 300;   ///< cost evaluations per controller (the budget)
  std::uint64_t seed = 1;  ///< seed of the optimiser's exploration
  int threads = 0;         ///< 0: all cores
  double duration_s = analysis::kPaperDuration_s;  ///< each nominal tuning run (not --campaign)
  /// Robust tuning over this campaign file's samples (empty: the nominal tuning).
  std::filesystem::path campaign;
  /// A scenario (file or built-in name) to tune on instead of the nominal one: its own rig,
  /// reference, disturbance and transient; not with `campaign` (a campaign names its base).
  std::string config;
  /// Tune only this controller type (control::controller_type_names: "pid", "abc", "absmc-do",
  /// "arc-leso", ...). With `config`: that type, starting from the scenario's own gains when
  /// its controller is of this type, else from the paper's (or the library's) gains; with
  /// `campaign`: the campaign's controllers of this type; alone: the nominal scenario.
  std::string controller;
  /// With a campaign: "mean", "p95" or "max" of the cost; empty: "mean". Refused without a
  /// campaign (the nominal tuning has one run per evaluation: no statistic to choose).
  std::string statistic;
  StageProgress progress = {};
};

struct TuneResult {
  ExitCode code = ExitCode::kOk;
  std::vector<analysis::TunedController> tuned;
  std::vector<std::string> labels;  ///< per tuned controller ("PID", a campaign's labels)
  std::filesystem::path gains_file;  ///< written
};

/// Throws io::InputError for invalid input (a bad campaign file, an unknown statistic, a
/// statistic without a campaign) and
/// io::OutputError when the gains file cannot be written (the earlier file is kept).
[[nodiscard]] TuneResult tune(const TuneRequest& request);

}  // namespace hydrosteer::app
