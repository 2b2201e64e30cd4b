#include "hydrosteer/io/scenario_toml.hpp"

#include <cmath>
#include <sstream>

#include "hydrosteer/sim/scenario.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

template <class S>
toml::table to_table(const S& object) {
  toml::table out;
  const auto put = [&](const auto& row) {
    using R = std::decay_t<decltype(row)>;
    const auto& value = object.*(row.member);
    const std::string key(row.key);
    if constexpr (requires { row.names; }) {
      out.insert_or_assign(key, std::string(row.names[static_cast<std::size_t>(value)]));
    } else if constexpr (std::is_same_v<R, FieldInfo<S>>) {
      if (std::isfinite(value)) out.insert_or_assign(key, value);
    } else if constexpr (std::is_same_v<R, BoolFieldInfo<S>> ||
                         std::is_same_v<R, StringFieldInfo<S>>) {
      out.insert_or_assign(key, value);
    } else {  // integer rows (seeds are below 2^63 by their bounds)
      out.insert_or_assign(key, static_cast<std::int64_t>(value));
    }
  };
  detail::for_each_table<S>([&](const auto& rows) { detail::for_each_row(rows, put); });
  return out;
}

template <class Variant>
toml::table variant_table(const Variant& variant, std::string_view selector) {
  return std::visit(
      [&](const auto& alt) {
        toml::table out = to_table(alt);
        out.insert_or_assign(std::string(selector),
                             std::string(variant_name<std::decay_t<decltype(alt)>>()));
        return out;
      },
      variant);
}

toml::table plant_table(const model::PlantParameters& p) {
  toml::table plant;
  plant.insert_or_assign("fluid", to_table(p.fluid));
  plant.insert_or_assign("cylinder", to_table(p.cylinder));
  plant.insert_or_assign("load", to_table(p.load));
  plant.insert_or_assign("valve", to_table(p.valve));
  return plant;
}

}  // namespace

std::string scenario_to_toml(const sim::Scenario& s) {
  toml::table root;
  root.insert_or_assign("scenario", to_table(s));
  root.insert_or_assign("plant", plant_table(s.plant));
  toml::table sensors = to_table(s.sensors);
  sensors.insert_or_assign("position", to_table(s.sensors.position));
  sensors.insert_or_assign("pressure1", to_table(s.sensors.pressure1));
  sensors.insert_or_assign("pressure2", to_table(s.sensors.pressure2));
  root.insert_or_assign("sensors", std::move(sensors));
  root.insert_or_assign("actuator", to_table(s.actuator));
  root.insert_or_assign("simulation", to_table(s.simulation));
  root.insert_or_assign("reference", variant_table(s.reference, "kind"));
  toml::table disturbance = variant_table(s.disturbance.profile, "kind");
  for (auto&& [key, node] : to_table(s.disturbance)) disturbance.insert_or_assign(key, node);
  root.insert_or_assign("disturbance", std::move(disturbance));
  if (s.open_loop) {
    root.insert_or_assign("open_loop", variant_table(s.open_loop_input.voltage, "kind"));
  } else {
    toml::table controller = variant_table(s.controller, "type");
    if (s.design_plant) controller.insert_or_assign("design_plant", plant_table(*s.design_plant));
    root.insert_or_assign("controller", std::move(controller));
  }
  std::ostringstream text;
  text << root << "\n";
  return text.str();
}

}  // namespace hydrosteer::io
