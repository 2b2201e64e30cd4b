#include "hydrosteer/app/identify.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/identify/replay.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/experiment_log.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::app {

namespace {

using nlohmann::ordered_json;

bool parse_number(std::string_view text, double& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc{} && end == text.data() + text.size() && std::isfinite(value);
}

/// Loads the rig (or model) file with its overrides; it must have an [identify] table.
sim::Scenario load_rig(const std::string& file, const std::vector<io::ScenarioOverride>& overrides) {
  sim::LoadedInputs inputs;
  io::KeyPositions where;
  sim::Scenario rig = io::resolve_scenario(file, overrides, &inputs, &where);
  if (!rig.identify) {
    throw io::InputError({file}, "identify",
                         "this scenario has no [identify] table: a rig file names its log's "
                         "columns, the replay and the free parameters there "
                         "(docs/identification.md; rigs/hopsan_rigA.toml is one)");
  }
  return rig;
}

/// A constant command excites nothing: its spread must exceed the D/A's resolution (or a
/// nanovolt on an analogue output).
std::optional<std::string> constant_command(const sim::ExperimentLog& log,
                                            const sim::ActuatorParameters& actuator) {
  const auto [low, high] = std::minmax_element(log.command_V.begin(), log.command_V.end());
  const double lsb = actuator.dac_bits > 0 ? (actuator.max_voltage_V - actuator.min_voltage_V) /
                                                 std::ldexp(1.0, actuator.dac_bits)
                                           : 1.0e-9;
  if (*high - *low > lsb) return std::nullopt;
  return fmt::format("the command is constant ({:g} V in all {} rows): nothing excites the "
                     "plant, so no parameter can be identified from this log; record one with "
                     "a varying command (hydrosteer excite designs one)",
                     *low, log.rows());
}

/// Wraps what the algorithms refuse (std::invalid_argument) as an input error of the log.
template <class F>
auto on_log(const std::filesystem::path& log, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw io::InputError({log.string()}, "", e.what());
  }
}

std::string number(double v) { return fmt::format("{:.10g}", v); }

/// What kLogDerivedBytesPerRow is for, in the message of a log too long for the budget.
constexpr std::string_view kLogDerivedWhat =
    "the replay of the log and fit.csv's text (app::kLogDerivedBytesPerRow)";

/// The log and its replay as columns, for the figures (python/plot_identification.py).
std::string fit_csv(const sim::ExperimentLog& log, const identify::Replay& replayed) {
  std::string out =
      "time_s,reference_m,command_V,simulated_command_V,position_m,simulated_position_m";
  const bool pressures = log.has_pressures() && !replayed.pressure1_Pa.empty();
  if (pressures) {
    out += ",pressure1_Pa,simulated_pressure1_Pa,pressure2_Pa,simulated_pressure2_Pa";
  }
  out += '\n';
  const std::size_t n = std::min(log.rows(), replayed.rows);
  // Its longest text, at once (kLogDerivedBytesPerRow counts it): a string grown by doubling
  // would hold up to twice that while it moves.
  out.reserve(out.size() +
              n * static_cast<std::size_t>(kFitCsvColumns * (kMaxFitCsvValueChars + 1.0)));
  for (std::size_t i = 0; i < n; ++i) {
    const double t = log.start_s + static_cast<double>(i) * log.sample_period_s;
    const double r = log.reference_m.empty() ? std::nan("") : log.reference_m[i];
    out += fmt::format("{},{},{},{},{},{}", number(t), number(r), number(log.command_V[i]),
                       number(replayed.command_V[i]), number(log.position_m[i]),
                       number(replayed.position_m[i]));
    if (pressures) {
      out += fmt::format(",{},{},{},{}", number(log.pressure1_Pa[i]),
                         number(replayed.pressure1_Pa[i]), number(log.pressure2_Pa[i]),
                         number(replayed.pressure2_Pa[i]));
    }
    out += '\n';
  }
  return out;
}

/// io::write_output_set of `small` and the fit data's text, moved in: the one copy of it that
/// kLogDerivedBytesPerRow counts (an initializer list of files would copy it twice more).
std::vector<std::filesystem::path> write_with_fit_data(const std::filesystem::path& directory,
                                                       const std::vector<io::ExtraOutput>& small,
                                                       const std::string& fit_name,
                                                       std::string fit_text) {
  std::vector<io::OutputFile> outputs;
  for (const auto& f : small) outputs.push_back(io::text_output(f.file_name, f.content));
  outputs.push_back(io::text_output(fit_name, std::move(fit_text)));
  return io::write_output_set(directory, outputs);
}

ordered_json fits_json(const std::vector<identify::SignalFit>& fits) {
  ordered_json out = ordered_json::object();
  for (const auto& f : fits) {
    out[f.signal] = {{"fit_percent", f.fit_percent},
                     {"rms_difference", f.rms_difference},
                     {"unit", f.unit},
                     {"noise_cap_percent", f.noise_cap_percent},
                     {"fraction_of_cap", f.fraction_of_cap}};
  }
  return out;
}

std::string fits_text(const std::vector<identify::SignalFit>& fits) {
  std::string text = "signal           fit %     noise cap %  of cap   rms difference\n";
  for (const auto& f : fits) {
    text += fmt::format("{:16} {:8.3f}  {:8.3f}     {:6.4f}   {:.4g} {}\n", f.signal,
                        f.fit_percent, f.noise_cap_percent, f.fraction_of_cap, f.rms_difference,
                        f.unit);
  }
  return text;
}

/// The identified scenario replays the training log's experiment: its reference becomes the
/// log's reference column (when the log writes it in metres on a time grid from 0 s, as a CSV
/// profile is read), its duration the log's.
void take_experiment(sim::Scenario& s, const std::filesystem::path& log_file,
                     const sim::ExperimentLog& log) {
  const sim::IdentifySpec& spec = *s.identify;
  if (spec.columns.reference.empty() || spec.units.reference != sim::LengthUnit::kMetre ||
      spec.units.time != sim::TimeUnit::kSecond || log.start_s != 0.0) {
    return;
  }
  s.reference = sim::CsvReferenceSpec{std::filesystem::absolute(log_file).lexically_normal().string(),
                                      spec.columns.reference, log.sample_period_s};
  s.simulation.duration_s = log.duration_s();
}

/// Draws `kind` ("fit", "validation") of `dir` with python/plot_identification.py when asked;
/// the figures' paths join `files`. A script that fails leaves the data written and says so.
/// The script is located before any work (figure_script), so a missing one costs no fit.
std::filesystem::path figure_script(bool figures, const PythonScripts& scripts) {
  return figures ? script_path("plot_identification.py", scripts.dir) : std::filesystem::path{};
}

void draw(const std::filesystem::path& script, const PythonScripts& scripts, const char* kind,
          const std::filesystem::path& dir, ExitCode& code, std::vector<std::string>& warnings,
          std::vector<std::filesystem::path>& files) {
  if (script.empty()) return;
  const ExitCode drawn =
      script_exit_code(run_python_script(scripts.python, script, {kind, dir.string()}));
  if (drawn != ExitCode::kOk) {
    warnings.push_back(fmt::format("warning: {} failed ({}): the data are written, the figure "
                                   "is not",
                                   script.string(), kind));
    if (code == ExitCode::kOk) code = drawn;
    return;
  }
  files.push_back(dir / fmt::format("{}.png", kind));
  files.push_back(dir / fmt::format("{}.svg", kind));
}

}  // namespace

io::ScenarioOverride free_override(std::string_view text) {
  const std::string origin = fmt::format("--free {}", text);
  const auto equals = text.find('=');
  const std::string_view key = text.substr(0, equals);
  if (key.empty()) {
    throw io::InputError({origin}, "", "expected KEY or KEY=LO:HI (e.g. --free plant.load.mass_kg=60:140)");
  }
  if (equals == std::string_view::npos) {
    return {"identify.free." + std::string(key), "[]", origin};
  }
  const std::string_view bounds = text.substr(equals + 1);
  const auto colon = bounds.find(':');
  double lo = 0.0, hi = 0.0;
  if (colon == std::string_view::npos || !parse_number(bounds.substr(0, colon), lo) ||
      !parse_number(bounds.substr(colon + 1), hi)) {
    throw io::InputError({origin}, std::string(key),
                         "expected KEY=LO:HI with two finite numbers, in the key's unit "
                         "(e.g. --free plant.load.mass_kg=60:140)");
  }
  return {"identify.free." + std::string(key), fmt::format("[{}, {}]", number(lo), number(hi)),
          origin};
}

IdentifyResult identify(const IdentifyRequest& request) {
  const std::vector<std::string> names{std::string(kIdentifiedScenarioFile),
                                       std::string(kIdentificationFile), std::string(kFitDataFile)};
  io::check_output_directory(request.out_dir, names);  // before any work
  const std::filesystem::path script = figure_script(request.figures, request.scripts);
  const sim::Scenario rig = load_rig(request.rig, request.overrides);
  const sim::ExperimentLog log =
      io::read_experiment_log(request.log, rig, request.log_memory_budget_bytes,
                              kLogDerivedBytesPerRow, std::string(kLogDerivedWhat));
  IdentifyResult result;
  if (const auto finding = constant_command(log, rig.actuator)) {
    result.exit_code = ExitCode::kRunFailed;
    result.warnings.push_back("warning: identifiability: " + *finding);
    result.text = fmt::format("identify: {}: {}\nnothing written\n", request.log.string(), *finding);
    return result;
  }
  const identify::IdentificationResult estimate =
      on_log(request.log, [&] { return identify::estimate(rig, log, request.settings); });
  sim::Scenario identified = estimate.identified;
  take_experiment(identified, request.log, log);
  const identify::OutputNoise noise = identify::output_noise(identified.sensors);
  const identify::Replay replayed = on_log(request.log, [&] { return identify::replay(identified, log); });
  const std::vector<identify::SignalFit> fits = identify::fit_signals(log, replayed, noise);

  ordered_json doc;
  doc["format"] = "hydrosteer identification 1";
  doc["version"] = std::string(hydrosteer::version());
  doc["git_commit"] = std::string(hydrosteer::git_commit());
  doc["log"] = request.log.string();
  doc["rig"] = request.rig;
  doc["rows"] = log.rows();
  doc["sample_period_s"] = log.sample_period_s;
  ordered_json parameters = ordered_json::array();
  for (const auto& p : estimate.parameters) {
    parameters.push_back({{"key", p.key},
                          {"what", p.what},
                          {"unit", p.unit},
                          {"start", p.start},
                          {"estimate", p.estimate},
                          {"standard_error", p.standard_error},
                          {"lower95", p.lower95},
                          {"upper95", p.upper95},
                          {"interval", p.logarithmic ? "log-normal (relative)" : "normal"},
                          {"lower_bound", p.lower_bound},
                          {"upper_bound", p.upper_bound},
                          {"at_bound", p.at_bound}});
  }
  doc["parameters"] = parameters;
  std::vector<std::string> keys;
  for (const auto& p : estimate.parameters) keys.push_back(p.key);
  doc["correlation"] = {{"keys", keys}, {"matrix", estimate.correlation}};
  ordered_json profiles = ordered_json::array();
  for (const auto& c : estimate.profile_checks) {
    profiles.push_back({{"key", c.key},
                        {"lower", c.lower},
                        {"upper", c.upper},
                        {"rise_at_lower", c.rise_at_lower},
                        {"rise_at_upper", c.rise_at_upper},
                        {"expected_rise", 3.841458820694124},
                        {"consistent", c.consistent}});
  }
  doc["profile_checks"] = profiles;
  doc["cost"] = estimate.cost;
  doc["residual_variance_factor"] = estimate.residual_variance_factor;
  const char* channels[] = {"position", "pressure1", "pressure2"};
  ordered_json rms = ordered_json::object();
  for (std::size_t i = 0; i < estimate.normalised_rms.size(); ++i) rms[channels[i]] = estimate.normalised_rms[i];
  doc["normalised_residual_rms"] = rms;
  doc["fit"] = {{"log", request.log.string()},
                {"replay", identified.identify->replay == sim::ReplayMode::kClosedLoop ? "closed_loop" : "open_loop"},
                {"status", sim::to_string(replayed.status)},
                {"signals", fits_json(fits)}};
  doc["solver"] = {{"segments", estimate.segments},
                   {"segment_samples", estimate.segment_samples},
                   {"residuals", estimate.residuals},
                   {"iterations", estimate.iterations},
                   {"seconds", estimate.seconds},
                   {"termination", estimate.termination}};
  ordered_json findings = ordered_json::array();
  for (const auto& f : estimate.findings) {
    findings.push_back({{"kind", f.kind}, {"keys", f.keys}, {"message", f.message}});
    result.warnings.push_back(fmt::format("warning: {}: {}", f.kind, f.message));
  }
  doc["findings"] = findings;
  doc["warnings"] = result.warnings;
  result.document = doc.dump(2) + "\n";

  const std::string toml = io::scenario_to_toml(identified);
  result.files =
      write_with_fit_data(request.out_dir, {{names[0], toml}, {names[1], result.document}},
                          names[2], fit_csv(log, replayed));
  draw(script, request.scripts, "fit", request.out_dir, result.exit_code,
       result.warnings, result.files);

  std::string text = fmt::format("identify   {} on rig {}\n", request.log.string(), request.rig);
  text += fmt::format("fit        {} segments of {} samples, {} residuals, cost {:.6g}, s^2 = {:.4g}, "
                      "{} iterations, {:.1f} s\n",
                      estimate.segments, estimate.segment_samples, estimate.residuals,
                      estimate.cost, estimate.residual_variance_factor, estimate.iterations,
                      estimate.seconds);
  text += "parameter                                        estimate      95 % interval\n";
  for (const auto& p : estimate.parameters) {
    text += fmt::format("{:46} {:12.6g}  [{:.6g}, {:.6g}] {}{}\n", p.key, p.estimate, p.lower95,
                        p.upper95, p.unit, p.at_bound ? "  (at a bound)" : "");
  }
  text += fmt::format("replay of the training log ({}):\n", doc["fit"]["replay"].get<std::string>());
  text += fits_text(fits);
  for (const auto& file : result.files) text += fmt::format("wrote      {}\n", file.string());
  result.text = std::move(text);
  return result;
}

ValidateResult validate_model(const ValidateRequest& request) {
  const std::vector<std::string> names{std::string(kValidationFile),
                                       std::string(kValidationDataFile)};
  io::check_output_directory(request.out_dir, names);
  const std::filesystem::path script = figure_script(request.figures, request.scripts);
  const sim::Scenario model = load_rig(request.model, request.overrides);
  const sim::ExperimentLog log =
      io::read_experiment_log(request.log, model, request.log_memory_budget_bytes,
                              kLogDerivedBytesPerRow, std::string(kLogDerivedWhat));
  const identify::OutputNoise noise =
      on_log(request.log, [&] { return identify::output_noise(model.sensors); });
  const identify::Replay replayed = on_log(request.log, [&] { return identify::replay(model, log); });
  ValidateResult result;
  result.fits = identify::fit_signals(log, replayed, noise);
  result.exit_code = replayed.status == sim::RunStatus::kCompleted ? ExitCode::kOk : ExitCode::kRunFailed;
  if (result.exit_code != ExitCode::kOk) {
    result.warnings.push_back(fmt::format(
        "warning: the replay stopped after {} of {} rows ({}): the fits cover those rows",
        replayed.rows, log.rows(), sim::to_string(replayed.status)));
  }
  ordered_json doc;
  doc["format"] = "hydrosteer validation 1";
  doc["version"] = std::string(hydrosteer::version());
  doc["git_commit"] = std::string(hydrosteer::git_commit());
  doc["model"] = request.model;
  doc["log"] = request.log.string();
  doc["rows"] = log.rows();
  doc["replay"] = model.identify->replay == sim::ReplayMode::kClosedLoop ? "closed_loop" : "open_loop";
  doc["status"] = sim::to_string(replayed.status);
  doc["rows_replayed"] = replayed.rows;
  doc["signals"] = fits_json(result.fits);
  result.document = doc.dump(2) + "\n";
  result.files = write_with_fit_data(request.out_dir, {{names[0], result.document}}, names[1],
                                     fit_csv(log, replayed));
  draw(script, request.scripts, "validation", request.out_dir, result.exit_code,
       result.warnings, result.files);
  std::string text = fmt::format("validate   {} on {} ({} replay, {})\n", request.model,
                                 request.log.string(), doc["replay"].get<std::string>(),
                                 sim::to_string(replayed.status));
  text += fits_text(result.fits);
  for (const auto& file : result.files) text += fmt::format("wrote      {}\n", file.string());
  result.text = std::move(text);
  return result;
}

ExciteResult excite(const ExciteRequest& request) {
  if (request.out.extension() != ".toml") {
    throw io::InputError({request.out.string()}, "",
                         "--out names the experiment's scenario file: FILE.toml");
  }
  const std::filesystem::path directory =
      request.out.has_parent_path() ? request.out.parent_path() : std::filesystem::path(".");
  const std::string stem = request.out.stem().string();
  const std::string csv_name = stem + ".reference.csv";
  const std::vector<std::string> names{request.out.filename().string(), csv_name};
  io::check_output_directory(directory, names);
  sim::Scenario rig = load_rig(request.rig, request.overrides);
  ExciteResult result;
  result.design = on_log(request.rig, [&] { return identify::design_excitation(rig, request.settings); });
  const identify::ExcitationDesign& d = result.design;
  const double period = rig.simulation.control_period_s;

  sim::Scenario experiment = rig;
  experiment.name = rig.name + "_excitation";
  experiment.description = fmt::format(
      "Identification experiment for {} (hydrosteer excite): {} log-spaced lines {:.4g}-{:.4g} Hz, "
      "peak {:.4g} mm, crest factor {:.3f}, {:g} s. Run it on the rig (hydrosteer run), then "
      "hydrosteer identify --log DIR/trace.csv --rig this file.",
      rig.name, d.reference.components.size(), d.reference.components.front().frequency_Hz,
      d.reference.components.back().frequency_Hz, 1e3 * d.peak_m, d.crest_factor,
      request.settings.duration_s);
  experiment.reference = sim::CsvReferenceSpec{csv_name, "position_m", period};
  experiment.simulation.duration_s = request.settings.duration_s;
  sim::IdentifySpec& spec = *experiment.identify;
  spec.columns = sim::IdentifyColumns{};  // hydrosteer's trace.csv, as run writes it
  spec.units = sim::IdentifyUnits{};
  spec.pressure_datum = sim::PressureDatum::kGauge;
  spec.replay = sim::ReplayMode::kClosedLoop;
  spec.duration_s = request.settings.duration_s;
  std::string csv = "time_s,position_m\n";
  for (std::size_t k = 0; k < d.samples_m.size(); ++k) {
    csv += fmt::format("{},{}\n", number(static_cast<double>(k) * period), number(d.samples_m[k] + 0.0));
  }
  result.files = io::write_output_files(
      directory, {{names[0], io::scenario_to_toml(experiment)}, {names[1], csv}});
  const auto& demand = d.feasibility.reference;
  std::string text = fmt::format(
      "excite     {} for {:g} s\n"
      "lines      {} from {:.4g} to {:.4g} Hz (log-spaced, whole cycles), constant velocity below "
      "the loop's crossover {:.3g} Hz\n"
      "phases     random (seed {}), crest factor {:.3f} (from {:.3f})\n"
      "amplitude  peak {:.4g} mm, rms {:.4g} mm: peak command {:.3g} V; valve {:.2f}, stroke "
      "{:.2f} of the limits (at most {:.2f})\n",
      request.rig, request.settings.duration_s, d.reference.components.size(),
      d.reference.components.front().frequency_Hz, d.reference.components.back().frequency_Hz,
      d.crossover_Hz, request.settings.seed, d.crest_factor, d.crest_factor_start, 1e3 * d.peak_m,
      1e3 * d.rms_m, d.peak_command_V, demand.valve_utilisation, demand.stroke_utilisation,
      request.settings.utilisation);
  for (const auto& file : result.files) text += fmt::format("wrote      {}\n", file.string());
  result.text = std::move(text);
  return result;
}

}  // namespace hydrosteer::app
