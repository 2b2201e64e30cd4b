#include "hydrosteer/io/experiment_log.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

namespace {

constexpr double kRelativeTimeTolerance = 1.0e-6;

struct Column {
  const std::string* name;
  std::vector<double>* into;
  double factor;
  double shift;        ///< subtracted after scaling (absolute -> gauge pressure)
  std::string_view key;  ///< [identify.columns] key
};

/// The median of a copy of `values`.
double median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

sim::ExperimentLog read_experiment_log(const std::filesystem::path& file, const sim::Scenario& rig,
                                       double memory_budget_bytes, double derived_bytes_per_row,
                                       std::string derived) {
  const sim::IdentifySpec& spec = *rig.identify;
  const std::string name = file.string();
  sim::ExperimentLog log;
  log.sample_period_s = rig.simulation.control_period_s;
  const double atmosphere =
      spec.pressure_datum == sim::PressureDatum::kAbsolute ? spec.atmospheric_pressure_Pa : 0.0;
  const auto& c = spec.columns;
  const auto& u = spec.units;
  std::vector<Column> columns{
      {&c.command, &log.command_V, sim::si_factor(u.command), 0.0, "command"},
      {&c.position, &log.position_m, sim::si_factor(u.position), 0.0, "position"}};
  if (!c.reference.empty()) {
    columns.push_back({&c.reference, &log.reference_m, sim::si_factor(u.reference), 0.0, "reference"});
  }
  if (!c.pressure1.empty() && !c.pressure2.empty()) {
    columns.push_back({&c.pressure1, &log.pressure1_Pa, sim::si_factor(u.pressure1), atmosphere, "pressure1"});
    columns.push_back({&c.pressure2, &log.pressure2_Pa, sim::si_factor(u.pressure2), atmosphere, "pressure2"});
  }
  CsvReadOptions options;
  options.time_column = c.time;
  for (const auto& column : columns) options.columns.push_back(*column.name);
  options.max_bytes = memory_budget_bytes;
  options.derived_bytes_per_row = derived_bytes_per_row;
  options.derived = std::move(derived);
  CsvTable table = read_csv(file, options);

  // --- time: uniform steps of the rig's control period ----------------------------------------
  const std::vector<double>& time_raw = *table.find(c.time);
  const double time_factor = sim::si_factor(u.time);
  const double t0 = time_raw.front() * time_factor;
  log.start_s = t0;
  const double period = log.sample_period_s;
  const std::size_t rows = time_raw.size();
  for (std::size_t i = 1; i < rows; ++i) {
    const double t = time_raw[i] * time_factor;
    const double expected = t0 + static_cast<double>(i) * period;
    if (std::abs(t - expected) > kRelativeTimeTolerance * period) {
      const double step = t - time_raw[i - 1] * time_factor;
      throw InputError(
          {name, table.row_lines[i]}, c.time,
          fmt::format("irregular time: {:.9g} s follows {:.9g} s (a step of {:.6g} s); the log "
                      "must hold one row every control period, simulation.control_period_s = "
                      "{:g} s, without gaps (row {} should be at {:.9g} s)",
                      t, time_raw[i - 1] * time_factor, step, period, i, expected));
    }
  }

  // --- length: the experiment's, or the whole log -----------------------------------------------
  std::size_t used = rows;
  const double span = static_cast<double>(rows - 1) * period;
  if (spec.duration_s > 0.0) {
    if (span < spec.duration_s * (1.0 - kRelativeTimeTolerance)) {
      throw InputError({name, table.last_line}, c.time,
                       fmt::format("the log covers {:g} s ({} rows), shorter than its experiment "
                                   "(identify.duration_s = {:g} s): was the run cut short?",
                                   span, rows, spec.duration_s));
    }
    used = static_cast<std::size_t>(std::llround(spec.duration_s / period)) + 1;
  }
  for (const auto& column : columns) {
    std::vector<double>& values = table.columns[static_cast<std::size_t>(
        table.find(*column.name) - table.columns.data())];
    values.resize(used);
    for (double& v : values) v = v * column.factor - column.shift;
    *column.into = std::move(values);
  }

  // --- what the values can be -------------------------------------------------------------------
  const auto line_of = [&](std::size_t i) { return table.row_lines[i]; };
  // Beyond the stroke by more than a tenth: not a piston on its end stop but another unit.
  const double half_stroke = 0.5 * rig.plant.cylinder.stroke_m;
  for (std::size_t i = 0; i < used; ++i) {
    if (std::abs(log.position_m[i]) > 1.1 * half_stroke) {
      throw InputError(
          {name, line_of(i)}, c.position,
          fmt::format("position {:g} m lies far beyond the stroke (+-{:g} m, plant.cylinder.stroke_m "
                      "= {:g} m): is the column's unit right ([identify.units] position = '{}')?",
                      log.position_m[i], half_stroke, rig.plant.cylinder.stroke_m,
                      Describe<sim::IdentifyUnits>::kLengthNames[static_cast<std::size_t>(u.position)]));
    }
  }
  if (log.has_pressures()) {
    const auto& fluid = rig.plant.fluid;
    const double span_Pa = fluid.supply_pressure_Pa - fluid.return_pressure_Pa;
    for (const auto& column : columns) {
      if (column.into != &log.pressure1_Pa && column.into != &log.pressure2_Pa) continue;
      const auto& values = *column.into;
      const auto unit = column.into == &log.pressure1_Pa ? u.pressure1 : u.pressure2;
      const std::string_view unit_name =
          Describe<sim::IdentifyUnits>::kPressureNames[static_cast<std::size_t>(unit)];
      // A chamber of a working rig sits at a good part of the supply (about half, for a
      // critically centred valve); a median below 2 % of it is a column in another unit.
      const double typical = median(values);
      const double lowest_typical = fluid.return_pressure_Pa + 0.02 * span_Pa;
      const double floor = fluid.cavitation_pressure_Pa - 0.1e6;
      const double ceiling = fluid.supply_pressure_Pa + 0.5 * span_Pa;
      const auto [low, high] = std::minmax_element(values.begin(), values.end());
      std::size_t at = 0;  // the row shown: the first out of range, else the first row
      bool bad = typical < lowest_typical;
      for (std::size_t i = 0; i < values.size() && !bad; ++i) {
        if (values[i] < floor || values[i] > ceiling) {
          bad = true;
          at = i;
        }
      }
      if (bad) {
        throw InputError(
            {name, line_of(at)}, *column.name,
            fmt::format("these pressures cannot be the rig's: median {:g} Pa, range [{:g}, {:g}] "
                        "Pa (gauge, read as '{}'{}), where the supply is {:g} Pa "
                        "(plant.fluid.supply_pressure_Pa); a chamber's pressures lie within "
                        "[{:g}, {:g}] Pa with a median above {:g} Pa: is the column's unit "
                        "right ([identify.units] {} = '{}'; 'Pa', 'kPa', 'MPa', 'bar' and 'psi' "
                        "are known)?",
                        typical, *low, *high, unit_name,
                        atmosphere > 0.0 ? ", absolute minus the atmosphere" : "",
                        fluid.supply_pressure_Pa, floor, ceiling, lowest_typical, column.key,
                        unit_name));
      }
    }
  }
  const double limit = std::min({rig.actuator.max_voltage_V, -rig.actuator.min_voltage_V,
                                 rig.plant.valve.max_control_voltage_V});
  std::size_t saturated = 0;
  for (const double v : log.command_V) saturated += std::abs(v) >= 0.999 * limit ? 1 : 0;
  const double fraction = static_cast<double>(saturated) / static_cast<double>(used);
  if (fraction > kMaxSaturatedFraction) {
    throw InputError(
        {name, table.header_line}, c.command,
        fmt::format("the command is at its limit (+-{:g} V) in {:.0f} % of the rows, more than "
                    "{:.0f} %: at full opening the valve's flow gain and dynamics are hidden; "
                    "record a log with a smaller excitation (hydrosteer excite)",
                    limit, 100.0 * fraction, 100.0 * kMaxSaturatedFraction));
  }
  return log;
}

}  // namespace hydrosteer::io
