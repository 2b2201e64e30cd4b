#pragma once
/// \file
/// Parameter tables (Describe<>) for the simulation-side structs: sensors, actuator, simulation
/// settings, the reference kinds and the disturbance kinds. They drive the TOML loader, its
/// error messages and `hydrosteer params` exactly like the plant's tables in model/parameters.hpp.
///
/// Alternatives of a variant (reference kinds, force kinds) carry `kind`: the value of the
/// `kind = "..."` key that selects them. Controllers carry `kTypeName` on the gains struct.
/// Non-finite values are never accepted from a file; an infinite default (the disturbance
/// window) is written by leaving the key out.

#include <array>
#include <cstdint>
#include <limits>
#include <tuple>

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io::limits {
/// Largest seed a TOML integer (int64) can carry.
inline constexpr std::uint64_t kMaxSeed = static_cast<std::uint64_t>(
    std::numeric_limits<std::int64_t>::max());
/// Any finite value (infinities excluded by the loader anyway).
inline constexpr Bounds kReal{};
/// A time within a run: [0, 1e6] s (11 days; anything longer is a typo).
inline constexpr Bounds kTime{0.0, 1.0e6};
/// A displacement that fits the 500 mm position sensor's span many times over.
inline constexpr Bounds kLength{-10.0, 10.0};
}  // namespace hydrosteer::io::limits

namespace hydrosteer {

// --- sensors and actuator ---------------------------------------------------------------------

template <>
struct Describe<sim::ChannelParameters> {
  using S = sim::ChannelParameters;
  static constexpr std::string_view section = "sensors.<channel>";
  static constexpr auto fields = std::array<FieldInfo<S>, 4>{{
      {"min_value", "channel unit (m or Pa)", &S::min_value, -0.25, io::limits::kReal,
       "Lower end of the A/D range; readings clamp here."},
      {"max_value", "channel unit (m or Pa)", &S::max_value, 0.25, io::limits::kReal,
       "Upper end of the A/D range; must exceed min_value."},
      {"noise_std", "channel unit (m or Pa)", &S::noise_std, 0.0, kNonNegative,
       "Standard deviation of the seeded white measurement noise; 0 disables it."},
      {"lowpass_cutoff_Hz", "Hz", &S::lowpass_cutoff_Hz, 0.0, kNonNegative,
       "Cut-off of the first-order low-pass after the noise; 0 disables it."},
  }};
  static constexpr auto int_fields = std::array<IntFieldInfo<S>, 2>{{
      {"adc_bits", "bit", &S::adc_bits, 16, 0, 32, "A/D resolution; 0 disables quantisation."},
      {"delay_samples", "1", &S::delay_samples, 0, 0, 10000,
       "Transport delay in control periods."},
  }};
};

template <>
struct Describe<sim::SensorParameters> {
  using S = sim::SensorParameters;
  static constexpr std::string_view section = "sensors";
  static constexpr auto fields = std::array<FieldInfo<S>, 0>{};
  static constexpr auto int_fields = std::tuple{IntFieldInfo<S, std::uint64_t>{
      "seed", "1", &S::seed, 1, 0, io::limits::kMaxSeed,
      "Seed of the measurement-noise generator (same seed, same noise)."}};
  static constexpr auto bool_fields = std::array<BoolFieldInfo<S>, 1>{{
      {"ideal", &S::ideal, false,
       "true: every channel passes the true value unchanged (no range, A/D, noise, delay)."},
  }};
};

template <>
struct Describe<sim::ActuatorParameters> {
  using S = sim::ActuatorParameters;
  static constexpr std::string_view section = "actuator";
  static constexpr auto fields = std::array<FieldInfo<S>, 2>{{
      {"min_voltage_V", "V", &S::min_voltage_V, -10.0, {-100.0, 100.0},
       "Lower end of the D/A output range (the command saturates here)."},
      {"max_voltage_V", "V", &S::max_voltage_V, 10.0, {-100.0, 100.0},
       "Upper end of the D/A output range; must exceed min_voltage_V."},
  }};
  static constexpr auto int_fields = std::array<IntFieldInfo<S>, 1>{{
      {"dac_bits", "bit", &S::dac_bits, 12, 0, 32,
       "D/A resolution (12-bit PCI-6126 class on the rig); 0 disables quantisation."},
  }};
};

// --- simulation settings ----------------------------------------------------------------------

template <>
struct Describe<sim::SimulationSettings> {
  using S = sim::SimulationSettings;
  static constexpr std::string_view section = "simulation";
  static constexpr auto fields = std::array<FieldInfo<S>, 4>{{
      {"duration_s", "s", &S::duration_s, 6.0, {0.0, 1.0e6, true, false},
       "Simulated time; an integer multiple of control_period_s (the paper's runs: 6 s)."},
      {"control_period_s", "s", &S::control_period_s, 1.0e-3, {0.0, 1.0, true, false},
       "Control period T_c (1 kHz on the paper's xPC target)."},
      {"reference_relative_tolerance", "1", &S::reference_relative_tolerance, 1.0e-10,
       {1.0e-14, 1.0e-2}, "Relative tolerance of the CVODE reference integrator (cvode only)."},
      {"initial_position_m", "m", &S::initial_position_m, 0.0, io::limits::kLength,
       "Piston position at rest at t = 0 (chambers at p_s/2); must lie inside the stroke."},
  }};
  static constexpr auto int_fields = std::array<IntFieldInfo<S>, 2>{{
      {"plant_substeps", "1", &S::plant_substeps, S{}.plant_substeps, 1, 10000,
       "Plant integration steps N per control period (plant step h = T_c / N); the minimum when "
       "adaptive_substeps is on."},
      {"max_plant_substeps", "1", &S::max_plant_substeps, S{}.max_plant_substeps, 1, 10000,
       "Upper bound of the adaptive sub-step count."},
  }};
  static constexpr auto bool_fields = std::array<BoolFieldInfo<S>, 1>{{
      {"adaptive_substeps", &S::adaptive_substeps, S{}.adaptive_substeps,
       "Raise the sub-step count in periods whose pressure dynamics need it for RK4 stability "
       "(piston near an end stop with the valve open); see docs/model.md."},
  }};
  static constexpr auto choices = std::tuple{
      ChoiceFieldInfo<S, sim::PlantIntegrator, 3>{
          "integrator", &S::integrator, {"rk4", "euler", "cvode"},
          "Plant integrator: 'rk4' (fixed step, default), 'euler' (first order, for "
          "convergence studies), 'cvode' (SUNDIALS BDF, the accuracy reference)."}};
};

// --- reference kinds: [reference] kind = "..." -------------------------------------------------

template <>
struct Describe<sim::SineReference> {
  using S = sim::SineReference;
  static constexpr std::string_view section = "reference";
  static constexpr std::string_view kind = "sine";
  static constexpr auto fields = std::array<FieldInfo<S>, 4>{{
      {"amplitude_m", "m", &S::amplitude_m, 0.02, io::limits::kLength,
       "Amplitude of r = offset + amplitude sin(2 pi f t + phase)."},
      {"frequency_Hz", "Hz", &S::frequency_Hz, 1.0, {0.0, 1.0e3}, "Frequency f."},
      {"phase_rad", "rad", &S::phase_rad, 0.0, {-100.0, 100.0}, "Phase at t = 0."},
      {"offset_m", "m", &S::offset_m, 0.0, io::limits::kLength, "Constant offset."},
  }};
};

template <>
struct Describe<sim::MultiSineSpec> {
  using S = sim::MultiSineSpec;
  static constexpr std::string_view section = "reference";
  static constexpr std::string_view kind = "multisine";
  static constexpr auto fields = std::array<FieldInfo<S>, 3>{{
      {"peak_amplitude_m", "m", &S::peak_amplitude_m, 0.02, {0.0, 10.0},
       "Peak of the sum over the run (the components are scaled to reach it)."},
      {"min_frequency_Hz", "Hz", &S::min_frequency_Hz, 0.2, {0.0, 1.0e3, true, false},
       "Lowest component frequency."},
      {"max_frequency_Hz", "Hz", &S::max_frequency_Hz, 1.0, {0.0, 1.0e3, true, false},
       "Highest component frequency; must be >= min_frequency_Hz."},
  }};
  static constexpr auto int_fields = std::tuple{
      IntFieldInfo<S>{"components", "1", &S::components, 5, 1, 1000,
                      "Number of sine components."},
      IntFieldInfo<S, std::uint64_t>{"seed", "1", &S::seed, 1, 0, io::limits::kMaxSeed,
                                     "Seed of the random amplitudes and phases."}};
};

template <>
struct Describe<sim::SmoothStepReference> {
  using S = sim::SmoothStepReference;
  static constexpr std::string_view section = "reference";
  static constexpr std::string_view kind = "smooth_step";
  static constexpr auto fields = std::array<FieldInfo<S>, 4>{{
      {"height_m", "m", &S::height_m, 0.01, io::limits::kLength, "Step height h."},
      {"start_s", "s", &S::start_s, 0.0, io::limits::kTime, "Time of the step."},
      {"time_constant_s", "s", &S::time_constant_s, 0.02, {0.0, 100.0, true, false},
       "Time constant of the critically damped third-order smoothing filter."},
      {"initial_m", "m", &S::initial_m, 0.0, io::limits::kLength, "Position before the step."},
  }};
};

template <>
struct Describe<sim::RampReference> {
  using S = sim::RampReference;
  static constexpr std::string_view section = "reference";
  static constexpr std::string_view kind = "ramp";
  static constexpr auto fields = std::array<FieldInfo<S>, 3>{{
      {"slope_m_per_s", "m/s", &S::slope_m_per_s, 0.01, {-10.0, 10.0}, "Ramp slope."},
      {"start_s", "s", &S::start_s, 0.0, io::limits::kTime, "Time the ramp starts."},
      {"initial_m", "m", &S::initial_m, 0.0, io::limits::kLength, "Position before the ramp."},
  }};
};

template <>
struct Describe<sim::CsvReferenceSpec> {
  using S = sim::CsvReferenceSpec;
  static constexpr std::string_view section = "reference";
  static constexpr std::string_view kind = "csv";
  static constexpr auto fields = std::array<FieldInfo<S>, 1>{{
      {"sample_period_s", "s", &S::sample_period_s, 1.0e-3, {0.0, 100.0, true, false},
       "Spacing of the samples in the file (uniform grid from t = 0)."},
  }};
  static constexpr auto string_fields = std::array<StringFieldInfo<S>, 2>{{
      {"path", &S::path, true,
       "CSV file (relative paths are relative to the config file); first row is the header."},
      {"column", &S::column, true, "Header name of the position column, in m."},
  }};
};

// --- disturbance kinds: [disturbance] kind = "..." ---------------------------------------------

template <>
struct Describe<sim::DisturbanceSpec> {
  using S = sim::DisturbanceSpec;
  static constexpr std::string_view section = "disturbance";
  static constexpr auto fields = std::array<FieldInfo<S>, 2>{{
      {"on_s", "s", &S::on_s, -std::numeric_limits<double>::infinity(), io::limits::kTime,
       "The force acts from this time on (omit: from the start). A constant force with on_s "
       "is a step."},
      {"off_s", "s", &S::off_s, std::numeric_limits<double>::infinity(), io::limits::kTime,
       "The force stops at this time (omit: never); must exceed on_s."},
  }};
};

template <>
struct Describe<sim::NoForce> {
  using S = sim::NoForce;
  static constexpr std::string_view section = "disturbance";
  static constexpr std::string_view kind = "none";
  static constexpr auto fields = std::array<FieldInfo<S>, 0>{};
};

template <>
struct Describe<sim::ConstantForce> {
  using S = sim::ConstantForce;
  static constexpr std::string_view section = "disturbance";
  static constexpr std::string_view kind = "constant";
  static constexpr auto fields = std::array<FieldInfo<S>, 1>{{
      {"force_N", "N", &S::force_N, 0.0, {-1.0e7, 1.0e7},
       "External load force F_L, opposing positive motion."},
  }};
};

template <>
struct Describe<sim::RandomForceSpec> {
  using S = sim::RandomForceSpec;
  static constexpr std::string_view section = "disturbance";
  static constexpr std::string_view kind = "random";
  static constexpr auto fields = std::array<FieldInfo<S>, 3>{{
      {"amplitude_N", "N", &S::amplitude_N, 1000.0, {0.0, 1.0e7},
       "Peak of the band-limited random force over its window (the paper: 1000 N)."},
      {"min_frequency_Hz", "Hz", &S::min_frequency_Hz, 0.5, {0.0, 1.0e3, true, false},
       "Lowest component frequency."},
      {"max_frequency_Hz", "Hz", &S::max_frequency_Hz, 5.0, {0.0, 1.0e3, true, false},
       "Highest component frequency; must be >= min_frequency_Hz."},
  }};
  static constexpr auto int_fields = std::tuple{
      IntFieldInfo<S>{"components", "1", &S::components, 8, 1, 1000,
                      "Number of sine components."},
      IntFieldInfo<S, std::uint64_t>{"seed", "1", &S::seed, 7, 0, io::limits::kMaxSeed,
                                     "Seed of the random frequencies and phases."}};
};

template <>
struct Describe<sim::CsvForceSpec> {
  using S = sim::CsvForceSpec;
  static constexpr std::string_view section = "disturbance";
  static constexpr std::string_view kind = "csv";
  static constexpr auto fields = std::array<FieldInfo<S>, 1>{{
      {"sample_period_s", "s", &S::sample_period_s, 1.0e-3, {0.0, 100.0, true, false},
       "Spacing of the samples in the file (uniform grid from t = 0)."},
  }};
  static constexpr auto string_fields = std::array<StringFieldInfo<S>, 2>{{
      {"path", &S::path, true,
       "CSV file (relative paths are relative to the config file); first row is the header."},
      {"column", &S::column, true, "Header name of the force column, in N."},
  }};
};

// --- [scenario] --------------------------------------------------------------------------------

template <>
struct Describe<sim::Scenario> {
  using S = sim::Scenario;
  static constexpr std::string_view section = "scenario";
  static constexpr auto fields = std::array<FieldInfo<S>, 0>{};
  static constexpr auto string_fields = std::array<StringFieldInfo<S>, 2>{{
      {"name", &S::name, true, "Short name, written to the summary (default 'nominal')."},
      {"description", &S::description, false, "Free text: what the run is for."},
  }};
};

}  // namespace hydrosteer

namespace hydrosteer::io {

/// The spelling that selects variant alternative T: T::kTypeName (controllers) or
/// Describe<T>::kind (reference and force kinds).
template <class T>
[[nodiscard]] constexpr std::string_view variant_name() {
  if constexpr (requires { T::kTypeName; }) {
    return T::kTypeName;
  } else {
    return Describe<T>::kind;
  }
}

}  // namespace hydrosteer::io
