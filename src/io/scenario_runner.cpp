#include "hydrosteer/io/scenario_runner.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "controller_factory.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/sim_describe.hpp"
#include "hydrosteer/model/plant.hpp"

namespace hydrosteer::io {

namespace {

/// The open-loop "controller": applies a voltage profile (system identification). The
/// profile is a reference whose "position" is read as volts, evaluated at the sample time.
class OpenLoopVoltage {
 public:
  static constexpr std::array<std::string_view, 1> kSignalNames{"profile_V"};
  OpenLoopVoltage(sim::Reference profile, double limit_V)
      : profile_(std::move(profile)), limit_V_(limit_V) {}
  void reset() noexcept { last_V_ = 0.0; }
  [[nodiscard]] control::Command update(const control::Measurement& m,
                                        const control::ReferenceSample&) noexcept {
    last_V_ = sim::evaluate(profile_, m.time_s).position_m;
    const bool saturated = std::abs(last_V_) > limit_V_;
    return {std::clamp(last_V_, -limit_V_, limit_V_), control::Fault::kNone, saturated};
  }
  [[nodiscard]] std::array<double, 1> signals() const noexcept { return {last_V_}; }

 private:
  sim::Reference profile_;
  double limit_V_;
  double last_V_ = 0.0;
};
static_assert(control::ControllerLike<OpenLoopVoltage>);

std::string describe_end(const sim::RunResult& r) {
  if (r.ok()) return fmt::format("completed at t = {:g} s", r.stop_time_s);
  const auto& x = r.final_state;
  return fmt::format(
      "run stopped at t = {:g} s: {}; state: position {:g} m, velocity {:g} m/s, p1 {:g} Pa, "
      "p2 {:g} Pa, spool {:g} m, spool velocity {:g} m/s (the trace up to then is kept)",
      r.stop_time_s, sim::to_string(r.status), x.position(), x.velocity(), x.pressure1(),
      x.pressure2(), x.spool_position(), x.spool_velocity());
}

template <class C>
RunOutcome run_with(sim::Simulator& simulator, C& controller, std::string name) {
  RunOutcome outcome{{}, sim::TraceRecorder::for_run<C>(simulator), std::move(name), {}};
  outcome.result = simulator.run(controller, outcome.trace);
  outcome.message = describe_end(outcome.result);
  return outcome;
}

}  // namespace

// The analysis layer builds references and disturbances from their specs without touching files;
// io's part is only to read the CSV samples a spec names.
sim::Reference build_reference(const sim::ReferenceSpec& spec, double horizon_s) {
  std::optional<sim::SampledReference> loaded;
  if (const auto* csv = std::get_if<sim::CsvReferenceSpec>(&spec)) {
    loaded = sim::SampledReference{0.0, csv->sample_period_s, read_csv_column(csv->path, csv->column)};
  }
  return analysis::build_reference(spec, horizon_s, loaded);
}

sim::Disturbance build_disturbance(const sim::DisturbanceSpec& spec, double horizon_s) {
  std::optional<sim::SampledForce> loaded;
  if (const auto* csv = std::get_if<sim::CsvForceSpec>(&spec.profile)) {
    loaded = sim::SampledForce{0.0, csv->sample_period_s, read_csv_column(csv->path, csv->column)};
  }
  return analysis::build_disturbance(spec, horizon_s, loaded);
}

RunOutcome run_scenario(const sim::Scenario& scenario) {
  const double horizon = scenario.simulation.duration_s;
  try {
    const model::Plant plant(scenario.plant);
    sim::Simulator simulator(plant, build_reference(scenario.reference, horizon),
                             build_disturbance(scenario.disturbance, horizon), scenario.sensors,
                             scenario.actuator, scenario.simulation, &cvode::make_integrator);
    if (scenario.open_loop) {
      OpenLoopVoltage open_loop(build_reference(scenario.open_loop_input.voltage, horizon),
                                scenario.plant.valve.max_control_voltage_V);
      return run_with(simulator, open_loop, "open_loop");
    }
    return std::visit(
        [&](const auto& gains) -> RunOutcome {
          using G = std::decay_t<decltype(gains)>;
          const std::string name(variant_name<G>());
          if constexpr (detail::kRunnable<G>) {
            auto controller =
                detail::make_controller(gains, scenario.plant, scenario.simulation.control_period_s);
            return run_with(simulator, controller, name);
          } else {
            throw InputError({}, "controller.type",
                             fmt::format("controller '{}' is not wired into the simulator yet",
                                         name));
          }
        },
        scenario.controller);
  } catch (const std::invalid_argument& e) {
    // A constructor rejected the configuration (gains, settings): invalid input.
    throw InputError({scenario.name}, "", e.what());
  }
}

}  // namespace hydrosteer::io
