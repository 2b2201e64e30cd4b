// The campaign file (docs/campaigns.md, "The campaign file"): parsed with toml++ through the
// scenario loader's machinery (io::detail::LoadContext: file:line:column of every key; the same
// did-you-mean), then written back as one self-contained document (resolved_toml).
#include "hydrosteer/campaign/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
#include "runtime_tables.hpp"
#include "table_loader.hpp"

namespace hydrosteer::campaign {

namespace {

using io::detail::LoadContext;
namespace fs = std::filesystem;

// --- limits of what a campaign may imply (docs/campaigns.md) -----------------------------------
/// More runs than this is a typo or a job for several campaigns (at ~3 ms a run on 2 cores, 1e8
/// runs take about two days).
constexpr double kMaxRuns = 1.0e8;
/// Total control periods over all runs: 1e12 is about a week of one core at the measured
/// ~0.5 us per period of the nominal loop (bench/README.md).
constexpr double kMaxTotalPeriods = 1.0e12;
/// The database estimate: one row of `runs` is a record header, 8 bytes per stored real
/// (index, seed, status, controller, every parameter, every metric) and the index's share.
constexpr double kRowOverheadBytes = 48.0;
constexpr double kBytesPerColumn = 9.0;
constexpr double kFixedColumns = 4.0;  // run_index, sample seed, status, controller
/// 64 GiB of database: beyond it, store fewer metrics or split the campaign.
constexpr double kMaxDatabaseBytes = 64.0 * 1024.0 * 1024.0 * 1024.0;
/// A grid axis from start/stop/count, and an explicit list, hold at most this many values.
constexpr std::int64_t kMaxAxisValues = 1000000;
/// [campaign] runs: draws per grid point.
constexpr std::int64_t kMaxDraws = 100000000;
/// Defaults of [campaign].
constexpr std::int64_t kDefaultDraws = 100;
constexpr double kDefaultTransient_s = 0.5;

constexpr std::array<std::string_view, 2> kMethodNames{"monte_carlo", "latin_hypercube"};
constexpr std::array<std::string_view, 4> kDistributionNames{"normal", "truncated_normal",
                                                             "uniform", "log_uniform"};
constexpr std::array<std::string_view, 2> kSpacingNames{"linear", "log"};

const std::vector<std::string_view> kTopLevel{"campaign", "scenario", "controllers",
                                              "parameters", "grid", "store"};
const std::vector<std::string_view> kCampaignKeys{"name",   "scenario",    "runs",        "seed",
                                                  "method", "transient_s", "reseed_noise"};
const std::vector<std::string_view> kControllerKeys{"label", "type", "gains", "gains_from"};
const std::vector<std::string_view> kParameterKeys{"distribution", "lower",    "upper",      "mean",
                                                   "std_dev",      "relative", "also_scales"};
const std::vector<std::string_view> kGridKeys{"values", "start", "stop", "count", "spacing",
                                              "relative"};
const std::vector<std::string_view> kStoreKeys{"metrics"};

/// Reads the typed values of one table and rejects keys it does not know.
class TableReader {
 public:
  TableReader(const toml::table& table, const io::detail::LoadContext& ctx, std::string prefix)
      : table_(table), ctx_(ctx), prefix_(std::move(prefix)) {}

  void allow_only(const std::vector<std::string_view>& valid) const {
    for (const auto& [key, node] : table_) {
      bool known = false;
      for (const auto v : valid) known = known || v == key.str();
      if (!known) {
        ctx_.fail(ctx_.position(key), path(key.str()),
                  io::detail::unknown_key_message(key.str(), valid));
      }
    }
  }

  [[nodiscard]] const toml::node* get(std::string_view key) const { return table_.get(key); }
  [[nodiscard]] std::string path(std::string_view key) const {
    return io::detail::join_path(prefix_, key);
  }
  [[noreturn]] void fail(std::string_view key, const std::string& message) const {
    const toml::node* node = get(key);
    ctx_.fail(node != nullptr ? ctx_.position(*node) : ctx_.locate(prefix_), path(key), message);
  }

  [[nodiscard]] std::optional<std::string> string(std::string_view key) const {
    const toml::node* node = get(key);
    if (node == nullptr) return std::nullopt;
    if (const auto* s = node->as_string()) return s->get();
    fail(key, fmt::format("expected a string, got {}", io::detail::type_name(*node)));
  }
  [[nodiscard]] std::optional<double> number(std::string_view key, std::string_view unit) const {
    const toml::node* node = get(key);
    if (node == nullptr) return std::nullopt;
    const io::detail::InputValue v = io::detail::input_value(*node);
    if (v.kind != io::detail::InputValue::Kind::kFloat && v.kind != io::detail::InputValue::Kind::kInteger) {
      fail(key, fmt::format("expected a number in {}, got {}", unit, v.type_name));
    }
    if (!std::isfinite(v.number)) fail(key, "must be finite");
    return v.number;
  }
  [[nodiscard]] std::optional<std::int64_t> integer(std::string_view key, std::int64_t lower,
                                                    std::int64_t upper) const {
    const toml::node* node = get(key);
    if (node == nullptr) return std::nullopt;
    const auto* i = node->as_integer();
    if (i == nullptr) {
      fail(key, fmt::format("expected an integer, got {}", io::detail::type_name(*node)));
    }
    if (i->get() < lower || i->get() > upper) {
      fail(key, fmt::format("{} is out of range: must be an integer in [{}, {}]", i->get(), lower,
                            upper));
    }
    return i->get();
  }
  [[nodiscard]] std::optional<bool> boolean(std::string_view key) const {
    const toml::node* node = get(key);
    if (node == nullptr) return std::nullopt;
    if (const auto* b = node->as_boolean()) return b->get();
    fail(key, fmt::format("expected a boolean (true or false), got {}", io::detail::type_name(*node)));
  }
  template <std::size_t N>
  [[nodiscard]] std::optional<std::size_t> choice(std::string_view key,
                                                  const std::array<std::string_view, N>& names) const {
    const auto text = string(key);
    if (!text) return std::nullopt;
    for (std::size_t k = 0; k < N; ++k) {
      if (names[k] == *text) return k;
    }
    fail(key, io::detail::unknown_name_message(*text, names, "a valid choice"));
  }
  [[nodiscard]] const toml::table& table() const noexcept { return table_; }
  [[nodiscard]] const io::detail::LoadContext& ctx() const noexcept { return ctx_; }
  [[nodiscard]] const std::string& prefix() const noexcept { return prefix_; }

 private:
  const toml::table& table_;
  const io::detail::LoadContext& ctx_;
  std::string prefix_;
};

const toml::table& require_table(const toml::node& node, const io::detail::LoadContext& ctx,
                                 const std::string& path) {
  const auto* table = node.as_table();
  if (table == nullptr) {
    ctx.fail(ctx.position(node), path,
             fmt::format("expected a table ([{}]), got {}", path, io::detail::type_name(node)));
  }
  return *table;
}

// --- the base scenario -----------------------------------------------------------------------------

/// A name without a path separator or .toml that is no file next to the campaign is a built-in
/// scenario (io::builtin_scenario_names).
bool names_a_file(const std::string& text, const fs::path& base_dir) {
  std::error_code ec;
  return text.find('/') != std::string::npos || text.find(".toml") != std::string::npos ||
         fs::exists(base_dir / text, ec);
}

sim::Scenario load_base(const toml::table& root, const TableReader& campaign, io::detail::LoadContext& ctx,
                        const fs::path& base_dir, sim::LoadedInputs& inputs) {
  const auto named = campaign.string("scenario");
  const toml::node* inline_table = root.get("scenario");
  if (named && inline_table != nullptr) {
    campaign.fail("scenario", "give the base scenario either as campaign.scenario (a file or a "
                              "built-in name) or as an inline [scenario] table, not both");
  }
  if (inline_table != nullptr) {
    const auto& table = require_table(*inline_table, ctx, "scenario");
    // The inline tables are the scenario file's tables, one level down; errors keep this
    // file's line and column and name the key with its "scenario." prefix.
    io::detail::LoadContext inner(ctx.file());
    try {
      return io::detail::load_scenario_document(table, inner, base_dir, inputs);
    } catch (const io::InputError& e) {
      throw io::InputError(e.where(), e.key().empty() ? "scenario" : "scenario." + e.key(),
                       e.message());
    }
  }
  if (!named) {
    ctx.fail(ctx.locate("campaign"), "campaign.scenario",
             fmt::format("no base scenario: give campaign.scenario = \"FILE.toml\" (relative to "
                         "this file) or a built-in name ({}), or an inline [scenario] table",
                         io::detail::join(io::builtin_scenario_names())));
  }
  try {
    if (names_a_file(*named, base_dir)) {
      return io::load_scenario((base_dir / *named).lexically_normal(), &inputs);
    }
    return io::builtin_scenario(*named);
  } catch (const io::InputError& e) {
    if (e.where().line != 0) throw;  // an error inside the scenario file: its own file:line
    campaign.fail("scenario", e.message().empty() ? e.what() : e.message());
  }
}

// --- controllers ------------------------------------------------------------------------------------

/// Alternative `type` of ControllerConfig with its Describe<> keys read from `table` (starting
/// from that struct's defaults, as a gains file's object does).
control::ControllerConfig inline_gains(const toml::table& table, std::string_view type,
                                       io::detail::LoadContext& ctx, const std::string& prefix) {
  control::ControllerConfig config;
  bool matched = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto try_one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
      using Alt = std::variant_alternative_t<K, control::ControllerConfig>;
      if (matched || variant_name<Alt>() != type) return;
      matched = true;
      Alt value{};
      io::detail::load_table(table, value, ctx, prefix);
      config = value;
    };
    (try_one(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<control::ControllerConfig>>{});
  return config;
}

std::string_view type_of(const control::ControllerConfig& config) {
  return std::visit([](const auto& alt) { return variant_name<std::decay_t<decltype(alt)>>(); },
                    config);
}

std::vector<CampaignController> load_controllers(const toml::table& root, io::detail::LoadContext& ctx,
                                                 const fs::path& base_dir,
                                                 const sim::Scenario& base) {
  const toml::node* node = root.get("controllers");
  const auto* array = node != nullptr ? node->as_array() : nullptr;
  if (node != nullptr && (array == nullptr || !array->is_array_of_tables())) {
    ctx.fail(ctx.position(*node), "controllers",
             "expected an array of tables: one [[controllers]] per controller");
  }
  if (array == nullptr || array->empty()) {
    ctx.fail(ctx.locate("campaign"), "controllers",
             fmt::format("a campaign needs at least one [[controllers]] with type = one of: {}",
                         io::detail::join(control::controller_type_names())));
  }
  if (base.open_loop) {
    ctx.fail(ctx.locate("scenario"), "scenario",
             "the base scenario is open loop ([open_loop]): a campaign runs controllers");
  }
  const double period_s = base.simulation.control_period_s;
  std::vector<CampaignController> controllers;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto& table = *array->get(i)->as_table();
    const std::string prefix = fmt::format("controllers[{}]", i);
    ctx.remember(prefix, ctx.position(*array->get(i)));
    TableReader reader(table, ctx, prefix);
    reader.allow_only(kControllerKeys);
    const auto type = reader.string("type");
    if (!type) {
      reader.fail("type", fmt::format("needs type = one of: {}",
                                      io::detail::join(control::controller_type_names())));
    }
    const auto names = control::controller_type_names();
    if (std::find(names.begin(), names.end(), *type) == names.end()) {
      reader.fail("type", io::detail::unknown_name_message(*type, names, "a known type"));
    }
    CampaignController c;
    c.label = reader.string("label").value_or(*type);
    if (c.label.empty()) reader.fail("label", "must not be empty");
    for (const auto& other : controllers) {
      if (other.label == c.label) {
        reader.fail(table.get("label") != nullptr ? "label" : "type",
                    fmt::format("label '{}' is given twice: each controller needs its own label",
                                c.label));
      }
    }
    const toml::node* gains = table.get("gains");
    if (gains == nullptr) {
      sim::Scenario paper = base;
      io::override_controller(paper, *type);  // analysis::paper_gains
      c.config = paper.controller;
    } else if (const auto* file = gains->as_string()) {
      const fs::path path = fs::absolute(base_dir / file->get()).lexically_normal();
      std::vector<control::ControllerConfig> configs;
      try {
        configs = io::load_gains_file(path, period_s);
      } catch (const io::InputError& e) {
        if (e.where().line != 0) throw;  // inside the gains file: its own file:line
        reader.fail("gains", e.what());
      }
      std::vector<control::ControllerConfig> of_type;
      std::vector<std::string_view> types;
      for (const auto& config : configs) {
        types.push_back(type_of(config));
        if (type_of(config) == *type) of_type.push_back(config);
      }
      if (of_type.size() != 1) {
        reader.fail("gains", fmt::format("{} holds {} controller(s) of type '{}' (types: {}); "
                                         "it must hold exactly one",
                                         path.string(), of_type.size(), *type,
                                         io::detail::join(types)));
      }
      c.config = of_type.front();
      c.gains_file = path.string();
    } else if (const auto* inline_table = gains->as_table()) {
      c.config = inline_gains(*inline_table, *type, ctx, prefix + ".gains");
      if (const auto from = reader.string("gains_from")) c.gains_file = *from;
    } else {
      reader.fail("gains", fmt::format("expected a gains file name (\"FILE.json\") or an inline "
                                       "table of gains, got {}",
                                       io::detail::type_name(*gains)));
    }
    if (table.get("gains_from") != nullptr && (gains == nullptr || !gains->is_table())) {
      reader.fail("gains_from", "is written only beside an inline gains table (the resolved "
                                "copy records where its gains came from)");
    }
    for (auto e : control::validate(c.config, period_s)) {
      reader.fail(gains != nullptr ? "gains" : "type",
                  fmt::format("{}: {} (at control_period_s = {:g} s)", e.key, e.message,
                              period_s));
    }
    controllers.push_back(std::move(c));
  }
  return controllers;
}

// --- parameters and grid ---------------------------------------------------------------------------

/// A table under [parameters] or [grid] that holds one of `leaf_keys` is one key's entry;
/// others are the dotted key's inner tables ([parameters.plant.load.mass_kg] without quotes).
void collect_leaves(const toml::table& table, const std::string& prefix,
                    std::string_view leaf_key, const io::detail::LoadContext& ctx, std::string_view section,
                    std::vector<std::pair<std::string, const toml::table*>>& out) {
  for (const auto& [key, node] : table) {
    const std::string path = io::detail::join_path(prefix, key.str());
    const std::string where = fmt::format("{}.\"{}\"", section, path);
    const auto* sub = node.as_table();
    if (sub == nullptr) {
      ctx.fail(ctx.position(key), std::string(section) + "." + path,
               fmt::format("expected a table [{}] with {} = ..., got {}", where, leaf_key,
                           io::detail::type_name(node)));
    }
    bool leaf = false;
    for (const auto& [inner, value] : *sub) leaf = leaf || !value.is_table();
    if (!leaf) {
      collect_leaves(*sub, path, leaf_key, ctx, section, out);
      continue;
    }
    out.emplace_back(path, sub);
  }
}

/// The entries of [parameters] or [grid], each key once, in the order of their keys.
std::vector<std::pair<std::string, const toml::table*>> leaves_in_file_order(
    const toml::table& table, std::string_view leaf_key, const io::detail::LoadContext& ctx,
    std::string_view section) {
  std::vector<std::pair<std::string, const toml::table*>> out;
  collect_leaves(table, "", leaf_key, ctx, section, out);
  const auto before = [](const auto& a, const auto& b) {
    const auto& pa = a.second->source().begin;
    const auto& pb = b.second->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  };
  std::stable_sort(out.begin(), out.end(), before);  // the later of two is the one reported
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (out[i].first == out[j].first) {
        ctx.fail(ctx.position(*out[i].second), fmt::format("{}.{}", section, out[i].first),
                 fmt::format("'{}' is given twice in [{}] (as a quoted and as a dotted key)",
                             out[i].first, section));
      }
    }
  }
  // TOML tables are unordered: the keys' order is their spelling's, so a file and its resolved
  // copy (whose writer orders keys so) give the same plan.
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

/// Resolves `key` in the base scenario; an unknown or integer key is an input error here.
sim::ScenarioField resolve_field(const sim::Scenario& base, const std::string& key,
                                 const io::detail::LoadContext& ctx, const std::string& location) {
  try {
    return sim::find_scenario_field(base, key);
  } catch (const std::invalid_argument& e) {
    ctx.fail(ctx.locate(location), location, e.what());
  }
}

std::string bounds_text(const sim::ScenarioField& field) {
  return fmt::format("{} {}", field.bounds.describe(), field.unit);
}

campaign::RandomParameter load_parameter(const std::string& key, const toml::table& table,
                                         const sim::Scenario& base, sim::ScenarioField& field,
                                         std::size_t lead,
                                         std::vector<Campaign::Follower>& followers,
                                         io::detail::LoadContext& ctx) {
  const std::string prefix = fmt::format("parameters.{}", key);
  ctx.remember(prefix, ctx.position(table));
  TableReader reader(table, ctx, prefix);
  reader.allow_only(kParameterKeys);
  field = resolve_field(base, key, ctx, prefix);
  const auto kind = reader.choice("distribution", kDistributionNames);
  if (!kind) {
    reader.fail("distribution",
                fmt::format("needs distribution = one of: {}", io::detail::join(kDistributionNames)));
  }
  campaign::Distribution d;
  d.kind = static_cast<campaign::DistributionKind>(*kind);
  const bool relative = reader.boolean("relative").value_or(false);
  sim::Scenario probe = base;  // ref() reaches into a mutable scenario; read a copy
  const double base_value = field.ref(probe);
  if (relative && !(std::isfinite(base_value) && base_value != 0.0)) {
    reader.fail("relative", fmt::format("relative = true needs a finite, non-zero base value; "
                                        "{} is {:g} {} in the base scenario",
                                        key, base_value, field.unit));
  }
  const std::string unit = relative ? std::string("1 (a factor of the base value)") : field.unit;
  const auto need = [&](std::string_view name) {
    const auto value = reader.number(name, unit);
    if (!value) {
      reader.fail(name, fmt::format("distribution = \"{}\" needs {}", kDistributionNames[*kind],
                                    name));
    }
    return *value;
  };
  const auto forbid = [&](std::string_view name) {
    if (reader.get(name) != nullptr) {
      reader.fail(name, fmt::format("distribution = \"{}\" takes no {}",
                                    kDistributionNames[*kind], name));
    }
  };
  const bool has_mean = d.kind == campaign::DistributionKind::normal ||
                        d.kind == campaign::DistributionKind::truncated_normal;
  const bool has_bounds = d.kind != campaign::DistributionKind::normal;
  if (has_mean) {
    d.mean = need("mean");
    d.std_dev = need("std_dev");
  } else {
    forbid("mean");
    forbid("std_dev");
  }
  if (has_bounds) {
    d.lower = need("lower");
    d.upper = need("upper");
  } else {
    forbid("lower");
    forbid("upper");
  }
  if (relative) {  // factors of the base value; a negative base value reverses the bounds
    d.mean *= base_value;
    d.std_dev *= std::fabs(base_value);
    d.lower *= base_value;
    d.upper *= base_value;
    if (base_value < 0.0) std::swap(d.lower, d.upper);
  }
  if (has_mean && !(d.std_dev > 0.0)) reader.fail("std_dev", "must be > 0");
  if (has_bounds && !(d.lower < d.upper)) {
    reader.fail(reader.get("upper") != nullptr ? "upper" : "lower",
                fmt::format("must exceed lower: [{:g}, {:g}] {} is empty or inverted", d.lower,
                            d.upper, field.unit));
  }
  if (d.kind == campaign::DistributionKind::log_uniform && !(d.lower > 0.0)) {
    reader.fail("lower", "a log-uniform distribution needs lower > 0");
  }
  const auto [low, high] = campaign::support(d);
  if (!field.bounds.contains(low) || !field.bounds.contains(high)) {
    const bool unbounded = !std::isfinite(low) || !std::isfinite(high);
    reader.fail(has_bounds ? (field.bounds.contains(low) ? "upper" : "lower") : "distribution",
                unbounded
                    ? fmt::format("a normal distribution reaches every value, but {} must lie in "
                                  "{}: use truncated_normal with lower/upper inside it",
                                  key, bounds_text(field))
                    : fmt::format("the distribution's support [{:g}, {:g}] {} leaves {}'s "
                                  "admissible values {}",
                                  low, high, field.unit, key, bounds_text(field)));
  }
  if (const toml::node* list = reader.get("also_scales")) {
    const auto* array = list->as_array();
    if (array == nullptr || array->empty()) {
      reader.fail("also_scales", "expected a non-empty array of scenario keys (strings)");
    }
    if (!(std::isfinite(base_value) && base_value != 0.0)) {
      reader.fail("also_scales", fmt::format("also_scales moves keys by the factor value / {}; "
                                             "its base value {:g} {} must be finite and "
                                             "non-zero",
                                             key, base_value, field.unit));
    }
    for (const auto& element : *array) {
      const auto* name = element.as_string();
      if (name == nullptr) reader.fail("also_scales", "expected scenario keys (strings)");
      const std::string follower_key = name->get();
      Campaign::Follower f;
      f.lead = lead;
      f.field = resolve_field(base, follower_key, ctx, prefix + ".also_scales");
      const double follower_base = f.field.ref(probe);
      f.ratio = follower_base / base_value;
      // The follower's values over the support: factor * its base.
      const double a = low * f.ratio, b = high * f.ratio;
      if (!f.field.bounds.contains(std::min(a, b)) || !f.field.bounds.contains(std::max(a, b))) {
        reader.fail("also_scales",
                    fmt::format("{} follows {} to [{:g}, {:g}] {}, outside its admissible "
                                "values {}",
                                follower_key, key, std::min(a, b), std::max(a, b), f.field.unit,
                                bounds_text(f.field)));
      }
      followers.push_back(std::move(f));
    }
  }
  return {key, d};
}

std::vector<double> load_axis(const std::string& key, const toml::table& table,
                              const sim::Scenario& base, sim::ScenarioField& field,
                              io::detail::LoadContext& ctx) {
  const std::string prefix = fmt::format("grid.{}", key);
  ctx.remember(prefix, ctx.position(table));
  TableReader reader(table, ctx, prefix);
  reader.allow_only(kGridKeys);
  field = resolve_field(base, key, ctx, prefix);
  const bool relative = reader.boolean("relative").value_or(false);
  sim::Scenario probe = base;  // ref() reaches into a mutable scenario; read a copy
  const double base_value = field.ref(probe);
  if (relative && !(std::isfinite(base_value) && base_value != 0.0)) {
    reader.fail("relative", fmt::format("relative = true needs a finite, non-zero base value; "
                                        "{} is {:g} {} in the base scenario",
                                        key, base_value, field.unit));
  }
  const double scale = relative ? base_value : 1.0;
  const std::string unit = relative ? std::string("1 (a factor of the base value)") : field.unit;
  std::vector<double> values;
  if (const toml::node* list = reader.get("values")) {
    for (const auto name : {"start", "stop", "count", "spacing"}) {
      if (reader.get(name) != nullptr) {
        reader.fail(name, "give either values = [...] or start/stop/count, not both");
      }
    }
    const auto* array = list->as_array();
    if (array == nullptr) {
      reader.fail("values", fmt::format("expected an array of numbers in {}, got {}", unit,
                                        io::detail::type_name(*list)));
    }
    if (array->empty()) reader.fail("values", "the grid axis is empty: give at least one value");
    if (std::cmp_greater(array->size(), kMaxAxisValues)) {
      reader.fail("values", fmt::format("more than {} values", kMaxAxisValues));
    }
    for (const auto& element : *array) {
      const io::detail::InputValue v = io::detail::input_value(element);
      if ((v.kind != io::detail::InputValue::Kind::kFloat &&
           v.kind != io::detail::InputValue::Kind::kInteger) ||
          !std::isfinite(v.number)) {
        ctx.fail(ctx.position(element), prefix + ".values",
                 fmt::format("expected finite numbers in {}, got {}", unit, v.type_name));
      }
      values.push_back(v.number * scale);
    }
  } else {
    const auto start = reader.number("start", unit);
    const auto stop = reader.number("stop", unit);
    if (!start || !stop) {
      reader.fail(start ? "stop" : "start",
                  "a grid axis needs values = [...] or start, stop and count");
    }
    const auto count = reader.integer("count", 1, kMaxAxisValues);
    if (!count) reader.fail("count", "a grid axis from start/stop needs count (>= 1)");
    const bool log = reader.choice("spacing", kSpacingNames).value_or(0) == 1;
    if (log && !(*start > 0.0 && *stop > 0.0)) {
      reader.fail(*start > 0.0 ? "stop" : "start", "spacing = \"log\" needs start > 0 and stop > 0");
    }
    for (std::int64_t k = 0; k < *count; ++k) {
      // Value k from its index (no accumulation); the last one is stop exactly.
      const double t = *count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(*count - 1);
      double v = log ? std::exp(std::log(*start) + t * (std::log(*stop) - std::log(*start)))
                     : *start + t * (*stop - *start);
      if (k == 0) v = *start;  // the ends exactly (exp(log(x)) need not be x)
      if (k == *count - 1) v = *stop;
      values.push_back(v * scale);
    }
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!field.bounds.contains(values[i])) {
      reader.fail(reader.get("values") != nullptr ? "values" : (i == 0 ? "start" : "stop"),
                  fmt::format("value {:g} {} (axis value {}) is outside {}'s admissible values {}",
                              values[i], field.unit, i, key, bounds_text(field)));
    }
  }
  std::vector<double> sorted = values;  // O(n log n): an axis may hold a million values
  std::sort(sorted.begin(), sorted.end());
  if (const auto twice = std::adjacent_find(sorted.begin(), sorted.end()); twice != sorted.end()) {
    reader.fail(reader.get("values") != nullptr ? "values" : "count",
                fmt::format("value {:g} appears twice on the axis", *twice));
  }
  return values;
}

// --- the resolved document ---------------------------------------------------------------------------

toml::array numbers(const std::vector<double>& values) {
  toml::array array;
  for (const double v : values) array.push_back(v);
  return array;
}

/// The gains of `config` as [controller] writes them (io::scenario_to_toml), without `type`.
toml::table gains_table(const sim::Scenario& base, const control::ControllerConfig& config) {
  sim::Scenario with = base;
  with.controller = config;
  with.design_plant.reset();
  toml::table root = io::detail::scenario_to_table(with);
  toml::table gains = *root["controller"].as_table();
  gains.erase("type");
  return gains;
}

std::string resolved_document(const Campaign& c, const std::vector<std::string_view>& metrics) {
  toml::table root;
  toml::table campaign;
  campaign.insert("name", c.name);
  campaign.insert("runs", static_cast<std::int64_t>(c.plan.draws));
  campaign.insert("seed", static_cast<std::int64_t>(c.plan.seed));
  campaign.insert("method", std::string(kMethodNames[static_cast<std::size_t>(c.plan.method)]));
  campaign.insert("transient_s", c.transient_s);
  campaign.insert("reseed_noise", c.reseed_noise);
  root.insert("campaign", std::move(campaign));
  root.insert("scenario", io::detail::scenario_to_table(c.base));
  toml::array controllers;
  for (const auto& controller : c.controllers) {
    toml::table entry;
    entry.insert("label", controller.label);
    entry.insert("type", std::string(type_of(controller.config)));
    entry.insert("gains", gains_table(c.base, controller.config));
    if (!controller.gains_file.empty()) entry.insert("gains_from", controller.gains_file);
    controllers.push_back(std::move(entry));
  }
  root.insert("controllers", std::move(controllers));
  if (!c.plan.random.empty()) {
    toml::table parameters;
    for (const auto& p : c.plan.random) {
      toml::table entry;
      entry.insert("distribution",
                   std::string(kDistributionNames[static_cast<std::size_t>(p.distribution.kind)]));
      if (p.distribution.kind == campaign::DistributionKind::normal ||
          p.distribution.kind == campaign::DistributionKind::truncated_normal) {
        entry.insert("mean", p.distribution.mean);
        entry.insert("std_dev", p.distribution.std_dev);
      }
      if (p.distribution.kind != campaign::DistributionKind::normal) {
        entry.insert("lower", p.distribution.lower);
        entry.insert("upper", p.distribution.upper);
      }
      toml::array also;
      for (const auto& f : c.followers) {
        if (c.fields[f.lead].key == p.key) also.push_back(f.field.key);
      }
      if (!also.empty()) entry.insert("also_scales", std::move(also));
      parameters.insert(p.key, std::move(entry));
    }
    root.insert("parameters", std::move(parameters));
  }
  if (!c.plan.grid.empty()) {
    toml::table grid;
    for (const auto& axis : c.plan.grid) {
      toml::table entry;
      entry.insert("values", numbers(axis.values));
      grid.insert(axis.key, std::move(entry));
    }
    root.insert("grid", std::move(grid));
  }
  toml::table store;
  toml::array names;
  for (const auto name : metrics) names.push_back(std::string(name));
  store.insert("metrics", std::move(names));
  root.insert("store", std::move(store));
  std::ostringstream out;
  out << "# A resolved campaign (hydrosteer): the base scenario and the gains inlined, every "
         "default explicit.\n"
      << "# parse_campaign of this text gives the same campaign (resume, replay).\n"
      << toml::toml_formatter(root) << '\n';
  return out.str();
}

// --- what the values imply together ------------------------------------------------------------------

/// A product of counts, exact while it fits in 64 bits: the messages print what the user's
/// numbers multiply to, not a rounded 1e+08.
class ExactCount {
 public:
  void times(std::uint64_t factor) noexcept {
    if (!overflow_ && __builtin_mul_overflow(value_, factor, &value_)) overflow_ = true;
  }
  [[nodiscard]] std::string text() const {
    return overflow_ ? fmt::format("more than {}", std::numeric_limits<std::uint64_t>::max())
                     : fmt::format("{}", value_);
  }

 private:
  std::uint64_t value_ = 1;
  bool overflow_ = false;
};

void check_size(const Campaign& c, const io::detail::LoadContext& ctx) {
  double points = 1.0;
  ExactCount exact_points;
  for (const auto& axis : c.plan.grid) {
    points *= static_cast<double>(axis.values.size());
    exact_points.times(axis.values.size());
  }
  ExactCount exact_runs = exact_points;
  exact_runs.times(c.plan.draws);
  exact_runs.times(c.controllers.size());
  const double runs =
      points * static_cast<double>(c.plan.draws) * static_cast<double>(c.controllers.size());
  const std::string shape =
      fmt::format("{} grid point(s) x {} draw(s) ([campaign] runs) x {} controller(s) = {} runs",
                  exact_points.text(), c.plan.draws, c.controllers.size(), exact_runs.text());
  const std::string where = c.plan.grid.empty() ? "campaign.runs" : "grid";
  if (runs > kMaxRuns) {
    ctx.fail_at(where, fmt::format("{}: more than the {} a campaign may hold; reduce runs, "
                                   "the grid or the controllers, or split the campaign",
                                   shape, static_cast<std::uint64_t>(kMaxRuns)));
  }
  const double periods = std::round(c.base.simulation.duration_s /
                                    c.base.simulation.control_period_s);
  if (runs * periods > kMaxTotalPeriods) {
    ctx.fail_at(where, fmt::format("{} of {:g} control periods each ({:g} s at {:g} s) is {:.3g} "
                                   "periods, above the {:g} a campaign may take (about a week "
                                   "of one core); shorten the runs or run fewer",
                                   shape, periods, c.base.simulation.duration_s,
                                   c.base.simulation.control_period_s, runs * periods,
                                   kMaxTotalPeriods));
  }
  const double columns = kFixedColumns + static_cast<double>(c.fields.size()) +
                         static_cast<double>(c.metrics.size());
  const double bytes = runs * (kRowOverheadBytes + kBytesPerColumn * columns);
  if (bytes > kMaxDatabaseBytes) {
    ctx.fail_at(c.metrics.size() > 1 ? "store.metrics" : where,
                fmt::format("{} of {:g} columns make a database of about {:.1f} GiB, above "
                            "the {:g} GiB a campaign may write; store fewer metrics or run "
                            "fewer",
                            shape, columns, bytes / (1024.0 * 1024.0 * 1024.0),
                            kMaxDatabaseBytes / (1024.0 * 1024.0 * 1024.0)));
  }
}

std::vector<campaign::MetricColumn> load_metrics(const toml::table& root, io::detail::LoadContext& ctx,
                                                 std::vector<std::string_view>& names) {
  const auto all = campaign::metric_columns();
  std::vector<std::string_view> valid;
  for (const auto& column : all) valid.push_back(column.name);
  std::vector<campaign::MetricColumn> chosen(all.begin(), all.end());
  names = valid;
  const toml::node* node = root.get("store");
  if (node == nullptr) return chosen;
  const auto& table = require_table(*node, ctx, "store");
  ctx.remember("store", ctx.position(*node));
  TableReader reader(table, ctx, "store");
  reader.allow_only(kStoreKeys);
  const toml::node* metrics = table.get("metrics");
  if (metrics == nullptr) return chosen;
  if (const auto* text = metrics->as_string(); text != nullptr && text->get() == "all") {
    return chosen;
  }
  const auto* array = metrics->as_array();
  if (array == nullptr) {
    reader.fail("metrics", fmt::format("expected \"all\" or an array of metric names, got {}; "
                                       "valid names: {}",
                                       io::detail::type_name(*metrics), io::detail::join(valid)));
  }
  if (array->empty()) reader.fail("metrics", "store at least one metric (or \"all\")");
  chosen.clear();
  names.clear();
  for (const auto& element : *array) {
    const auto* text = element.as_string();
    if (text == nullptr) {
      ctx.fail(ctx.position(element), "store.metrics",
               fmt::format("expected metric names (strings), got {}", io::detail::type_name(element)));
    }
    const auto it = std::find(valid.begin(), valid.end(), text->get());
    if (it == valid.end()) {
      ctx.fail(ctx.position(element), "store.metrics",
               io::detail::unknown_name_message(text->get(), valid, "a metric"));
    }
    if (std::find(names.begin(), names.end(), *it) != names.end()) {
      ctx.fail(ctx.position(element), "store.metrics",
               fmt::format("'{}' is listed twice", text->get()));
    }
    names.push_back(*it);
  }
  // Stored in metric_columns() order whatever the file's order (one column order everywhere).
  std::vector<std::string_view> ordered;
  for (const auto& column : all) {
    if (std::find(names.begin(), names.end(), column.name) != names.end()) {
      chosen.push_back(column);
      ordered.push_back(column.name);
    }
  }
  names = ordered;
  return chosen;
}

Campaign parse_document(const toml::table& root, const std::string& source_name,
                        const fs::path& base_dir, const CampaignLoadOptions& options) {
  io::detail::LoadContext ctx(source_name);
  for (const auto& [key, node] : root) {
    bool known = false;
    for (const auto v : kTopLevel) known = known || v == key.str();
    if (!known) {
      ctx.fail(ctx.position(key), std::string(key.str()),
               io::detail::unknown_key_message(key.str(), kTopLevel, "table"));
    }
    ctx.remember(std::string(key.str()), ctx.position(key));
  }
  const toml::node* campaign_node = root.get("campaign");
  if (campaign_node == nullptr) {
    ctx.fail({source_name}, "campaign",
             "a campaign file needs a [campaign] table (name, scenario, runs, seed, method)");
  }
  const auto& campaign_table = require_table(*campaign_node, ctx, "campaign");
  TableReader campaign(campaign_table, ctx, "campaign");
  campaign.allow_only(kCampaignKeys);
  for (const auto& [key, node] : campaign_table) {
    ctx.remember(campaign.path(key.str()), ctx.position(key));
  }

  Campaign c;
  c.source_name = source_name;
  c.name = campaign.string("name").value_or("campaign");
  if (c.name.empty()) campaign.fail("name", "must not be empty");
  c.base = load_base(root, campaign, ctx, base_dir, c.inputs);
  c.plan.draws = static_cast<std::size_t>(campaign.integer("runs", 1, kMaxDraws).value_or(kDefaultDraws));
  if (options.draws) {
    if (*options.draws < 1 || *options.draws > static_cast<std::size_t>(kMaxDraws)) {
      throw io::InputError({"--runs"}, "campaign.runs",
                       fmt::format("{} is out of range: must be an integer in [1, {}]",
                                   *options.draws, kMaxDraws));
    }
    c.plan.draws = *options.draws;
  }
  c.plan.seed = static_cast<std::uint64_t>(
      campaign.integer("seed", 0, static_cast<std::int64_t>(sim::limits::kMaxSeed)).value_or(1));
  if (options.seed) {
    if (*options.seed > sim::limits::kMaxSeed) {
      ctx.fail(
          ctx.locate("campaign"), "campaign.seed",
          fmt::format("the seed override {} exceeds {}", *options.seed, sim::limits::kMaxSeed));
    }
    c.plan.seed = *options.seed;
  }
  c.plan.method = static_cast<campaign::SamplingMethod>(
      campaign.choice("method", kMethodNames).value_or(0));
  c.transient_s = campaign.number("transient_s", "s").value_or(kDefaultTransient_s);
  if (!(c.transient_s >= 0.0 && c.transient_s < c.base.simulation.duration_s)) {
    campaign.fail("transient_s",
                  fmt::format("{:g} s must lie in [0, simulation.duration_s = {:g} s)",
                              c.transient_s, c.base.simulation.duration_s));
  }
  c.reseed_noise = campaign.boolean("reseed_noise").value_or(true);
  c.controllers = load_controllers(root, ctx, base_dir, c.base);

  // The sampled keys: the grid axes, then the random parameters (SamplingPlan's order).
  std::vector<std::pair<std::string, const toml::table*>> axes;
  std::vector<std::pair<std::string, const toml::table*>> parameters;
  if (const toml::node* grid = root.get("grid")) {
    axes = leaves_in_file_order(require_table(*grid, ctx, "grid"), "values", ctx, "grid");
    if (axes.empty()) ctx.fail(ctx.position(*grid), "grid", "[grid] has no axis");
  }
  if (const toml::node* random = root.get("parameters")) {
    parameters = leaves_in_file_order(require_table(*random, ctx, "parameters"),
                                      "distribution", ctx, "parameters");
    if (parameters.empty()) {
      ctx.fail(ctx.position(*random), "parameters", "[parameters] has no parameter");
    }
  }
  for (const auto& [key, table] : axes) {
    sim::ScenarioField field;
    c.plan.grid.push_back({key, load_axis(key, *table, c.base, field, ctx)});
    c.fields.push_back(std::move(field));
  }
  for (const auto& [key, table] : parameters) {
    for (const auto& axis : c.plan.grid) {
      if (axis.key == key) {
        ctx.fail(ctx.position(*table), "parameters." + key,
                 fmt::format("'{}' is both a grid axis and a random parameter: it can be only "
                             "one",
                             key));
      }
    }
    sim::ScenarioField field;
    c.plan.random.push_back(
        load_parameter(key, *table, c.base, field, c.fields.size(), c.followers, ctx));
    c.fields.push_back(std::move(field));
  }
  // A follower is moved by its lead alone: not sampled itself, not following twice.
  for (std::size_t i = 0; i < c.followers.size(); ++i) {
    const std::string& key = c.followers[i].field.key;
    const std::string where = "parameters." + c.fields[c.followers[i].lead].key;
    for (const auto& f : c.fields) {
      if (f.key == key) {
        ctx.fail(ctx.locate(where), where,
                 fmt::format("also_scales: '{}' is sampled itself; it cannot also follow another "
                             "key",
                             key));
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (c.followers[j].field.key == key) {
        ctx.fail(ctx.locate(where), where, fmt::format("also_scales: '{}' follows two keys", key));
      }
    }
  }
  std::vector<std::string_view> metric_names;
  c.metrics = load_metrics(root, ctx, metric_names);
  check_size(c, ctx);
  c.resolved_toml = resolved_document(c, metric_names);
  return c;
}

}  // namespace

Campaign parse_campaign(std::string_view toml_text, const std::string& source_name,
                        const fs::path& base_dir, const CampaignLoadOptions& options) {
  io::require_text(toml_text, source_name, "campaign file");
  const toml::table root = io::detail::parse_toml(toml_text, source_name);
  // Absolute, so that the resolved copy's paths (CSV profiles, gains files) load from anywhere.
  return parse_document(root, source_name, fs::absolute(base_dir).lexically_normal(), options);
}

Campaign load_campaign(const fs::path& file, const CampaignLoadOptions& options) {
  const std::string text = io::read_text_file(file, "campaign file", io::kMaxScenarioFileBytes);
  return parse_campaign(text, file.string(), file.parent_path().empty() ? "." : file.parent_path(),
                        options);
}

sim::Scenario sample_scenario(const Campaign& campaign, std::size_t sample_index) {
  sim::Scenario scenario = campaign.base;
  std::vector<double> values(campaign.fields.size());
  campaign.plan.sample(sample_index, values);
  for (std::size_t k = 0; k < values.size(); ++k) campaign.fields[k].ref(scenario) = values[k];
  for (const auto& f : campaign.followers) f.field.ref(scenario) = values[f.lead] * f.ratio;
  if (campaign.reseed_noise) {
    // Distinct streams of the sample seed: the sensors' noise and the random force. The
    // reference (a multi-sine's seed) is left alone: every sample tracks the same task.
    const std::uint64_t seed = campaign.plan.sample_seed(sample_index);
    const auto derived = [&](std::uint64_t stream) {
      return analysis::run_seed(seed, stream) & sim::limits::kMaxSeed;
    };
    scenario.sensors.seed = derived(kSensorNoiseStream);
    if (auto* force = std::get_if<sim::RandomForceSpec>(&scenario.disturbance.profile)) {
      force->seed = derived(kRandomForceStream);
    }
  }
  return scenario;
}

}  // namespace hydrosteer::campaign
