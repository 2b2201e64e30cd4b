#pragma once
/// \file
/// A campaign's runs, by index (analysis/campaign.hpp gives the indexing): run i is the
/// campaign's sample i / C with controller i % C, built through the one run path (the
/// scenario's sim::Assembly via analysis::make_experiment, then analysis::run) and reduced to
/// the record the database stores. Nothing here depends on which thread, rank or order runs
/// it, so run(i) is bit-identical wherever it is computed and `replay` reproduces it.
///
/// Built once: the base scenario's assembly (its reference and disturbance, their tables and
/// scans). Per run:
///   1. scenario = campaign::sample_scenario(campaign, sample) with the controller's configuration;
///   2. sim::validate(scenario): a broken cross-field rule makes the run "rejected" (the
///      message says which), since a sample may break a rule no single bound catches;
///   3. the run's assembly is built from the base one (sim::Assembly(base, varied): the
///      reference and disturbance are reused when the sample leaves their specs alone, and the
///      result is bit-identical to building it from scratch) and the controller designed
///      (gains the sampled design plant rejects: "rejected");
///   4. the closed loop runs, metrics only; the simulator's status gives "completed",
///      "diverged" (diverged or non-finite state) or "faulted" (integrator failure).

#include <cstddef>
#include <filesystem>
#include <string>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/store.hpp"

namespace hydrosteer::campaign {

class CampaignRunner {
 public:
  /// Keeps a reference: `campaign` must outlive the runner. Builds the base assembly (throws
  /// io::InputError if the base scenario itself breaks a rule).
  explicit CampaignRunner(const Campaign& campaign);

  [[nodiscard]] const Campaign& campaign() const noexcept { return campaign_; }
  [[nodiscard]] std::size_t run_count() const noexcept { return campaign_.run_count(); }
  [[nodiscard]] std::size_t sample_of(std::size_t run_index) const noexcept;
  [[nodiscard]] std::size_t controller_of(std::size_t run_index) const noexcept;

  /// The complete scenario of run `run_index` (its sampled values, seeds and controller).
  [[nodiscard]] sim::Scenario scenario(std::size_t run_index) const;

  /// Runs it (metrics only) and returns its record. Never throws for what a sample does (a
  /// rejected scenario or gains, a diverged run: the status says so); thread-safe (const, and
  /// every run builds its own simulator and controller).
  [[nodiscard]] CampaignRunRecord run(std::size_t run_index) const;

  /// Runs it again with the trace recorded: the outcome `simulate` would write for scenario(i).
  /// Throws io::InputError if the run's scenario is rejected.
  [[nodiscard]] analysis::RunOutcome replay(std::size_t run_index) const;

  /// The experiment of sample `sample_index` (its plant, noise and disturbance; the controller
  /// is chosen when it runs): what robust tuning evaluates every gain point on. Throws
  /// io::InputError if the sample breaks a cross-field rule.
  [[nodiscard]] analysis::Experiment sample_experiment(std::size_t sample_index) const;

  /// The layout of this campaign's database (parameters, metrics, controllers).
  [[nodiscard]] CampaignLayout layout() const;

 private:
  /// The run's assembly, from the base one (sim::Assembly(base, varied)).
  [[nodiscard]] analysis::Experiment experiment(const sim::Scenario& scenario) const;

  const Campaign& campaign_;
  analysis::Experiment base_;
};

/// The record of a run from its outcome (status, metrics in campaign::metric_columns order).
[[nodiscard]] CampaignRunRecord make_run_record(const CampaignRunner& runner,
                                                std::size_t run_index, const analysis::RunOutcome& outcome);

}  // namespace hydrosteer::campaign
