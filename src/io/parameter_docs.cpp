#include "hydrosteer/io/parameter_docs.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/sim/scenario.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

struct Row {
  std::string key, unit, default_value, admissible, doc;
};

struct Section {
  std::string title;  // "[plant.fluid]" or "[reference] kind = \"sine\""
  std::vector<Row> rows;
  std::string note;   // a table without keys of its own says what it holds instead
};

constexpr std::string_view kDesignPlantNote =
    "The plant the controller is designed on (its nominal model), with the same sub-tables and "
    "keys as `[plant]`: `[controller.design_plant.fluid]`, `.cylinder`, `.load`, `.valve`. "
    "Absent: the controller is designed on the true plant `[plant]`. Present: a full plant "
    "description whose omitted keys take the `[plant]` values, so a file states only what "
    "the controller believes differently (the paper's 4.2.2: `mass_kg = 100.0` while the "
    "true slider weighs 120 kg). Not allowed with `[open_loop]`.";

std::string number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf (omit the key)" : "-inf (omit the key)";
  return fmt::format("{:g}", value);
}

template <class S>
Section describe(std::string title, const S& defaults) {
  Section section{std::move(title), {}, {}};
  const auto add = [&](const auto& row) {
    using R = std::decay_t<decltype(row)>;
    const auto& value = defaults.*(row.member);
    Row out{std::string(row.key), "", "", "", std::string(row.doc)};
    if constexpr (requires { row.names; }) {
      out.unit = "-";
      out.default_value = fmt::format("\"{}\"", row.names[static_cast<std::size_t>(value)]);
      out.admissible = "one of: " + detail::join(std::span<const std::string_view>(row.names));
    } else if constexpr (std::is_same_v<R, BoolFieldInfo<S>>) {
      out.unit = "-";
      out.default_value = value ? "true" : "false";
      out.admissible = "true, false";
    } else if constexpr (std::is_same_v<R, StringFieldInfo<S>>) {
      out.unit = "text";
      out.default_value = fmt::format("\"{}\"", value);
      out.admissible = row.must_be_non_empty ? "non-empty" : "any";
    } else if constexpr (std::is_same_v<R, FieldInfo<S>>) {
      out.unit = std::string(row.unit);
      out.default_value = number(value);
      out.admissible = row.bounds.describe();
    } else {  // integer rows
      out.unit = std::string(row.unit);
      out.default_value = fmt::format("{}", value);
      out.admissible = fmt::format("integer in [{}, {}]", row.lower, row.upper);
    }
    section.rows.push_back(std::move(out));
  };
  detail::for_each_table<S>([&](const auto& rows) { detail::for_each_row(rows, add); });
  return section;
}

template <class Variant>
void describe_alternatives(std::vector<Section>& out, std::string_view table,
                           std::string_view selector) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (out.push_back(describe(
         fmt::format("[{}] {} = \"{}\"", table, selector,
                     variant_name<std::variant_alternative_t<I, Variant>>()),
         std::variant_alternative_t<I, Variant>{})),
     ...);
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

std::vector<Section> all_sections() {
  const sim::Scenario d;
  std::vector<Section> s;
  s.push_back(describe("[scenario]", d));
  s.push_back(describe("[plant.fluid]", d.plant.fluid));
  s.push_back(describe("[plant.cylinder]", d.plant.cylinder));
  s.push_back(describe("[plant.load]", d.plant.load));
  s.push_back(describe("[plant.valve]", d.plant.valve));
  s.push_back(describe("[sensors]", d.sensors));
  s.push_back(describe("[sensors.position]", d.sensors.position));
  s.push_back(describe("[sensors.pressure1]", d.sensors.pressure1));
  s.push_back(describe("[sensors.pressure2]", d.sensors.pressure2));
  s.push_back(describe("[actuator]", d.actuator));
  s.push_back(describe("[simulation]", d.simulation));
  describe_alternatives<sim::ReferenceSpec>(s, "reference", "kind");
  s.push_back(describe("[disturbance] (any kind)", d.disturbance));
  describe_alternatives<decltype(d.disturbance.profile)>(s, "disturbance", "kind");
  describe_alternatives<control::ControllerConfig>(s, "controller", "type");
  s.push_back(Section{"[controller.design_plant]", {}, std::string(kDesignPlantNote)});
  return s;
}

std::string escape_cell(std::string text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

}  // namespace

std::string parameter_markdown() {
  std::string text;
  for (const auto& section : all_sections()) {
    text += fmt::format("#### `{}`\n\n", section.title);
    if (!section.note.empty()) {
      text += section.note + "\n\n";
      continue;
    }
    if (section.rows.empty()) {
      text += "No parameters.\n\n";
      continue;
    }
    text += "| key | unit | default | admissible | meaning and source |\n";
    text += "|---|---|---|---|---|\n";
    for (const auto& r : section.rows) {
      text += fmt::format("| `{}` | {} | {} | {} | {} |\n", r.key, escape_cell(r.unit),
                          escape_cell(r.default_value), escape_cell(r.admissible),
                          escape_cell(r.doc));
    }
    text += "\n";
  }
  return text;
}

std::string parameter_text() {
  std::string text;
  for (const auto& section : all_sections()) {
    text += section.title + "\n";
    if (!section.note.empty()) text += "  " + section.note + "\n";
    for (const auto& r : section.rows) {
      text += fmt::format("  {} = {}  [{}]  admissible: {}\n      {}\n", r.key, r.default_value,
                          r.unit, r.admissible, r.doc);
    }
    text += "\n";
  }
  return text;
}

}  // namespace hydrosteer::io
