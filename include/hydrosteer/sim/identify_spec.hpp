#pragma once
/// \file
/// The `[identify]` table of a scenario (a rig file): how a log of the rig is read (which
/// column is what, in which unit), how its experiment is replayed (the rig's controller on the
/// log's reference, or the log's command into the valve) and which parameters are estimated,
/// with their bounds. Data only: hydrosteer::identify holds the algorithms, io loads and writes
/// the table (docs/identification.md, docs/configuration.md).

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::sim {

/// How `identify validate` (and the fit figure) replays the log's experiment.
enum class ReplayMode {
  kClosedLoop,  ///< the scenario's [controller] runs on the log's reference column
  kOpenLoop,    ///< the log's command column drives the valve
};

/// What the log's pressures are measured against; the model's pressures are gauge.
enum class PressureDatum { kGauge, kAbsolute };

enum class TimeUnit { kSecond, kMillisecond };
enum class LengthUnit { kMetre, kMillimetre, kMicrometre };
enum class VoltageUnit { kVolt, kMillivolt };
enum class PressureUnit { kPascal, kKilopascal, kMegapascal, kBar, kPsi };

/// Factor from the unit to SI (s, m, V, Pa).
[[nodiscard]] double si_factor(TimeUnit unit) noexcept;
[[nodiscard]] double si_factor(LengthUnit unit) noexcept;
[[nodiscard]] double si_factor(VoltageUnit unit) noexcept;
[[nodiscard]] double si_factor(PressureUnit unit) noexcept;

/// Header names of the log's columns. The defaults are the columns of hydrosteer's own
/// trace.csv (written by `simulate` and `run`), so a log of hydrosteer needs no table.
/// An empty pressure column: the log has none (the fit then uses the others).
struct IdentifyColumns {
  std::string time = "time_s";
  std::string reference = "reference_position_m";
  std::string command = "applied_voltage_V";
  std::string position = "measured_position_m";
  std::string pressure1 = "measured_pressure1_Pa";
  std::string pressure2 = "measured_pressure2_Pa";
  bool operator==(const IdentifyColumns&) const = default;
};

/// The unit each column is written in (converted to SI when the log is read).
struct IdentifyUnits {
  TimeUnit time = TimeUnit::kSecond;
  LengthUnit reference = LengthUnit::kMetre;
  VoltageUnit command = VoltageUnit::kVolt;
  LengthUnit position = LengthUnit::kMetre;
  PressureUnit pressure1 = PressureUnit::kPascal;
  PressureUnit pressure2 = PressureUnit::kPascal;
  bool operator==(const IdentifyUnits&) const = default;
};

/// One parameter to estimate: a numeric scenario key (`plant.load.mass_kg`, sensor offsets) or
/// the I/O latency (identify::kLatencyKey), with its search interval. NaN bounds: the
/// parameter's default interval (identify/parameters.hpp lists them).
struct FreeParameterSpec {
  std::string key;
  double lower = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool has_bounds() const noexcept {
    return !std::isnan(lower) && !std::isnan(upper);
  }
  bool operator==(const FreeParameterSpec& other) const {
    const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
    return key == other.key && same(lower, other.lower) && same(upper, other.upper);
  }
};

/// The free-parameter key of the I/O latency: every sensor channel's transport delay, together,
/// in control periods (sensors.CHANNEL.delay_samples). From a log only the loop's total delay
/// shows (a delay of the command and one of the measurements look alike), so one value sets
/// all three channels.
inline constexpr std::string_view kLatencyKey = "latency_periods";

/// A parameter hydrosteer knows how to estimate without being told its interval: the default
/// search interval, absolute or relative to the rig file's value (the data sheet's).
struct IdentifiableParameter {
  std::string_view key;
  double lower;
  double upper;
  bool relative;  ///< true: [lower, upper] times the rig file's value
  std::string_view what;
};

/// The parameters of issue 23's list with their default intervals (wide: the data sheet's
/// value may be off by a factor; a key not listed here can still be freed with explicit
/// bounds, `--free KEY=LO:HI`).
inline constexpr std::array<IdentifiableParameter, 17> kIdentifiableParameters{{
    {"plant.valve.max_spool_travel_m", 0.2, 5.0, true,
     "valve flow gain (K_v is proportional to the spool travel at full command)"},
    {"plant.valve.discharge_coefficient", 0.05, 1.0, false, "valve flow gain (C_d)"},
    {"plant.valve.area_gradient_m", 0.2, 5.0, true, "valve flow gain (area gradient w)"},
    {"plant.valve.natural_frequency_rad_per_s", 20.0, 5000.0, false, "spool natural frequency"},
    {"plant.valve.damping_ratio", 0.1, 3.0, false, "spool damping ratio"},
    {"latency_periods", 0.0, 5.0, false, "I/O latency"},
    {"plant.fluid.bulk_modulus_Pa", 1.0e8, 3.0e9, false, "effective bulk modulus"},
    {"plant.cylinder.total_volume_m3", 0.5, 2.0, true, "oil volume of both chambers (dead volume)"},
    {"plant.cylinder.internal_leakage_m3_per_s_Pa", 0.0, 1.0e-10, false, "internal leakage"},
    {"plant.cylinder.external_leakage_m3_per_s_Pa", 0.0, 1.0e-11, false, "external leakage"},
    {"plant.load.viscous_damping_N_s_per_m", 0.0, 1.0e6, false, "viscous friction"},
    {"plant.load.coulomb_friction_N", 0.0, 1.0e4, false, "Coulomb friction"},
    {"plant.load.static_friction_N", 0.0, 1.0e4, false, "static (Stribeck) friction"},
    {"plant.load.mass_kg", 0.25, 4.0, true, "moving mass"},
    {"plant.load.stiffness_N_per_m", 0.0, 1.0e8, false, "load stiffness"},
    {"sensors.pressure1.offset", -1.0e6, 1.0e6, false, "pressure sensor 1 offset"},
    {"sensors.pressure2.offset", -1.0e6, 1.0e6, false, "pressure sensor 2 offset"},
}};

/// The row of kIdentifiableParameters for `key`, or nullptr.
[[nodiscard]] const IdentifiableParameter* identifiable_parameter(std::string_view key) noexcept;

struct IdentifySpec {
  ReplayMode replay = ReplayMode::kClosedLoop;
  PressureDatum pressure_datum = PressureDatum::kGauge;
  double atmospheric_pressure_Pa = 101325.0;
  /// The experiment's length in the log, from its first row; 0: the whole log. A log shorter
  /// than a stated length is refused.
  double duration_s = 0.0;
  /// Length of each shooting segment of the fit (docs/identification.md, "Formulation").
  double segment_s = 0.1;
  /// The most log time the fit uses: a longer log is fitted on segments spread evenly over it.
  double max_fitted_s = 120.0;
  IdentifyColumns columns;
  IdentifyUnits units;
  std::vector<FreeParameterSpec> free;
};

struct Scenario;

/// A free parameter with its interval settled: the spec's bounds, or the default interval of
/// kIdentifiableParameters (relative ones times the rig file's value), and the start value
/// (the rig file's).
struct ResolvedFreeParameter {
  std::string key;
  std::string unit;
  double lower = 0.0;
  double upper = 0.0;
  double start = 0.0;
  Bounds admissible;  ///< the values the key may take at all (its Describe<> bounds)
};

/// Throws std::invalid_argument saying what is wrong: an unknown key (with the valid ones), a
/// key without bounds that has no default interval, lower >= upper, an interval outside the
/// key's admissible values, or a rig file value outside the interval. The latency's start is
/// the sensor channels' delay, which must then be the same on all three.
[[nodiscard]] ResolvedFreeParameter resolve_free_parameter(const Scenario& scenario,
                                                           const FreeParameterSpec& spec);

/// The [identify] table's rules beyond each field's bounds (keys "identify.free.<key>", ...);
/// sim::validate calls it for a scenario that has the table.
[[nodiscard]] std::vector<FieldError> validate_identify(const Scenario& scenario);

/// Sets the I/O latency of `scenario`'s sensors (every channel) to `periods` control periods:
/// the whole ones as delay_samples, the fraction of one as delay_s. Throws
/// std::invalid_argument for a value outside the channels' bounds.
void set_latency_periods(Scenario& scenario, double periods);
/// The sensors' common delay in periods, delay_samples + delay_s / T (throws
/// std::invalid_argument when the channels differ).
[[nodiscard]] double latency_periods(const Scenario& scenario);

}  // namespace hydrosteer::sim

namespace hydrosteer {

template <>
struct Describe<sim::IdentifyColumns> {
  using S = sim::IdentifyColumns;
  static constexpr std::string_view section = "identify.columns";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(time, TextRule::kNonEmpty,
                       "Header of the time column (uniform steps of the control period)."),
      HYDROSTEER_FIELD(reference, TextRule::kAny,
                       "Header of the position reference column (closed-loop replay and tracking "
                       "error)."),
      HYDROSTEER_FIELD(command, TextRule::kNonEmpty,
                       "Header of the valve command column (the voltage written to the valve)."),
      HYDROSTEER_FIELD(position, TextRule::kNonEmpty,
                       "Header of the measured piston position column."),
      HYDROSTEER_FIELD(pressure1, TextRule::kAny,
                       "Header of the measured chamber 1 pressure column; empty: not logged."),
      HYDROSTEER_FIELD(pressure2, TextRule::kAny,
                       "Header of the measured chamber 2 pressure column; empty: not logged."),
  };
};

template <>
struct Describe<sim::IdentifyUnits> {
  using S = sim::IdentifyUnits;
  static constexpr std::string_view section = "identify.units";
  static constexpr std::array<std::string_view, 3> kLengthNames{"m", "mm", "um"};
  static constexpr std::array<std::string_view, 5> kPressureNames{"Pa", "kPa", "MPa", "bar",
                                                                  "psi"};
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(time, {"s", "ms"}, "Unit of the time column."),
      HYDROSTEER_FIELD(reference, kLengthNames, "Unit of the reference column."),
      HYDROSTEER_FIELD(command, {"V", "mV"}, "Unit of the command column."),
      HYDROSTEER_FIELD(position, kLengthNames, "Unit of the position column."),
      HYDROSTEER_FIELD(pressure1, kPressureNames, "Unit of the chamber 1 pressure column."),
      HYDROSTEER_FIELD(pressure2, kPressureNames, "Unit of the chamber 2 pressure column."),
  };
};

template <>
struct Describe<sim::IdentifySpec> {
  using S = sim::IdentifySpec;
  static constexpr std::string_view section = "identify";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(atmospheric_pressure_Pa, "Pa", {5.0e4, 1.2e5},
                       "Subtracted from absolute pressures (pressure_datum = 'absolute') to give "
                       "the model's gauge pressures."),
      HYDROSTEER_FIELD(duration_s, "s", {0.0, 1.0e6},
                       "The experiment's length in the log from its first row; 0: the whole log. "
                       "A log shorter than a stated length is refused."),
      HYDROSTEER_FIELD(segment_s, "s", {0.0, 10.0, true, false},
                       "Length of each shooting segment of the fit: each starts from its own "
                       "estimated state (docs/identification.md)."),
      HYDROSTEER_FIELD(max_fitted_s, "s", {0.0, 1.0e5, true, false},
                       "The most log time the fit uses; a longer log is fitted on segments spread "
                       "evenly over it (memory and run time stay bounded)."),
      HYDROSTEER_FIELD(replay, {"closed_loop", "open_loop"},
                       "How the log's experiment is replayed by validate and the fit figure: "
                       "'closed_loop' (the scenario's [controller] on the log's reference column) "
                       "or 'open_loop' (the log's command column drives the valve)."),
      HYDROSTEER_FIELD(pressure_datum, {"gauge", "absolute"},
                       "What the log's pressures are measured against: 'gauge' (as the model) or "
                       "'absolute' (atmospheric_pressure_Pa is subtracted)."),
  };
};

}  // namespace hydrosteer
