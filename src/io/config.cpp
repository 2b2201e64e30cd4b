#include "hydrosteer/io/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/scenario_tables.hpp"
#include "hydrosteer/model/parameters.hpp"
#include "identify_table.hpp"
#include "runtime_tables.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

using detail::LoadContext;

// The runtime's top-level tables ([runtime], [supervisor], [faults.NAME]) are validated here
// too (runtime_config.cpp), so one file drives both `simulate` (which ignores them) and `run`;
// so is [identify] (identify_table.cpp), which only identify and validate use.
const std::vector<std::string_view> kRuntimeSections{"runtime", "supervisor", "faults",
                                                     "identify"};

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

// --- the walk of sim::tables::scenario_tables() ---------------------------------------------

using sim::tables::NodeKind;

/// Names of the sub-tables among `nodes` (those with a name of their own), in order.
template <class Nodes>
std::vector<std::string_view> sub_table_names(const Nodes& nodes) {
  std::vector<std::string_view> names;
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    if (!node.name.empty()) names.push_back(node.name);
  });
  return names;
}

template <class Owner, class Nodes>
void load_nodes(const toml::table& table, Owner& owner, const Nodes& nodes, LoadContext& ctx,
                const std::string& prefix);

/// A node with a table of its own, `table` being that table.
template <class Owner, class Node>
void load_own_table(const toml::table& table, Owner& owner, const Node& node, LoadContext& ctx,
                    const std::string& path) {
  if constexpr (Node::kind == NodeKind::fields) {
    detail::load_table(table, node.get(owner), ctx, path);
  } else if constexpr (Node::kind == NodeKind::choice) {
    detail::load_variant(table, node.get(owner), ctx, path, node.selector);
  } else if constexpr (Node::kind == NodeKind::group) {
    load_nodes(table, node.get(owner), node.children, ctx, path);
  } else {
    // Stated: a full description whose omitted keys keep the value the run would use without
    // it (the design plant starts from [plant]).
    auto value = node.effective(std::as_const(owner));
    load_nodes(table, value, node.children, ctx, path);
    node.get(owner) = std::move(value);
  }
}

/// The nodes of one table: keys shared with the table itself ("" nodes), then the sub-tables.
/// A variant sharing the table is read first (its selector decides which keys are valid);
/// keys of shared fields and sub-table names are valid beside its alternative's keys.
template <class Owner, class Nodes>
void load_nodes(const toml::table& table, Owner& owner, const Nodes& nodes, LoadContext& ctx,
                const std::string& prefix) {
  const std::vector<std::string_view> subs = sub_table_names(nodes);
  std::vector<std::string_view> shared_keys;
  bool shares_table = false;
  bool shared_choice = false;
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    if (!node.name.empty()) return;
    shares_table = true;
    if constexpr (Node::kind == NodeKind::choice) shared_choice = true;
    if constexpr (Node::kind == NodeKind::fields) {
      using S = std::decay_t<decltype(node.get(owner))>;
      for (const auto key : detail::keys_of<S>()) shared_keys.push_back(key);
    }
  });
  if (!shares_table) reject_unknown(table, subs, ctx, prefix, "table");
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    if constexpr (Node::kind == NodeKind::choice) {
      if (!node.name.empty()) return;
      std::vector<std::string_view> extra = shared_keys;
      extra.insert(extra.end(), subs.begin(), subs.end());
      detail::load_variant(table, node.get(owner), ctx, prefix, node.selector, extra);
    }
  });
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    if (node.name.empty()) {
      if constexpr (Node::kind == NodeKind::fields) {
        detail::load_table(table, node.get(owner), ctx, prefix, subs, !shared_choice);
      }
      return;
    }
    const toml::node* sub = table.get(node.name);
    if (sub == nullptr) return;
    const std::string path = sim::tables::join(prefix, node.name);
    ctx.remember(path, ctx.position(*sub));
    load_own_table(require_table(*sub, ctx, path), owner, node, ctx, path);
  });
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
  const auto tables = sim::tables::scenario_tables();
  std::vector<std::string_view> sections = sub_table_names(tables);
  sections.insert(sections.end(), kRuntimeSections.begin(), kRuntimeSections.end());
  reject_unknown(root, sections, ctx, "", "table");
  for (const auto& [key, node] : root) {
    ctx.remember(std::string(key.str()), ctx.position(key));
    (void)require_table(node, ctx, std::string(key.str()));
  }
  // Closed-loop tables ([controller]) and open-loop ones ([open_loop]) exclude each other.
  std::string closed_loop_table;
  std::string open_loop_table;
  sim::tables::for_each_node(tables, [&](const auto& node) {
    if (root.get(node.name) == nullptr) return;
    if (node.presence == sim::tables::Presence::closed_loop && closed_loop_table.empty()) {
      closed_loop_table = node.name;
    }
    if (node.presence == sim::tables::Presence::open_loop && open_loop_table.empty()) {
      open_loop_table = node.name;
    }
  });
  if (!closed_loop_table.empty() && !open_loop_table.empty()) {
    ctx.fail_at(open_loop_table,
                fmt::format("a scenario has either [{}] (closed loop) or [{}] (a voltage "
                            "profile), not both",
                            closed_loop_table, open_loop_table));
  }
  scenario.open_loop = !open_loop_table.empty();
  sim::tables::for_each_node(tables, [&](const auto& node) {
    const toml::node* table = root.get(node.name);
    if (table == nullptr) return;
    load_own_table(*table->as_table(), scenario, node, ctx, std::string(node.name));
  });
  // CSV profiles, read once, now: a bad CSV is an input error before any output exists.
  resolve_reference_csv(scenario.reference, base_dir, ctx, "reference",
                        scenario.simulation.duration_s, inputs.reference);
  if (auto* csv = std::get_if<sim::CsvForceSpec>(&scenario.disturbance.profile)) {
    // The force acts on [on_s, off_s) within the run: the samples must reach its end.
    const bool window_ends_first = scenario.disturbance.off_s < scenario.simulation.duration_s;
    resolve_csv(*csv, base_dir, ctx, "disturbance",
                window_ends_first ? scenario.disturbance.off_s : scenario.simulation.duration_s,
                window_ends_first ? "disturbance.off_s" : "simulation.duration_s", inputs.force);
  }
  if (scenario.open_loop) {
    resolve_reference_csv(scenario.open_loop_input.voltage, base_dir, ctx, "open_loop",
                          scenario.simulation.duration_s, inputs.open_loop_voltage);
  }
  detail::load_identify_table(root, ctx, scenario);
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

namespace {
/// The paper's experiments that need no file (4.2.4 reads its cutting-load CSV).
constexpr std::array<analysis::PaperExperiment, 3> kBuiltinPaperExperiments{
    analysis::PaperExperiment::kNoDisturbance, analysis::PaperExperiment::kUncertainParameters,
    analysis::PaperExperiment::kExternalDisturbance};
}  // namespace

std::vector<std::string_view> builtin_scenario_names() {
  std::vector<std::string_view> names{"nominal", "open_loop"};
  for (const auto e : kBuiltinPaperExperiments) names.push_back(analysis::scenario_name(e));
  for (const auto e : kBuiltinPaperExperiments) {
    names.push_back(analysis::realistic_scenario_name(e));
  }
  names.push_back(analysis::kUncertaintyBaseName);
  return names;
}

sim::Scenario builtin_scenario(std::string_view name) {
  for (const auto e : kBuiltinPaperExperiments) {
    if (name == analysis::scenario_name(e)) return analysis::paper_scenario(e);
    if (name == analysis::realistic_scenario_name(e)) return analysis::realistic_scenario(e);
  }
  if (name == analysis::kUncertaintyBaseName) return analysis::realistic_uncertainty_base();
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

namespace {

bool is_builtin_name(const std::string& file_or_name) {
  std::error_code ec;
  const bool looks_like_path = file_or_name.find('/') != std::string::npos ||
                               file_or_name.find(".toml") != std::string::npos;
  return file_or_name != kStdinScenario && !looks_like_path &&
         !std::filesystem::exists(file_or_name, ec);
}

/// Standard input, bounded like a file (a scenario is a page of TOML).
std::string read_stdin() {
  std::string text;
  char buffer[4096];
  while (std::cin.read(buffer, sizeof buffer) || std::cin.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(std::cin.gcount()));
    if (text.size() > kMaxScenarioFileBytes) {
      throw InputError({std::string(kStdinSourceName)}, "",
                       fmt::format("scenario text longer than {} bytes", kMaxScenarioFileBytes));
    }
  }
  std::cin.clear();
  return text;
}

/// `text` as one TOML basic string.
std::string toml_quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// Merges `from` into `into`: tables both have (not inline ones: an inline table is a value)
/// merge key by key, anything else in `from` replaces what `into` had. Nodes and keys are
/// moved, so they keep their source (the override's origin).
void merge_into(toml::table& into, toml::table& from) {
  for (auto&& [key, node] : from) {
    toml::node* existing = into.get(key.str());
    toml::table* sub = node.as_table();
    if (existing != nullptr && existing->is_table() && sub != nullptr && !sub->is_inline()) {
      merge_into(*existing->as_table(), *sub);
      continue;
    }
    into.erase(key.str());
    node.visit([&, &k = key](auto& n) { into.insert(k, std::move(n)); });
  }
}

/// The keys of `Variant`'s alternative called `name` (none when no alternative is).
template <class Variant>
std::vector<std::string_view> alternative_keys(std::string_view name) {
  std::vector<std::string_view> keys;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
      using Alt = std::variant_alternative_t<K, Variant>;
      if (variant_name<Alt>() == name) keys = detail::keys_of<Alt>();
    };
    (one(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
  return keys;
}

/// The table at dotted `path` of `root` (nullptr when a part is missing or not a table).
toml::table* table_at(toml::table& root, const std::string& path) {
  toml::table* table = &root;
  std::size_t from = 0;
  while (table != nullptr && from < path.size()) {
    const std::size_t dot = std::min(path.find('.', from), path.size());
    toml::node* next = table->get(std::string_view(path).substr(from, dot - from));
    table = next != nullptr ? next->as_table() : nullptr;
    from = dot + 1;
  }
  return table;
}

bool set_by_an_override(const toml::node& node, const std::vector<ScenarioOverride>& earlier) {
  const auto& path = node.source().path;
  return path != nullptr && std::any_of(earlier.begin(), earlier.end(),
                                        [&](const auto& o) { return o.origin == *path; });
}

/// An override that switches an alternative (`--set reference.kind=smooth_step` on a document
/// whose [reference] is a sine): the keys of the alternative selected before that the new one
/// does not have are dropped, as a file naming the new kind would not write them; the others
/// keep their values. A key an earlier override set stays, so the loader names it if the new
/// alternative has no such key. Walks the scenario's description (sim::scenario_tables), so
/// every choice table ([reference], [disturbance], [controller], [open_loop]) follows the rule.
template <class Owner, class Nodes>
void drop_switched_alternative(toml::table& root, toml::table& overlay, Owner& owner,
                               const Nodes& nodes, const std::string& prefix,
                               const std::vector<ScenarioOverride>& earlier) {
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    const std::string path = sim::tables::join(prefix, node.name);
    if constexpr (Node::kind == NodeKind::group) {
      drop_switched_alternative(root, overlay, node.get(owner), node.children, path, earlier);
    } else if constexpr (Node::kind == NodeKind::choice) {
      toml::table* table = table_at(root, path);
      toml::table* set = table_at(overlay, path);
      if (table == nullptr || set == nullptr) return;
      const auto chosen = set->get_as<std::string>(node.selector);
      if (chosen == nullptr) return;
      using Variant = std::decay_t<decltype(node.get(owner))>;
      const auto* stated = table->get_as<std::string>(node.selector);
      const std::string before =
          stated != nullptr ? stated->get()
                            : std::string(std::visit([](const auto& alt) {
                                return variant_name<std::decay_t<decltype(alt)>>();
                              }, node.get(owner)));
      if (before == chosen->get()) return;
      const std::vector<std::string_view> now = alternative_keys<Variant>(chosen->get());
      for (const std::string_view key : alternative_keys<Variant>(before)) {
        const toml::node* value = table->get(key);
        if (value == nullptr || std::find(now.begin(), now.end(), key) != now.end() ||
            set_by_an_override(*value, earlier)) {
          continue;
        }
        table->erase(key);
      }
    }
  });
}

void apply_override(toml::table& root, const ScenarioOverride& o,
                    const std::vector<ScenarioOverride>& earlier) {
  if (o.key.find_first_of("\r\n") != std::string::npos ||
      o.value_text.find_first_of("\r\n") != std::string::npos) {
    throw InputError({o.origin}, "", "an override is one line: KEY=VALUE");
  }
  toml::table overlay;
  try {
    overlay = toml::parse(o.key + " = " + o.value_text, o.origin);
  } catch (const toml::parse_error&) {
    try {  // not a TOML value: the text itself, as a string (--set reference.kind=sine)
      overlay = toml::parse(o.key + " = " + toml_quoted(o.value_text), o.origin);
    } catch (const toml::parse_error& e) {
      throw InputError({o.origin}, "",
                       fmt::format("'{}' is not a dotted TOML key such as plant.load.mass_kg "
                                   "({})",
                                   printable(o.key), e.description()));
    }
  }
  sim::Scenario defaults;  // the alternatives a document that names none selects
  drop_switched_alternative(root, overlay, defaults, sim::tables::scenario_tables(), "", earlier);
  merge_into(root, overlay);
}

}  // namespace

ScenarioOverride parse_override(std::string_view assignment, std::string_view option) {
  const auto trim = [](std::string_view t) {
    const auto first = t.find_first_not_of(" \t");
    if (first == std::string_view::npos) return std::string_view{};
    return t.substr(first, t.find_last_not_of(" \t") - first + 1);
  };
  const auto eq = assignment.find('=');
  const std::string_view key = eq == std::string_view::npos ? "" : trim(assignment.substr(0, eq));
  if (key.empty()) {
    throw InputError({std::string(option)}, "",
                     fmt::format("'{}': expected KEY=VALUE, e.g. {} plant.load.mass_kg=120",
                                 printable(assignment), option));
  }
  return {std::string(key), std::string(trim(assignment.substr(eq + 1))),
          fmt::format("{} {}", option, printable(assignment, 120))};
}

detail::ScenarioDocument detail::read_scenario_document(
    const std::string& file_or_name, const std::vector<ScenarioOverride>& overrides) {
  ScenarioDocument doc;
  if (file_or_name == kStdinScenario) {
    doc.source = kStdinSourceName;
    doc.base_dir = ".";
    const std::string text = read_stdin();
    require_text(text, doc.source, "scenario text");
    doc.root = parse_toml(text, doc.source);
  } else if (is_builtin_name(file_or_name)) {
    doc.source = file_or_name;
    doc.base_dir = ".";
    doc.root = scenario_to_table(builtin_scenario(file_or_name));
  } else {
    const std::filesystem::path file(file_or_name);
    doc.source = file.string();
    doc.base_dir = file.parent_path().empty() ? "." : file.parent_path();
    const std::string text = read_text_file(file, "scenario file", kMaxScenarioFileBytes);
    require_text(text, doc.source, "scenario file");
    doc.root = parse_toml(text, doc.source);
  }
  std::vector<ScenarioOverride> earlier;
  for (const auto& o : overrides) {
    apply_override(doc.root, o, earlier);
    earlier.push_back(o);
  }
  return doc;
}

sim::Scenario resolve_scenario(const std::string& file_or_name,
                               const std::vector<ScenarioOverride>& overrides,
                               sim::LoadedInputs* inputs, KeyPositions* positions) {
  if (overrides.empty() && file_or_name != kStdinScenario) {
    return resolve_scenario(file_or_name, inputs, positions);
  }
  detail::ScenarioDocument doc = detail::read_scenario_document(file_or_name, overrides);
  LoadContext ctx(doc.source);
  sim::LoadedInputs loaded;
  sim::Scenario scenario = load_document(doc.root, ctx, doc.base_dir, loaded);
  if (inputs != nullptr) *inputs = std::move(loaded);
  if (positions != nullptr) *positions = ctx.positions();
  return scenario;
}

sim::Scenario resolve_scenario(const std::string& file_or_name, sim::LoadedInputs* inputs,
                               KeyPositions* positions) {
  if (file_or_name == kStdinScenario) return resolve_scenario(file_or_name, std::vector<ScenarioOverride>{}, inputs, positions);
  if (!is_builtin_name(file_or_name)) {
    return load_scenario(file_or_name, inputs, positions);  // (reports a missing file)
  }
  sim::Scenario scenario = builtin_scenario(file_or_name);
  if (positions != nullptr) *positions = KeyPositions(file_or_name);
  return scenario;
}

void override_controller(sim::Scenario& scenario, std::string_view type_name,
                         std::string_view origin) {
  bool matched = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto try_one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
      using Alt = std::variant_alternative_t<K, control::ControllerConfig>;
      if (matched || variant_name<Alt>() != type_name) return;
      matched = true;
      scenario.controller = Alt{};
      // The paper's printed gains where it prints some (Section 4.1): one rule for every
      // controller; the proportional test loop keeps its library defaults.
      for (const auto& published : analysis::paper_gains()) {
        if (std::holds_alternative<Alt>(published.config)) scenario.controller = published.config;
      }
    };
    (try_one(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<control::ControllerConfig>>{});
  if (!matched) {
    constexpr auto names = control::controller_type_names();
    std::string message = fmt::format("unknown controller '{}'", type_name);
    if (const auto near = detail::closest(type_name, names); !near.empty()) {
      message += fmt::format("; did you mean '{}'?", near);
    }
    throw InputError({std::string(origin)}, "", message + " valid: " + detail::join(names));
  }
  scenario.open_loop = false;
}

}  // namespace hydrosteer::io
