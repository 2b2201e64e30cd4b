#include "hydrosteer/campaign/runner.hpp"

#include <chrono>
#include <exception>
#include <span>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/campaign/sampling.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/io/summary.hpp"

namespace hydrosteer::campaign {
namespace {

const char* status_name(sim::RunStatus status) noexcept {
  switch (status) {
    case sim::RunStatus::kCompleted: return "completed";
    case sim::RunStatus::kNonFiniteState:
    case sim::RunStatus::kDiverged: return "diverged";
    case sim::RunStatus::kIntegratorFailure:
    case sim::RunStatus::kInterrupted: return "faulted";  // (a campaign run is never interrupted)
  }
  return "faulted";
}

std::string first_error(const std::vector<FieldError>& errors) {
  std::string message = fmt::format("{}: {}", errors.front().key, errors.front().message);
  if (errors.size() > 1) message += fmt::format(" (and {} more)", errors.size() - 1);
  return message;
}

/// The metrics the campaign stores ([store] metrics; all when the campaign names none).
std::span<const campaign::MetricColumn> stored_metrics(const Campaign& campaign) noexcept {
  if (campaign.metrics.empty()) return campaign::metric_columns();
  return campaign.metrics;
}

/// The record's fixed columns and parameters, before the run.
CampaignRunRecord record_head(const CampaignRunner& runner, std::size_t run_index) {
  const Campaign& c = runner.campaign();
  CampaignRunRecord record;
  record.run_index = run_index;
  record.sample_index = runner.sample_of(run_index);
  record.controller_index = runner.controller_of(run_index);
  record.seed = c.plan.sample_seed(record.sample_index);
  record.parameters.resize(c.fields.size());
  c.plan.sample(record.sample_index, record.parameters);
  record.metrics.assign(stored_metrics(c).size(), std::numeric_limits<double>::quiet_NaN());
  return record;
}

analysis::RunOptions run_options(const Campaign& campaign, bool trace) {
  analysis::RunOptions options;
  options.transient_s = campaign.transient_s;
  options.record_trace = trace;
  options.compound_disturbance = false;
  return options;
}

}  // namespace

namespace {
/// The base scenario's assembly, checked like any run's (the loader validated it already; a
/// campaign built in code may not have been).
analysis::Experiment base_experiment(const Campaign& campaign) {
  if (campaign.controllers.empty()) {
    throw std::invalid_argument("CampaignRunner: a campaign needs at least one controller");
  }
  if (const auto errors = sim::validate(campaign.base); !errors.empty()) {
    throw io::InputError({}, errors.front().key,
                     fmt::format("the base scenario is rejected: {}", first_error(errors)));
  }
  return analysis::make_experiment(campaign.base, campaign.inputs);
}
}  // namespace

CampaignRunner::CampaignRunner(const Campaign& campaign)
    : campaign_(campaign), base_(base_experiment(campaign)) {}

analysis::Experiment CampaignRunner::experiment(const sim::Scenario& scenario) const {
  return analysis::Experiment(base_, scenario);
}

std::size_t CampaignRunner::sample_of(std::size_t run_index) const noexcept {
  return run_index / campaign_.controllers.size();
}

std::size_t CampaignRunner::controller_of(std::size_t run_index) const noexcept {
  return run_index % campaign_.controllers.size();
}

sim::Scenario CampaignRunner::scenario(std::size_t run_index) const {
  if (run_index >= run_count()) {
    throw std::out_of_range(fmt::format("run {} is not in this campaign (it has {} runs: 0 to {})",
                                        run_index, run_count(), run_count() - 1));
  }
  sim::Scenario s = sample_scenario(campaign_, sample_of(run_index));
  s.open_loop = false;
  s.controller = campaign_.controllers[controller_of(run_index)].config;
  return s;
}

CampaignRunRecord make_run_record(const CampaignRunner& runner, std::size_t run_index,
                                  const analysis::RunOutcome& outcome) {
  CampaignRunRecord record = record_head(runner, run_index);
  record.status = status_name(outcome.result.status);
  if (!outcome.result.ok()) record.message = io::describe_end(outcome.result);
  // A completed run that oscillates (or rides the limits in a cycle) is stored as such, with
  // the figures that say so: the failure rates, the worst runs and the ECDFs' "completed"
  // see it.
  const analysis::TrackingMetrics& after = outcome.metrics.after_transient;
  if (outcome.result.ok()) {
    const analysis::RunHealth health = analysis::run_health(after);
    if (health != analysis::RunHealth::kHealthy) {
      record.status = "oscillating";
      record.message = fmt::format(
          "{}: command-increment RMS {:.3g} V (>= {:g} V), {:.1f} % of "
          "the samples saturated",
          analysis::to_string(health), after.command_increment_rms_V,
          analysis::kOscillationIncrement_V, 100.0 * after.saturated_fraction);
    }
  }
  const auto columns = stored_metrics(runner.campaign());
  for (std::size_t m = 0; m < columns.size(); ++m) {
    record.metrics[m] = columns[m].value(outcome.metrics);
  }
  return record;
}

CampaignRunRecord CampaignRunner::run(std::size_t run_index) const {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const sim::Scenario s = scenario(run_index);
  if (const auto errors = sim::validate(s); !errors.empty()) {
    CampaignRunRecord record = record_head(*this, run_index);
    record.status = "rejected";
    record.message = first_error(errors);
    record.wall_time_s = elapsed();
    return record;
  }
  try {
    CampaignRunRecord record = make_run_record(
        *this, run_index, analysis::run(experiment(s), run_options(campaign_, false)));
    record.wall_time_s = elapsed();
    return record;
  } catch (const std::invalid_argument& e) {  // the sample's design plant rejects the gains
    CampaignRunRecord record = record_head(*this, run_index);
    record.status = "rejected";
    record.message = e.what();
    record.wall_time_s = elapsed();
    return record;
  }
}

analysis::RunOutcome CampaignRunner::replay(std::size_t run_index) const {
  const sim::Scenario s = scenario(run_index);
  if (const auto errors = sim::validate(s); !errors.empty()) {
    throw io::InputError({}, errors.front().key,
                     fmt::format("run {} was rejected: {}", run_index, first_error(errors)));
  }
  try {
    return analysis::run(experiment(s), run_options(campaign_, true));
  } catch (const std::invalid_argument& e) {
    throw io::InputError({}, "controllers",
                     fmt::format("run {} was rejected: {}", run_index, e.what()));
  }
}

analysis::Experiment CampaignRunner::sample_experiment(std::size_t sample_index) const {
  if (sample_index >= campaign_.plan.sample_count()) {
    throw std::out_of_range(fmt::format("sample {} is not in this campaign (it has {})",
                                        sample_index, campaign_.plan.sample_count()));
  }
  const sim::Scenario s = scenario(sample_index * campaign_.controllers.size());
  if (const auto errors = sim::validate(s); !errors.empty()) {
    throw io::InputError({}, errors.front().key,
                     fmt::format("sample {} is rejected: {}", sample_index, first_error(errors)));
  }
  return experiment(s);
}

CampaignLayout CampaignRunner::layout() const {
  CampaignLayout layout;
  layout.name = campaign_.name;
  layout.run_count = run_count();
  layout.parameter_keys = campaign_.plan.parameter_keys();
  for (const auto& column : stored_metrics(campaign_)) layout.metric_names.emplace_back(column.name);
  for (const auto& controller : campaign_.controllers) layout.controllers.push_back(controller.label);
  return layout;
}

}  // namespace hydrosteer::campaign
