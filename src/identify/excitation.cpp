#include "hydrosteer/identify/excitation.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "segment_model.hpp"

namespace hydrosteer::identify {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kFadeIn_s = 1.0;  ///< at most a tenth of the run

/// The crossover of the rig's proportional loop, k_p K_v sqrt(p_s - p_r) / A / (2 pi), Hz;
/// 2 Hz for another controller.
double crossover_Hz(const sim::Scenario& rig) {
  constexpr double kOtherControllers_Hz = 2.0;
  const auto* p = std::get_if<control::ProportionalGains>(&rig.controller);
  if (p == nullptr) return kOtherControllers_Hz;
  const auto& plant = rig.plant;
  const double velocity_per_volt =
      model::load_flow_gain(plant) *
      std::sqrt(plant.fluid.supply_pressure_Pa - plant.fluid.return_pressure_Pa) /
      plant.cylinder.piston_area_m2;
  return p->proportional_V_per_m * velocity_per_volt / kTwoPi;
}

/// Values of the multisine at the instants k * period, k = 0 .. n - 1.
std::vector<double> sample(const std::vector<sim::MultiSineReference::Component>& lines,
                           double period, std::size_t n) {
  std::vector<double> x(n, 0.0);
  for (const auto& c : lines) {
    for (std::size_t k = 0; k < n; ++k) {
      x[k] += c.amplitude_m * std::sin(kTwoPi * c.frequency_Hz * static_cast<double>(k) * period +
                                       c.phase_rad);
    }
  }
  return x;
}

double crest_factor(const std::vector<double>& x) {
  double peak = 0.0, square = 0.0;
  for (const double v : x) {
    peak = std::max(peak, std::abs(v));
    square += v * v;
  }
  const double rms = std::sqrt(square / static_cast<double>(x.size()));
  return rms > 0.0 ? peak / rms : 0.0;
}

/// Lowers the crest factor by clipping: clip at kClip of the peak, read each line's phase off
/// the clipped signal (its Fourier coefficient at the line), keep the amplitudes; the phases of
/// the lowest crest factor seen are kept.
void minimise_crest_factor(std::vector<sim::MultiSineReference::Component>& lines, double period,
                           std::size_t n) {
  constexpr int kIterations = 60;
  constexpr double kClip = 0.8;
  std::vector<sim::MultiSineReference::Component> best = lines;
  std::vector<double> x = sample(lines, period, n);
  double best_crest = crest_factor(x);
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    double peak = 0.0;
    for (const double v : x) peak = std::max(peak, std::abs(v));
    const double level = kClip * peak;
    for (double& v : x) v = std::clamp(v, -level, level);
    for (auto& c : lines) {
      std::complex<double> coefficient{0.0, 0.0};
      for (std::size_t k = 0; k < n; ++k) {
        const double angle = kTwoPi * c.frequency_Hz * static_cast<double>(k) * period;
        coefficient += x[k] * std::complex<double>(std::sin(angle), std::cos(angle));
      }
      // sin(w t + phi) = Im(e^{i(w t + phi)}): the coefficient's argument is the phase.
      c.phase_rad = std::arg(coefficient);
    }
    x = sample(lines, period, n);
    const double crest = crest_factor(x);
    if (crest < best_crest) {
      best_crest = crest;
      best = lines;
    }
  }
  lines = best;
}

/// The rig's model running the experiment in closed loop: the peak command and the position
/// trajectory (the motion the feasibility check then scans).
struct TrialRun {
  double peak_command_V = 0.0;
  std::vector<double> position_m;
  bool completed = false;
};

TrialRun run_trial(const sim::Scenario& rig, const std::vector<double>& samples, double period) {
  sim::Scenario s = rig;
  s.reference = sim::CsvReferenceSpec{"(excitation)", "position_m", period};
  s.simulation.duration_s = static_cast<double>(samples.size() - 1) * period;
  s.simulation.plant_substeps = std::max(
      s.simulation.plant_substeps, detail::spool_substeps(s.plant.valve, period, 2.5));
  s.simulation.max_plant_substeps = std::max(s.simulation.max_plant_substeps, s.simulation.plant_substeps);
  sim::LoadedInputs inputs;
  inputs.reference = sim::SampledReference{0.0, period, samples};
  const sim::Assembly assembly(s, inputs, &cvode::make_integrator);
  sim::Simulator simulator = assembly.simulator();
  TrialRun out;
  out.position_m.assign(samples.size(), 0.0);
  struct Observer {
    TrialRun* out;
    void on_tick(const sim::TickRecord& t, std::span<const double>) noexcept {
      out->peak_command_V = std::max(out->peak_command_V, std::abs(t.command.voltage_V));
      const auto k = static_cast<std::size_t>(t.index);
      if (k < out->position_m.size()) out->position_m[k] = t.state.position();
    }
  } observer{&out};
  auto controller = assembly.controller();
  const sim::RunResult result =
      std::visit([&](auto& c) { return simulator.run(c, observer); }, controller);
  out.completed = result.ok();
  return out;
}

}  // namespace

ExcitationDesign design_excitation(const sim::Scenario& rig, const ExcitationSettings& settings) {
  if (rig.open_loop) {
    throw std::invalid_argument(
        "excite designs a closed-loop experiment: the rig file needs its [controller] (the "
        "loop the rig is logged under)");
  }
  const double period = rig.simulation.control_period_s;
  const double duration = settings.duration_s;
  const double periods = duration / period;
  if (!(duration > 0.0) || std::abs(periods - std::round(periods)) > 1.0e-6 * periods) {
    throw std::invalid_argument(fmt::format(
        "--duration {:g} s must be a positive whole number of control periods ({:g} s)",
        duration, period));
  }
  const double nyquist = 0.5 / period;
  const double f_min = settings.min_frequency_Hz > 0.0 ? settings.min_frequency_Hz : 2.0 / duration;
  double f_max = settings.max_frequency_Hz;
  if (!(f_max > 0.0)) {
    const auto& valve = rig.plant.valve;
    f_max = valve.dynamics == model::ValveDynamics::kSecondOrder
                ? std::min(0.2 * nyquist, 2.0 * valve.natural_frequency_rad_per_s / kTwoPi)
                : 0.1 * nyquist;
  }
  if (!(f_min < f_max) || f_max >= nyquist) {
    throw std::invalid_argument(fmt::format(
        "the band [{:g}, {:g}] Hz must be rising and below the Nyquist frequency {:g} Hz",
        f_min, f_max, nyquist));
  }
  if (settings.lines < 2) throw std::invalid_argument("an excitation needs at least 2 lines");
  // Log-spaced lines on the grid of whole cycles over the run (1 / duration); where two round
  // to one count (the low end of a short run) the later takes the next count up.
  std::vector<double> cycles;
  for (int k = 0; k < settings.lines; ++k) {
    const double f = f_min * std::pow(f_max / f_min, static_cast<double>(k) / (settings.lines - 1));
    double n = std::max(1.0, std::round(f * duration));
    if (!cycles.empty() && n <= cycles.back()) n = cycles.back() + 1.0;
    if (n / duration < nyquist) cycles.push_back(n);
  }
  if (cycles.size() < static_cast<std::size_t>(settings.lines)) {
    throw std::invalid_argument(fmt::format(
        "{} log-spaced lines in [{:g}, {:g}] Hz need distinct whole numbers of cycles in {:g} s; "
        "only {} fit: lengthen --duration or use fewer lines",
        settings.lines, f_min, f_max, duration, cycles.size()));
  }
  ExcitationDesign design;
  design.crossover_Hz = crossover_Hz(rig);
  std::mt19937_64 random(settings.seed);
  std::uniform_real_distribution<double> phase(-std::numbers::pi, std::numbers::pi);
  std::vector<sim::MultiSineReference::Component> lines;
  for (const double n : cycles) {
    const double f = n / duration;
    // Constant velocity below the crossover, constant position above (unit scale for now).
    const double amplitude = 1.0 / std::max(f, design.crossover_Hz);
    lines.push_back({amplitude, f, phase(random)});
  }
  const auto samples_count = static_cast<std::size_t>(std::llround(periods)) + 1;
  design.crest_factor_start = crest_factor(sample(lines, period, samples_count));
  minimise_crest_factor(lines, period, samples_count);
  std::vector<double> unit = sample(lines, period, samples_count);
  design.crest_factor = crest_factor(unit);
  // A raised-cosine fade-in: the rig starts at rest at the reference's start (a multisine
  // starts anywhere: a step the loop would answer with a saturated command).
  const double fade_s = std::min(kFadeIn_s, 0.1 * duration);
  for (std::size_t k = 0; k < unit.size(); ++k) {
    const double t = static_cast<double>(k) * period;
    if (t < fade_s) unit[k] *= 0.5 * (1.0 - std::cos(std::numbers::pi * t / fade_s));
  }
  double unit_peak = 0.0;
  for (const double v : unit) unit_peak = std::max(unit_peak, std::abs(v));

  // Scale by bisection on the peak position: the largest peak whose closed-loop run keeps the
  // command and every utilisation inside the limits.
  const double limit_V = std::min({rig.actuator.max_voltage_V, -rig.actuator.min_voltage_V,
                                   rig.plant.valve.max_control_voltage_V});
  const auto acceptable = [&](double peak_m, ExcitationDesign* keep) {
    std::vector<double> x = unit;
    for (double& v : x) v *= peak_m / unit_peak;
    const TrialRun trial = run_trial(rig, x, period);
    if (!trial.completed || trial.peak_command_V > settings.command_fraction * limit_V) return false;
    const sim::Reference motion = sim::SampledReference{0.0, period, trial.position_m};
    const analysis::FeasibilityReport report =
        analysis::assess(rig.plant, motion, sim::Disturbance{}, duration);
    const double force = report.reference.peak_required_load_pressure_Pa /
                         (rig.plant.fluid.supply_pressure_Pa - rig.plant.fluid.return_pressure_Pa);
    const bool within = report.reference.valve_utilisation <= settings.utilisation &&
                        report.reference.stroke_utilisation <= settings.utilisation &&
                        force <= settings.utilisation;
    if (within && keep != nullptr) {
      keep->samples_m = std::move(x);
      keep->peak_command_V = trial.peak_command_V;
      keep->feasibility = report;
    }
    return within;
  };
  double low = 0.0;
  double high = 0.5 * rig.plant.cylinder.stroke_m;  // never beyond the stroke
  constexpr int kBisections = 24;
  for (int i = 0; i < kBisections; ++i) {
    const double middle = 0.5 * (low + high);
    if (acceptable(middle, nullptr)) {
      low = middle;
    } else {
      high = middle;
    }
  }
  if (!(low > 0.0) || !acceptable(low, &design)) {
    throw std::invalid_argument(
        "no excitation amplitude keeps the rig model's closed loop within its limits (the "
        "command saturates or the run fails even for a tiny reference): check the rig file");
  }
  for (auto& c : lines) c.amplitude_m *= low / unit_peak;
  design.reference.components = lines;
  design.peak_m = low;
  double square = 0.0;
  for (const double v : design.samples_m) square += v * v;
  design.rms_m = std::sqrt(square / static_cast<double>(design.samples_m.size()));
  return design;
}

}  // namespace hydrosteer::identify
