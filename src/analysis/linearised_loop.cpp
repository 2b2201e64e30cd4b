#include "hydrosteer/analysis/linearised_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/model/valve.hpp"

namespace hydrosteer::analysis {

namespace {

constexpr std::array<std::string_view, 4> kReferenceInputs{
    "reference_position_m", "reference_velocity_m_per_s", "reference_acceleration_m_per_s2",
    "reference_jerk_m_per_s3"};
constexpr std::string_view kCommandInput = "command_offset_V";
/// The force over period k as its Taylor polynomial F(t_k + tau) = sum_i F^(i) tau^i / i!: for a
/// sine, F^(i) = (jw)^i F, and the truncation after the cubic term leaves (wT)^4 / 120 (0.3 %
/// at 120 Hz and 1 kHz; a held force alone would leave wT / 2, 22 degrees there).
constexpr std::array<std::string_view, 4> kForceInputs{
    "force_N", "force_rate_N_per_s", "force_second_derivative_N_per_s2",
    "force_third_derivative_N_per_s3"};
/// Samples per period of the piecewise-linear force that carries each polynomial term (its
/// interpolation error is below (T/64)^2 / 8 times the term's second derivative).
constexpr int kForceSamplesPerPeriod = 64;
/// Outputs: the plant states they read (index into z), then the command row.
constexpr std::array<std::string_view, 3> kStateOutputs{"position_m", "velocity_m_per_s",
                                                        "spool_position_m"};
constexpr std::array<Eigen::Index, 3> kStateOutputIndex{0, 1, 4};
constexpr std::string_view kCommandOutput = "command_V";

/// The open loop as a controller with no state: the command is always 0 V, so the held
/// voltage is the offset input alone and the command row is zero.
struct ZeroCommand {
  static constexpr std::array<std::string_view, 0> kSignalNames{};
  static constexpr std::size_t kStateSize = 0;
  double period_s = 1.0e-3;
  [[nodiscard]] control::Command update(const control::Measurement&,
                                        const control::ReferenceSample&) noexcept {
    return {0.0, control::Fault::kNone, false};
  }
  void reset() noexcept {}
  [[nodiscard]] double control_period_s() const noexcept { return period_s; }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return 0; }
  [[nodiscard]] std::array<double, 0> signals() const noexcept { return {}; }
  [[nodiscard]] std::array<double, 0> state() const noexcept { return {}; }
  void set_state(const std::array<double, 0>&) noexcept {}
};
static_assert(control::ControllerWithState<ZeroCommand>);

/// The output rows: the plant states of kStateOutputs and the command row c (with the direct
/// feedthrough `command_feedthrough` of each input). A static valve's spool is k_xv times the
/// applied voltage at the same instant (eq. 3), so its row is k_xv (c, feedthrough + the
/// voltage offset) instead of the spool state (which holds the previous period's opening).
void set_outputs(StateSpaceModel& m, const Eigen::RowVectorXd& c,
                 const Eigen::RowVectorXd& command_feedthrough,
                 const std::vector<Eigen::Index>& kept, bool static_valve, double spool_gain) {
  const Eigen::Index n = m.a.rows();
  const Eigen::Index inputs = m.b.cols();
  const auto outputs = static_cast<Eigen::Index>(kStateOutputs.size() + 1);
  m.c = Eigen::MatrixXd::Zero(outputs, n);
  m.d = Eigen::MatrixXd::Zero(outputs, inputs);
  m.output_names.clear();
  for (std::size_t o = 0; o < kStateOutputs.size(); ++o) {
    m.output_names.emplace_back(kStateOutputs[o]);
    const auto row = static_cast<Eigen::Index>(o);
    if (static_valve && kStateOutputs[o] == "spool_position_m") {
      m.c.row(row) = spool_gain * c;
      m.d.row(row) = spool_gain * command_feedthrough;
      const Eigen::Index offset = m.input_index(kCommandInput);
      if (offset >= 0) m.d(row, offset) += spool_gain;
      continue;
    }
    const auto at = std::find(kept.begin(), kept.end(), kStateOutputIndex[o]);
    if (at != kept.end()) m.c(row, at - kept.begin()) = 1.0;
  }
  m.output_names.emplace_back(kCommandOutput);
  m.c.row(outputs - 1) = c;
  m.d.row(outputs - 1) = command_feedthrough;
}

StateSpaceModel open_loop_model(const LoopJacobian& loop, double period_s,
                                const std::vector<std::string>& names) {
  StateSpaceModel open;
  open.sample_time_s = period_s;
  open.a = loop.j - loop.b * loop.c;
  open.b = loop.b;
  open.c = -loop.c;
  open.d = Eigen::MatrixXd::Zero(1, 1);
  open.state_names = names;
  open.input_names = {std::string(kCommandInput)};
  open.output_names = {"minus_command_V"};
  return open;
}

struct Difference {
  Eigen::VectorXd next;  ///< d z_k+1 / d input
  double command = 0.0;  ///< d command_k / d input
};

template <class Map>
Difference difference(Map& plus_map, Map& minus_map, std::int64_t k,
                      const typename Map::State& z,
                      const typename Map::InputOffset& plus,
                      const typename Map::InputOffset& minus, double width) {
  const auto up = plus_map.advance(k, z, plus);
  const auto down = minus_map.advance(k, z, minus);
  Difference d;
  d.next.resize(static_cast<Eigen::Index>(z.size()));
  for (std::size_t i = 0; i < z.size(); ++i) {
    d.next[static_cast<Eigen::Index>(i)] = (up.next[i] - down.next[i]) / width;
  }
  d.command = (up.command_V - down.command_V) / width;
  return d;
}

/// The simulator of `scenario` (r = 0) with the force F(t_k + tau) = amount tau^order / order!
/// over period k only (a piecewise-linear profile on kForceSamplesPerPeriod intervals).
sim::Simulator force_simulator(const sim::Assembly& rest, std::int64_t k, int order,
                               double amount) {
  const sim::Scenario& s = rest.scenario();
  const double period = s.simulation.control_period_s;
  const double dt = period / kForceSamplesPerPeriod;
  const double factorial = std::tgamma(order + 1.0);
  std::vector<double> samples;
  for (int i = 0; i <= kForceSamplesPerPeriod; ++i) {
    samples.push_back(amount * std::pow(i * dt, order) / factorial);
  }
  sim::Disturbance force;
  force.profile = sim::SampledForce{static_cast<double>(k) * period, dt, std::move(samples)};
  return sim::Simulator(model::Plant(s.plant), rest.tabulated_reference(), std::move(force),
                        s.sensors, s.actuator, s.simulation, &cvode::make_integrator);
}

template <control::ControllerWithState C>
void linearise_controller_at_rest(const sim::Assembly& rest, const sim::Assembly& excited,
                                  const C& prototype, const RestLinearisationSettings& settings,
                                  LinearisedLoop& out) {
  using Map = SampledLoopMap<C>;
  const sim::Scenario& scenario = rest.scenario();
  const double period = scenario.simulation.control_period_s;
  Map map(rest, prototype);
  const std::size_t n = map.size();

  // Each coordinate's scale: its largest magnitude along the excited run (the open loop is
  // driven by the excited scenario's voltage profile; its map has no controller state).
  std::vector<double> scale(n, 0.0);
  const auto scan = [&](auto driver) {
    Map packer(excited, prototype);
    sim::Simulator simulator = excited.simulator();
    sim::NullObserver none;
    sim::Stepper stepper = simulator.begin_run(driver);
    do {
      typename Map::State z;
      if constexpr (std::is_same_v<decltype(driver), C>) {
        z = packer.pack(stepper.state(), simulator, driver);
      } else {
        z = packer.pack(stepper.state(), simulator, prototype);
      }
      for (std::size_t i = 0; i < n; ++i) scale[i] = std::max(scale[i], std::abs(z[i]));
    } while (stepper.close_loop(driver, none) && stepper.advance() == sim::RunStatus::kCompleted);
  };
  if constexpr (std::is_same_v<C, ZeroCommand>) {
    scan(excited.open_loop());
  } else {
    scan(prototype);
  }

  // The rest point.
  const auto k = static_cast<std::int64_t>(std::llround(settings.settle_s / period));
  sim::Simulator simulator = rest.simulator();
  C controller = prototype;
  sim::NullObserver none;
  sim::Stepper stepper = simulator.begin_run(controller);
  std::vector<double> positions;
  positions.push_back(stepper.state().position());
  while (stepper.tick() < k && stepper.close_loop(controller, none) &&
         stepper.advance() == sim::RunStatus::kCompleted) {
    positions.push_back(stepper.state().position());
  }
  if (stepper.tick() != k) {
    out.not_linearised_reason = "the loop at rest failed before its operating point";
    return;
  }
  // The operating point must be rest: a loop unstable at its equilibrium leaves it within the
  // settling time (roundoff, or the drift of leaking chambers, grows into a limit cycle) and the
  // state after settle_s is a point of that cycle, whose Jacobian describes no small-signal
  // response (docs/frequency-response.md, "Where the linearisation is not the loop").
  const double half_stroke_m = 0.5 * scenario.plant.cylinder.stroke_m;
  const std::size_t window =
      std::min(positions.size(),
               static_cast<std::size_t>(std::llround(settings.rest_window_s / period)) + 1);
  const auto [lowest, highest] =
      std::minmax_element(positions.end() - static_cast<std::ptrdiff_t>(window), positions.end());
  const double excursion_m = *highest - *lowest;
  if (!(excursion_m <= settings.rest_tolerance * half_stroke_m)) {
    out.not_linearised_reason = fmt::format(
        "the loop does not stay at rest: the piston moves by {:.3g} m over the last {:g} s before "
        "the operating point (at most {:g} of the half stroke is rest); unstable at its "
        "equilibrium, it is in a limit cycle, so there is no small-signal response (check gains "
        "reports the spectral radius at rest)",
        excursion_m, settings.rest_window_s, settings.rest_tolerance);
    return;
  }
  const auto z = map.pack(stepper.state(), simulator, controller);

  constexpr double kFloor = 1.0e-9;
  std::vector<double> steps(n);
  for (std::size_t i = 0; i < n; ++i) {
    steps[i] = settings.relative_step * std::max({scale[i], std::abs(z[i]), kFloor});
  }
  const model::PlantParameters& p = scenario.plant;
  const double input_step_V = settings.relative_step * p.valve.max_control_voltage_V;
  bool held = false, saturated = false;
  const LoopJacobian full = map.jacobian(k, z, steps, input_step_V, &held, &saturated);

  // The reference's columns: offsets of the sample the controller reads, scaled as a sine of
  // the half stroke at 10 Hz would scale its derivatives.
  const double half_stroke = 0.5 * p.cylinder.stroke_m;
  const double w = 2.0 * std::numbers::pi * 10.0;
  if constexpr (control::SwitchingHoldable<C>) (void)map.controller().hold_switching(true);
  std::vector<Difference> reference;
  for (std::size_t i = 0; i < kReferenceInputs.size(); ++i) {
    const double step = settings.relative_step * half_stroke * std::pow(w, static_cast<double>(i));
    typename Map::InputOffset plus, minus;
    double* fields_plus[] = {&plus.reference.position_m, &plus.reference.velocity_m_per_s,
                             &plus.reference.acceleration_m_per_s2, &plus.reference.jerk_m_per_s3};
    double* fields_minus[] = {&minus.reference.position_m, &minus.reference.velocity_m_per_s,
                              &minus.reference.acceleration_m_per_s2,
                              &minus.reference.jerk_m_per_s3};
    *fields_plus[i] = step;
    *fields_minus[i] = -step;
    reference.push_back(difference(map, map, k, z, plus, minus, 2.0 * step));
  }
  if constexpr (control::SwitchingHoldable<C>) (void)map.controller().hold_switching(false);

  // The force's columns: separate simulators whose only force acts over period k.
  const double stall_N = (p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa) *
                         p.cylinder.piston_area_m2;
  std::vector<Difference> force;
  for (int order = 0; order < static_cast<int>(kForceInputs.size()); ++order) {
    // Each term reaches relative_step of the stall force at the period's end.
    const double amount = settings.relative_step * stall_N * std::tgamma(order + 1.0) /
                          std::pow(period, order);
    Map plus(force_simulator(rest, k, order, amount), prototype);
    Map minus(force_simulator(rest, k, order, -amount), prototype);
    // Prime the copies' switching terms at the operating point, then hold them.
    (void)plus.advance(k, z);
    (void)minus.advance(k, z);
    if constexpr (control::SwitchingHoldable<C>) {
      (void)plus.controller().hold_switching(true);
      (void)minus.controller().hold_switching(true);
    }
    force.push_back(difference(plus, minus, k, z, {}, {}, 2.0 * amount));
  }

  std::vector<Eigen::Index> kept;
  std::size_t dropped = 0;
  const LoopJacobian loop = drop_inert_coordinates(full, &dropped, &kept);
  const std::vector<std::string> all = loop_state_names(map.sensor_states(), C::kStateSize);
  std::vector<std::string> names;
  for (const Eigen::Index i : kept) names.push_back(all[static_cast<std::size_t>(i)]);
  const auto m = static_cast<Eigen::Index>(kept.size());

  StateSpaceModel& closed = out.closed_loop;
  closed.sample_time_s = period;
  closed.a = loop.j;
  closed.state_names = names;
  closed.input_names = {std::string(kCommandInput)};
  for (const auto name : kReferenceInputs) closed.input_names.emplace_back(name);
  for (const auto name : kForceInputs) closed.input_names.emplace_back(name);
  const auto inputs = static_cast<Eigen::Index>(closed.input_names.size());
  closed.b.resize(m, inputs);
  Eigen::RowVectorXd feedthrough = Eigen::RowVectorXd::Zero(inputs);
  closed.b.col(0) = loop.b;
  std::vector<const Difference*> columns;
  for (const auto& d : reference) columns.push_back(&d);
  for (const auto& d : force) columns.push_back(&d);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const auto col = static_cast<Eigen::Index>(c + 1);
    for (Eigen::Index r = 0; r < m; ++r) closed.b(r, col) = columns[c]->next[kept[static_cast<std::size_t>(r)]];
    feedthrough[col] = columns[c]->command;
  }
  const bool static_valve = p.valve.dynamics == model::ValveDynamics::kStatic;
  set_outputs(closed, loop.c, feedthrough, kept, static_valve,
              model::valve::spool_gain_m_per_V(p.valve));
  out.open_loop_at_command = open_loop_model(loop, period, names);
  out.tick = k;
  out.time_s = static_cast<double>(k) * period;
  out.command_saturated = saturated;
  if (held) out.held_switching = "the controller's discontinuous term, at its value at rest";
  out.linearised = true;
}

/// The scenario at rest (r = 0, no force, noise-free) and an excited copy for the scales.
std::pair<sim::Scenario, sim::Scenario> rest_scenarios(const sim::Scenario& base,
                                                       const RestLinearisationSettings& settings,
                                                       bool open_loop) {
  sim::Scenario rest = noise_free(base);
  rest.disturbance = sim::DisturbanceSpec{};
  const double centre = base.simulation.initial_position_m;  // the operating point
  rest.reference = sim::SineReference{0.0, 1.0, 0.0, centre};
  rest.open_loop = false;
  const double period = rest.simulation.control_period_s;
  const auto ticks = std::llround(settings.settle_s / period) + 2;
  rest.simulation.duration_s = static_cast<double>(ticks) * period;
  sim::Scenario excited = rest;
  excited.simulation.duration_s =
      static_cast<double>(std::llround(settings.scale_run_s / period)) * period;
  if (open_loop) {
    excited.open_loop = true;
    excited.open_loop_input.voltage = sim::SineReference{
        settings.scale_amplitude * base.plant.valve.max_control_voltage_V,
        settings.scale_frequency_Hz, 0.5 * std::numbers::pi, 0.0};
  } else {
    excited.reference = sim::SineReference{
        settings.scale_amplitude * 0.5 * base.plant.cylinder.stroke_m, settings.scale_frequency_Hz,
        0.0, centre};
  }
  return {rest, excited};
}

}  // namespace

Eigen::Index StateSpaceModel::input_index(std::string_view name) const {
  const auto at = std::find(input_names.begin(), input_names.end(), name);
  return at == input_names.end() ? -1 : at - input_names.begin();
}

Eigen::Index StateSpaceModel::output_index(std::string_view name) const {
  const auto at = std::find(output_names.begin(), output_names.end(), name);
  return at == output_names.end() ? -1 : at - output_names.begin();
}

Eigen::VectorXd balancing_scale(const Eigen::MatrixXd& a) {
  // Parlett & Reinsch's sweep (LAPACK's dgebal) by powers of 2; the sampled-loop analysis'
  // balance() applies it.
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd m = a;
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  constexpr double kRadix = 2.0;
  bool converged = false;
  for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double column = m.col(i).cwiseAbs().sum() - std::abs(m(i, i));
      const double row = m.row(i).cwiseAbs().sum() - std::abs(m(i, i));
      if (column == 0.0 || row == 0.0) continue;
      double f = 1.0;
      double c = column, r = row;
      const double total = c + r;
      while (c < r / kRadix) { c *= kRadix; r /= kRadix; f *= kRadix; }
      while (c >= r * kRadix) { c /= kRadix; r *= kRadix; f /= kRadix; }
      if (c + r < 0.95 * total) {
        converged = false;
        m.row(i) /= f;
        m.col(i) *= f;
        scale[i] *= f;
      }
    }
  }
  return scale;
}

StateSpaceModel StateSpaceModel::balanced() const {
  StateSpaceModel out = *this;
  const Eigen::VectorXd s = balancing_scale(a);
  out.a = s.cwiseInverse().asDiagonal() * a * s.asDiagonal();
  out.b = s.cwiseInverse().asDiagonal() * b;
  out.c = c * s.asDiagonal();
  return out;
}

Eigen::MatrixXcd StateSpaceModel::response(double frequency_Hz) const {
  const StateSpaceModel m = balanced();
  const std::complex<double> z =
      std::polar(1.0, 2.0 * std::numbers::pi * frequency_Hz * sample_time_s);
  const Eigen::Index n = m.a.rows();
  const Eigen::MatrixXcd lhs = z * Eigen::MatrixXcd::Identity(n, n) - m.a.cast<std::complex<double>>();
  const Eigen::MatrixXcd x = lhs.partialPivLu().solve(m.b.cast<std::complex<double>>());
  return m.c.cast<std::complex<double>>() * x + m.d.cast<std::complex<double>>();
}

namespace {
std::complex<double> combined(const StateSpaceModel& model, std::string_view output,
                              double frequency_Hz, std::span<const std::string_view> inputs) {
  const Eigen::Index row = model.output_index(output);
  if (row < 0) throw std::invalid_argument("the model has no output " + std::string(output));
  const Eigen::MatrixXcd h = model.response(frequency_Hz);
  const std::complex<double> jw{0.0, 2.0 * std::numbers::pi * frequency_Hz};
  std::complex<double> sum = 0.0, power = 1.0;
  for (const auto name : inputs) {
    const Eigen::Index col = model.input_index(name);
    if (col < 0) throw std::invalid_argument("the model has no input " + std::string(name));
    sum += h(row, col) * power;
    power *= jw;
  }
  return sum;
}
}  // namespace

std::complex<double> reference_response(const StateSpaceModel& model, std::string_view output,
                                        double frequency_Hz) {
  return combined(model, output, frequency_Hz, kReferenceInputs);
}

std::complex<double> force_response(const StateSpaceModel& model, std::string_view output,
                                    double frequency_Hz) {
  return combined(model, output, frequency_Hz, kForceInputs);
}

std::complex<double> command_response(const StateSpaceModel& model, std::string_view output,
                                      double frequency_Hz) {
  constexpr std::array<std::string_view, 1> inputs{kCommandInput};
  return combined(model, output, frequency_Hz, inputs);
}

LinearisedLoop linearised_loop(const KeptJacobian& jacobian, double control_period_s) {
  LinearisedLoop out;
  const LoopJacobian& loop = jacobian.loop;
  StateSpaceModel& closed = out.closed_loop;
  closed.sample_time_s = control_period_s;
  closed.a = loop.j;
  closed.b = loop.b;
  closed.state_names = jacobian.state_names;
  closed.input_names = {std::string(kCommandInput)};
  // The kept coordinates' original indices, from their names (the plant's come first).
  const std::vector<std::string> plant = loop_state_names(0, 0);
  std::vector<Eigen::Index> kept;
  for (const auto& name : jacobian.state_names) {
    const auto at = std::find(plant.begin(), plant.end(), name);
    kept.push_back(at == plant.end() ? -1 : at - plant.begin());
  }
  set_outputs(closed, loop.c, Eigen::RowVectorXd::Zero(1), kept, false, 0.0);
  out.open_loop_at_command = open_loop_model(loop, control_period_s, jacobian.state_names);
  out.linearised = true;
  return out;
}

LinearisedLoop worst_margin_loop(const SampledLoopAnalysis& analysis) {
  LinearisedLoop out;
  if (!analysis.analysed) {
    out.not_linearised_reason = analysis.not_analysed_reason;
    return out;
  }
  if (analysis.jacobians.size() != analysis.points.size()) {
    out.not_linearised_reason = "the analysis did not keep its Jacobians (keep_jacobians)";
    return out;
  }
  std::size_t worst = analysis.points.size();
  for (std::size_t i = 0; i < analysis.points.size(); ++i) {
    const auto& p = analysis.points[i];
    if (p.command_saturated || !(p.spectral_radius < 1.0)) continue;
    if (worst == analysis.points.size() ||
        p.gain_margin_upper_dB < analysis.points[worst].gain_margin_upper_dB) {
      worst = i;
    }
  }
  if (worst == analysis.points.size()) {
    out.not_linearised_reason = "no operating point is stable and unsaturated";
    return out;
  }
  out = linearised_loop(analysis.jacobians[worst], analysis.control_period_s);
  out.tick = analysis.points[worst].tick;
  out.time_s = analysis.points[worst].time_s;
  out.operating_point = fmt::format(
      "check gains' operating point with the smallest upper gain margin ({:.4g} dB): tick {} "
      "of the noise-free run, t = {:g} s",
      analysis.points[worst].gain_margin_upper_dB, out.tick, out.time_s);
  out.held_switching = analysis.held_switching;
  out.gain_margin_dB = analysis.points[worst].gain_margin_upper_dB;
  return out;
}

LoopMargins loop_margins(const StateSpaceModel& open_loop, int grid_points) {
  LoopMargins m;
  const double nyquist = 0.5 / open_loop.sample_time_s;
  const auto loop = [&](double f) { return open_loop.response(f)(0, 0); };
  // Log-spaced from 1e-6 of the Nyquist frequency up to it (the top point is z = -1).
  std::vector<double> f(static_cast<std::size_t>(grid_points));
  std::vector<std::complex<double>> l(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i] = nyquist * std::pow(1e-6, 1.0 - static_cast<double>(i) / static_cast<double>(f.size() - 1));
    l[i] = loop(f[i]);
  }
  const auto refine = [&](double a, double b, auto&& value) {
    double va = value(loop(a));
    for (int i = 0; i < 100; ++i) {
      const double mid = std::sqrt(a * b);
      const double vm = value(loop(mid));
      if ((vm > 0.0) == (va > 0.0)) {
        a = mid;
        va = vm;
      } else {
        b = mid;
      }
    }
    return std::sqrt(a * b);
  };
  double best_below = -1.0;  // the largest |L| < 1 at a phase crossover
  double smallest_above = std::numeric_limits<double>::infinity();
  double f_below = LoopMargins::kNaN, f_above = LoopMargins::kNaN;
  const auto phase_crossover = [&](double at) {
    const std::complex<double> v = loop(at);
    if (!(v.real() < 0.0)) return;
    const double magnitude = std::abs(v);
    if (magnitude < 1.0 && magnitude > best_below) {
      best_below = magnitude;
      f_below = at;
    } else if (magnitude >= 1.0 && magnitude < smallest_above) {
      smallest_above = magnitude;
      f_above = at;
    }
  };
  double worst_phase = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < f.size(); ++i) {
    if ((l[i - 1].imag() > 0.0) != (l[i].imag() > 0.0)) {
      phase_crossover(refine(f[i - 1], f[i], [](std::complex<double> v) { return v.imag(); }));
    }
    const double a = std::abs(l[i - 1]) - 1.0, b = std::abs(l[i]) - 1.0;
    if ((a > 0.0) != (b > 0.0)) {
      const double at = refine(f[i - 1], f[i], [](std::complex<double> v) { return std::abs(v) - 1.0; });
      const double phase = 180.0 + std::arg(loop(at)) * 180.0 / std::numbers::pi;
      if (phase < worst_phase) {
        worst_phase = phase;
        m.phase_margin_deg = phase;
        m.gain_crossover_Hz = at;
      }
    }
  }
  // z = -1 itself (L real there): a crossover at the Nyquist frequency.
  if (std::abs(l.back().imag()) <= 1e-12 * std::abs(l.back())) phase_crossover(f.back());
  if (best_below >= 0.0) {
    m.gain_margin_dB = -20.0 * std::log10(best_below);
    m.phase_crossover_Hz = f_below;
  } else if (std::isfinite(smallest_above)) {
    m.gain_margin_dB = -20.0 * std::log10(smallest_above);
    m.phase_crossover_Hz = f_above;
  } else {
    m.gain_margin_dB = std::numeric_limits<double>::infinity();
  }
  return m;
}

LinearisedLoop linearise_at_rest(const sim::Assembly& experiment,
                                 const control::ControllerConfig* config,
                                 const RestLinearisationSettings& settings) {
  const auto [rest_scenario, excited_scenario] =
      rest_scenarios(experiment.scenario(), settings, config == nullptr);
  const sim::Assembly rest(rest_scenario, {}, &cvode::make_integrator);
  const sim::Assembly excited(excited_scenario, {}, &cvode::make_integrator);
  LinearisedLoop out;
  out.operating_point = fmt::format(
      "rest at the initial position, no external force, noise-free, after {:g} s", settings.settle_s);
  if (config == nullptr) {
    // The open loop: scales from the voltage sine, played by the open-loop profile; the map
    // itself around the zero command.
    ZeroCommand zero{rest_scenario.simulation.control_period_s};
    linearise_controller_at_rest(rest, excited, zero, settings, out);
    return out;
  }
  const bool sliding_differentiator = std::visit(
      [](const auto& g) {
        if constexpr (requires { g.state_acquisition; }) {
          return g.state_acquisition == control::StateAcquisition::kDifferentiator ||
                 g.state_acquisition == control::StateAcquisition::kAidedDifferentiator;
        } else {
          return false;
        }
      },
      *config);
  if (sliding_differentiator) {
    out.not_linearised_reason =
        "the state acquisition is a sliding-mode differentiator, whose sgn is not held";
    return out;
  }
  const control::AnyController controller = rest.controller(*config);
  std::visit(
      [&](const auto& c) {
        using C = std::decay_t<decltype(c)>;
        if constexpr (control::ControllerWithState<C>) {
          linearise_controller_at_rest(rest, excited, c, settings, out);
        } else {
          out.not_linearised_reason =
              "the controller does not expose its state (control/controller_state.hpp)";
        }
      },
      controller);
  return out;
}

}  // namespace hydrosteer::analysis
