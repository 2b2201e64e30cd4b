// _hydrosteer, the C++ side of the Python module `hydrosteer` (docs/python.md). Thin bindings
// over hydrosteer::app, the pipelines the CLI runs: a scenario is loaded by the one loader
// (io::resolve_scenario / io::parse_scenario, so its errors are the same io::InputError
// messages) and run as `simulate` runs it (app::simulate_run: budget refused, feasibility
// warned, the one run path scenario -> sim::Assembly -> analysis::run); simulate, check gains,
// tune, reproduce, campaign (run, resume, replay, report) and the real-time run are the app
// functions themselves, called with their request structs and the GIL released, their results
// handed back as dicts. Batches run on analysis::run_batch's thread pool. The Python package
// (hydrosteer/__init__.py) turns dicts and overrides into TOML text for the loader, builds the
// requests' keyword arguments and wraps the results.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/frequency_response.hpp"
#include "hydrosteer/app/campaign.hpp"
#include "hydrosteer/app/check_gains.hpp"
#include "hydrosteer/app/identify.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/reproduce.hpp"
#include "hydrosteer/app/run.hpp"
#include "hydrosteer/app/simulate.hpp"
#include "hydrosteer/app/tune.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/version.hpp"

namespace py = pybind11;

namespace hydrosteer::python {
namespace {

/// A loaded and validated scenario (with the CSV samples it read and where its keys were).
struct LoadedScenario {
  app::ResolvedScenario resolved;
  std::string source;  ///< the file or built-in name, or the text's source name
  [[nodiscard]] const sim::Scenario& scenario() const { return resolved.scenario; }
};

/// One run to make: a scenario, and optionally another controller and its gains. The gains
/// are JSON text (a dict from Python, dumped) or a gains file, read by the io gains reader.
struct RunRequest {
  LoadedScenario loaded;
  std::string controller;   ///< a type name ("pid", ...); empty: the scenario's own or the gains'
  std::string gains_json;   ///< empty: none
  std::string gains_file;   ///< empty: none
};

/// What a run gives: the scenario as run, what was known before it, its outcome (the one
/// result type of simulate's run, app::SimulatedRun).
using RunRecord = app::SimulatedRun;

/// The scenario's controller replaced as the request says (nothing to do without one).
void apply_controller(sim::Scenario& scenario, const RunRequest& request) {
  if (request.gains_json.empty() && request.gains_file.empty()) {
    if (!request.controller.empty()) {
      io::override_controller(scenario, request.controller, "controller");  // run()'s argument
    }
    return;
  }
  const double period_s = scenario.simulation.control_period_s;
  const auto layout = io::GainsLayout::kListOrSingle;
  const std::vector<control::ControllerConfig> configs =
      request.gains_file.empty()
          ? io::parse_gains_json(request.gains_json, "<gains>", period_s, layout)
          : io::load_gains_file(request.gains_file, period_s, layout);
  const std::string source = request.gains_file.empty() ? "<gains>" : request.gains_file;
  std::string found;
  for (const auto& config : configs) {
    const std::string name(control::type_name(config));
    if (request.controller.empty() ? configs.size() == 1 : name == request.controller) {
      scenario.controller = config;
      scenario.open_loop = false;
      return;
    }
    found += (found.empty() ? "" : ", ") + name;
  }
  throw io::InputError({source}, "",
                       request.controller.empty()
                           ? "the gains hold several controllers (" + found +
                                 "): name one with controller="
                           : "the gains hold no '" + request.controller +
                                 "' controller (they hold: " + found + ")");
}

/// The one run path, as `simulate` takes it (app::simulate_run): controller, preflight (budget
/// refused with the key's position, feasibility warned), run. Touches no Python object
/// (batches release the GIL).
RunRecord execute(const RunRequest& request) {
  app::ResolvedScenario resolved = request.loaded.resolved;
  apply_controller(resolved.scenario, request);
  return app::simulate_run(resolved);
}

std::vector<RunRecord> execute_batch(const std::vector<RunRequest>& requests, int threads) {
  const py::gil_scoped_release release;  // the runs touch no Python object
  return analysis::run_batch(
      requests.size(), 0, [](std::size_t index, analysis::SplitMix64&) { return index; },
      [&requests](std::size_t index) { return execute(requests[index]); },
      analysis::BatchOptions{threads});
}

/// A Python callable called from a pipeline's threads: the GIL is taken for the call, and an
/// exception it raises is reported as unraisable (it cannot cross the C++ threads).
template <class... Args>
std::function<void(Args...)> from_python(const py::object& callback) {
  if (callback.is_none()) return {};
  return [callback](Args... args) {
    const py::gil_scoped_acquire acquire;
    try {
      callback(args...);
    } catch (py::error_already_set& e) {
      e.discard_as_unraisable(__func__);
    }
  };
}

/// Calls `call` with the GIL released; the pipeline's exceptions propagate (io::InputError is
/// hydrosteer.InputError, io::OutputError is OSError).
template <class Call>
auto without_gil(Call&& call) -> decltype(call()) {
  const py::gil_scoped_release release;
  return call();
}

/// "KEY=VALUE" pairs (the Python package turns a dict into them) as overrides, like --set.
std::vector<io::ScenarioOverride> overrides_of(const std::vector<std::string>& assignments) {
  std::vector<io::ScenarioOverride> overrides;
  for (const auto& a : assignments) overrides.push_back(io::parse_override(a, "overrides"));
  return overrides;
}

io::TraceFormat trace_format(const std::string& name) {
  const std::optional<io::TraceFormat> format = io::trace_format_named(name);
  if (!format) {
    throw io::InputError({"trace"}, "",
                         fmt::format("'{}': valid: {}", name, fmt::join(io::trace_format_names(), ", ")));
  }
  return *format;
}

std::vector<std::string> path_strings(const std::vector<std::filesystem::path>& paths) {
  std::vector<std::string> out;
  for (const auto& p : paths) out.push_back(p.string());
  return out;
}

/// Every metric of a window, by the keys metrics.json uses (Describe<TrackingMetrics>).
/// identify's and validate's result: its exit code, its JSON document, warnings, files and the
/// text the CLI prints.
template <class Result>
py::dict document_result(const Result& r) {
  py::dict d;
  d["exit_code"] = app::exit_status(r.exit_code);
  d["document"] = r.document;
  d["warnings"] = r.warnings;
  d["files"] = path_strings(r.files);
  d["text"] = r.text;
  return d;
}

py::dict metrics_dict(const analysis::TrackingMetrics& m) {
  py::dict d;
  for_each_field<analysis::TrackingMetrics>(
      [&](const auto& row) { d[py::str(std::string(row.key))] = m.*(row.member); });
  return d;
}

/// The trace's columns in their recorded order, each copied into a numpy array.
py::dict trace_columns(const analysis::RunOutcome& outcome) {
  py::dict columns;
  if (!outcome.trace) return columns;
  const auto& trace = *outcome.trace;
  for (std::size_t c = 0; c < trace.column_count(); ++c) {
    const auto values = trace.column(c);
    columns[py::str(trace.column_names()[c])] =
        py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
  }
  return columns;
}

py::dict feasibility_dict(const analysis::Preflight& checks) {
  py::dict d;
  d["assessed"] = checks.assessed;
  if (!checks.assessed) return d;
  const analysis::FeasibilityReport& f = checks.feasibility;
  d["feasible"] = f.feasible;
  d["findings"] = f.findings;
  d["valve_utilisation"] = f.reference.valve_utilisation;
  d["stroke_utilisation"] = f.reference.stroke_utilisation;
  d["peak_velocity_m_per_s"] = f.reference.peak_velocity_m_per_s;
  d["peak_required_load_pressure_Pa"] = f.reference.peak_required_load_pressure_Pa;
  d["max_no_load_velocity_m_per_s"] = f.plant.max_no_load_velocity_m_per_s;
  d["max_amplitude_at_1Hz_m"] = f.plant.max_amplitude_at_1Hz_m;
  d["max_force_N"] = f.plant.max_force_N;
  return d;
}

/// A response curve as numpy arrays (one per point field) and its features.
py::dict curve_dict(const analysis::ResponseCurve& c) {
  const std::size_t n = c.points.size();
  const auto array = [&](auto field) {
    py::array_t<double> a(static_cast<py::ssize_t>(n));
    auto v = a.mutable_unchecked<1>();
    for (std::size_t i = 0; i < n; ++i) v(static_cast<py::ssize_t>(i)) = field(c.points[i]);
    return a;
  };
  py::dict d;
  d["label"] = c.label;
  d["amplitude_fraction"] = c.linearised ? std::nan("") : c.amplitude_fraction;
  d["linearised"] = c.linearised;
  d["frequency_Hz"] = array([](const auto& p) { return p.frequency_Hz; });
  d["gain"] = array([](const auto& p) { return p.gain; });
  d["gain_dB"] = array([](const auto& p) { return p.gain_dB; });
  d["phase_deg"] = array([](const auto& p) { return p.phase_deg; });
  d["distortion"] = array([](const auto& p) { return p.distortion; });
  d["coherence"] = array([](const auto& p) { return p.coherence; });
  d["settled"] = array([](const auto& p) { return p.settled ? 1.0 : 0.0; });
  const auto& f = c.features;
  d["features"] = py::dict(
      py::arg("low_frequency_gain_dB") = f.low_frequency_gain_dB,
      py::arg("minus_3dB_Hz") = f.minus_3dB_Hz, py::arg("minus_90deg_Hz") = f.minus_90deg_Hz,
      py::arg("peak_gain_dB") = f.peak_gain_dB, py::arg("peak_Hz") = f.peak_Hz,
      py::arg("resonance_peak_dB") = f.resonance_peak_dB,
      py::arg("natural_frequency_Hz") = f.natural_frequency_Hz,
      py::arg("damping_ratio") = f.damping_ratio);
  return d;
}

/// analysis::measure_frequency_response on a loaded scenario (freqresp's sweep without files).
py::dict frequency_response(const LoadedScenario& loaded, const std::string& what,
                            const std::vector<double>& amplitudes, double from_Hz, double to_Hz,
                            int points, const std::string& excitation,
                            const std::string& controller, bool noise, bool refine, int threads) {
  analysis::FrequencyResponseRequest q;
  const auto kind = analysis::parse_response_kind(what);
  const auto signal = analysis::parse_excitation(excitation);
  if (!kind) throw io::InputError({}, "what", "'" + what + "': valve, actuator, closed-loop or disturbance");
  if (!signal) throw io::InputError({}, "excitation", "'" + excitation + "': stepped-sine or multisine");
  q.what = *kind;
  q.excitation = *signal;
  q.amplitudes = amplitudes;
  q.from_Hz = from_Hz;
  q.to_Hz = to_Hz;
  q.points = points;
  q.measurement_noise = noise;
  q.refine_crossings = refine;
  q.threads = threads;
  sim::Scenario scenario = loaded.scenario();
  if (!controller.empty()) io::override_controller(scenario, controller);
  if (const auto errors = analysis::validate(q, scenario); !errors.empty()) {
    throw io::InputError({}, "", errors.front());
  }
  analysis::FrequencyResponse r;
  {
    const py::gil_scoped_release release;
    r = analysis::measure_frequency_response(analysis::make_experiment(scenario, loaded.resolved.inputs),
                                             nullptr, q);
  }
  py::dict d;
  d["what"] = std::string(analysis::to_string(r.what));
  d["excitation"] = std::string(analysis::to_string(r.excitation));
  d["controller"] = r.controller;
  d["input"] = r.signals.input;
  d["output"] = r.signals.output;
  d["gain_unit"] = r.signals.gain_unit;
  d["rated_input"] = r.signals.rated_input;
  d["zero_dB_gain"] = r.signals.reference_gain;
  py::list curves;
  for (const auto& c : r.curves) curves.append(curve_dict(c));
  d["curves"] = curves;
  d["linearised"] = r.linearised_curve ? py::object(curve_dict(*r.linearised_curve)) : py::none();
  d["linear_max_gain_difference_dB"] = r.linear_max_gain_difference_dB;
  d["linear_max_phase_difference_deg"] = r.linear_max_phase_difference_deg;
  py::list effects;
  for (const auto& e : r.amplitude_effects) {
    effects.append(py::dict(py::arg("label") = e.label,
                            py::arg("max_gain_change_dB") = e.max_gain_change_dB,
                            py::arg("minus_3dB_shift_percent") = e.minus_3dB_shift_percent,
                            py::arg("minus_90deg_shift_percent") = e.minus_90deg_shift_percent));
  }
  d["amplitude_effects"] = effects;
  d["notes"] = r.notes;
  d["json"] = analysis::frequency_response_json(r, scenario.name);
  return d;
}

}  // namespace
}  // namespace hydrosteer::python

PYBIND11_MODULE(_hydrosteer, m) {
  using namespace hydrosteer;
  using namespace hydrosteer::python;
  m.doc() = "C++ core of the hydrosteer Python package (import hydrosteer, not this)";
  m.attr("__version__") = std::string(version());
  m.attr("git_commit") = std::string(git_commit());
  // An invalid input: its message is the io layer's, "file:line:column: key: what is valid".
  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);
  // An output that cannot be written (a full disk, an unusable out directory): nothing written.
  py::register_exception<io::OutputError>(m, "OutputError", PyExc_OSError);

  py::class_<LoadedScenario>(m, "Scenario", "A loaded, validated scenario (hydrosteer.load)")
      .def_property_readonly("name", [](const LoadedScenario& s) { return s.scenario().name; })
      .def_property_readonly("source", [](const LoadedScenario& s) { return s.source; })
      .def_property_readonly("open_loop",
                             [](const LoadedScenario& s) { return s.scenario().open_loop; })
      .def_property_readonly("controller",
                             [](const LoadedScenario& s) {
                               return std::string(control::type_name(s.scenario().controller));
                             })
      .def_property_readonly("duration_s", [](const LoadedScenario& s) {
        return s.scenario().simulation.duration_s;
      })
      .def_property_readonly("control_period_s", [](const LoadedScenario& s) {
        return s.scenario().simulation.control_period_s;
      })
      .def("to_toml", [](const LoadedScenario& s) { return io::scenario_to_toml(s.scenario()); },
           "The scenario as a complete TOML file (every key), as `reproduce --export-scenarios`")
      .def("__repr__", [](const LoadedScenario& s) {
        return "<hydrosteer.Scenario '" + s.scenario().name + "' from " + s.source + ">";
      });

  m.def("load", [](const std::string& file_or_name) {
    LoadedScenario s;
    s.resolved.scenario =
        io::resolve_scenario(file_or_name, &s.resolved.inputs, &s.resolved.positions);
    s.source = file_or_name;
    return s;
  });
  m.def("parse", [](const std::string& toml_text, const std::string& source_name,
                    const std::string& base_dir) {
    LoadedScenario s;
    s.resolved.scenario = io::parse_scenario(toml_text, source_name, base_dir, &s.resolved.inputs,
                                             &s.resolved.positions);
    s.source = source_name;
    return s;
  });
  m.def("builtin_scenarios", [] {
    std::vector<std::string> names;
    for (const auto name : io::builtin_scenario_names()) names.emplace_back(name);
    return names;
  });
  m.def("controller_types", [] {
    std::vector<std::string> names;
    for (const auto name : control::controller_type_names()) names.emplace_back(name);
    return names;
  });

  py::class_<RunRequest>(m, "RunRequest")
      .def(py::init([](const LoadedScenario& scenario, std::string controller,
                       std::string gains_json, std::string gains_file) {
             return RunRequest{scenario, std::move(controller), std::move(gains_json),
                               std::move(gains_file)};
           }),
           py::arg("scenario"), py::arg("controller") = "", py::arg("gains_json") = "",
           py::arg("gains_file") = "");

  py::class_<RunRecord>(m, "RunRecord")
      .def_property_readonly("status", [](const RunRecord& r) {
        return std::string(sim::to_string(r.outcome.result.status));
      })
      .def_property_readonly("ok", [](const RunRecord& r) { return r.outcome.result.ok(); })
      .def_property_readonly("message",
                             [](const RunRecord& r) { return io::describe_end(r.outcome.result); })
      .def_property_readonly("stop_time_s",
                             [](const RunRecord& r) { return r.outcome.result.stop_time_s; })
      .def_property_readonly("controller",
                             [](const RunRecord& r) { return r.outcome.controller_name; })
      // The list summary.json holds (io::run_warnings, the one list of a run's warnings).
      .def_property_readonly("warnings",
                             [](const RunRecord& r) {
                               return io::run_warnings(r.outcome, &r.preflight);
                             })
      .def_property_readonly("transient_s",
                             [](const RunRecord& r) { return r.outcome.metrics.transient_s; })
      .def("columns", [](const RunRecord& r) { return trace_columns(r.outcome); })
      .def("metrics", [](const RunRecord& r) { return metrics_dict(r.outcome.metrics.whole_run); })
      .def("metrics_after_transient",
           [](const RunRecord& r) { return metrics_dict(r.outcome.metrics.after_transient); })
      .def("feasibility", [](const RunRecord& r) { return feasibility_dict(r.preflight); })
      .def("summary_json", [](const RunRecord& r) {
        return io::summary_json(r.scenario, r.outcome, &r.preflight);
      });

  m.def("run", [](const RunRequest& request) {
    const py::gil_scoped_release release;
    return execute(request);
  });
  m.def("run_batch", &execute_batch, py::arg("requests"), py::arg("threads") = 0,
        "Runs every request on analysis::run_batch's workers with the GIL released");
  m.def("freqresp", &frequency_response, py::arg("scenario"), py::arg("what"),
        py::arg("amplitudes"), py::arg("from_Hz"), py::arg("to_Hz"), py::arg("points"),
        py::arg("excitation"), py::arg("controller"), py::arg("noise"), py::arg("refine"),
        py::arg("threads"),
        "analysis::measure_frequency_response with the GIL released (hydrosteer.freqresp)");
  m.def("check", [](const LoadedScenario& s) {
    return feasibility_dict(app::preflight(s.scenario(), s.resolved.inputs));
  });

  // --- the pipelines (hydrosteer::app), as the CLI runs them ------------------------------------
  // Each takes the request's fields as keyword arguments (the package's wrappers name them, with
  // the CLI's defaults) and returns a dict of the result. Exit codes are app::ExitCode's values.
  m.def("exit_codes", [] {
    py::dict d;
    d["ok"] = app::exit_status(app::ExitCode::kOk);
    d["run_failed"] = app::exit_status(app::ExitCode::kRunFailed);
    d["invalid_input"] = app::exit_status(app::ExitCode::kInvalidInput);
    d["internal_error"] = app::exit_status(app::ExitCode::kInternalError);
    d["not_checked"] = app::exit_status(app::ExitCode::kNotChecked);
    d["interrupted"] = app::exit_status(app::ExitCode::kInterrupted);
    return d;
  });

  m.def(
      "simulate",
      [](const std::string& config, const std::vector<std::string>& overrides,
         const std::string& controller, const std::string& gains_file,
         const std::filesystem::path& out, const std::string& trace, bool mat73) {
        app::SimulateRequest request;
        request.scenario = {config, overrides_of(overrides), controller, gains_file};
        request.out_dir = out;
        request.traces = trace_format(trace);
        request.mat_version = mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5;
        const app::SimulateResult r = without_gil([&] { return app::simulate(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["status"] = std::string(sim::to_string(r.run.outcome.result.status));
        d["files"] = path_strings(r.files);
        d["warnings"] = r.warnings;
        d["text"] = app::simulate_text(r);
        return d;
      },
      py::arg("config"), py::arg("overrides"), py::arg("controller"), py::arg("gains_file"),
      py::arg("out"), py::arg("trace"), py::arg("mat73"));

  m.def(
      "check_gains",
      [](const std::string& config, const std::vector<std::string>& overrides,
         const std::string& controller, const std::string& gains_file,
         const std::vector<std::pair<std::string, double>>& absmc_do_gains,
         std::optional<double> disturbance_rate_bound, std::optional<double> min_gain_margin_dB,
         std::optional<int> min_delay_margin_periods, std::optional<int> operating_points,
         const std::filesystem::path& campaign) {
        app::CheckGainsRequest request;
        request.campaign = campaign;
        request.scenario = {config, overrides_of(overrides), controller, gains_file};
        request.absmc_do_gains = absmc_do_gains;
        request.certificate.disturbance_rate_bound_m_per_s4 = disturbance_rate_bound;
        // Absent: the defaults of analysis::CertificateOptions, as the CLI's.
        analysis::CertificateOptions& options = request.certificate;
        if (min_gain_margin_dB) options.min_gain_margin_dB = *min_gain_margin_dB;
        if (min_delay_margin_periods) options.min_delay_margin_periods = *min_delay_margin_periods;
        if (operating_points) options.sampled.operating_points = *operating_points;
        const app::CheckGainsResult r = without_gil([&] { return app::check_gains(request); });
        const analysis::GainCertificate& c = r.certificate;
        py::list lines;
        for (const auto& line : c.lines) {
          py::dict l;
          l["condition"] = line.condition;
          l["verdict"] = std::string(analysis::to_string(line.verdict));
          l["detail"] = line.detail;
          l["assumption"] = line.assumption;
          lines.append(l);
        }
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["result"] = std::string(analysis::to_string(c.result));
        d["controller"] = c.controller;
        d["source"] = c.source;
        d["scenario"] = c.scenario;
        d["disturbance_rate_bound_m_per_s4"] = c.disturbance_rate_bound_m_per_s4;
        d["lines"] = lines;
        d["text"] = c.text;
        if (r.over_sample) {
          py::list unstable;
          for (const std::size_t i : r.over_sample->unstable_rigs) unstable.append(i);
          d["unstable_rigs"] = unstable;
          d["gain_margin_dB"] = r.over_sample->gain_margin_dB;
          d["delay_margin_periods"] = r.over_sample->delay_margin_periods;
        }
        return d;
      },
      py::arg("config"), py::arg("overrides"), py::arg("controller"), py::arg("gains_file"),
      py::arg("absmc_do_gains"), py::arg("disturbance_rate_bound"), py::arg("min_gain_margin_dB"),
      py::arg("min_delay_margin_periods"), py::arg("operating_points"), py::arg("campaign"));
  m.def("absmc_do_gain_names", [] {
    std::vector<std::string> names;
    for (const auto& g : app::absmc_do_gain_names()) names.emplace_back(g.name);
    return names;
  });

  const auto tuned_list = [](const std::vector<analysis::TunedController>& tuned,
                             const std::vector<std::string>& labels) {
    py::list out;
    for (std::size_t i = 0; i < tuned.size(); ++i) {
      py::dict t;
      t["label"] = labels[i];
      t["type"] = std::string(control::type_name(tuned[i].gains));
      t["start_cost"] = tuned[i].start_cost;
      py::list clamped;  // the starting gains the search box clamped (start_cost's gains)
      for (const auto& c : tuned[i].clamped) {
        py::dict g;
        g["key"] = c.key;
        g["value"] = c.value;
        g["clamped"] = c.clamped;
        clamped.append(g);
      }
      t["clamped"] = clamped;
      t["best_cost"] = tuned[i].search.best_cost;
      t["evaluations"] = tuned[i].search.evaluations;
      out.append(t);
    }
    return out;
  };
  m.def(
      "tune",
      [tuned_list](const std::filesystem::path& out, int evaluations, std::uint64_t seed,
                   int threads, double duration_s, const std::filesystem::path& campaign,
                   const std::string& statistic, const std::string& config,
                   const std::string& controller, const py::object& progress) {
        app::TuneRequest request;
        request.config = config;
        request.controller = controller;
        request.out = out;
        request.evaluations = evaluations;
        request.seed = seed;
        request.threads = threads;
        request.duration_s = duration_s;
        request.campaign = campaign;
        request.statistic = statistic;
        request.progress = from_python<const std::string&, int, int>(progress);
        const app::TuneResult r = without_gil([&] { return app::tune(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["gains_file"] = r.gains_file.string();
        d["controllers"] = tuned_list(r.tuned, r.labels);
        return d;
      },
      py::arg("out"), py::arg("evaluations"), py::arg("seed"), py::arg("threads"),
      py::arg("duration_s"), py::arg("campaign"), py::arg("statistic"), py::arg("config"),
      py::arg("controller"), py::arg("progress"));

  m.def(
      "reproduce",
      [](const std::filesystem::path& out, const std::filesystem::path& gains_file,
         const std::filesystem::path& cutting_load, std::optional<int> evaluations,
         std::uint64_t seed, int threads, bool quick, bool report, const std::string& python,
         const std::filesystem::path& python_dir, const std::filesystem::path& uncertainty,
         bool compare_uncertainty, const py::object& progress) {
        app::ReproduceRequest request;
        request.uncertainty = uncertainty;
        request.compare_uncertainty = compare_uncertainty;
        request.out = out;
        request.gains_file = gains_file;
        request.cutting_load = cutting_load;
        request.evaluations = evaluations;
        request.seed = seed;
        request.threads = threads;
        request.quick = quick;
        request.report = report;
        request.scripts = {python, python_dir};
        request.progress = from_python<const std::string&, int, int>(progress);
        const app::ReproduceResult r = without_gil([&] { return app::reproduce(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["metrics"] = r.metrics.string();
        d["report"] = r.report.string();
        d["runs"] = r.reproduction.runs.size();
        d["failed_runs"] = r.failed_runs;
        return d;
      },
      py::arg("out"), py::arg("gains_file"), py::arg("cutting_load"), py::arg("evaluations"),
      py::arg("seed"), py::arg("threads"), py::arg("quick"), py::arg("report"), py::arg("python"),
      py::arg("python_dir"), py::arg("uncertainty"), py::arg("compare_uncertainty"),
      py::arg("progress"));
  m.def("export_scenarios", [](const std::filesystem::path& dir) {
    without_gil([&] { app::export_scenarios(dir); });
  });

  m.def(
      "campaign",
      [](const std::filesystem::path& config, const std::filesystem::path& out,
         std::optional<std::size_t> runs, int threads, std::size_t batch, bool resume,
         const py::object& progress) {
        app::CampaignRequest request;
        request.config = config;
        request.out_dir = out;
        request.runs = runs;
        request.threads = threads;
        request.batch = batch;
        request.resume = resume;
        request.progress = from_python<std::size_t, std::size_t, std::size_t, double>(progress);
        const app::CampaignResult r = without_gil([&] { return app::run_campaign(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["name"] = r.start.name;
        d["runs"] = r.start.runs;
        d["samples"] = r.start.samples;
        d["controllers"] = r.start.controllers;
        d["stored_before"] = r.start.stored_before;
        d["stored_now"] = r.engine.stored_now;
        d["stored_total"] = r.engine.stored_total;
        d["interrupted"] = r.engine.interrupted;
        d["database"] = r.database.string();
        return d;
      },
      py::arg("config"), py::arg("out"), py::arg("runs"), py::arg("threads"), py::arg("batch"),
      py::arg("resume"), py::arg("progress"));
  m.def(
      "campaign_replay",
      [](const std::filesystem::path& dir, std::size_t run, const std::filesystem::path& out,
         const std::string& trace) {
        app::ReplayRequest request{dir, run, out, trace_format(trace)};
        const app::ReplayResult r = without_gil([&] { return app::replay_campaign_run(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["identical"] = r.code == app::ExitCode::kOk;
        d["sample"] = r.sample;
        d["controller"] = r.controller;
        d["status"] = r.status;
        d["stored_status"] = r.stored_status;
        d["files"] = path_strings(r.files);
        return d;
      },
      py::arg("dir"), py::arg("run"), py::arg("out"), py::arg("trace"));
  m.def(
      "campaign_report",
      [](const std::filesystem::path& dir, const std::filesystem::path& out,
         const std::vector<std::string>& thresholds, int worst, bool svg,
         const std::string& python, const std::filesystem::path& python_dir) {
        app::CampaignReportRequest request{dir, out, thresholds, worst, svg, {python, python_dir}};
        const app::CampaignReportResult r =
            without_gil([&] { return app::campaign_report(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["script_status"] = r.script_status;
        d["report"] = (out.empty() ? dir / "report.md" : out).string();
        return d;
      },
      py::arg("dir"), py::arg("out"), py::arg("thresholds"), py::arg("worst"), py::arg("svg"),
      py::arg("python"), py::arg("python_dir"));

  m.def(
      "identify",
      [](const std::filesystem::path& log, const std::string& rig, const std::filesystem::path& out,
         const std::vector<std::string>& overrides, const std::vector<std::string>& frees,
         int threads, bool figures, const std::string& python,
         const std::filesystem::path& python_dir) {
        app::IdentifyRequest request;
        request.log = log;
        request.rig = rig;
        request.out_dir = out;
        request.overrides = overrides_of(overrides);
        for (const auto& f : frees) request.overrides.push_back(app::free_override(f));
        request.settings.threads = threads;
        request.figures = figures;
        request.scripts = {python, python_dir};
        const app::IdentifyResult r = without_gil([&] { return app::identify(request); });
        return document_result(r);
      },
      py::arg("log"), py::arg("rig"), py::arg("out"), py::arg("overrides"), py::arg("frees"),
      py::arg("threads"), py::arg("figures"), py::arg("python"), py::arg("python_dir"));
  m.def(
      "validate_model",
      [](const std::string& model, const std::filesystem::path& log,
         const std::filesystem::path& out, const std::vector<std::string>& overrides,
         bool figures, const std::string& python, const std::filesystem::path& python_dir) {
        app::ValidateRequest request;
        request.model = model;
        request.log = log;
        request.out_dir = out;
        request.overrides = overrides_of(overrides);
        request.figures = figures;
        request.scripts = {python, python_dir};
        const app::ValidateResult r = without_gil([&] { return app::validate_model(request); });
        return document_result(r);
      },
      py::arg("model"), py::arg("log"), py::arg("out"), py::arg("overrides"), py::arg("figures"),
      py::arg("python"), py::arg("python_dir"));
  m.def(
      "excite",
      [](const std::string& rig, const std::filesystem::path& out,
         const std::vector<std::string>& overrides, double duration_s, int lines,
         double min_frequency_Hz, double max_frequency_Hz, std::uint64_t seed,
         double utilisation) {
        app::ExciteRequest request;
        request.rig = rig;
        request.out = out;
        request.overrides = overrides_of(overrides);
        request.settings.duration_s = duration_s;
        request.settings.lines = lines;
        request.settings.min_frequency_Hz = min_frequency_Hz;
        request.settings.max_frequency_Hz = max_frequency_Hz;
        request.settings.seed = seed;
        request.settings.utilisation = utilisation;
        const app::ExciteResult r = without_gil([&] { return app::excite(request); });
        py::dict d;
        d["exit_code"] = app::exit_status(r.exit_code);
        d["crest_factor"] = r.design.crest_factor;
        d["peak_m"] = r.design.peak_m;
        d["rms_m"] = r.design.rms_m;
        d["peak_command_V"] = r.design.peak_command_V;
        d["warnings"] = r.warnings;
        d["files"] = path_strings(r.files);
        d["text"] = r.text;
        return d;
      },
      py::arg("rig"), py::arg("out"), py::arg("overrides"), py::arg("duration_s"),
      py::arg("lines"), py::arg("min_frequency_Hz"), py::arg("max_frequency_Hz"),
      py::arg("seed"), py::arg("utilisation"));

  m.def(
      "run_realtime",
      [](const std::string& config, const std::vector<std::string>& overrides,
         const std::filesystem::path& out, const std::string& controller,
         const std::string& backend, double duration_s, const std::vector<std::string>& faults,
         const std::string& overrun_policy, const std::string& connect,
         const std::filesystem::path& key, const std::string& hil_mode,
         const std::filesystem::path& rig, const std::filesystem::path& socket, bool mat73,
         const std::string& panel, bool panel_allow_remote, double panel_wait_s,
         const std::filesystem::path& panel_token_file) {
        app::RunRequest request;
        request.config = config;
        request.overrides = overrides_of(overrides);
        request.out_dir = out;
        request.controller = controller;
        request.backend = backend;
        request.duration_s = duration_s;
        request.faults = faults;
        request.overrun_policy = overrun_policy;
        request.connect = connect;
        request.key = key;
        request.hil_mode = hil_mode;
        request.rig = rig;
        request.socket = socket;
        request.mat_version = mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5;
        request.panel = panel;
        request.panel_allow_remote = panel_allow_remote;
        request.panel_wait_s = panel_wait_s;
        request.panel_token_file = panel_token_file;
        std::string panel_line;
        request.on_started = [&panel_line](const std::string& line) {
          if (line.rfind("panel", 0) == 0) panel_line = line;
        };
        const app::RunResult r = without_gil([&] { return app::run_realtime(request); });
        const rt::SessionResult& session = r.session;
        py::dict d;
        d["exit_code"] = app::exit_status(r.code);
        d["error"] = r.error;
        d["backend"] = r.backend;
        d["controller"] = r.controller;
        d["period_s"] = r.period_s;
        d["ticks_run"] = session.loop.ticks_run;
        d["overruns"] = session.loop.overruns;
        d["records_lost"] = session.loop.records_lost;
        d["stop_reason"] = std::string(rt::stop_reason_name(session.loop.stop_reason));
        d["stop_time_s"] = r.stop_time_s;
        d["files"] = path_strings(r.files);
        d["text"] = r.outputs_written ? app::run_text(r) : std::string();
        d["panel"] = panel_line;  // "panel      http://...?token=...", or ""
        return d;
      },
      py::arg("config"), py::arg("overrides"), py::arg("out"), py::arg("controller"),
      py::arg("backend"), py::arg("duration_s"), py::arg("faults"), py::arg("overrun_policy"),
      py::arg("connect"), py::arg("key"), py::arg("hil_mode"), py::arg("rig"), py::arg("socket"),
      py::arg("mat73"), py::arg("panel"), py::arg("panel_allow_remote"), py::arg("panel_wait_s"),
      py::arg("panel_token_file"));
}
