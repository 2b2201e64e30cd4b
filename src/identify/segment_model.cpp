#include "segment_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "hydrosteer/model/valve.hpp"
#include "hydrosteer/sim/integrators.hpp"

namespace hydrosteer::identify::detail {

namespace {
constexpr std::string_view kCoulombKey = "plant.load.coulomb_friction_N";
constexpr std::string_view kStaticKey = "plant.load.static_friction_N";
}  // namespace

double ContinuousParameter::value(double theta) const {
  // Ceres keeps its iterates inside the search interval, and a finite difference at its edge
  // steps just beyond it, which is fine for the model (a damping ratio of 3 + 1e-8) unless it
  // leaves the key's admissible values (a leakage of -1e-19 m^3/(s Pa) the plant refuses):
  // only those clamp. A clamp inside the interval would zero the derivative there.
  const double v = logarithmic ? resolved.start * std::exp(theta) : resolved.start + scale * theta;
  const Bounds& a = resolved.admissible;
  return std::min(std::max(v, a.lower), a.upper);  // infinite ends clamp nothing
}

double ContinuousParameter::theta(double v) const {
  return logarithmic ? std::log(v / resolved.start) : (v - resolved.start) / scale;
}

double ContinuousParameter::slope(double theta) const {
  return logarithmic ? value(theta) : scale;
}

void FreeParameters::apply(std::span<const double> theta, sim::Scenario& scenario) const {
  for (std::size_t i = 0; i < continuous.size(); ++i) {
    if (!continuous[i].latency) continuous[i].field.ref(scenario) = key_value(theta, i);
  }
  // The plant requires static (Stribeck) friction >= Coulomb friction (model::validate). A
  // free static friction is fitted as its excess over Coulomb (ContinuousParameter::
  // stribeck_excess) and keeps it; a fixed one that a free Coulomb friction passes is raised to
  // it (static = Coulomb: no Stribeck peak), as refusing the iterate would reject every step
  // that reaches the relation and end the fit there (Ceres: FAILURE).
  auto& load = scenario.plant.load;
  load.static_friction_N = std::max(load.static_friction_N, load.coulomb_friction_N);
}

double FreeParameters::key_value(std::span<const double> theta, std::size_t i) const {
  const ContinuousParameter& c = continuous[i];
  if (!c.stribeck_excess) return c.value(theta[i]);
  const double coulomb =
      coulomb_index ? continuous[*coulomb_index].value(theta[*coulomb_index]) : fixed_coulomb_N;
  return coulomb + c.value(theta[i]);
}

double FreeParameters::key_slope(std::span<const double> theta, std::size_t i,
                                 std::size_t j) const {
  const ContinuousParameter& c = continuous[i];
  if (i == j) return c.slope(theta[i]);
  if (c.stribeck_excess && coulomb_index && j == *coulomb_index) {
    return continuous[j].slope(theta[j]);
  }
  return 0.0;
}

double FreeParameters::latency_periods(std::span<const double> theta) const {
  return latency_index ? continuous[*latency_index].value(theta[*latency_index])
                       : fixed_latency_periods;
}

FreeParameters resolve_free_parameters(const sim::Scenario& rig) {
  if (!rig.identify) throw std::invalid_argument("the rig file has no [identify] table");
  FreeParameters out;
  for (const auto& spec : rig.identify->free) {
    sim::ResolvedFreeParameter resolved = sim::resolve_free_parameter(rig, spec);
    ContinuousParameter p{resolved, resolved, "", {}, false};
    if (spec.key == sim::kLatencyKey) {
      p.latency = true;
      out.latency_index = out.continuous.size();
    } else {
      p.field = sim::find_scenario_field(rig, spec.key);
    }
    if (spec.key == kCoulombKey) out.coulomb_index = out.continuous.size();
    p.stribeck_excess = spec.key == kStaticKey;
    const auto* known = sim::identifiable_parameter(spec.key);
    p.what = known != nullptr ? std::string(known->what) : spec.key;
    // A parameter bounded away from zero is estimated in log coordinates: its interval is
    // relative (a bulk modulus of 1.2 GPa +- 8 %), and it can never reach zero.
    p.logarithmic = p.resolved.lower > 0.0;
    p.scale = (p.resolved.upper - p.resolved.lower) / 100.0;
    out.continuous.push_back(std::move(p));
  }
  if (out.continuous.empty()) {
    throw std::invalid_argument(
        "nothing to estimate: [identify.free] is empty (give parameters there or with --free)");
  }
  // The static friction's coordinate is its excess over Coulomb's: from the rig file's
  // excess, within 0 and the largest the two intervals allow (the static friction's interval
  // bounds static - Coulomb between its ends less Coulomb's).
  out.fixed_coulomb_N = rig.plant.load.coulomb_friction_N;
  for (ContinuousParameter& p : out.continuous) {
    if (!p.stribeck_excess) continue;
    const bool coulomb_free = out.coulomb_index.has_value();
    const double coulomb_lower =
        coulomb_free ? out.continuous[*out.coulomb_index].resolved.lower : out.fixed_coulomb_N;
    const double coulomb_upper =
        coulomb_free ? out.continuous[*out.coulomb_index].resolved.upper : out.fixed_coulomb_N;
    p.resolved.start = p.key.start - out.fixed_coulomb_N;  // >= 0: the rig file is valid
    p.resolved.lower = std::max(0.0, p.key.lower - coulomb_upper);
    p.resolved.upper = p.key.upper - coulomb_lower;
    p.resolved.admissible = Bounds{0.0, std::numeric_limits<double>::infinity()};
    if (!(p.resolved.upper > p.resolved.lower) ||
        !(p.resolved.start >= p.resolved.lower && p.resolved.start <= p.resolved.upper)) {
      throw std::invalid_argument(fmt::format(
          "{}: the interval [{:g}, {:g}] N leaves the static friction no room above the Coulomb "
          "friction ({:g} N, interval [{:g}, {:g}] N); the fit estimates static - Coulomb: "
          "give the static friction an upper bound above Coulomb's lower one",
          p.key.key, p.key.lower, p.key.upper, out.fixed_coulomb_N, coulomb_lower, coulomb_upper));
    }
    p.logarithmic = false;  // the excess may be 0: no Stribeck peak
    p.scale = (p.resolved.upper - p.resolved.lower) / 100.0;
  }
  out.fixed_latency_periods = sim::latency_periods(rig);
  out.max_latency_periods = out.latency_index
                                ? out.continuous[*out.latency_index].resolved.upper
                                : out.fixed_latency_periods;
  return out;
}

model::PlantState StateScaling::state(std::span<const double> z) const {
  model::PlantState x = centre;
  for (std::size_t i = 0; i < size; ++i) x[static_cast<int>(i)] += scale[static_cast<int>(i)] * z[i];
  return x;
}

void StateScaling::normalise(const model::PlantState& x, std::span<double> z) const {
  for (std::size_t i = 0; i < size; ++i) {
    const int k = static_cast<int>(i);
    z[i] = (x[k] - centre[k]) / scale[k];
  }
}

int spool_substeps(const model::ValveParameters& valve, double control_period_s,
                   double step_times_rate) {
  if (valve.dynamics != model::ValveDynamics::kSecondOrder) return 1;
  const double w = valve.natural_frequency_rad_per_s;
  const double z = valve.damping_ratio;
  const double fastest = z > 1.0 ? w * (z + std::sqrt(z * z - 1.0)) : w;
  return std::max(1, static_cast<int>(std::ceil(control_period_s * fastest / step_times_rate)));
}

std::size_t spool_warmup_periods(const model::ValveParameters& valve, double control_period_s) {
  if (valve.dynamics != model::ValveDynamics::kSecondOrder) return 0;
  const double w = valve.natural_frequency_rad_per_s;
  const double z = valve.damping_ratio;
  const double slowest = z > 1.0 ? w * (z - std::sqrt(z * z - 1.0)) : z * w;
  // e^-16 (1e-7) of the start's error is left: a noise-free log of the realistic rig is fitted to
  // a normalised residual 45 times smaller than with e^-8 (140, then), docs/identification.md.
  constexpr double kTimeConstants = 16.0;
  const double periods = std::ceil(kTimeConstants / (slowest * control_period_s));
  return static_cast<std::size_t>(std::clamp(periods, 10.0, 1000.0));
}

namespace {

/// The spool's position and velocity at instant `instant`: the log's commands (through the
/// D/A) from `warmup` periods before it, starting at rest at the steady opening (at rest and
/// closed from the log's first row, where a run starts from rest), integrated
/// with the plant's sub-step by RK4 (the spool's part of the plant's own step: it depends on
/// the spool and the command only), stopped at its travel as Plant::constrain does.
Eigen::Vector2d warm_spool(const ExperimentLog& log, const sim::Simulator& simulator,
                           std::size_t instant, std::size_t warmup) {
  const auto& valve = simulator.plant().parameters().valve;
  const std::size_t first = instant > warmup ? instant - warmup : 0;
  const auto opening = [&](double voltage) {
    return model::valve::spool_gain_m_per_V(valve) * model::valve::saturate_command(voltage, valve);
  };
  Eigen::Vector2d x(first == 0 ? 0.0 : opening(simulator.actuate_command(log.command_V[first])), 0.0);
  const int n = simulator.settings().plant_substeps;
  const double h = log.sample_period_s / n;
  for (std::size_t k = first; k < instant; ++k) {
    const double command =
        model::valve::saturate_command(simulator.actuate_command(log.command_V[k]), valve);
    const auto rate = [&](double, const Eigen::Vector2d& s) {
      const model::valve::SpoolRates r = model::valve::spool_rates(s[0], s[1], command, valve);
      return Eigen::Vector2d(r.position_m_per_s, r.velocity_m_per_s2);
    };
    for (int j = 0; j < n; ++j) {
      x = sim::rk4_step(rate, 0.0, x, h);
      model::valve::constrain_spool(x[0], x[1], valve);
    }
  }
  return x;
}

}  // namespace

std::array<double, 2> SegmentModel::warmed_spool(const sim::Simulator& simulator) const {
  const auto& valve = simulator.plant().parameters().valve;
  const std::array<double, 5> key{valve.max_spool_travel_m, valve.max_control_voltage_V,
                                  valve.natural_frequency_rad_per_s, valve.damping_ratio,
                                  static_cast<double>(simulator.settings().plant_substeps)};
  const std::lock_guard lock(spool_cache_->mutex);
  if (!spool_cache_->valid || spool_cache_->key != key) {
    const Eigen::Vector2d x = warm_spool(*context_->log, simulator, start_, context_->spool_warmup);
    spool_cache_->key = key;
    spool_cache_->spool = {x[0], x[1]};
    spool_cache_->valid = true;
  }
  return spool_cache_->spool;
}

std::vector<double> SegmentModel::predict(std::span<const double> theta,
                                          std::span<const double> z) const {
  const FitContext& c = *context_;
  const ExperimentLog& log = *c.log;
  const std::size_t outputs = c.weights.count();
  std::vector<double> out;
  try {
    sim::Scenario scenario = c.base;
    c.free->apply(theta, scenario);
    sim::Simulator simulator = sim::Assembly(*c.assembly, scenario).simulator();
    const model::Plant& plant = simulator.plant();
    // The trajectory at the segment's instants, and the voltage held after each.
    const std::size_t n = c.segment_samples;
    std::vector<model::PlantState> states(n);
    std::vector<double> held(n);
    states[0] = c.scaling.state(z);
    if (c.spool_warmup > 0) {
      const std::array<double, 2> spool = warmed_spool(simulator);
      states[0].spool_position() = spool[0];
      states[0].spool_velocity() = spool[1];
    }
    for (std::size_t i = 0; i < n; ++i) {
      held[i] = simulator.actuate_command(log.command_V[start_ + i]);
      if (i + 1 == n) break;
      states[i + 1] = states[i];
      const auto k = static_cast<std::int64_t>(start_ + i);
      if (!simulator.advance_plant(states[i + 1], k, held[i])) return {};
    }
    // Row j reads the trajectory at t_j - D: between instants a and a + 1, a cubic Hermite
    // on the states and the plant's rates there (the voltage held over [t_a, t_a+1]).
    const double latency = c.free->latency_periods(theta);
    const auto& sensors = scenario.sensors;
    const double period = log.sample_period_s;
    out.resize(c.compared_rows() * outputs);
    for (std::size_t r = 0; r < c.compared_rows(); ++r) {
      const double tau = static_cast<double>(c.skipped_rows + r) - latency;  // in the segment
      const double floor_tau = std::floor(tau);
      auto a = static_cast<std::size_t>(std::max(0.0, floor_tau));
      double f = tau - static_cast<double>(a);
      if (a + 1 >= n) {  // tau at the last instant
        a = n - 1;
        f = 0.0;
      }
      model::PlantState x = states[a];
      if (f > 0.0) {
        const model::PlantInput input{held[a], 0.0};
        const model::PlantState ra = plant.derivative(states[a], input);
        const model::PlantState rb = plant.derivative(states[a + 1], input);
        const double f2 = f * f, f3 = f2 * f;
        x = (2.0 * f3 - 3.0 * f2 + 1.0) * states[a] + ((f3 - 2.0 * f2 + f) * period) * ra +
            (-2.0 * f3 + 3.0 * f2) * states[a + 1] + ((f3 - f2) * period) * rb;
      }
      out[r * outputs] = x.position() + sensors.position.offset;
      if (outputs == 3) {
        out[r * outputs + 1] = x.pressure1() + sensors.pressure1.offset;
        out[r * outputs + 2] = x.pressure2() + sensors.pressure2.offset;
      }
    }
    for (const double v : out) {
      if (!std::isfinite(v)) return {};
    }
  } catch (const std::invalid_argument&) {
    return {};  // parameters the plant refuses (a cross-field rule): the step is rejected
  }
  return out;
}

bool SegmentModel::operator()(double const* const* parameters, double* residuals) const {
  const FitContext& c = *context_;
  const std::span<const double> theta(parameters[0], c.free->continuous.size());
  const std::span<const double> z(parameters[1], c.scaling.size);
  const std::vector<double> predicted = predict(theta, z);
  if (predicted.empty()) return false;
  const ExperimentLog& log = *c.log;
  const std::size_t outputs = c.weights.count();
  for (std::size_t r = 0; r < c.compared_rows(); ++r) {
    const std::size_t row = start_ + c.skipped_rows + r;
    residuals[r * outputs] = (log.position_m[row] - predicted[r * outputs]) * c.weights.position;
    if (outputs == 3) {
      residuals[r * outputs + 1] =
          (log.pressure1_Pa[row] - predicted[r * outputs + 1]) * c.weights.pressure1;
      residuals[r * outputs + 2] =
          (log.pressure2_Pa[row] - predicted[r * outputs + 2]) * c.weights.pressure2;
    }
  }
  return true;
}

model::PlantState initial_state(const FitContext& context, std::size_t row, std::size_t instant) {
  const ExperimentLog& log = *context.log;
  const sim::Scenario& s = context.base;
  model::PlantState x = context.scaling.centre;
  x.position() = log.position_m[row] - s.sensors.position.offset;
  // Velocity: slope of a least-squares line through the positions of rows row-5 .. row+5.
  constexpr std::size_t kHalfWidth = 5;
  const std::size_t first = row >= kHalfWidth ? row - kHalfWidth : 0;
  const std::size_t last = std::min(row + kHalfWidth, log.rows() - 1);
  double mean_t = 0.0, mean_x = 0.0;
  const double n = static_cast<double>(last - first + 1);
  for (std::size_t j = first; j <= last; ++j) {
    mean_t += static_cast<double>(j) / n;
    mean_x += log.position_m[j] / n;
  }
  double stt = 0.0, stx = 0.0;
  for (std::size_t j = first; j <= last; ++j) {
    const double dt = static_cast<double>(j) - mean_t;
    stt += dt * dt;
    stx += dt * (log.position_m[j] - mean_x);
  }
  x.velocity() = stt > 0.0 ? stx / stt / log.sample_period_s : 0.0;
  if (log.has_pressures()) {
    x.pressure1() = log.pressure1_Pa[row] - s.sensors.pressure1.offset;
    x.pressure2() = log.pressure2_Pa[row] - s.sensors.pressure2.offset;
  }
  (void)instant;
  return x;
}

}  // namespace hydrosteer::identify::detail
