#include "hydrosteer/app/freqresp.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/frequency_response_writers.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::app {

namespace {

io::InputError option_error(const std::string& message) { return io::InputError({}, "", message); }

/// The column called `name` of the log, or an error naming the file and the header.
const std::vector<double>& log_column(const io::CsvTable& table, const std::filesystem::path& log,
                                      const std::string& name, std::string_view option) {
  if (const auto* column = table.find(name)) return *column;
  std::string header;
  for (const auto& h : table.header) header += (header.empty() ? "" : ", ") + h;
  throw io::InputError({log.string(), table.header_line, 0}, "",
                       fmt::format("{} {}: no such column (the log has: {})", option, name, header));
}

/// H1 of the log's columns, as a response with one curve.
analysis::FrequencyResponse log_response(const FreqrespRequest& r, const sim::Scenario& model) {
  const analysis::ResponseKind kind = r.measurement.what;
  if (kind != analysis::ResponseKind::kClosedLoop && kind != analysis::ResponseKind::kActuator) {
    throw option_error(fmt::format(
        "--what {} --log: a log gives closed-loop (reference -> position) or actuator (command "
        "-> velocity, the position's derivative)",
        analysis::to_string(kind)));
  }
  const io::CsvTable table = io::read_csv(r.log);
  const auto& time = log_column(table, r.log, r.columns.time, "--time-column");
  const auto& input = log_column(table, r.log, r.columns.input, "--input-column");
  const auto& output = log_column(table, r.log, r.columns.output, "--output-column");
  double period = 0.0;
  analysis::SpectralEstimate estimate;
  try {
    period = analysis::uniform_sample_period(time);
    analysis::SpectralSettings spectral = r.spectral;
    if (std::isfinite(r.measurement.from_Hz)) spectral.from_Hz = r.measurement.from_Hz;
    if (std::isfinite(r.measurement.to_Hz)) spectral.to_Hz = r.measurement.to_Hz;
    estimate = analysis::estimate_h1(input, output, period, spectral);
  } catch (const std::invalid_argument& e) {
    throw io::InputError({r.log.string(), 0, 0}, "", e.what());
  }
  analysis::FrequencyResponse out;
  out.what = kind;
  out.signals = analysis::response_signals(kind, model);
  out.signals.input = r.columns.input;
  out.signals.output = kind == analysis::ResponseKind::kActuator
                           ? "d/dt " + r.columns.output : r.columns.output;
  out.control_period_s = period;
  out.controller = "rig log";
  out.excitation = analysis::Excitation::kMeasuredH1;
  analysis::ResponseCurve curve;
  curve.label = fmt::format("rig log {} (H1, {} segments of {} samples)",
                            r.log.filename().string(), estimate.segments, estimate.segment_samples);
  curve.points = std::move(estimate.points);
  if (kind == analysis::ResponseKind::kActuator) {
    for (auto& p : curve.points) {
      p.response *= std::complex<double>(0.0, 2.0 * std::numbers::pi * p.frequency_Hz);
    }
  }
  // Features from the excited bins only (between a multisine's lines H1 is noise).
  analysis::finish_points(curve.points, out.signals.reference_gain);
  std::vector<analysis::ResponsePoint> excited;
  for (const auto& p : curve.points) {
    if (p.settled) excited.push_back(p);
  }
  analysis::finish_points(excited, out.signals.reference_gain);
  curve.features = analysis::response_features(excited, kind == analysis::ResponseKind::kActuator);
  out.curves.push_back(std::move(curve));
  out.notes.push_back(fmt::format(
      "H1 and coherence from {} ({} s at {:g} Hz; Welch: Hann windows, half overlap, {:.4g} Hz "
      "resolution); 'settled' marks the bins the input excites (power >= {:g} of the largest)",
      r.log.string(), static_cast<double>(input.size()) * period, 1.0 / period,
      1.0 / (estimate.segment_samples * period), r.spectral.excited_fraction));
  return out;
}

std::vector<StepRun> step_runs(const FreqrespRequest& r, const ResolvedScenario& l) {
  std::vector<StepRun> runs;
  const sim::Scenario& base = l.scenario;
  if (base.open_loop) throw option_error("--step: the scenario is open loop (choose --controller)");
  for (const double fraction : r.measurement.amplitudes) {
    if (!(fraction > 0.0 && fraction <= 1.0)) {
      throw option_error(fmt::format("--amplitude {}: a fraction of the half stroke in (0, 1]", fraction));
    }
    sim::Scenario s = base;
    const double start = 0.1;
    const sim::SmoothStepReference step{fraction * 0.5 * s.plant.cylinder.stroke_m, start,
                                        r.step_time_constant_s, s.simulation.initial_position_m};
    s.reference = step;
    s.disturbance = {};
    const double period = s.simulation.control_period_s;
    s.simulation.duration_s = std::ceil((start + r.step_duration_s) / period) * period;
    analysis::RunOptions options;
    options.record_trace = true;
    options.compound_disturbance = false;
    const analysis::RunOutcome outcome = analysis::run(analysis::make_experiment(s, l.inputs), options);
    StepRun run;
    run.label = fmt::format("{:g} % ({:.4g} mm)", 100.0 * fraction, 1e3 * step.height_m);
    run.height_m = step.height_m;
    const auto& trace = *outcome.trace;
    const auto t = trace.column("time_s");
    const auto x = trace.column("position_m");
    const auto ref = trace.column("reference_position_m");
    run.time_s.assign(t.begin(), t.end());
    run.position_m.assign(x.begin(), x.end());
    run.reference_m.assign(ref.begin(), ref.end());
    run.metrics = analysis::step_metrics(t, x, analysis::step_spec(step, outcome.result.stop_time_s));
    runs.push_back(std::move(run));
  }
  return runs;
}

std::string step_json(const std::vector<StepRun>& runs, const sim::Scenario& s,
                      const FreqrespRequest& r) {
  nlohmann::json doc;
  doc["format"] = "hydrosteer-step-1";
  doc["version"] = std::string(hydrosteer::version());
  doc["git_commit"] = std::string(hydrosteer::git_commit());
  doc["scenario"] = s.name;
  doc["reference"] = {{"kind", "smooth_step"}, {"start_s", 0.1},
                      {"time_constant_s", r.step_time_constant_s},
                      {"initial_m", s.simulation.initial_position_m}};
  for (const auto& run : runs) {
    nlohmann::json metrics;
    for (const auto& [name, field] : analysis::kStepMetricFields) {
      const double v = run.metrics.*field;
      metrics[std::string(name)] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
    }
    metrics["settled"] = run.metrics.settled;
    doc["runs"].push_back({{"label", run.label}, {"height_m", run.height_m},
                           {"metrics", metrics}, {"time_s", run.time_s},
                           {"position_m", run.position_m}, {"reference_m", run.reference_m}});
  }
  return doc.dump(1) + "\n";
}

std::string step_csv(const std::vector<StepRun>& runs) {
  std::string text = "run,label,height_m";
  for (const auto& [name, field] : analysis::kStepMetricFields) text += fmt::format(",{}", name);
  text += ",settled\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    text += fmt::format("{},\"{}\",{:.10g}", i, runs[i].label, runs[i].height_m);
    for (const auto& [name, field] : analysis::kStepMetricFields) {
      const double v = runs[i].metrics.*field;
      text += std::isfinite(v) ? fmt::format(",{:.10g}", v) : std::string(",");
    }
    text += runs[i].metrics.settled ? ",1\n" : ",0\n";
  }
  return text;
}

std::string describe(const analysis::FrequencyResponse& r) {
  std::string text = fmt::format("{}: {} per {} ({}, {})\n", analysis::to_string(r.what),
                                 r.signals.output, r.signals.input, r.controller,
                                 analysis::to_string(r.excitation));
  const auto line = [&](const analysis::ResponseCurve& c) {
    const auto& f = c.features;
    std::string s = fmt::format("  {:<28} -3 dB {:>9} Hz   -90 deg {:>9} Hz   peak {:+.3g} dB at {:.4g} Hz",
                                c.label, std::isfinite(f.minus_3dB_Hz) ? fmt::format("{:.4g}", f.minus_3dB_Hz) : "none",
                                std::isfinite(f.minus_90deg_Hz) ? fmt::format("{:.4g}", f.minus_90deg_Hz) : "none",
                                f.resonance_peak_dB, f.peak_Hz);
    if (std::isfinite(f.natural_frequency_Hz)) {
      s += fmt::format("   w_n {:.4g} Hz ({:.4g} rad/s), zeta {:.3g}", f.natural_frequency_Hz,
                       2.0 * std::numbers::pi * f.natural_frequency_Hz, f.damping_ratio);
    }
    return s + "\n";
  };
  for (const auto& c : r.curves) text += line(c);
  if (r.linearised_curve) text += line(*r.linearised_curve);
  for (const auto& e : r.amplitude_effects) {
    text += fmt::format("  {} against {}: largest gain change {:+.3g} dB; -3 dB frequency {:+.3g} %, "
                        "-90 deg frequency {:+.3g} %\n",
                        e.label, r.curves.front().label, e.max_gain_change_dB,
                        e.minus_3dB_shift_percent, e.minus_90deg_shift_percent);
  }
  if (r.linearised_curve && std::isfinite(r.linear_max_gain_difference_dB)) {
    // With a rig log the check is the model's (curves[1]) against its own linearisation.
    const bool log = r.excitation == analysis::Excitation::kMeasuredH1 && r.curves.size() > 1;
    text += fmt::format(
        "  nonlinear ({}) vs linearised up to its -3 dB frequency: {:.3g} dB, {:.3g} deg\n",
        r.curves[log ? 1 : 0].label, r.linear_max_gain_difference_dB,
        r.linear_max_phase_difference_deg);
  }
  if (r.model_vs_log) {
    const analysis::LogAgreement& a = *r.model_vs_log;
    text += fmt::format(
        "  model over the log on its {} lines with coherence >= {:g} ({:.4g} to {:.4g} Hz): "
        "largest "
        "difference {:.3g} dB, {:.3g} deg (rms {:.3g} dB, {:.3g} deg)\n",
        a.lines, a.min_coherence, a.from_Hz, a.to_Hz, a.max_gain_difference_dB,
        a.max_phase_difference_deg, a.rms_gain_difference_dB, a.rms_phase_difference_deg);
  }
  for (const auto& n : r.notes) text += "  note: " + n + "\n";
  return text;
}

}  // namespace

FreqrespResult freqresp(const FreqrespRequest& r) {
  const bool from_log = !r.log.empty();
  std::vector<std::string> names;
  if (r.step) {
    names = {"step.json", "step.csv"};
  } else {
    names = {"freqresp.json", "freqresp.csv", "linearised_loop.mat", "linearised_loop.json"};
  }
  io::check_output_directory(r.out_dir, names);  // before any work
  FreqrespResult result;
  std::optional<ResolvedScenario> loaded;
  if (!from_log || !r.scenario.config.empty()) {
    loaded = resolve(r.scenario, kDefaultFreqrespScenario);
    result.scenario = loaded->scenario.name;
  } else {
    result.scenario = "rig log";
  }
  std::vector<io::OutputFile> outputs;
  if (r.step) {
    if (from_log) throw option_error("--step and --log: one or the other");
    result.steps = step_runs(r, *loaded);
    outputs.push_back(io::text_output("step.json", step_json(result.steps, loaded->scenario, r)));
    outputs.push_back(io::text_output("step.csv", step_csv(result.steps)));
    for (const auto& s : result.steps) {
      result.text += fmt::format(
          "step {}: rise {:.4g} ms, overshoot {:.3g} %, settling (2 %) {:.4g} ms, steady-state "
          "error {:.3g} um{}\n",
          s.label, 1e3 * s.metrics.rise_time_s, s.metrics.overshoot_percent,
          1e3 * s.metrics.settling_time_s, 1e6 * s.metrics.steady_state_error_m,
          s.metrics.settled ? "" : " (not settled within the run)");
    }
  } else {
    analysis::FrequencyResponse response;
    if (from_log) {
      response = log_response(r, loaded ? loaded->scenario : sim::Scenario{});
      if (loaded) {
        // The model's sweep over the log's: same kind, the request's amplitudes.
        const analysis::Experiment x = analysis::make_experiment(loaded->scenario, loaded->inputs);
        // Without --from/--to the model is swept over the log's excited bins, so every line
        // the log measured has the model's response beside it.
        analysis::FrequencyResponseRequest sweep = r.measurement;
        const auto& bins = response.curves.front().points;
        const auto first =
            std::find_if(bins.begin(), bins.end(), [](const auto& p) { return p.settled; });
        const auto last =
            std::find_if(bins.rbegin(), bins.rend(), [](const auto& p) { return p.settled; });
        if (first != bins.end()) {
          if (!std::isfinite(sweep.from_Hz)) sweep.from_Hz = first->frequency_Hz;
          if (!std::isfinite(sweep.to_Hz)) sweep.to_Hz = last->frequency_Hz;
        }
        if (const auto errors = analysis::validate(sweep, loaded->scenario); !errors.empty()) {
          throw option_error(errors.front());
        }
        analysis::FrequencyResponse model = analysis::measure_frequency_response(x, nullptr, sweep);
        if (!model.curves.empty()) {
          response.model_vs_log =
              analysis::compare_with_log(response.curves.front(), model.curves.front());
        }
        for (auto& c : model.curves) {
          c.label = "model " + loaded->scenario.name + ", " + c.label;
          response.curves.push_back(std::move(c));
        }
        response.linearised = std::move(model.linearised);
        response.linearised_curve = std::move(model.linearised_curve);
        // The small-signal check compares the model with its own linearisation.
        response.linear_max_gain_difference_dB = model.linear_max_gain_difference_dB;
        response.linear_max_phase_difference_deg = model.linear_max_phase_difference_deg;
        for (auto& n : model.notes) response.notes.push_back("model: " + n);
      }
    } else {
      if (const auto errors = analysis::validate(r.measurement, loaded->scenario); !errors.empty()) {
        throw option_error(errors.front());
      }
      const analysis::Experiment x = analysis::make_experiment(loaded->scenario, loaded->inputs);
      try {
        response = analysis::measure_frequency_response(x, nullptr, r.measurement);
      } catch (const std::invalid_argument& e) {
        throw option_error(e.what());
      }
    }
    outputs.push_back(io::text_output("freqresp.json",
                                      analysis::frequency_response_json(response, result.scenario)));
    outputs.push_back(io::text_output("freqresp.csv", io::frequency_response_csv(response)));
    if (response.linearised.linearised) {
      const analysis::LinearisedLoop loop = response.linearised;
      const io::MatVersion version = r.mat_version;
      outputs.push_back({"linearised_loop.mat", [loop, version](const std::filesystem::path& f) {
                           io::write_linearised_loop_mat(f, loop, version);
                         }});
      outputs.push_back(io::text_output("linearised_loop.json", io::linearised_loop_json(loop)));
    }
    result.text = describe(response);
    result.response = std::move(response);
  }
  result.files = io::write_output_set(r.out_dir, outputs);
  for (const auto& f : result.files) result.text += fmt::format("wrote {}\n", f.string());
  return result;
}

}  // namespace hydrosteer::app
