// _hydrosteer, the C++ side of the Python module `hydrosteer` (docs/python.md). Thin bindings
// over the io layer: a scenario is loaded by the one loader (io::resolve_scenario /
// io::parse_scenario, so its errors are the same io::InputError messages), checked by the one
// preflight (app::preflight: budget and feasibility, what `simulate` and `check` use) and run by
// the one run path (app::run_scenario: scenario -> sim::Assembly -> analysis::run). Batches run
// on analysis::run_batch's thread pool with the GIL released. The Python package
// (hydrosteer/__init__.py) turns dicts and overrides into TOML text for the loader and wraps the
// results.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>
#include <vector>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/version.hpp"

namespace py = pybind11;

namespace hydrosteer::python {
namespace {

/// A loaded and validated scenario with the CSV samples it read and where its keys were.
struct LoadedScenario {
  sim::Scenario scenario;
  sim::LoadedInputs inputs;
  io::KeyPositions positions;
  std::string source;  ///< the file or built-in name, or the text's source name
};

/// One run to make: a scenario, and optionally another controller and its gains. The gains
/// are JSON text (a dict from Python, dumped) or a gains file, read by the io gains reader.
struct RunRequest {
  LoadedScenario loaded;
  std::string controller;   ///< a type name ("pid", ...); empty: the scenario's own or the gains'
  std::string gains_json;   ///< empty: none
  std::string gains_file;   ///< empty: none
};

/// What a run gives: the scenario as run, what was known before it, its outcome.
struct RunRecord {
  sim::Scenario scenario;
  analysis::Preflight preflight;
  analysis::RunOutcome outcome;
  std::string warnings;  ///< e.g. an infeasible reference (app::feasibility_warning)
};

std::string type_name(const control::ControllerConfig& config) {
  return std::visit([](const auto& gains) { return std::string(gains.kTypeName); }, config);
}

/// The scenario's controller replaced as the request says (nothing to do without one).
void apply_controller(sim::Scenario& scenario, const RunRequest& request) {
  if (request.gains_json.empty() && request.gains_file.empty()) {
    if (!request.controller.empty()) io::override_controller(scenario, request.controller);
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
    const std::string name = type_name(config);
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

/// The one run path, as `simulate` takes it: controller, preflight (budget refused with the
/// key's position, feasibility warned), run. Touches no Python object (batches release the GIL).
RunRecord execute(const RunRequest& request) {
  RunRecord record;
  record.scenario = request.loaded.scenario;
  apply_controller(record.scenario, request);
  record.preflight = app::preflight(record.scenario, request.loaded.inputs);
  app::require_budget(record.preflight.budget, request.loaded.positions);
  record.warnings = app::feasibility_warning(record.preflight);
  record.outcome = app::run_scenario(record.scenario, request.loaded.inputs);
  return record;
}

std::vector<RunRecord> execute_batch(const std::vector<RunRequest>& requests, int threads) {
  const py::gil_scoped_release release;  // the runs touch no Python object
  return analysis::run_batch(
      requests.size(), 0, [](std::size_t index, analysis::SplitMix64&) { return index; },
      [&requests](std::size_t index) { return execute(requests[index]); },
      analysis::BatchOptions{threads});
}

/// Every metric of a window, by the field names metrics.json uses.
py::dict metrics_dict(const analysis::TrackingMetrics& m) {
  py::dict d;
  d["samples"] = m.samples;
  d["start_s"] = m.start_s;
  d["end_s"] = m.end_s;
  d["peak_abs_error_m"] = m.peak_abs_error_m;
  d["rmse_m"] = m.rmse_m;
  d["max_abs_reference_m"] = m.max_abs_reference_m;
  d["nrmse"] = m.nrmse;
  d["iae_m_s"] = m.iae_m_s;
  d["peak_abs_command_V"] = m.peak_abs_command_V;
  d["rms_command_V"] = m.rms_command_V;
  d["command_total_variation_V_per_s"] = m.command_total_variation_V_per_s;
  d["command_increment_rms_V"] = m.command_increment_rms_V;
  d["saturated_fraction"] = m.saturated_fraction;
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

  py::class_<LoadedScenario>(m, "Scenario", "A loaded, validated scenario (hydrosteer.load)")
      .def_property_readonly("name", [](const LoadedScenario& s) { return s.scenario.name; })
      .def_property_readonly("source", [](const LoadedScenario& s) { return s.source; })
      .def_property_readonly("open_loop",
                             [](const LoadedScenario& s) { return s.scenario.open_loop; })
      .def_property_readonly(
          "controller", [](const LoadedScenario& s) { return type_name(s.scenario.controller); })
      .def_property_readonly("duration_s", [](const LoadedScenario& s) {
        return s.scenario.simulation.duration_s;
      })
      .def_property_readonly("control_period_s", [](const LoadedScenario& s) {
        return s.scenario.simulation.control_period_s;
      })
      .def("to_toml", [](const LoadedScenario& s) { return io::scenario_to_toml(s.scenario); },
           "The scenario as a complete TOML file (every key), as `reproduce --export-scenarios`")
      .def("__repr__", [](const LoadedScenario& s) {
        return "<hydrosteer.Scenario '" + s.scenario.name + "' from " + s.source + ">";
      });

  m.def("load", [](const std::string& file_or_name) {
    LoadedScenario s;
    s.positions = io::KeyPositions(file_or_name);
    s.scenario = io::resolve_scenario(file_or_name, &s.inputs, &s.positions);
    s.source = file_or_name;
    return s;
  });
  m.def("parse", [](const std::string& toml_text, const std::string& source_name,
                    const std::string& base_dir) {
    LoadedScenario s;
    s.scenario = io::parse_scenario(toml_text, source_name, base_dir, &s.inputs, &s.positions);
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
    for (const auto name : io::controller_type_names()) names.emplace_back(name);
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
      .def_property_readonly("warnings", [](const RunRecord& r) { return r.warnings; })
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
  m.def("check", [](const LoadedScenario& s) {
    return feasibility_dict(app::preflight(s.scenario, s.inputs));
  });
}
