#include "hydrosteer/analysis/sampled_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "hydrosteer/analysis/linearised_loop.hpp"
#include "hydrosteer/control/any_controller.hpp"

namespace hydrosteer::analysis {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Geometric scan of K from 1 towards `limit` (> 1 or < 1) in steps of `factor`, then bisection
/// of the first crossing of rho = 1. Returns the crossing gain, or `limit` when none is found.
double first_unstable_gain(const LoopJacobian& loop, double limit) {
  // 1 dB per scan step: the margin a scan can miss between two stable grid points is a dip of
  // rho above 1 narrower than 1 dB, which the frozen Jacobians of these loops do not have.
  const double factor = limit > 1.0 ? std::pow(10.0, 1.0 / 20.0) : std::pow(10.0, -1.0 / 20.0);
  double stable = 1.0;
  for (;;) {
    double next = stable * factor;
    const bool last = limit > 1.0 ? next >= limit : next <= limit;
    if (last) next = limit;
    if (spectral_radius_with_gain(loop, next) >= 1.0) {
      double unstable = next;
      // 40 halvings of a 1 dB interval in log K: far below the digits printed.
      for (int i = 0; i < 40; ++i) {
        const double mid = std::sqrt(stable * unstable);
        (spectral_radius_with_gain(loop, mid) < 1.0 ? stable : unstable) = mid;
      }
      return unstable;
    }
    if (last) return limit;
    stable = next;
  }
}

OperatingPointResult analyse_point(const LoopJacobian& loop, const SampledLoopSettings& settings) {
  OperatingPointResult r;
  r.spectral_radius = spectral_radius(loop.j);
  if (!(r.spectral_radius < 1.0)) return r;
  const double upper = first_unstable_gain(loop, settings.max_gain);
  const double lower = first_unstable_gain(loop, 1.0 / settings.max_gain);
  r.gain_margin_upper_dB = upper >= settings.max_gain ? kInf : 20.0 * std::log10(upper);
  r.gain_margin_lower_dB = lower <= 1.0 / settings.max_gain ? -kInf : 20.0 * std::log10(lower);
  r.delay_margin_periods = 0;
  for (int m = 1; m <= settings.max_added_delay_periods; ++m) {
    if (!(spectral_radius_with_delay(loop, m) < 1.0)) break;
    r.delay_margin_periods = m;
  }
  return r;
}

/// The controller's state entries that are adaptive estimates (C::kAdaptiveStates), none when
/// it declares none.
template <class C>
constexpr auto adaptive_states() {
  if constexpr (requires { C::kAdaptiveStates; }) {
    return C::kAdaptiveStates;
  } else {
    return std::array<std::size_t, 0>{};
  }
}

/// The map restricted to the coordinates `keep` (rows, columns, input and command entries).
LoopJacobian restricted_to(const LoopJacobian& loop, const std::vector<Eigen::Index>& keep) {
  const auto k = static_cast<Eigen::Index>(keep.size());
  LoopJacobian out{Eigen::MatrixXd(k, k), Eigen::VectorXd(k), Eigen::RowVectorXd(k)};
  for (Eigen::Index a = 0; a < k; ++a) {
    const Eigen::Index ra = keep[static_cast<std::size_t>(a)];
    out.b[a] = loop.b[ra];
    out.c[a] = loop.c[ra];
    for (Eigen::Index b = 0; b < k; ++b)
      out.j(a, b) = loop.j(ra, keep[static_cast<std::size_t>(b)]);
  }
  return out;
}

/// z_i+ = z_i (to rounding of the difference quotient) and nothing, no other coordinate nor
/// the input, enters it: the map holds z_i constant.
bool held_constant(const LoopJacobian& loop, Eigen::Index i) {
  if (!(std::abs(loop.j(i, i) - 1.0) < 1.0e-6) || loop.b[i] != 0.0) return false;
  for (Eigen::Index r = 0; r < loop.j.cols(); ++r) {
    if (r != i && loop.j(i, r) != 0.0) return false;
  }
  return true;
}

/// `loop` without the coordinates `held` (rows and columns): the map with them frozen as
/// parameters. A gradient adaptation of two estimates driven by one error signal (ARC-LESO's
/// theta^ and delta^, both integrators of d^) has, at any frozen point, a combination of them
/// that the map leaves unchanged, and one on a regressor that vanishes there (F^ on s(r') at a
/// reversal) does not move: eigenvalues 1 that are not modes of the loop (over time the
/// regressors turn and the estimates are identified; docs/controllers.md, "What `hydrosteer
/// check gains` finds for it"). Frozen, they shift the operating point only.
/// `kept` gets the indices of `loop` that remain.
LoopJacobian without_coordinates(const LoopJacobian& loop, const std::vector<Eigen::Index>& held,
                                 std::vector<Eigen::Index>* kept) {
  kept->clear();
  for (Eigen::Index i = 0; i < loop.j.rows(); ++i) {
    if (std::find(held.begin(), held.end(), i) == held.end()) kept->push_back(i);
  }
  return restricted_to(loop, *kept);
}

template <control::ControllerWithState C>
void analyse_controller(const sim::Assembly& experiment, const C& prototype,
                        const SampledLoopSettings& settings, SampledLoopAnalysis& out) {
  SampledLoopMap<C> map(experiment, prototype);
  out.plant_states = SampledLoopMap<C>::kPlantStates;
  out.sensor_states = map.sensor_states();
  out.controller_states = C::kStateSize;
  std::vector<Eigen::Index> frozen;
  for (const std::size_t i : adaptive_states<C>()) {
    frozen.push_back(
        static_cast<Eigen::Index>(SampledLoopMap<C>::kPlantStates + map.sensor_states() + i));
  }

  // The noise-free run, tick by tick as Simulator::run does it, with the loop's state taken
  // just before the ticks of the grid.
  sim::Simulator simulator = experiment.simulator();
  C controller = prototype;
  const std::int64_t periods = simulator.period_count();
  const int wanted = std::max(1, settings.operating_points);
  std::vector<std::int64_t> grid;
  for (int i = 0; i < wanted; ++i) {
    const auto k = static_cast<std::int64_t>(
        std::llround(static_cast<double>(periods) * (i + 1) / (wanted + 1.0)));
    if (k >= 1 && k < periods && (grid.empty() || grid.back() != k)) grid.push_back(k);
  }
  std::vector<std::pair<std::int64_t, typename SampledLoopMap<C>::State>> snapshots;
  sim::NullObserver none;
  sim::Stepper stepper = simulator.begin_run(controller);
  std::size_t next = 0;
  for (;;) {
    if (next < grid.size() && stepper.tick() == grid[next]) {
      snapshots.emplace_back(stepper.tick(), map.pack(stepper.state(), simulator, controller));
      ++next;
    }
    if (!stepper.close_loop(controller, none) || stepper.advance() != sim::RunStatus::kCompleted) {
      break;
    }
  }
  out.run_status = stepper.result().status;
  out.run_stop_time_s = stepper.result().stop_time_s;
  if (snapshots.empty()) return;

  // Steps relative to each coordinate's scale along the run (its largest magnitude), so a
  // pressure is perturbed by Pa and a position by nm; a coordinate that stays 0 gets an
  // absolute step that cannot matter.
  const std::size_t n = map.size();
  std::vector<double> scale(n, 0.0);
  for (const auto& [k, z] : snapshots) {
    for (std::size_t i = 0; i < n; ++i) scale[i] = std::max(scale[i], std::abs(z[i]));
  }
  constexpr double kFloor = 1.0e-9;
  const double input_step_V = settings.relative_step * simulator.plant().parameters().valve.max_control_voltage_V;
  bool any_held = false;
  for (const auto& [k, z] : snapshots) {
    std::vector<double> steps(n);
    for (std::size_t i = 0; i < n; ++i) {
      steps[i] = settings.relative_step * std::max({scale[i], std::abs(z[i]), kFloor});
    }
    bool held = false, saturated = false;
    const LoopJacobian full = map.jacobian(k, z, steps, input_step_V, &held, &saturated);
    any_held = any_held || held;
    std::size_t dropped = 0;
    std::vector<Eigen::Index> active;
    const LoopJacobian live = drop_inert_coordinates(full, &dropped, &active);
    // Held as parameters: the declared adaptive estimates, and every coordinate the map keeps
    // constant (z_i+ = z_i, nothing enters it) that still enters the loop (an estimate
    // switched off: its value is a parameter of the map, its eigenvalue 1 not a mode).
    std::vector<Eigen::Index> parameters;
    for (Eigen::Index a = 0; a < static_cast<Eigen::Index>(active.size()); ++a) {
      const Eigen::Index i = active[static_cast<std::size_t>(a)];
      if (held_constant(live, a) || std::find(frozen.begin(), frozen.end(), i) != frozen.end()) {
        parameters.push_back(a);
      }
    }
    out.frozen_parameter_states = std::max(out.frozen_parameter_states, parameters.size());
    std::vector<Eigen::Index> kept;
    LoopJacobian loop = without_coordinates(live, parameters, &kept);
    for (Eigen::Index& i : kept) i = active[static_cast<std::size_t>(i)];
    out.inert_states = std::max(out.inert_states, dropped);
    OperatingPointResult r = analyse_point(loop, settings);
    r.tick = k;
    r.time_s = static_cast<double>(k) * simulator.settings().control_period_s;
    r.command_saturated = saturated;
    out.points.push_back(r);
    if (settings.keep_jacobians) {
      const std::vector<std::string> all = loop_state_names(map.sensor_states(), C::kStateSize);
      KeptJacobian keep{std::move(loop), {}};
      for (const Eigen::Index i : kept) keep.state_names.push_back(all[static_cast<std::size_t>(i)]);
      out.jacobians.push_back(std::move(keep));
    }
  }
  if (any_held) {
    out.held_switching = std::is_same_v<C, control::AbsmcDo>
                             ? "eps sgn(s) of the reaching law (eq. 19)"
                             : "the controller's discontinuous term (hold_switching)";
  }
}

/// Balances `a` in place by a diagonal similarity of powers of 2 (Parlett & Reinsch 1969, as
/// LAPACK's dgebal does), which leaves the eigenvalues unchanged. The loop's coordinates span
/// Pa and m (entries from 1e-18 to 1e9): unbalanced, the eigenvalues of such a matrix are
/// computed with absolute errors of order one, which is what a frozen spectral radius must not
/// have.
void balance(Eigen::MatrixXd& a) {
  // The sweep is balancing_scale's (linearised_loop.hpp); its factors are powers of 2, so this
  // similarity is exact.
  const Eigen::VectorXd scale = balancing_scale(a);
  a = scale.cwiseInverse().asDiagonal() * a * scale.asDiagonal();
}

}  // namespace

double spectral_radius(const Eigen::MatrixXd& m) {
  if (m.size() == 0) return 0.0;
  if (!m.allFinite()) return kInf;
  Eigen::MatrixXd balanced = m;
  balance(balanced);
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(balanced, false);
  if (solver.info() != Eigen::Success) return kInf;
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

double spectral_radius_with_gain(const LoopJacobian& loop, double gain) {
  // J(K) = A + K b c with A = J - b c.
  return spectral_radius(loop.j + (gain - 1.0) * loop.b * loop.c);
}

double spectral_radius_with_delay(const LoopJacobian& loop, int added_periods) {
  if (added_periods <= 0) return spectral_radius(loop.j);
  const Eigen::Index n = loop.j.rows();
  const Eigen::Index m = added_periods;
  // [z; w_1 .. w_m], w_1 the command of the last tick: z+ = A z + b w_m, w_1+ = c z,
  // w_i+ = w_i-1. The plant sees the command m periods late; the controller's own memory of
  // its command (if any) is not delayed, as on a rig whose output stage adds the latency.
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + m, n + m);
  big.topLeftCorner(n, n) = loop.j - loop.b * loop.c;
  big.block(0, n + m - 1, n, 1) = loop.b;
  big.block(n, 0, 1, n) = loop.c;
  for (Eigen::Index i = 1; i < m; ++i) big(n + i, n + i - 1) = 1.0;
  return spectral_radius(big);
}

LoopJacobian drop_inert_coordinates(const LoopJacobian& loop, std::size_t* dropped,
                                    std::vector<Eigen::Index>* kept) {
  const Eigen::Index n = loop.j.rows();
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < n; ++i) {
    // Inert: held constant, and z_i enters nothing else, nor the command.
    bool inert = held_constant(loop, i) && loop.c[i] == 0.0;
    for (Eigen::Index r = 0; inert && r < n; ++r) {
      if (r != i && loop.j(r, i) != 0.0) inert = false;
    }
    if (!inert) keep.push_back(i);
  }
  if (dropped != nullptr) *dropped = static_cast<std::size_t>(n) - keep.size();
  if (kept != nullptr) *kept = keep;
  return restricted_to(loop, keep);
}

std::vector<std::string> loop_state_names(std::size_t sensor_states,
                                          std::size_t controller_states) {
  std::vector<std::string> names{"position_m",   "velocity_m_per_s",  "pressure1_Pa",
                                 "pressure2_Pa", "spool_position_m", "spool_velocity_m_per_s"};
  for (std::size_t i = 0; i < sensor_states; ++i) names.push_back("sensor_memory_" + std::to_string(i));
  for (std::size_t i = 0; i < controller_states; ++i) {
    names.push_back("controller_state_" + std::to_string(i));
  }
  return names;
}

sim::Scenario noise_free(sim::Scenario scenario) {
  for (sim::ChannelParameters* c : {&scenario.sensors.position, &scenario.sensors.pressure1,
                                    &scenario.sensors.pressure2}) {
    c->noise_std = 0.0;
    c->adc_bits = 0;
  }
  scenario.actuator.dac_bits = 0;
  return scenario;
}

SampledLoopAnalysis analyse_sampled_loop(const sim::Assembly& experiment,
                                         const control::ControllerConfig& config,
                                         const SampledLoopSettings& settings) {
  const sim::Assembly quiet(experiment, noise_free(experiment.scenario()));
  const sim::Scenario& scenario = quiet.scenario();
  SampledLoopAnalysis out;
  out.control_period_s = scenario.simulation.control_period_s;
  const double period_s = scenario.simulation.control_period_s;
  out.sensor_delay_periods =
      scenario.sensors.ideal ? 0.0
                             : scenario.sensors.position.delay_samples +
                                   scenario.sensors.position.delay_s / period_s;
  out.actuator_delay_periods = scenario.actuator.delay_s / period_s;
  out.dynamic_valve = scenario.plant.valve.dynamics == model::ValveDynamics::kSecondOrder;
  out.max_added_delay_periods = settings.max_added_delay_periods;
  const bool sliding_differentiator = std::visit(
      [](const auto& g) {
        if constexpr (requires { g.state_acquisition; }) {
          return g.state_acquisition == control::StateAcquisition::kDifferentiator ||
                 g.state_acquisition == control::StateAcquisition::kAidedDifferentiator;
        } else {
          return false;
        }
      },
      config);
  if (sliding_differentiator) {
    out.not_analysed_reason =
        "the state acquisition is a sliding-mode differentiator, whose sgn is not held: its "
        "finite differences are not a linearisation";
    return out;
  }
  const control::AnyController controller = quiet.controller(config);
  std::visit(
      [&](const auto& c) {
        using C = std::decay_t<decltype(c)>;
        if constexpr (control::ControllerWithState<C>) {
          analyse_controller(quiet, c, settings, out);
          out.analysed = true;
        } else {
          out.not_analysed_reason = "the controller does not expose its state "
                                    "(control/controller_state.hpp)";
        }
      },
      controller);
  if (!out.analysed) return out;
  if (out.points.empty()) {
    out.analysed = false;
    out.not_analysed_reason = "the noise-free run stopped before the first operating point";
    return out;
  }
  out.worst_spectral_radius = -kInf;
  out.min_gain_margin_upper_dB = kInf;
  out.max_gain_margin_lower_dB = -kInf;
  out.min_delay_margin_periods = settings.max_added_delay_periods;
  for (const auto& p : out.points) {
    if (p.command_saturated) {
      ++out.saturated_points;
      continue;
    }
    if (!(p.spectral_radius <= out.worst_spectral_radius)) {
      out.worst_spectral_radius = p.spectral_radius;
      out.worst_time_s = p.time_s;
    }
    if (!(p.spectral_radius < 1.0)) {
      ++out.unstable_points;
      continue;
    }
    out.min_gain_margin_upper_dB = std::min(out.min_gain_margin_upper_dB, p.gain_margin_upper_dB);
    out.max_gain_margin_lower_dB = std::max(out.max_gain_margin_lower_dB, p.gain_margin_lower_dB);
    out.min_delay_margin_periods = std::min(out.min_delay_margin_periods, p.delay_margin_periods);
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (out.saturated_points == out.points.size()) {
    out.worst_spectral_radius = out.worst_time_s = kNaN;
    out.min_gain_margin_upper_dB = out.max_gain_margin_lower_dB = kNaN;
    out.min_delay_margin_periods = -1;
  }
  if (out.unstable_points > 0) {
    out.min_gain_margin_upper_dB = out.max_gain_margin_lower_dB = kNaN;
    out.min_delay_margin_periods = -1;
  }
  return out;
}

}  // namespace hydrosteer::analysis
