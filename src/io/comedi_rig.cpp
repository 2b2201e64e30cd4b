#include "hydrosteer/io/comedi_rig.hpp"

#include <array>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "hydrosteer/io/error.hpp"
#include "load_context.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {
constexpr std::array<std::string_view, 4> kChannelTables{"position", "pressure1", "pressure2",
                                                        "valve"};
}

rt::ComediRig parse_comedi_rig(std::string_view toml_text, const std::string& source_name) {
  detail::LoadContext ctx(source_name);
  const toml::table root = detail::parse_toml(toml_text, source_name);
  rt::ComediRig rig;
  detail::load_table(root, rig, ctx, "",
                     std::vector<std::string_view>(kChannelTables.begin(), kChannelTables.end()));
  rt::ComediChannel* const channels[] = {&rig.position, &rig.pressure1, &rig.pressure2, &rig.valve};
  for (std::size_t i = 0; i < kChannelTables.size(); ++i) {
    const std::string_view name = kChannelTables[i];
    const toml::node* node = root.get(name);
    if (node == nullptr) {
      throw InputError({source_name}, std::string(name),
                       fmt::format("missing table [{}]: every channel of the rig must be mapped "
                                   "explicitly (subdevice, channel, range, unit_per_volt, ...)",
                                   name));
    }
    const toml::table* table = node->as_table();
    if (table == nullptr) {
      ctx.fail(ctx.position(*node), std::string(name),
               fmt::format("expected a table, got {}", detail::type_name(*node)));
    }
    detail::load_table(*table, *channels[i], ctx, name);
  }
  return rig;
}

rt::ComediRig load_comedi_rig(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError({name}, "", "cannot read rig file: no such regular file");
  }
  std::ifstream in(file);
  if (!in) throw InputError({name}, "", "cannot read rig file: not readable");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_comedi_rig(text.str(), name);
}

}  // namespace hydrosteer::io
