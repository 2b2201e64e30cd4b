#include "hydrosteer/io/config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/model/parameters.hpp"
#include "runtime_tables.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

using detail::LoadContext;

// Top-level tables of a scenario file, in the order docs/configuration.md presents them. The
// runtime's tables ([runtime], [supervisor], [faults.NAME]) are validated here too, so one file
// drives both `simulate` (which ignores them) and `run`.
const std::vector<std::string_view> kSections{"scenario", "plant",     "sensors",
                                              "actuator", "simulation", "reference",
                                              "disturbance", "controller", "open_loop",
                                              "runtime", "supervisor", "faults"};
const std::vector<std::string_view> kPlantSections{"fluid", "cylinder", "load", "valve"};
const std::vector<std::string_view> kChannels{"position", "pressure1", "pressure2"};

const toml::table& require_table(const toml::node& node, const LoadContext& ctx,
                                 const std::string& path) {
  const auto* table = node.as_table();
  if (table == nullptr) {
    ctx.fail(ctx.position(node), path,
             fmt::format("expected a table ([{}]), got {}", path, detail::type_name(node)));
  }
  return *table;
}

/// Fails on any key of `table` that is not in `valid` (tables holding only sub-tables).
void reject_unknown(const toml::table& table, const std::vector<std::string_view>& valid,
                    const LoadContext& ctx, std::string_view prefix, std::string_view what) {
  for (const auto& [key, node] : table) {
    bool known = false;
    for (const auto v : valid) known = known || v == key.str();
    if (!known) {
      ctx.fail(ctx.position(key), detail::join_path(prefix, key.str()),
               detail::unknown_key_message(key.str(), valid, what));
    }
  }
}

/// A plant description ([plant] or [controller.design_plant]); keys not given keep their value.
void load_plant(const toml::table& table, model::PlantParameters& plant, LoadContext& ctx,
                const std::string& prefix) {
  reject_unknown(table, kPlantSections, ctx, prefix, "table");
  const auto sub = [&](std::string_view name, auto& out) {
    if (const toml::node* node = table.get(name)) {
      const std::string path = prefix + "." + std::string(name);
      ctx.remember(path, ctx.position(*node));
      detail::load_table(require_table(*node, ctx, path), out, ctx, path);
    }
  };
  sub("fluid", plant.fluid);
  sub("cylinder", plant.cylinder);
  sub("load", plant.load);
  sub("valve", plant.valve);
}

void load_sensors(const toml::table& table, sim::SensorParameters& sensors, LoadContext& ctx) {
  detail::load_table(table, sensors, ctx, "sensors", kChannels);
  sim::ChannelParameters* channels[] = {&sensors.position, &sensors.pressure1,
                                        &sensors.pressure2};
  for (std::size_t i = 0; i < kChannels.size(); ++i) {
    if (const toml::node* node = table.get(kChannels[i])) {
      const std::string path = "sensors." + std::string(kChannels[i]);
      ctx.remember(path, ctx.position(*node));
      detail::load_table(require_table(*node, ctx, path), *channels[i], ctx, path);
    }
  }
}

/// Relative CSV paths are relative to the config file; the file must be readable and hold the
/// column (checked now, so a bad CSV is an input error before any output exists).
/// The profile must cover `required_span_s` (the run, or the disturbance window within it).
template <class Spec, class Samples>
void resolve_csv(Spec& spec, const std::filesystem::path& base_dir, const LoadContext& ctx,
                 const std::string& prefix, double required_span_s, std::string_view span_key,
                 std::optional<Samples>& loaded) {
  if (spec.path.empty()) {
    ctx.fail_at(prefix + ".path", "kind = \"csv\" needs path = \"FILE.csv\" (relative to this "
                                  "file) and column = \"HEADER NAME\"");
  }
  std::filesystem::path path(spec.path);
  if (path.is_relative()) path = base_dir / path;
  spec.path = path.lexically_normal().string();
  try {
    loaded.emplace(Samples{0.0, spec.sample_period_s,
                           read_csv_profile(spec.path, spec.column, spec.sample_period_s,
                                            required_span_s, prefix + ".sample_period_s",
                                            span_key)});
  } catch (const InputError& e) {
    ctx.fail(ctx.locate(prefix + ".path"), prefix + ".path", e.what());
  }
}

void resolve_reference_csv(sim::ReferenceSpec& spec, const std::filesystem::path& base_dir,
                           const LoadContext& ctx, const std::string& prefix,
                           double duration_s, std::optional<sim::SampledReference>& loaded) {
  if (auto* csv = std::get_if<sim::CsvReferenceSpec>(&spec)) {
    resolve_csv(*csv, base_dir, ctx, prefix, duration_s, "simulation.duration_s", loaded);
  }
}

sim::Scenario load_document(const toml::table& root, LoadContext& ctx,
                            const std::filesystem::path& base_dir, sim::LoadedInputs& inputs) {
  sim::Scenario scenario;
  reject_unknown(root, kSections, ctx, "", "table");
  for (const auto& [key, node] : root) {
    ctx.remember(std::string(key.str()), ctx.position(key));
    (void)require_table(node, ctx, std::string(key.str()));
  }
  const auto section = [&](std::string_view name) -> const toml::table* {
    const toml::node* node = root.get(name);
    return node == nullptr ? nullptr : node->as_table();
  };
  if (const auto* t = section("scenario")) detail::load_table(*t, scenario, ctx, "scenario");
  if (const auto* t = section("plant")) load_plant(*t, scenario.plant, ctx, "plant");
  if (const auto* t = section("sensors")) load_sensors(*t, scenario.sensors, ctx);
  if (const auto* t = section("actuator")) detail::load_table(*t, scenario.actuator, ctx, "actuator");
  if (const auto* t = section("simulation")) {
    detail::load_table(*t, scenario.simulation, ctx, "simulation");
  }
  if (const auto* t = section("reference")) {
    detail::load_variant(*t, scenario.reference, ctx, "reference", "kind");
    resolve_reference_csv(scenario.reference, base_dir, ctx, "reference",
                          scenario.simulation.duration_s, inputs.reference);
  }
  if (const auto* t = section("disturbance")) {
    const auto window_keys = detail::keys_of<sim::DisturbanceSpec>();
    detail::load_variant(*t, scenario.disturbance.profile, ctx, "disturbance", "kind", window_keys);
    detail::load_table(*t, scenario.disturbance, ctx, "disturbance", {}, false);
    if (auto* csv = std::get_if<sim::CsvForceSpec>(&scenario.disturbance.profile)) {
      // The force acts on [on_s, off_s) within the run: the samples must reach its end.
      const bool window_ends_first = scenario.disturbance.off_s < scenario.simulation.duration_s;
      resolve_csv(*csv, base_dir, ctx, "disturbance",
                  window_ends_first ? scenario.disturbance.off_s : scenario.simulation.duration_s,
                  window_ends_first ? "disturbance.off_s" : "simulation.duration_s", inputs.force);
    }
  }
  const auto* controller = section("controller");
  const auto* open_loop = section("open_loop");
  if (controller != nullptr && open_loop != nullptr) {
    ctx.fail_at("open_loop",
                "a scenario has either [controller] (closed loop) or [open_loop] (a voltage "
                "profile), not both");
  }
  if (controller != nullptr) {
    detail::load_variant(*controller, scenario.controller, ctx, "controller", "type",
                         {"design_plant"});
    if (const toml::node* node = controller->get("design_plant")) {
      // A full plant description whose omitted keys take the [plant] values.
      const std::string path = "controller.design_plant";
      ctx.remember(path, ctx.position(*node));
      model::PlantParameters design = scenario.plant;
      load_plant(require_table(*node, ctx, path), design, ctx, path);
      scenario.design_plant = design;
    }
  }
  if (open_loop != nullptr) {
    scenario.open_loop = true;
    detail::load_variant(*open_loop, scenario.open_loop_input.voltage, ctx, "open_loop", "kind");
    resolve_reference_csv(scenario.open_loop_input.voltage, base_dir, ctx, "open_loop",
                          scenario.simulation.duration_s, inputs.open_loop_voltage);
  }
  const auto errors = sim::validate(scenario);
  if (!errors.empty()) {
    std::string message = errors.front().message;
    if (errors.size() > 1) message += fmt::format(" (and {} more)", errors.size() - 1);
    ctx.fail_at(errors.front().key, message);
  }
  (void)detail::load_runtime_tables(root, ctx, scenario);
  return scenario;
}

}  // namespace

sim::Scenario detail::load_scenario_document(const toml::table& root, LoadContext& ctx,
                                             const std::filesystem::path& base_dir,
                                             sim::LoadedInputs& inputs) {
  return load_document(root, ctx, base_dir, inputs);
}

sim::Scenario parse_scenario(std::string_view toml_text, const std::string& source_name,
                             const std::filesystem::path& base_dir, sim::LoadedInputs* inputs,
                             KeyPositions* positions) {
  require_text(toml_text, source_name, "scenario file");
  LoadContext ctx(source_name);
  const toml::table root = detail::parse_toml(toml_text, source_name);
  sim::LoadedInputs loaded;
  sim::Scenario scenario = load_document(root, ctx, base_dir, loaded);
  if (inputs != nullptr) *inputs = std::move(loaded);
  if (positions != nullptr) *positions = ctx.positions();
  return scenario;
}

sim::Scenario load_scenario(const std::filesystem::path& file, sim::LoadedInputs* inputs,
                            KeyPositions* positions) {
  const std::string name = file.string();
  const std::string text = read_text_file(file, "scenario file", kMaxScenarioFileBytes);
  return parse_scenario(text, name, file.parent_path().empty() ? "." : file.parent_path(),
                        inputs, positions);
}

std::vector<std::string_view> builtin_scenario_names() { return {"nominal", "open_loop"}; }

sim::Scenario builtin_scenario(std::string_view name) {
  sim::Scenario scenario;
  if (name == "nominal") {
    scenario.description =
        "The paper's rig (Ji & Liu 2021, Table 1 as corrected) with every built-in default: "
        "proportional controller tracking a 20 mm, 1 Hz sine for 6 s.";
    return scenario;
  }
  if (name == "open_loop") {
    scenario.name = "open_loop";
    scenario.description =
        "System identification: a 1 V, 1 Hz sine voltage into the valve, no controller.";
    scenario.open_loop = true;
    scenario.open_loop_input.voltage = sim::SineReference{1.0, 1.0, 0.0, 0.0};
    return scenario;
  }
  std::string message = fmt::format("'{}' is neither a file nor a built-in scenario", name);
  const auto names = builtin_scenario_names();
  if (const auto near = detail::closest(name, names); !near.empty()) {
    message += fmt::format("; did you mean '{}'?", near);
  }
  throw InputError({}, "", message + " built-in scenarios: " + detail::join(names));
}

sim::Scenario resolve_scenario(const std::string& file_or_name, sim::LoadedInputs* inputs,
                               KeyPositions* positions) {
  std::error_code ec;
  const bool looks_like_path = file_or_name.find('/') != std::string::npos ||
                               file_or_name.find(".toml") != std::string::npos;
  if (std::filesystem::exists(file_or_name, ec) || looks_like_path) {
    return load_scenario(file_or_name, inputs, positions);  // (reports a missing file)
  }
  sim::Scenario scenario = builtin_scenario(file_or_name);
  if (positions != nullptr) *positions = KeyPositions(file_or_name);
  return scenario;
}

std::vector<std::string_view> controller_type_names() {
  return detail::alternative_names<control::ControllerConfig>();
}

void override_controller(sim::Scenario& scenario, std::string_view type_name) {
  bool matched = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto try_one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
      using Alt = std::variant_alternative_t<K, control::ControllerConfig>;
      if (matched || variant_name<Alt>() != type_name) return;
      matched = true;
      scenario.controller = Alt{};
    };
    (try_one(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<control::ControllerConfig>>{});
  if (!matched) {
    const auto names = controller_type_names();
    std::string message = fmt::format("unknown controller '{}'", type_name);
    if (const auto near = detail::closest(type_name, names); !near.empty()) {
      message += fmt::format("; did you mean '{}'?", near);
    }
    throw InputError({"--controller"}, "", message + " valid: " + detail::join(names));
  }
  scenario.open_loop = false;
}

}  // namespace hydrosteer::io
