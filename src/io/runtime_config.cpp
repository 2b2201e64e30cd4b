#include "hydrosteer/io/runtime_config.hpp"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "field_reader.hpp"
#include "describe_json.hpp"
#include "runtime_tables.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

using detail::LoadContext;

const toml::table* sub_table(const toml::table& root, std::string_view name, const LoadContext& ctx,
                             const std::string& path) {
  const toml::node* node = root.get(name);
  if (node == nullptr) return nullptr;
  const auto* table = node->as_table();
  if (table == nullptr) {
    ctx.fail(ctx.position(*node), path,
             fmt::format("expected a table ([{}]), got {}", path, detail::type_name(*node)));
  }
  return table;
}

rt::FaultSpec load_fault(const toml::table& table, const std::string& name, LoadContext& ctx) {
  const std::string prefix = "faults." + name;
  rt::FaultSpec spec;
  spec.name = name;
  if (table.get("kind") == nullptr) {
    ctx.fail_at(prefix, fmt::format("each fault needs kind = one of: {}",
                                    detail::join(variant_names<rt::FaultKind>())));
  }
  const auto common = detail::keys_of<rt::FaultSpec>();
  detail::load_variant(table, spec.kind, ctx, prefix, "kind", common);
  detail::load_table(table, spec, ctx, prefix, {}, false);
  return spec;
}

}  // namespace

RuntimeConfig detail::load_runtime_tables(const toml::table& root, LoadContext& ctx,
                                          const sim::Scenario& scenario) {
  RuntimeConfig config;
  config.scenario = scenario;
  if (const auto* t = sub_table(root, "runtime", ctx, "runtime")) {
    load_table(*t, config.runtime, ctx, "runtime");
  }
  // The margin's default scales with the plant; a stated margin is the user's, checked below.
  config.supervisor.envelope_margin_m =
      rt::default_envelope_margin_m(scenario.plant.cylinder.stroke_m);
  if (const auto* t = sub_table(root, "supervisor", ctx, "supervisor")) {
    load_table(*t, config.supervisor, ctx, "supervisor");
  }
  if (const auto* t = sub_table(root, "faults", ctx, "faults")) {
    for (const auto& [key, node] : *t) {
      const std::string name(key.str());
      const std::string path = "faults." + name;
      ctx.remember(path, ctx.position(key));
      const auto* entry = node.as_table();
      if (entry == nullptr) {
        ctx.fail(ctx.position(key), path,
                 fmt::format("each fault is a named table, e.g. [faults.{}] with kind = ...", name));
      }
      config.faults.push_back(load_fault(*entry, name, ctx));
    }
    if (config.faults.size() > rt::kMaxFaults) {
      ctx.fail_at("faults", fmt::format("at most {} faults", rt::kMaxFaults));
    }
  }
  const double half_stroke = 0.5 * scenario.plant.cylinder.stroke_m;
  if (!(config.supervisor.envelope_margin_m < half_stroke)) {
    ctx.fail_at("supervisor.envelope_margin_m",
                fmt::format("must be smaller than half the stroke ({:g} m)", half_stroke));
  }
  return config;
}

RuntimeConfig parse_runtime_config(std::string_view toml_text, const std::string& source_name) {
  detail::LoadContext ctx(source_name);
  const toml::table root = detail::parse_toml(toml_text, source_name);
  sim::LoadedInputs inputs;
  const sim::Scenario scenario = detail::load_scenario_document(root, ctx, ".", inputs);
  RuntimeConfig config = detail::load_runtime_tables(root, ctx, scenario);
  config.inputs = std::move(inputs);
  return config;
}

RuntimeConfig load_runtime_config(const std::string& file_or_name,
                                  const std::vector<ScenarioOverride>& overrides) {
  std::error_code ec;
  if (overrides.empty() && file_or_name != kStdinScenario &&
      !std::filesystem::exists(file_or_name, ec)) {
    RuntimeConfig config;
    // A built-in name, or the missing-file error.
    config.scenario = resolve_scenario(file_or_name, &config.inputs);
    config.supervisor.envelope_margin_m =
        rt::default_envelope_margin_m(config.scenario.plant.cylinder.stroke_m);
    return config;
  }
  detail::ScenarioDocument doc = detail::read_scenario_document(file_or_name, overrides);
  detail::LoadContext ctx(doc.source);
  sim::LoadedInputs inputs;
  const sim::Scenario scenario = detail::load_scenario_document(doc.root, ctx, doc.base_dir, inputs);
  RuntimeConfig config = detail::load_runtime_tables(doc.root, ctx, scenario);
  config.inputs = std::move(inputs);
  return config;
}

rt::FaultSpec parse_fault_option(const std::string& option, const std::string& name) {
  // KIND[:key=value,...] becomes the TOML table [faults.NAME] and goes through the same loader.
  const auto colon = option.find(':');
  const std::string kind = option.substr(0, colon);
  std::string toml_text = fmt::format("kind = \"{}\"\n", kind);
  if (colon != std::string::npos) {
    std::stringstream pairs(option.substr(colon + 1));
    std::string pair;
    while (std::getline(pairs, pair, ',')) {
      const auto eq = pair.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw InputError({"--fault"}, "",
                         fmt::format("'{}': expected KIND[:key=value,...], e.g. "
                                     "sensor_nan:channel=position,start_s=2", option));
      }
      const std::string key = pair.substr(0, eq);
      const std::string value = pair.substr(eq + 1);
      char* end = nullptr;
      (void)std::strtod(value.c_str(), &end);
      const bool numeric = !value.empty() && end != nullptr && *end == '\0';
      toml_text += numeric ? fmt::format("{} = {}\n", key, value)
                           : fmt::format("{} = \"{}\"\n", key, value);
    }
  }
  const std::string source = "--fault " + option;
  detail::LoadContext ctx(source);
  toml::table table;
  try {
    table = toml::parse(std::string_view(toml_text), std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw InputError({"--fault"}, "", fmt::format("'{}': {}", option, e.description()));
  }
  return load_fault(table, name, ctx);
}

namespace {

/// Assigns `input` to [runtime]'s `key` through its row, or throws naming `option`. Only the
/// rows that `accepts` (integer rows for a number, choice rows for a word) can take it.
template <class Accepts>
void set_through_row(Accepts accepts, RuntimeSettings& settings, std::string_view key,
                     const detail::InputValue& input, std::string_view option) {
  std::string problem = "unknown key";
  RuntimeSettings changed = settings;
  for_each_field<RuntimeSettings>([&](const auto& row) {
    if constexpr (decltype(accepts(row))::value) {
      if (row.key == key) problem = detail::assign(row, input, changed);
    }
  });
  if (!problem.empty()) {
    throw InputError({std::string(option)}, fmt::format("runtime.{}", key), problem);
  }
  settings = changed;
}

/// Row kinds, as compile-time answers for set_through_row.
constexpr auto kIntegerRows = [](const auto& row) {
  return std::bool_constant<requires { row.lower; }>{};
};
constexpr auto kChoiceRows = [](const auto& row) {
  return std::bool_constant<requires { row.names; }>{};
};

}  // namespace

void set_runtime_option(RuntimeSettings& settings, std::string_view key, std::int64_t value,
                        std::string_view option) {
  detail::InputValue input;
  input.kind = detail::InputValue::Kind::kInteger;
  input.integer = value;
  input.number = static_cast<double>(value);
  input.type_name = "an integer";
  set_through_row(kIntegerRows, settings, key, input, option);
}

void set_runtime_option(RuntimeSettings& settings, std::string_view key, std::string_view value,
                        std::string_view option) {
  detail::InputValue input;
  input.kind = detail::InputValue::Kind::kString;
  input.text = value;
  input.type_name = "a string";
  set_through_row(kChoiceRows, settings, key, input, option);
}

std::string runtime_settings_json(const RuntimeConfig& config) {
  using nlohmann::json;
  json doc;
  doc["runtime"] = detail::to_json(config.runtime);
  doc["supervisor"] = detail::to_json(config.supervisor);
  json faults = json::object();
  for (const auto& f : config.faults) {
    json entry = std::visit([](const auto& kind) { return detail::to_json(kind); }, f.kind);
    entry["kind"] = std::string(rt::fault_kind_name(f.kind));
    entry["start_s"] = f.start_s;
    entry["duration_s"] = f.duration_s;
    faults[f.name] = entry;
  }
  doc["faults"] = faults;
  return doc.dump();
}

}  // namespace hydrosteer::io
