#include "hydrosteer/analysis/frequency_response.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>

#include "frequency_response_detail.hpp"
#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/feasibility.hpp"
#include "hydrosteer/model/valve.hpp"
#include "hydrosteer/sim/open_loop.hpp"

namespace hydrosteer::analysis {

namespace detail {
/// The multisine measurement (frequency_response_multisine.cpp).
std::vector<ResponsePoint> measure_multisine(const sim::Assembly& experiment,
                                             const control::AnyController* controller,
                                             ResponseKind kind, double amplitude,
                                             const std::vector<double>& frequencies_Hz,
                                             const MultisineSettings& settings);
}  // namespace detail

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Observer that turns each tick into the kind's sample and hands it to the sink.
struct SampleObserver {
  ResponseKind kind;
  const model::Plant* plant;
  detail::SampleSink sink;
  void* context;
  bool stop = false;
  void on_tick(const sim::TickRecord& tick, std::span<const double>) noexcept {
    if (stop) return;
    detail::KindSample s;
    s.saturated = tick.command.saturated;
    switch (kind) {
      case ResponseKind::kValve:
        s.input = tick.applied_voltage_V;
        s.output = plant->metering_spool_position(tick.state, {tick.applied_voltage_V, 0.0});
        break;
      case ResponseKind::kActuator:
        s.input = tick.applied_voltage_V;
        s.output = tick.state.velocity();
        break;
      case ResponseKind::kClosedLoop:
        s.input = tick.reference.position_m;
        s.output = tick.state.position();
        break;
      case ResponseKind::kDisturbance:
        s.input = tick.disturbance.force_N;
        s.output = -tick.state.position();  // displacement in the force's direction
        break;
    }
    stop = !sink(context, tick.index, s);
  }
};

}  // namespace

namespace detail {

bool held_output(ResponseKind kind, const sim::Scenario& scenario) noexcept {
  return kind == ResponseKind::kValve &&
         scenario.plant.valve.dynamics == model::ValveDynamics::kStatic;
}

bool run_test_signal(const sim::Assembly& experiment, const control::AnyController* controller,
                     ResponseKind kind, const TestSignal& signal, std::int64_t ticks,
                     SampleSink sink, void* context) {
  sim::Scenario s = experiment.scenario();
  const double period = s.simulation.control_period_s;
  s.simulation.duration_s = static_cast<double>(ticks) * period;
  // The operating point is the scenario's initial position: the reference is held there (or
  // oscillates about it), the loop starts at rest on it.
  const double centre = s.simulation.initial_position_m;
  sim::Reference reference = sim::SineReference{0.0, 1.0, 0.0, centre};
  sim::Disturbance disturbance;
  if (kind == ResponseKind::kClosedLoop) {
    reference = sim::MultiSineReference{signal.components, centre};
  } else if (kind == ResponseKind::kDisturbance) {
    sim::RandomForce force;
    for (const auto& c : signal.components) {
      force.components.push_back({c.amplitude_m, c.frequency_Hz, c.phase_rad});
    }
    disturbance.profile = std::move(force);
  }
  sim::Simulator simulator(model::Plant(s.plant), std::move(reference), std::move(disturbance),
                           s.sensors, s.actuator, s.simulation, &cvode::make_integrator);
  SampleObserver observer{kind, &simulator.plant(), sink, context};
  const auto drive = [&](auto& law) {
    sim::Stepper stepper = simulator.begin_run(law);
    while (!observer.stop && stepper.close_loop(law, observer) &&
           stepper.advance() == sim::RunStatus::kCompleted) {
    }
    return observer.stop || stepper.result().ok();
  };
  if (held_input(kind)) {
    sim::OpenLoopVoltage open(sim::MultiSineReference{signal.components, 0.0},
                              s.plant.valve.max_control_voltage_V, period);
    return drive(open);
  }
  control::AnyController law = *controller;
  return std::visit([&](auto& c) { return drive(c); }, law);
}

}  // namespace detail

namespace {

/// A stepped-sine point's plan: the moved frequency and the sample counts.
struct PointPlan {
  double frequency_Hz = 0.0;
  int periods_per_block = 0;
  std::int64_t block_samples = 0;
  std::int64_t settle_ticks = 0;
  int max_blocks = 0;
  int harmonics = 1;  ///< fundamental included, below the Nyquist frequency
};

PointPlan plan_point(double target_Hz, const SteppedSineSettings& s, double period_s) {
  PointPlan p;
  const int least = std::max(s.measure_periods, static_cast<int>(std::ceil(s.min_block_s * target_Hz)));
  // The best of a few whole-period counts: M / (N T) as close to the target as they get.
  double best = std::numeric_limits<double>::infinity();
  for (int m = least; m <= 4 * least; ++m) {
    const auto n = std::max<std::int64_t>(2, std::llround(m / (target_Hz * period_s)));
    const double f = m / (static_cast<double>(n) * period_s);
    const double error = std::abs(f / target_Hz - 1.0);
    if (error < best) {
      best = error;
      p.frequency_Hz = f;
      p.periods_per_block = m;
      p.block_samples = n;
    }
    if (best < 1.0e-6) break;
  }
  const double settle = std::max(s.settle_time_s, s.settle_periods / p.frequency_Hz);
  p.settle_ticks = static_cast<std::int64_t>(std::ceil(settle / period_s));
  p.max_blocks = std::max(2, s.max_blocks);
  const double nyquist = 0.5 / period_s;
  p.harmonics = 1;
  while (p.harmonics < std::max(1, s.harmonics) && (p.harmonics + 1) * p.frequency_Hz < nyquist) {
    ++p.harmonics;
  }
  return p;
}

/// The block-wise Fourier sums of one stepped-sine run (the sink's context).
struct BlockSums {
  const PointPlan* plan = nullptr;
  double period_s = 0.0;
  double tolerance = 0.0;
  bool held_in = false, held_out = false;
  std::vector<std::complex<double>> table;  // e^{-j 2 pi n / N}
  std::vector<std::complex<double>> y;      // per harmonic
  std::complex<double> u{0.0, 0.0};
  std::int64_t saturated = 0;
  struct Block {
    std::complex<double> response, input, output;
    double distortion, saturated_fraction;
  };
  std::vector<Block> blocks;
  double change = kNaN;
  bool converged = false;

  bool add(std::int64_t k, const detail::KindSample& s) {
    if (k < plan->settle_ticks) return true;
    const std::int64_t n_block = plan->block_samples;
    const std::int64_t n = (k - plan->settle_ticks) % n_block;
    const std::int64_t m = plan->periods_per_block;
    for (int h = 0; h < plan->harmonics; ++h) {
      y[static_cast<std::size_t>(h)] += s.output * table[static_cast<std::size_t>(((h + 1) * m * n) % n_block)];
    }
    u += s.input * table[static_cast<std::size_t>((m * n) % n_block)];
    if (s.saturated) ++saturated;
    if (n + 1 < n_block) return true;
    finish_block();
    return !converged && static_cast<int>(blocks.size()) < plan->max_blocks;
  }

  void finish_block() {
    const double scale = 2.0 / static_cast<double>(plan->block_samples);
    std::complex<double> input = scale * u;
    if (held_in) input *= detail::hold_factor(plan->frequency_Hz, period_s);
    std::vector<std::complex<double>> harmonic(y.size());
    double sum_squares = 0.0;
    for (std::size_t h = 0; h < y.size(); ++h) {
      harmonic[h] = scale * y[h];
      if (held_out) harmonic[h] *= detail::hold_factor(static_cast<double>(h + 1) * plan->frequency_Hz, period_s);
      if (h > 0) sum_squares += std::norm(harmonic[h]);
    }
    Block b{harmonic[0] / input, input, harmonic[0],
            std::sqrt(sum_squares) / std::abs(harmonic[0]),
            static_cast<double>(saturated) / static_cast<double>(plan->block_samples)};
    if (!blocks.empty()) {
      change = std::abs(b.response - blocks.back().response) / std::abs(b.response);
      converged = change < tolerance;
    }
    blocks.push_back(b);
    std::fill(y.begin(), y.end(), std::complex<double>{0.0, 0.0});
    u = {0.0, 0.0};
    saturated = 0;
  }
};

/// What every point of one curve shares.
struct SweepContext {
  const sim::Assembly* experiment = nullptr;
  const control::AnyController* controller = nullptr;
  ResponseKind kind = ResponseKind::kClosedLoop;
  const SteppedSineSettings* settings = nullptr;
  double amplitude = 0.0;  // input units
  bool held_in = false, held_out = false;
};

ResponsePoint measure_point(const SweepContext& c, double target_Hz) {
  const double period = c.experiment->scenario().simulation.control_period_s;
  const PointPlan plan = plan_point(target_Hz, *c.settings, period);
  BlockSums sums;
  sums.plan = &plan;
  sums.period_s = period;
  sums.tolerance = c.settings->settle_tolerance;
  sums.held_in = c.held_in;
  sums.held_out = c.held_out;
  sums.y.assign(static_cast<std::size_t>(plan.harmonics), {0.0, 0.0});
  sums.table.resize(static_cast<std::size_t>(plan.block_samples));
  for (std::size_t n = 0; n < sums.table.size(); ++n) {
    sums.table[n] = std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(n) /
                                        static_cast<double>(plan.block_samples));
  }
  // Held voltages start as a cosine (the piston then oscillates about its start); the
  // reference and the force as a sine (both start at zero, as the loop does).
  const double phase = detail::held_input(c.kind) ? 0.5 * std::numbers::pi : 0.0;
  const detail::TestSignal signal{{{c.amplitude, plan.frequency_Hz, phase}}};
  const std::int64_t ticks = plan.settle_ticks + plan.max_blocks * plan.block_samples + 1;
  const bool ok = detail::run_test_signal(
      *c.experiment, c.controller, c.kind, signal, ticks,
      [](void* context, std::int64_t k, const detail::KindSample& s) {
        return static_cast<BlockSums*>(context)->add(k, s);
      },
      &sums);
  ResponsePoint p;
  p.frequency_Hz = plan.frequency_Hz;
  p.blocks = static_cast<int>(sums.blocks.size());
  if (!ok || sums.blocks.empty()) return p;  // the run failed: NaN, not settled
  // The last block; once two agree, their mean (it halves what noise there is).
  auto last = sums.blocks.back();
  if (sums.converged) {
    const auto& before = sums.blocks[sums.blocks.size() - 2];
    last.response = 0.5 * (last.response + before.response);
    last.input = 0.5 * (last.input + before.input);
    last.output = 0.5 * (last.output + before.output);
  }
  p.response = last.response;
  p.gain = std::abs(last.response);
  p.distortion = last.distortion;
  p.input_amplitude = std::abs(last.input);
  p.output_amplitude = std::abs(last.output);
  p.saturated_fraction = last.saturated_fraction;
  p.settle_change = sums.change;
  p.settled = sums.converged;
  return p;
}

/// x at which the line through (x0, y0), (x1, y1) reaches y.
double interpolate(double x0, double y0, double x1, double y1, double y) {
  if (y1 == y0) return x1;
  return x0 + (x1 - x0) * (y - y0) / (y1 - y0);
}

/// Index i >= 1 of the first point at or below `level` of `value(point)`, or 0 (none).
template <class Value>
std::size_t first_at_or_below(const std::vector<ResponsePoint>& points, double level, Value value) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (value(points[i]) <= level) return i;
  }
  return 0;
}

double log_interpolated_crossing(const ResponsePoint& a, const ResponsePoint& b, double ya,
                                 double yb, double level) {
  return std::exp(interpolate(std::log(a.frequency_Hz), ya, std::log(b.frequency_Hz), yb, level));
}

}  // namespace

std::string_view to_string(ResponseKind kind) noexcept {
  return kResponseKindNames[static_cast<std::size_t>(kind)];
}

std::optional<ResponseKind> parse_response_kind(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kResponseKindNames.size(); ++i) {
    if (kResponseKindNames[i] == name) return static_cast<ResponseKind>(i);
  }
  return std::nullopt;
}

std::string_view to_string(Excitation excitation) noexcept {
  if (excitation == Excitation::kMeasuredH1) return "measured-h1";
  return kExcitationNames[static_cast<std::size_t>(excitation)];
}

std::optional<Excitation> parse_excitation(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kExcitationNames.size(); ++i) {
    if (kExcitationNames[i] == name) return static_cast<Excitation>(i);
  }
  return std::nullopt;
}

ResponseSignals response_signals(ResponseKind kind, const sim::Scenario& scenario) {
  const model::PlantParameters& p = scenario.plant;
  ResponseSignals s;
  switch (kind) {
    case ResponseKind::kValve:
      s = {"command_V", "spool_position_m", "V", "m", "m/V", p.valve.max_control_voltage_V,
           model::valve::spool_gain_m_per_V(p.valve),
           "the static spool gain k_xv = x_v,max / u_max"};
      break;
    case ResponseKind::kActuator:
      s = {"command_V", "velocity_m_per_s", "V", "m/s", "(m/s)/V", p.valve.max_control_voltage_V,
           model::load_flow_gain(p) *
               std::sqrt(p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa) /
               p.cylinder.piston_area_m2,
           "the no-load velocity gain K_v sqrt(p_s - p_r) / A"};
      break;
    case ResponseKind::kClosedLoop:
      s = {"reference_m", "position_m", "m", "m", "m/m", 0.5 * p.cylinder.stroke_m, 1.0, "1 m/m"};
      break;
    case ResponseKind::kDisturbance:
      s = {"force_N", "displacement_m", "N", "m", "m/N",
           (p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa) * p.cylinder.piston_area_m2,
           1.0, "1 m/N"};
      break;
  }
  return s;
}

std::vector<double> log_frequencies(double from_Hz, double to_Hz, int n) {
  std::vector<double> f;
  if (n <= 1) return {from_Hz};
  for (int i = 0; i < n; ++i) {
    f.push_back(from_Hz * std::pow(to_Hz / from_Hz, static_cast<double>(i) / (n - 1)));
  }
  return f;
}

FrequencyRange default_frequency_range(ResponseKind kind, double control_period_s) {
  FrequencyRange range;
  switch (kind) {
    case ResponseKind::kValve: range = {1.0, 200.0}; break;
    case ResponseKind::kActuator: range = {5.0, 400.0}; break;
    case ResponseKind::kClosedLoop: range = {0.5, 100.0}; break;
    case ResponseKind::kDisturbance: range = {0.5, 200.0}; break;
  }
  range.to_Hz = std::min(range.to_Hz, 0.4 / control_period_s);
  range.from_Hz = std::min(range.from_Hz, range.to_Hz);
  return range;
}

FrequencyResponseRequest with_default_range(FrequencyResponseRequest request,
                                            double control_period_s) {
  const FrequencyRange range = default_frequency_range(request.what, control_period_s);
  if (std::isnan(request.from_Hz)) request.from_Hz = range.from_Hz;
  if (std::isnan(request.to_Hz)) request.to_Hz = range.to_Hz;
  return request;
}

std::vector<std::string> validate(const FrequencyResponseRequest& request,
                                  const sim::Scenario& scenario) {
  const FrequencyResponseRequest r =
      with_default_range(request, scenario.simulation.control_period_s);
  std::vector<std::string> errors;
  const double period = scenario.simulation.control_period_s;
  const double top = 0.4 / period;
  if (r.amplitudes.empty()) errors.emplace_back("--amplitude: at least one amplitude");
  for (const double a : r.amplitudes) {
    if (!(a > 0.0 && a <= 1.0)) {
      errors.push_back(fmt::format("--amplitude {}: a fraction of the rated input in (0, 1]", a));
    }
  }
  if (!(r.from_Hz > 0.0)) errors.push_back(fmt::format("--from {} Hz: must be > 0", r.from_Hz));
  if (!(r.to_Hz >= r.from_Hz) || !(r.to_Hz <= top)) {
    errors.push_back(fmt::format(
        "--to {} Hz: must lie in [--from, 0.4 / control period] = [{}, {:g}] Hz", r.to_Hz,
        r.from_Hz, top));
  }
  if (r.points < 1 || r.points > 2000) {
    errors.push_back(fmt::format("--points {}: must lie in [1, 2000]", r.points));
  }
  const bool needs_loop = r.what == ResponseKind::kClosedLoop || r.what == ResponseKind::kDisturbance;
  if (needs_loop && scenario.open_loop) {
    errors.emplace_back(
        "--what closed-loop/disturbance: the scenario is open loop: choose a controller "
        "(--controller)");
  }
  if (r.excitation == Excitation::kMultisine && r.points > 1) {
    // Distinct bins need a period of at least 1 / (the smallest line spacing).
    const double ratio = std::pow(r.to_Hz / r.from_Hz, 1.0 / (r.points - 1));
    const double period_s = std::max(1, r.multisine.resolution_factor) / (r.from_Hz * (ratio - 1.0));
    if (period_s > 600.0) {
      errors.push_back(fmt::format(
          "--excitation multisine: {} lines from {} Hz need a {:.0f} s period (at most 600 s): "
          "fewer points or a higher --from",
          r.points, r.from_Hz, period_s));
    }
  }
  if (r.excitation == Excitation::kMeasuredH1) {
    errors.emplace_back("excitation measured-h1: an estimate from data (--log), not a simulation");
  }
  if (r.stepped.max_blocks < 2 || r.stepped.max_blocks > 1000) {
    errors.emplace_back("max_blocks: must lie in [2, 1000]");
  }
  return errors;
}

void finish_points(std::vector<ResponsePoint>& points, double reference_gain) {
  double previous = kNaN;
  for (auto& p : points) {
    p.gain = std::abs(p.response);
    p.gain_dB = 20.0 * std::log10(p.gain / reference_gain);
    double phase = std::arg(p.response) * 180.0 / std::numbers::pi;
    if (std::isfinite(previous) && std::isfinite(phase)) {
      phase += 360.0 * std::round((previous - phase) / 360.0);
    }
    p.phase_deg = phase;
    if (std::isfinite(phase)) previous = phase;
  }
}

ResponseFeatures response_features(const std::vector<ResponsePoint>& points, bool actuator) {
  ResponseFeatures f;
  if (points.empty() || !std::isfinite(points.front().gain_dB)) return f;
  f.low_frequency_gain_dB = points.front().gain_dB;
  const auto gain = [](const ResponsePoint& p) { return p.gain_dB; };
  const auto phase = [](const ResponsePoint& p) { return p.phase_deg; };
  const double level = f.low_frequency_gain_dB - 3.0;
  if (const std::size_t i = first_at_or_below(points, level, gain); i > 0) {
    f.minus_3dB_Hz = log_interpolated_crossing(points[i - 1], points[i], points[i - 1].gain_dB,
                                               points[i].gain_dB, level);
  }
  if (points.front().phase_deg > -90.0) {
    if (const std::size_t i = first_at_or_below(points, -90.0, phase); i > 0) {
      f.minus_90deg_Hz = log_interpolated_crossing(points[i - 1], points[i],
                                                   points[i - 1].phase_deg, points[i].phase_deg, -90.0);
    }
  }
  std::size_t top = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (points[i].gain_dB > points[top].gain_dB) top = i;
  }
  f.peak_gain_dB = points[top].gain_dB;
  f.peak_Hz = points[top].frequency_Hz;
  if (top > 0 && top + 1 < points.size()) {
    // Parabola through the three points in (log f, dB).
    const double x0 = std::log(points[top - 1].frequency_Hz), x1 = std::log(points[top].frequency_Hz),
                 x2 = std::log(points[top + 1].frequency_Hz);
    const double y0 = points[top - 1].gain_dB, y1 = points[top].gain_dB, y2 = points[top + 1].gain_dB;
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
    const double curvature = (d12 - d01) / (x2 - x0);
    if (x0 < x1 && x1 < x2 && std::isfinite(curvature) && curvature < 0.0) {
      const double x = 0.5 * (x0 + x1) - d01 / (2.0 * curvature);
      const double y = y0 + d01 * (x - x0) + curvature * (x - x0) * (x - x1);
      // Within the bracket, and never more than the rise from the neighbours allows.
      if (x > x0 && x < x2 && y >= y1 && y <= y1 + std::max(y1 - y0, y1 - y2)) {
        f.peak_Hz = std::exp(x);
        f.peak_gain_dB = y;
      }
    }
  }
  f.resonance_peak_dB = std::max(0.0, f.peak_gain_dB - f.low_frequency_gain_dB);
  if (actuator) {
    f.natural_frequency_Hz = f.minus_90deg_Hz;
    const double m = std::pow(10.0, f.resonance_peak_dB / 20.0);
    if (m > 1.0) f.damping_ratio = std::sqrt((1.0 - std::sqrt(1.0 - 1.0 / (m * m))) / 2.0);
  }
  return f;
}

namespace {

/// Narrows the bracket of a crossing (or the peak) with further points, inserted in order.
void refine(std::vector<ResponsePoint>& points, const SweepContext& c, double reference_gain,
            double tolerance, bool actuator) {
  const auto measure_at = [&](double f) {
    ResponsePoint p = measure_point(c, f);
    p.refinement = true;
    const auto at = std::lower_bound(points.begin(), points.end(), p.frequency_Hz,
                                     [](const ResponsePoint& q, double x) { return q.frequency_Hz < x; });
    // A frequency the plan moved onto (or next to) an existing point adds nothing.
    const auto near = [&](std::vector<ResponsePoint>::iterator q) {
      return std::abs(q->frequency_Hz / p.frequency_Hz - 1.0) < 1e-7;
    };
    if ((at != points.end() && near(at)) || (at != points.begin() && near(at - 1))) return false;
    points.insert(at, p);
    finish_points(points, reference_gain);
    return true;
  };
  // target 0: the -3 dB drop; 1: the -90 degree phase; 2: the peak (a golden-section step).
  for (int target = 0; target < 3; ++target) {
    for (int iteration = 0; iteration < 40; ++iteration) {
      const ResponseFeatures f = response_features(points, actuator);
      std::size_t hi = 0;
      if (target == 0 && std::isfinite(f.minus_3dB_Hz)) {
        hi = first_at_or_below(points, f.low_frequency_gain_dB - 3.0,
                               [](const ResponsePoint& p) { return p.gain_dB; });
      } else if (target == 1 && std::isfinite(f.minus_90deg_Hz)) {
        hi = first_at_or_below(points, -90.0, [](const ResponsePoint& p) { return p.phase_deg; });
      }
      double next = kNaN;
      if (target < 2) {
        if (hi == 0 || points[hi].frequency_Hz / points[hi - 1].frequency_Hz - 1.0 < tolerance) break;
        next = std::sqrt(points[hi].frequency_Hz * points[hi - 1].frequency_Hz);
      } else {
        if (!(f.resonance_peak_dB > 0.1)) break;
        std::size_t top = 0;
        for (std::size_t i = 1; i < points.size(); ++i) {
          if (points[i].gain_dB > points[top].gain_dB) top = i;
        }
        if (top == 0 || top + 1 >= points.size()) break;
        const double left = points[top].frequency_Hz / points[top - 1].frequency_Hz - 1.0;
        const double right = points[top + 1].frequency_Hz / points[top].frequency_Hz - 1.0;
        if (std::max(left, right) < tolerance) break;
        // Bisect the wider side of the top point.
        next = left > right ? std::sqrt(points[top].frequency_Hz * points[top - 1].frequency_Hz)
                            : std::sqrt(points[top].frequency_Hz * points[top + 1].frequency_Hz);
      }
      if (!measure_at(next)) break;
    }
  }
}

ResponseCurve measure_curve(const SweepContext& c, const FrequencyResponseRequest& r,
                            double reference_gain, double fraction) {
  ResponseCurve curve;
  curve.amplitude_fraction = fraction;
  curve.amplitude = c.amplitude;
  curve.label = fmt::format("{}{:g} %", r.label.empty() ? "" : r.label + ", ", 100.0 * fraction);
  const std::vector<double> grid = log_frequencies(r.from_Hz, r.to_Hz, r.points);
  const bool actuator = c.kind == ResponseKind::kActuator;
  if (r.excitation == Excitation::kMultisine) {
    curve.points = detail::measure_multisine(*c.experiment, c.controller, c.kind, c.amplitude,
                                             grid, r.multisine);
  } else {
    curve.points = run_batch(
        grid.size(), 0, [&](std::size_t i, SplitMix64&) { return grid[i]; },
        [&](double f) { return measure_point(c, f); }, BatchOptions{r.threads});
  }
  finish_points(curve.points, reference_gain);
  if (r.excitation == Excitation::kSteppedSine && r.refine_crossings) {
    refine(curve.points, c, reference_gain, r.crossing_tolerance, actuator);
  }
  curve.features = response_features(curve.points, actuator);
  return curve;
}

/// The linearised loop's response at `frequencies_Hz` for the kind.
std::vector<ResponsePoint> linear_points(const LinearisedLoop& loop, ResponseKind kind,
                                         const sim::Scenario& scenario,
                                         const std::vector<double>& frequencies_Hz) {
  const double period = scenario.simulation.control_period_s;
  const bool held_out = detail::held_output(kind, scenario);
  std::vector<ResponsePoint> points;
  for (const double f : frequencies_Hz) {
    ResponsePoint p;
    p.frequency_Hz = f;
    switch (kind) {
      case ResponseKind::kValve:
        p.response = command_response(loop.closed_loop, "spool_position_m", f);
        if (!held_out) p.response /= detail::hold_factor(f, period);
        break;
      case ResponseKind::kActuator:
        p.response = command_response(loop.closed_loop, "velocity_m_per_s", f) /
                     detail::hold_factor(f, period);
        break;
      case ResponseKind::kClosedLoop:
        p.response = reference_response(loop.closed_loop, "position_m", f);
        break;
      case ResponseKind::kDisturbance:
        p.response = -force_response(loop.closed_loop, "position_m", f);
        break;
    }
    p.settled = true;
    points.push_back(p);
  }
  return points;
}

void compare_amplitudes(FrequencyResponse& out) {
  if (out.curves.size() < 2) return;
  const ResponseCurve& first = out.curves.front();
  std::vector<const ResponsePoint*> base;
  for (const auto& p : first.points) {
    if (!p.refinement) base.push_back(&p);
  }
  for (std::size_t c = 1; c < out.curves.size(); ++c) {
    const ResponseCurve& curve = out.curves[c];
    AmplitudeEffect e;
    e.label = curve.label;
    std::size_t j = 0;
    for (const auto& p : curve.points) {
      if (p.refinement) continue;
      if (j < base.size() && std::isfinite(p.gain_dB) && std::isfinite(base[j]->gain_dB)) {
        const double change = p.gain_dB - base[j]->gain_dB;
        if (std::abs(change) > std::abs(e.max_gain_change_dB)) e.max_gain_change_dB = change;
      }
      ++j;
    }
    const double f3 = first.features.minus_3dB_Hz;
    if (std::isfinite(f3)) {
      // This curve's gain at the first's -3 dB frequency, interpolated against log f.
      for (std::size_t i = 1; i < curve.points.size(); ++i) {
        const auto& a = curve.points[i - 1];
        const auto& b = curve.points[i];
        if (a.frequency_Hz <= f3 && b.frequency_Hz >= f3) {
          const double t = (std::log(f3) - std::log(a.frequency_Hz)) /
                           (std::log(b.frequency_Hz) - std::log(a.frequency_Hz));
          e.gain_change_at_minus_3dB_dB = a.gain_dB + t * (b.gain_dB - a.gain_dB) -
                                          (first.features.low_frequency_gain_dB - 3.0);
          break;
        }
      }
      e.minus_3dB_shift_percent = 100.0 * (curve.features.minus_3dB_Hz / f3 - 1.0);
    }
    e.minus_90deg_shift_percent =
        100.0 * (curve.features.minus_90deg_Hz / first.features.minus_90deg_Hz - 1.0);
    out.amplitude_effects.push_back(e);
  }
}

void compare_linearised(FrequencyResponse& out, const ResponseSignals& signals,
                        const sim::Scenario& scenario, const FrequencyResponseRequest& r) {
  if (!out.linearised.linearised || out.curves.empty()) return;
  const ResponseCurve& first = out.curves.front();
  std::vector<double> at;
  for (const auto& p : first.points) at.push_back(p.frequency_Hz);
  ResponseCurve curve;
  curve.label = r.label.empty() ? "linearised" : r.label + ", linearised";
  curve.linearised = true;
  curve.points = linear_points(out.linearised, out.what, scenario, at);
  finish_points(curve.points, signals.reference_gain);
  // Features on a dense grid (the model is cheap), the plotted points at the curve's.
  std::vector<ResponsePoint> dense = linear_points(
      out.linearised, out.what, scenario, log_frequencies(r.from_Hz, r.to_Hz, 4000));
  finish_points(dense, signals.reference_gain);
  curve.features = response_features(dense, out.what == ResponseKind::kActuator);
  const double limit = std::isfinite(first.features.minus_3dB_Hz) ? first.features.minus_3dB_Hz
                                                                  : r.to_Hz;
  out.linear_max_gain_difference_dB = 0.0;
  out.linear_max_phase_difference_deg = 0.0;
  for (std::size_t i = 0; i < first.points.size(); ++i) {
    if (first.points[i].frequency_Hz > limit * (1.0 + 1e-12)) break;
    out.linear_max_gain_difference_dB = std::max(
        out.linear_max_gain_difference_dB, std::abs(first.points[i].gain_dB - curve.points[i].gain_dB));
    // Phases compared modulo a turn: the two curves are unwrapped separately.
    const double phase = first.points[i].phase_deg - curve.points[i].phase_deg;
    out.linear_max_phase_difference_deg =
        std::max(out.linear_max_phase_difference_deg,
                 std::abs(phase - 360.0 * std::round(phase / 360.0)));
  }
  out.linearised_curve = std::move(curve);
}

}  // namespace

FrequencyResponse measure_frequency_response(const sim::Assembly& experiment,
                                             const control::ControllerConfig* config,
                                             const FrequencyResponseRequest& given) {
  const FrequencyResponseRequest request =
      with_default_range(given, experiment.scenario().simulation.control_period_s);
  if (const auto errors = validate(request, experiment.scenario()); !errors.empty()) {
    throw std::invalid_argument(errors.front());
  }
  sim::Scenario quiet = experiment.scenario();
  if (!request.measurement_noise) {
    for (sim::ChannelParameters* c : {&quiet.sensors.position, &quiet.sensors.pressure1,
                                      &quiet.sensors.pressure2}) {
      c->noise_std = 0.0;
    }
  }
  const sim::Assembly measured(experiment, quiet);
  const sim::Scenario& scenario = measured.scenario();
  FrequencyResponse out;
  out.what = request.what;
  out.excitation = request.excitation;
  out.signals = response_signals(request.what, scenario);
  out.control_period_s = scenario.simulation.control_period_s;
  const bool open_loop = detail::held_input(request.what);
  std::optional<control::AnyController> controller;
  if (!open_loop) {
    controller.emplace(measured.controller(config != nullptr ? *config : scenario.controller));
    out.controller = std::string(control::type_name(*controller));
  } else {
    out.controller = "open_loop";
  }
  SweepContext c;
  c.experiment = &measured;
  c.controller = controller ? &*controller : nullptr;
  c.kind = request.what;
  c.settings = &request.stepped;
  c.held_in = detail::held_input(request.what);
  c.held_out = detail::held_output(request.what, scenario);
  for (const double fraction : request.amplitudes) {
    c.amplitude = fraction * out.signals.rated_input;
    out.curves.push_back(measure_curve(c, request, out.signals.reference_gain, fraction));
  }
  compare_amplitudes(out);
  if (request.linearised) {
    out.linearised = linearise_at_rest(
        experiment, open_loop ? nullptr : (config != nullptr ? config : &scenario.controller),
        request.rest);
    if (out.linearised.linearised) {
      compare_linearised(out, out.signals, scenario, request);
    } else {
      out.notes.push_back("no linearised loop: " + out.linearised.not_linearised_reason);
    }
  }
  const double leakage = scenario.plant.cylinder.external_leakage_m3_per_s_Pa;
  if (!open_loop && leakage > 0.0) {
    // V/beta p' = -C_ep p at a closed valve: each chamber drains with tau = (V_t/2) / (beta C_ep).
    const double tau = 0.5 * scenario.plant.cylinder.total_volume_m3 /
                       (scenario.plant.fluid.bulk_modulus_Pa * leakage);
    out.notes.push_back(fmt::format(
        "external leakage drains the chambers at a closed, critically centred valve with a time "
        "constant of {:.3g} s: an amplitude too small to keep the valve opening measures a loop "
        "whose mean pressures drift (the linearised loop is taken at {:g} s)",
        tau, request.rest.settle_s));
  }
  for (const auto& curve : out.curves) {
    std::size_t unsettled = 0, failed = 0;
    double saturated = 0.0;
    for (const auto& p : curve.points) {
      if (!std::isfinite(p.gain)) ++failed;
      else if (!p.settled) ++unsettled;
      if (std::isfinite(p.saturated_fraction)) saturated = std::max(saturated, p.saturated_fraction);
    }
    if (failed > 0) {
      out.notes.push_back(fmt::format("{}: {} point(s) failed (the run diverged)", curve.label, failed));
    }
    if (unsettled > 0) {
      out.notes.push_back(fmt::format(
          "{}: {} point(s) did not settle within the blocks allowed (their response changed by "
          "more than the tolerance between the last two blocks)",
          curve.label, unsettled));
    }
    if (saturated > 0.0) {
      out.notes.push_back(fmt::format(
          "{}: the command was at its limit during up to {:.1f} % of a point's measured samples "
          "(the response there is the saturated loop's)",
          curve.label, 100.0 * saturated));
    }
  }
  return out;
}

LogAgreement compare_with_log(const ResponseCurve& log, const ResponseCurve& model,
                              double min_coherence) {
  LogAgreement a;
  a.min_coherence = min_coherence;
  std::vector<const ResponsePoint*> curve;
  for (const auto& p : model.points) {
    if (std::isfinite(p.gain_dB) && std::isfinite(p.phase_deg)) curve.push_back(&p);
  }
  if (curve.size() < 2) return a;
  const auto& points = log.points;
  // The log's bins are multiples of its resolution (the smallest spacing); a bin missing from
  // the list was not excited. A line is a bin no adjacent bin is louder than.
  double resolution = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < points.size(); ++i) {
    resolution = std::min(resolution, points[i].frequency_Hz - points[i - 1].frequency_Hz);
  }
  const auto louder_neighbour = [&](std::size_t i, std::size_t j) {
    return std::abs(points[j].frequency_Hz - points[i].frequency_Hz) <= 1.5 * resolution &&
           points[j].input_amplitude > points[i].input_amplitude;
  };
  double sum_gain = 0.0, sum_phase = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ResponsePoint& p = points[i];
    if (!p.settled || !(p.coherence >= min_coherence) || !std::isfinite(p.gain_dB)) continue;
    if ((i > 0 && louder_neighbour(i, i - 1)) ||
        (i + 1 < points.size() && louder_neighbour(i, i + 1))) {
      continue;
    }
    const double f = p.frequency_Hz;
    if (f < curve.front()->frequency_Hz || f > curve.back()->frequency_Hz) continue;
    std::size_t k = 1;
    while (k + 1 < curve.size() && curve[k]->frequency_Hz < f) ++k;
    const ResponsePoint& lo = *curve[k - 1];
    const ResponsePoint& hi = *curve[k];
    const double t =
        hi.frequency_Hz > lo.frequency_Hz
            ? std::log(f / lo.frequency_Hz) / std::log(hi.frequency_Hz / lo.frequency_Hz)
            : 0.0;
    const double gain_dB = lo.gain_dB + t * (hi.gain_dB - lo.gain_dB);
    const double phase_deg = lo.phase_deg + t * (hi.phase_deg - lo.phase_deg);
    const double d_gain = gain_dB - p.gain_dB;
    // The log's unwrapped phase and the model's may differ by whole turns: the difference mod 360.
    const double d_phase = std::remainder(phase_deg - p.phase_deg, 360.0);
    if (a.lines == 0) a.from_Hz = f;
    a.to_Hz = f;
    ++a.lines;
    a.max_gain_difference_dB =
        a.lines == 1 ? std::abs(d_gain) : std::max(a.max_gain_difference_dB, std::abs(d_gain));
    a.max_phase_difference_deg =
        a.lines == 1 ? std::abs(d_phase) : std::max(a.max_phase_difference_deg, std::abs(d_phase));
    sum_gain += d_gain * d_gain;
    sum_phase += d_phase * d_phase;
  }
  if (a.lines > 0) {
    a.rms_gain_difference_dB = std::sqrt(sum_gain / a.lines);
    a.rms_phase_difference_deg = std::sqrt(sum_phase / a.lines);
  }
  return a;
}

}  // namespace hydrosteer::analysis
