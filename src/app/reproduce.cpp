#include "hydrosteer/app/reproduce.hpp"

#include <cctype>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/app/uncertainty.hpp"
#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/io/series_csv.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::app {

namespace {

constexpr int kDefaultEvaluations = 300;
constexpr int kQuickEvaluations = 6;

/// The cutting-load record as the CSV that scenarios/paper_4_2_4_prototype.toml reads.
void write_cutting_load(io::AtomicFileSet& files, const std::filesystem::path& file,
                        const sim::SampledForce& load) {
  std::vector<double> time(load.forces_N.size());
  for (std::size_t k = 0; k < time.size(); ++k) {
    time[k] = static_cast<double>(k) * load.sample_period_s;
  }
  const std::string_view names[] = {"time_s", analysis::kCuttingLoadColumn};
  const std::span<const double> columns[] = {time, load.forces_N};
  std::ofstream out(files.add(file));
  io::write_series_csv(out, names, columns);
  if (!out) throw io::OutputError("cannot write the cutting load");
}

/// Traces of every run (CSV and MAT for tuned gains, MAT for the paper's), each run's true
/// compound disturbance, metrics.json, gains_tuned.json, the synthesised cutting load.
void write_data(const ReproduceRequest& request, analysis::Reproduction& result,
                const analysis::ReproductionInputs& inputs) {
  const std::filesystem::path& dir = request.out;
  try {
    std::filesystem::create_directories(dir / "traces");
    std::filesystem::create_directories(dir / "inputs");
  } catch (const std::filesystem::filesystem_error& e) {
    throw io::OutputError(e.what());
  }
  io::AtomicFileSet files;
  if (result.uncertainty) {
    // The worst held-out runs' replay scenarios, named in metrics.json.
    result.uncertainty_worst_replays = write_uncertainty_replays(*result.uncertainty, dir, files);
  }
  for (const auto& run : result.runs) {
    if (!run.outcome.trace) continue;
    const std::string name = trace_stem(result, run);
    const bool tuned = result.controllers[run.controller].gains_source == "tuned";
    if (tuned) io::write_trace_csv(files.add(dir / "traces" / (name + ".csv")), *run.outcome.trace);
    io::write_trace_mat(files.add(dir / "traces" / (name + ".mat")), *run.outcome.trace);
    const std::string_view names[] = {"time_s", "compound_disturbance_m_per_s3"};
    const std::span<const double> columns[] = {run.outcome.trace->column("time_s"),
                                               run.outcome.compound_disturbance_m_per_s3};
    std::ofstream d(files.add(dir / "traces" / (name + "_compound_disturbance.csv")));
    io::write_series_csv(d, names, columns);
    if (!d) throw io::OutputError("cannot write " + name + "_compound_disturbance.csv");
  }
  {
    std::ofstream m(files.add(dir / "metrics.json"));
    m << analysis::reproduction_json(result, [&](const analysis::ScenarioRun& run) {
      return trace_stem(result, run);
    }) << "\n";
    if (!m) throw io::OutputError("cannot write metrics.json");
  }
  {
    std::vector<control::ControllerConfig> tuned;
    for (const auto& c : result.controllers) {
      if (c.gains_source == "tuned") tuned.push_back(c.config);
    }
    std::ofstream g(files.add(dir / "gains_tuned.json"));
    g << analysis::gains_json(tuned);
    if (!g) throw io::OutputError("cannot write gains_tuned.json");
  }
  if (request.cutting_load.empty()) {
    write_cutting_load(files, dir / "inputs" / analysis::kCuttingLoadFileName, inputs.cutting_load);
  }
  files.commit();
}

/// The shipped uncertainty set: <scripts>/../scenarios/campaigns/realistic_uncertainty.toml.
std::filesystem::path uncertainty_campaign(const ReproduceRequest& request) {
  if (!request.uncertainty.empty()) return request.uncertainty;
  const std::filesystem::path scripts =
      request.scripts.dir.empty() ? script_dir() : request.scripts.dir;
  return scripts.parent_path() / "scenarios" / std::string(kUncertaintyCampaign);
}

}  // namespace

std::string trace_stem(const analysis::Reproduction& reproduction,
                       const analysis::ScenarioRun& run) {
  const auto& c = reproduction.controllers[run.controller];
  std::string label = c.label;
  for (char& ch : label) ch = ch == '-' ? '_' : static_cast<char>(std::tolower(ch));
  return fmt::format("{}__{}__{}", reproduction.experiments[run.scenario].scenario().name, label,
                     c.gains_source);
}

ReproduceResult reproduce(const ReproduceRequest& request) {
  const std::filesystem::path& dir = request.out;
  analysis::ReproductionSettings settings;
  settings.quick = request.quick;
  settings.tuning.evaluations = request.evaluations.value_or(
      request.quick ? kQuickEvaluations : kDefaultEvaluations);
  settings.tuning.seed = request.seed;
  settings.threads = request.threads;
  analysis::ReproductionInputs inputs;
  ReproduceResult result;
  // Located before the experiments run, so a missing script costs no tuning time.
  if (request.report) result.report_script = script_path("make_report.py", request.scripts.dir);
  if (!request.gains_file.empty()) {
    settings.given_gains = io::load_gains_file(request.gains_file, analysis::kPaperControlPeriod_s);
  }
  if (request.cutting_load.empty()) {
    inputs.cutting_load = analysis::synthesise_cutting_load();
    inputs.cutting_load_path = (dir / "inputs" / analysis::kCuttingLoadFileName).string();
  } else {
    inputs.cutting_load.sample_period_s = analysis::kPaperControlPeriod_s;
    inputs.cutting_load.forces_N =
        io::read_csv_column(request.cutting_load, analysis::kCuttingLoadColumn);
    inputs.cutting_load_path = request.cutting_load.string();
  }
  try {
    result.reproduction = analysis::reproduce(settings, inputs, request.progress);
  } catch (const std::invalid_argument& e) {
    throw io::InputError({}, "", e.what());
  }
  if (request.compare_uncertainty) {
    UncertaintyRequest u;
    u.campaign = uncertainty_campaign(request);
    u.quick = request.quick;
    u.settings.threads = request.threads;
    UncertaintyResult over = compare_over_uncertainty(u, request.progress);
    result.reproduction.uncertainty = std::move(over.comparison);
    result.reproduction.uncertainty_changes = std::move(over.changes);
    result.reproduction.uncertainty_parameter_keys = std::move(over.parameter_keys);
  }
  write_data(request, result.reproduction, inputs);
  for (const auto& run : result.reproduction.runs) result.failed_runs += run.outcome.result.ok() ? 0 : 1;
  result.metrics = dir / "metrics.json";
  if (!request.report) return result;
  // The version and commit go to the report too (metrics.json does not record them).
  const std::vector<std::string> args{dir.string(), "--hydrosteer-version",
                                      std::string(hydrosteer::version()), "--commit",
                                      std::string(hydrosteer::git_commit())};
  if (run_python_script(request.scripts.python, result.report_script, args) != 0) {
    result.code = ExitCode::kRunFailed;
    return result;
  }
  result.report = dir / "report.md";
  return result;
}

void export_scenarios(const std::filesystem::path& dir) {
  try {
    std::filesystem::create_directories(dir);
  } catch (const std::filesystem::filesystem_error& e) {
    throw io::OutputError(e.what());
  }
  io::AtomicFileSet files;
  for (const auto e : analysis::kPaperExperiments) {
    for (const sim::Scenario& s : {analysis::paper_scenario(e), analysis::realistic_scenario(e)}) {
      std::ofstream f(files.add(dir / (s.name + ".toml")));
      f << io::scenario_to_toml(s);
      if (!f) throw io::OutputError("cannot write " + s.name + ".toml");
    }
  }
  {
    // The base of the uncertainty set U (scenarios/campaigns/realistic_uncertainty.toml).
    const sim::Scenario u = analysis::realistic_uncertainty_base();
    std::ofstream f(files.add(dir / (u.name + ".toml")));
    f << io::scenario_to_toml(u);
    if (!f) throw io::OutputError("cannot write " + u.name + ".toml");
  }
  write_cutting_load(files, dir / analysis::kCuttingLoadFileName, analysis::synthesise_cutting_load());
  files.commit();
}

}  // namespace hydrosteer::app
