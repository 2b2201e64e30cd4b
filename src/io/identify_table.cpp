// The [identify] table of a scenario document (sim/identify_spec.hpp): its keys and the
// [identify.columns] and [identify.units] sub-tables through their Describe<> tables,
// [identify.free] as `KEY = [LO, HI]` (or `KEY = []` for the default interval), where KEY is
// a dotted scenario key, written bare (TOML then nests it: identify.free.plant.load.mass_kg)
// or quoted.
#include <fmt/format.h>

#include "identify_table.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io::detail {

namespace {

constexpr std::array<std::string_view, 3> kIdentifySubTables{"columns", "units", "free"};

/// Collects `KEY = [LO, HI]` entries of [identify.free], joining nested tables into dotted keys.
void load_free(const toml::table& table, const std::string& prefix, sim::IdentifySpec& spec,
               LoadContext& ctx) {
  for (const auto& entry : table) {
    const auto& key = entry.first;
    const auto& node = entry.second;
    const std::string dotted = prefix.empty() ? std::string(key.str())
                                              : prefix + "." + std::string(key.str());
    const std::string path = "identify.free." + dotted;
    ctx.remember(path, ctx.position(key));
    if (const auto* nested = node.as_table()) {
      load_free(*nested, dotted, spec, ctx);
      continue;
    }
    const auto* array = node.as_array();
    const auto fail = [&] {
      ctx.fail(ctx.position(node), path,
               fmt::format("expected [LO, HI] (two numbers, the search interval in the key's "
                           "unit) or [] (its default interval); got {}",
                           type_name(node)));
    };
    if (array == nullptr || (array->size() != 0 && array->size() != 2)) {
      fail();
      return;
    }
    sim::FreeParameterSpec free{dotted};
    if (array->size() == 2) {
      const auto number = [&](std::size_t i) {
        const toml::node* item = array->get(i);
        if (item == nullptr) fail();
        if (const auto* f = item != nullptr ? item->as_floating_point() : nullptr) return f->get();
        if (const auto* n = item != nullptr ? item->as_integer() : nullptr) {
          return static_cast<double>(n->get());
        }
        fail();
        return 0.0;
      };
      free.lower = number(0);
      free.upper = number(1);
    }
    spec.free.push_back(std::move(free));
  }
}

}  // namespace

void load_identify_table(const toml::table& root, LoadContext& ctx, sim::Scenario& scenario) {
  const toml::node* node = root.get("identify");
  if (node == nullptr) return;
  const auto* table = node->as_table();
  if (table == nullptr) {
    ctx.fail(ctx.position(*node), "identify",
             fmt::format("expected a table ([identify]), got {}", type_name(*node)));
  }
  sim::IdentifySpec spec;
  load_table(*table, spec, ctx, "identify",
             std::vector<std::string_view>(kIdentifySubTables.begin(), kIdentifySubTables.end()));
  const auto sub = [&](std::string_view name) -> const toml::table* {
    const toml::node* n = table->get(name);
    if (n == nullptr) return nullptr;
    const std::string path = "identify." + std::string(name);
    ctx.remember(path, ctx.position(*n));
    const auto* t = n->as_table();
    if (t == nullptr) {
      ctx.fail(ctx.position(*n), path,
               fmt::format("expected a table ([{}]), got {}", path, type_name(*n)));
    }
    return t;
  };
  if (const auto* t = sub("columns")) load_table(*t, spec.columns, ctx, "identify.columns");
  if (const auto* t = sub("units")) load_table(*t, spec.units, ctx, "identify.units");
  if (const auto* t = sub("free")) load_free(*t, "", spec, ctx);
  scenario.identify = std::move(spec);
}

}  // namespace hydrosteer::io::detail
